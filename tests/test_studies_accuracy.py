"""``accuracy = REL`` in a study case (issue 16): the case gets ``buckle --accuracy``'s model and mesh,
chosen once for the whole case at its worst (eta, ends) point.

Independent routes: the worst point's row is ``buckle --accuracy`` at that point (the command's own
choice and solve), every other row is ``buckle`` with the chosen mesh spelled out (``--n-x --n-r
--rod-theory``), and the chooser run point by point (``choose_model``) must never ask for more than the
case's mesh. Refusals are one-line ParameterErrors naming ``case.N.KEY``, raised before anything is
written."""

from __future__ import annotations

import json

import pytest

from fem_rodmatrix import backends
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.accuracy3d_choice import choose_model
from fem_rodmatrix.study import apply_overrides, load_study, point_id, study_from_document
from fem_rodmatrix.sweep import run_sweep
from helpers import cli_json

ETAS = [1e4, 1e5]
#: the request of the harmonic case: at 3e-4 the chooser's meshes differ between the points (buckle
#: --accuracy alone: 24 x 18 Euler-Bernoulli at eta = 1e4 pinned .. 31 x 18 Timoshenko at 1e5 clamped),
#: so the case's one mesh is visibly the worst point's
REL = 3e-4


def _doc(case: dict, ends=("pinned", "clamped"), etas=ETAS, matrix=None) -> dict:
    return {"study": {"name": "acc", "ends": list(ends)}, "eta": {"start": 1e4, "stop": 1e4, "points": 1},
            "matrix": matrix or {}, "case": [{"eta_values": list(etas), "modes": 4, **case}]}


def _f(modes) -> list:
    return [m["f"] for m in modes]


@pytest.fixture(scope="module")
def harmonic_run(tmp_path_factory):
    study = study_from_document(_doc({"accuracy": REL}), "acc")
    out = tmp_path_factory.mktemp("acc")
    rows = run_sweep(study, out, log=lambda *_: None, vtk=False)
    return study, out, rows


def test_the_worst_point_is_buckles_own_choice(harmonic_run, capsys):
    study, _, rows = harmonic_run
    choice = rows[0]["mesh"]["accuracy_choice"]
    assert all(r["mesh"]["accuracy_choice"] == choice and r["mesh"]["accuracy"] == REL for r in rows)
    assert all(r["model"] == "axisym" and r["accuracy"] == REL and r["mesh_level"] is None for r in rows)
    at = choice["chosen_at"]
    # the largest eta and clamped ends need the most half-waves per rod element (n_check = n_2 + 2)
    assert at == {"eta": 1e5, "ends": "clamped"} and choice["points_evaluated"] == 4
    worst = next(r for r in rows if r["eta"] == at["eta"] and r["ends"] == at["ends"])
    cli = cli_json(capsys, ["buckle", "--accuracy", str(REL), "--eta", "1e5", "--ends", "clamped", "--modes", "4",
                         "--json"])
    assert {k: choice[k] for k in cli["mesh"]["accuracy_choice"]} == cli["mesh"]["accuracy_choice"]
    # the same mesh and operators, assembled and solved again: the condensed dense eigensolve repeats
    # (measured: equal to the last bit); 1e-9 is far above round-off (~1e-13 for a reordered
    # assembly) and far below what another mesh or rod theory changes (> 1e-5, the estimate's scale)
    assert _f(worst["modes"]) == pytest.approx(_f(cli["modes"]), rel=1e-9)
    assert worst["delta_f_over_f_cr"] == pytest.approx(cli["delta_f_over_f_cr"], rel=1e-8)


def test_every_row_is_buckle_on_the_chosen_mesh(harmonic_run, capsys):
    _, _, rows = harmonic_run
    choice = rows[0]["mesh"]["accuracy_choice"]
    mesh = ["--n-x", str(choice["n_x"]), "--n-r", str(choice["n_r"]), "--rod-theory", choice["rod_theory"]]
    for row in rows:
        if (row["eta"], row["ends"]) == (1e5, "clamped"):
            continue  # the test above
        cli = cli_json(capsys, ["buckle", "--eta", f"{row['eta']:g}", "--ends", row["ends"], "--modes", "4", "--json",
                             *mesh])
        assert row["mesh"]["n_x"] == cli["mesh"]["n_x"] == choice["n_x"]
        assert _f(row["modes"]) == pytest.approx(_f(cli["modes"]), rel=1e-9)  # as above


def test_no_point_asks_for_more_than_the_case_mesh(harmonic_run):
    """The chooser, point by point, never needs a finer mesh than the one the case got (the worst point
    covers them all, or the case took their envelope)."""
    study, _, rows = harmonic_run
    choice = rows[0]["mesh"]["accuracy_choice"]
    geometry = backends.case_geometry(study, study.cases[0])
    for ends in study.ends:
        for eta in ETAS:
            own = choose_model(geometry, eta, ends, REL)
            assert own.n_x <= choice["n_x"] and own.n_r <= choice["n_r"]
            assert own.rod_theory == "euler-bernoulli" or choice["rod_theory"] == "timoshenko"
    assert choose_model(geometry, 1e4, "pinned", REL).n_x < choice["n_x"]  # the case's mesh is not every point's


def test_a_resumed_run_gives_the_same_rows(harmonic_run, monkeypatch):
    study, out, rows = harmonic_run
    monkeypatch.setattr(backends.SweepModel, "solve", lambda *a: pytest.fail("recomputed a finished point"))
    again = run_sweep(study, out, log=lambda *_: None, vtk=False)
    assert json.dumps(again, sort_keys=True) == json.dumps(rows, sort_keys=True)


def test_choice_etas_keep_both_ends_of_a_long_grid():
    etas = [float(k) for k in range(1, 1001)]
    picked = backends.choice_etas(etas[::-1])
    assert len(picked) == backends.CHOICE_POINTS and picked[0] == 1.0 and picked[-1] == 1000.0
    assert backends.choice_etas([3.0, 1.0]) == [1.0, 3.0]


def test_a_scene_gets_the_3d_model_by_itself():
    """With accuracy and no model, as ``buckle --accuracy``: harmonic for the concentric cylinder, 3d
    for a scene without axisymmetry; an explicit harmonic model for such a scene stays refused."""
    concentric = study_from_document(_doc({"accuracy": 1e-2}), "acc").cases[0]
    offset = study_from_document(_doc({"accuracy": 1e-2, "scene": {"rod_offset_m": 0.0025}}), "acc").cases[0]
    assert (concentric.model, offset.model) == ("axisym", "3d")
    assert offset.label == "3d-surface-sleeve-sliding-acc0.01-offset0.0025"
    with pytest.raises(ParameterError, match=r"case\.0\.model"):
        study_from_document(_doc({"accuracy": 1e-2, "model": "axisym", "scene": {"rod_offset_m": 0.0025}}), "acc")


def test_set_gives_every_case_the_accuracy():
    doc = _doc({"label": "one"})
    doc["case"].append({"label": "two", "matrix_radius_m": 0.02})
    study = study_from_document(apply_overrides(doc, ["case.accuracy=3e-3"]), "acc")
    assert [c.accuracy for c in study.cases] == [3e-3, 3e-3]


def test_studies_without_accuracy_keep_their_ids_and_resolved_form():
    """The new case fields at their default stay out of study.json and the point ids (earlier run
    directories resume)."""
    study = load_study("paper_fe")
    for case in study.resolved()["cases"]:
        assert not {"accuracy", "matrix_length_m", "rod_start_m", "rod_end_size_over_a"} & set(case)
    # the id of the paper's first point (axisym default, pinned, eta = 5.4e4) as the study.py before
    # these fields computed it (commit 167b4f0, run on this file)
    assert point_id(study, study.cases[0], "pinned", 54000.0) == "6235a3ffb1cfb671"


REFUSED = [
    ({"accuracy": 0.5}, "case.0.accuracy", "a relative error in [1e-05, 0.05]"),
    ({"accuracy": 0.0}, "case.0.accuracy", "a relative error in"),
    ({"accuracy": True}, "case.0.accuracy", "a relative error in"),
    ({"accuracy": "1e-3"}, "case.0.accuracy", "a relative error in"),
    ({"accuracy": 1e-3, "mesh": "fine"}, "case.0.mesh", "left out with accuracy"),
    ({"accuracy": 1e-3, "rod_element_size_m": 0.004}, "case.0.rod_element_size_m", "left out with accuracy"),
    ({"accuracy": 1e-3, "rod_theory": "timoshenko"}, "case.0.rod_theory", "left out with accuracy"),
    ({"accuracy": 1e-3, "model": "3d", "coupling": "line"}, "case.0.coupling", "left out with accuracy"),
    ({"accuracy": 1e-3, "model": "winkler"}, "case.0.accuracy", "no mesh to pick"),
    ({"accuracy": 1e-3, "coupling": "solid"}, "case.0.accuracy", "no a-priori estimate"),
]


@pytest.mark.parametrize("case, name, fragment", REFUSED)
def test_refusals_name_the_case_key(case, name, fragment):
    with pytest.raises(ParameterError) as info:
        study_from_document(_doc(case), "acc")
    assert info.value.parameter == name and fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_an_unreachable_3d_request_is_refused_before_any_file(tmp_path):
    study = study_from_document(_doc({"accuracy": 1e-5, "scene": {"rod_offset_m": 0.0025}}, ends=("pinned",),
                                     etas=[1e5]), "acc")
    out = tmp_path / "run"
    with pytest.raises(ParameterError) as info:
        run_sweep(study, out, log=lambda *_: None)
    assert info.value.parameter == "case.0.accuracy" and "for this scene with the 3D model" in str(info.value)
    assert not out.exists()


def test_a_3d_case_is_buckles_3d_choice(tmp_path, capsys):
    """A 3D case (model 3d on the concentric cylinder, as buckle --model 3d --accuracy): two 3D
    preparations of ~25k dofs, ~3.5 s at load 4."""
    study = study_from_document(_doc({"accuracy": 1e-2, "model": "3d", "modes": 2}, ends=("pinned",), etas=[1e4]),
                                "acc")
    rows = run_sweep(study, tmp_path, log=lambda *_: None, vtk=False)
    cli = cli_json(capsys, ["buckle", "--model", "3d", "--accuracy", "1e-2", "--eta", "1e4", "--modes", "2", "--json"])
    choice = rows[0]["mesh"]["accuracy_choice"]
    assert rows[0]["model"] == cli["model"] == choice["model"] == "3d"
    assert {k: choice[k] for k in cli["mesh"]["accuracy_choice"]} == cli["mesh"]["accuracy_choice"]
    assert rows[0]["dofs"] == cli["dofs"]
    # the same mesh (gmsh, deterministic) and condensed solve: f repeats (measured: equal to the last
    # bit); 1e-8 is above the round-off of a reordered 3D factorisation (~1e-12) and far below what
    # another mesh changes (> 1e-4 at this request)
    assert _f(rows[0]["modes"]) == pytest.approx(_f(cli["modes"]), rel=1e-8)


def test_a_worst_point_that_does_not_cover_the_others_gives_their_envelope(monkeypatch):
    """The rule itself, on made-up choices (the real chooser's meshes grow together with eta): the
    costliest point (30 x 20, Timoshenko) has fewer rod elements than another's (40 x 10): the case
    takes 40 x 20 with the Timoshenko rod, and says so."""
    from fem_rodmatrix.solve import accuracy3d_choice
    from fem_rodmatrix.solve.accuracy import AccuracyChoice

    made = {1e4: AccuracyChoice(40, 10, "euler-bernoulli", 3, 5, 1e-4, 1e-4, 1e-4, 3),
            1e5: AccuracyChoice(30, 20, "timoshenko", 5, 7, 2e-4, 1e-4, 1e-5, 5)}
    monkeypatch.setattr(accuracy3d_choice, "choose_model", lambda geometry, eta, ends, rel, model=None: made[eta])
    study = study_from_document({**_doc({"accuracy": 1e-3}, ends=("pinned",)), "study": {"name": "envelope",
                                                                                         "ends": ["pinned"]}}, "acc")
    monkeypatch.setattr(backends, "_CHOICES", {})
    case_choice = backends.case_accuracy_choice(study, study.cases[0])
    c = case_choice.choice
    assert (c.n_x, c.n_r, c.rod_theory) == (40, 20, "timoshenko")
    assert case_choice.envelope and case_choice.covers and (case_choice.eta, case_choice.ends) == (1e5, "pinned")
    assert dict(case_choice.mesh_items())["accuracy_choice"]["envelope"] is True
    assert "envelope of 2 points" in case_choice.summary()
    # the options the case is prepared with are the envelope's
    options = backends.case_options(study.cases[0], c)
    assert (options.n_x, options.n_r, options.rod_theory) == (40, 20, "timoshenko")


def test_the_request_is_delivered_against_the_exact_reference(tmp_path):
    """Pinned ends, sleeve, sliding matrix ends: the exact-finite foundation (each row's
    ``exact_sliding_f_cr``) is the harmonic Euler-Bernoulli model's exact answer (docs/theory.md
    section 2). At 1e-3 the case gets 24 x 14 Euler-Bernoulli for eta 1e4..1e5 (estimate 5.65e-4 at
    the worst point; measured on f_cr 9.1e-5 and 2.0e-4): every row is within the request and within
    the case's estimate (a margin of 2.8x on the estimate, 5x on the request)."""
    lines = []
    study = study_from_document(_doc({"accuracy": 1e-3}, ends=("pinned",)), "acc")
    rows = run_sweep(study, tmp_path, log=lines.append, vtk=False)
    for row in rows:
        choice = row["mesh"]["accuracy_choice"]
        assert choice["rod_theory"] == "euler-bernoulli"
        error = abs(row["f_cr"] / row["exact_sliding_f_cr"] - 1.0)
        assert error <= 1e-3 and error <= choice["estimate"], (row["eta"], error)
    assert any("chosen at eta = 100000, pinned ends (the worst of 2 points)" in line for line in lines), lines


def test_the_preflight_checks_the_chosen_mesh_not_the_level():
    """At eta = 1e9 the default level cannot resolve the modes (the sweep's preflight refuses
    case.0.mesh, as buckle refuses its level), while accuracy = 1e-3 picks a mesh that does (buckle
    --accuracy 1e-3 --eta 1e9 runs on 677 x 16): the preflight passes that case."""
    from fem_rodmatrix.commands.sweep import preflight

    preflight(study_from_document(_doc({"model": "axisym", "accuracy": 1e-3}, etas=[1e9]), "acc"))
    with pytest.raises(ParameterError) as err:
        preflight(study_from_document(_doc({"model": "axisym"}, etas=[1e9]), "acc"))
    assert err.value.parameter == "case.0.mesh"


def test_a_3d_case_takes_the_timoshenko_rod_when_one_point_needs_it(monkeypatch):
    """Made-up 3D choices: the costliest point's mesh is Euler-Bernoulli, a cheaper point's needs the
    Timoshenko rod (its own choice): the case's one model is the costliest mesh with the Timoshenko
    rod (as the harmonic envelope takes it), which then covers both, and the case is prepared with it."""
    from fem_rodmatrix.solve import accuracy3d_choice
    from fem_rodmatrix.solve.accuracy3d import Accuracy3DChoice

    def made(n_axial, theory, dofs):
        return Accuracy3DChoice(n_axial, 16, 1.5, 4, 0.01, 0.097, 5, 7, 1e-4, 1e-4, 1e-4, 1e-4, dofs, 1, (),
                                rod_theory=theory)

    by_eta = {1e4: made(20, "timoshenko", 50_000), 1e5: made(30, "euler-bernoulli", 90_000)}
    monkeypatch.setattr(accuracy3d_choice, "choose_model", lambda geometry, eta, ends, rel, model=None: by_eta[eta])
    study = study_from_document({**_doc({"accuracy": 1e-3, "model": "3d"}, ends=("pinned",)),
                                 "study": {"name": "theory", "ends": ["pinned"]}}, "acc")
    monkeypatch.setattr(backends, "_CHOICES", {})
    case_choice = backends.case_accuracy_choice(study, study.cases[0])
    assert (case_choice.choice.n_axial, case_choice.choice.rod_theory) == (30, "timoshenko") and case_choice.covers
    options = backends.case_options(study.cases[0], case_choice.choice)
    assert options.rod_theory == "timoshenko" and options.mesh_spec == case_choice.choice.mesh_spec
