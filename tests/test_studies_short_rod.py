"""``coupling = "solid"`` study cases (issues 14, 16): the solid-rod reference and the rod shorter than
the matrix (``matrix_length_m``, ``rod_start_m``, ``rod_end_size_over_a``), swept over eta.

Independent routes: ``buckle --coupling solid ...`` on the command line (its own mesh counts and
solve) and the API (:func:`fem_rodmatrix.fem.axisym_short.solve_short_rod` on a mesh built here from
the level's counts); the example study's own check (the rod spanning the matrix, loaded by the
platens, against the solid-rod reference under a uniform pre-stress: a different route to the same
pre-stress). Refusals are one-line ParameterErrors naming ``case.N.KEY`` at load."""

from __future__ import annotations

import json

import pytest

from fem_rodmatrix import backends
from fem_rodmatrix.cli import main
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.study import load_study, study_from_document
from fem_rodmatrix.sweep import run_sweep
from helpers import cli_json

ETAS = [1e4, 3e4]
SHORT = {"coupling": "solid", "matrix_length_m": 0.12, "mesh": "coarse", "modes": 3}
CASES = [{**SHORT, "rod_start_m": 0.01, "label": "embedded"},  # both rod ends inside the matrix
         {**SHORT, "rod_start_m": 0.0, "label": "on-platen"},  # the rod's start on the platen x = 0
         {"coupling": "solid", "mesh": "coarse", "modes": 3, "label": "solid"}]  # the solid-rod reference
CLI = ["buckle", "--coupling", "solid", "--level", "coarse", "--modes", "3", "--json"]
#: two shift-and-invert (ARPACK) eigensolves of the same pencil each stop at a relative residual ~1e-6
#: (residual_max of the rows: 7e-7, 1e-6) and agree to ~1e-8 (measured: eps_cr 2.5e-9, f 4.2e-9 apart
#: between a study row and buckle; 3.1e-9 between the spanning rod and the solid reference); 1e-6 is
#: their own bound. A wrong mesh, placement or eta moves eps_cr and f by > 1e-3.
EIGEN_REL = 1e-6


def _doc(cases, ends=("pinned", "clamped"), etas=ETAS) -> dict:
    return {"study": {"name": "short", "ends": list(ends)}, "eta": {"start": 1e4, "stop": 1e4, "points": 1},
            "case": [{"eta_values": list(etas), **c} for c in cases]}


def _row(rows, label, eta, ends) -> dict:
    return next(r for r in rows if (r["label"], r["eta"], r["ends"]) == (label, eta, ends))


def _f(modes) -> list:
    return [m["f"] for m in modes]


@pytest.fixture(scope="module")
def solid_run(tmp_path_factory):
    study = study_from_document(_doc(CASES), "short")
    out = tmp_path_factory.mktemp("short")
    rows = run_sweep(study, out, log=lambda *_: None, vtk=True)
    return study, out, rows


def test_rows_of_every_point_and_no_fields_written(solid_run):
    study, out, rows = solid_run
    assert len(rows) == 3 * 2 * 2
    assert all(r["model"] == "axisym" and r["coupling"] == "solid" for r in rows)
    assert not (out / "vtk").exists()  # the solid-rod models write no fields (buckle refuses --vtk)
    assert all(r["residual_max"] < 1e-4 for r in rows)  # ARPACK's backward error, ~1e-6


def test_an_embedded_rod_is_buckle_and_the_api(solid_run, capsys):
    from fem_rodmatrix.config import DEFAULT_END_SIZE_OVER_A
    from fem_rodmatrix.config import RodPlacement
    from fem_rodmatrix.fem.axisym_short import ShortRodMesh, solve_short_rod
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
    from fem_rodmatrix.solve.case import BucklingCase

    _, _, rows = solid_run
    row = _row(rows, "embedded", 3e4, "pinned")
    cli = cli_json(capsys, [*CLI, "--eta", "3e4", "--matrix-length-m", "0.12", "--rod-start-m", "0.01"])
    assert row["dofs"] == cli["dofs"] and row["mesh"] == cli["mesh"]
    for key in ("critical_strain", "peak_force_n", "f_peak", "f_applied_strain", "transfer_efficiency"):
        assert row[f"short_rod_{key}"] == pytest.approx(cli["short_rod"][key], rel=EIGEN_REL), key
    assert row["short_rod_ends"] == cli["ends"] == "embedded" and row["ends"] == "pinned"
    assert _f(row["modes"]) == pytest.approx(_f(cli["modes"]), rel=EIGEN_REL)
    # the API on a mesh built here from the coarse level's counts (the rod's radial layers ~ a quarter
    # of the axial element size, docs/short_rods.md)
    case = BucklingCase(eta=1e4)
    n_x, n_r = MeridianMeshSpec(level="coarse").counts(case.rod.length_m)
    n_rod = max(2, round(4 * n_x * case.rod.radius_m / case.rod.length_m))
    mesh = ShortRodMesh.graded(case.geometry.a_over_l, n_x=n_x, n_rod=n_rod, n_r=n_r,
                               end_size_over_a=DEFAULT_END_SIZE_OVER_A)
    api = solve_short_rod(case.geometry, RodPlacement(0.12, 0.01), 1e4, "pinned", mesh, 3)
    row = _row(rows, "embedded", 1e4, "pinned")
    assert row["short_rod_critical_strain"] == pytest.approx(api.critical_strain, rel=EIGEN_REL)
    assert row["short_rod_f_applied_strain"] == pytest.approx(api.f_applied, rel=EIGEN_REL)
    assert row["f_cr"] == pytest.approx(api.f_peak, rel=EIGEN_REL)
    # f_applied_strain = f_peak / efficiency (ShortRodResult's definitions); shear lag: efficiency < 1
    assert row["short_rod_f_applied_strain"] == pytest.approx(row["f_cr"] / row["short_rod_transfer_efficiency"],
                                                              rel=1e-12)
    assert 0.0 < row["short_rod_transfer_efficiency"] < 1.0


def test_an_embedded_rod_does_not_see_the_rod_ends(solid_run):
    """Neither rod end on a platen: the end condition acts on nothing, so both rows are one solve."""
    _, _, rows = solid_run
    for eta in ETAS:
        pinned, clamped = (_row(rows, "embedded", eta, e) for e in ("pinned", "clamped"))
        assert pinned["short_rod_ends"] == clamped["short_rod_ends"] == "embedded"
        assert _f(pinned["modes"]) == _f(clamped["modes"])


def test_a_rod_on_a_platen_takes_the_end_condition(solid_run, capsys):
    _, _, rows = solid_run
    pinned, clamped = (_row(rows, "on-platen", 1e4, e) for e in ("pinned", "clamped"))
    assert (pinned["short_rod_ends"], clamped["short_rod_ends"]) == ("pinned", "clamped")
    assert clamped["short_rod_critical_strain"] > pinned["short_rod_critical_strain"] * (1 + 1e-3)  # a stiffer end
    cli = cli_json(capsys, [*CLI, "--eta", "1e4", "--ends", "clamped", "--matrix-length-m", "0.12", "--rod-start-m", "0"])
    assert clamped["short_rod_critical_strain"] == pytest.approx(cli["short_rod"]["critical_strain"], rel=EIGEN_REL)


def test_the_solid_reference_is_buckle_coupling_solid(solid_run, capsys):
    _, _, rows = solid_run
    row = _row(rows, "solid", 3e4, "clamped")
    cli = cli_json(capsys, [*CLI, "--eta", "3e4", "--ends", "clamped"])
    assert row["dofs"] == cli["dofs"] and "short_rod_ends" not in row
    assert _f(row["modes"]) == pytest.approx(_f(cli["modes"]), rel=EIGEN_REL)


def test_a_resumed_run_gives_the_same_rows(solid_run, monkeypatch):
    study, out, rows = solid_run
    monkeypatch.setattr(backends.SolidRodSweepModel, "point_fields",
                        lambda *a: pytest.fail("recomputed a finished point"))
    again = run_sweep(study, out, log=lambda *_: None, vtk=True)
    assert json.dumps(again, sort_keys=True) == json.dumps(rows, sort_keys=True)


def test_the_example_study_parses_and_checks_itself(tmp_path):
    """studies/short_rod.toml, shrunk (one eta, coarse): the rod spanning the matrix loaded by the
    platens is the solid-rod reference under a uniform pre-stress (docs/short_rods.md section 3: the
    same pencil to 1.5e-12 through one eigensolve; here two, EIGEN_REL)."""
    study = load_study("short_rod")
    assert [(c.label, c.coupling, c.matrix_length_m) for c in study.cases] == [
        ("embedded-1.5L", "solid", 0.1455), ("spanning-platens", "solid", 0.097), ("solid-reference", "solid", None),
        ("beam-harmonic", "surface", None)]
    shrunk = load_study("short_rod", ["eta.points=1", "case.mesh=coarse"])
    rows = run_sweep(shrunk, tmp_path, log=lambda *_: None, vtk=False)
    spanning, reference = (next(r for r in rows if r["label"] == k) for k in ("spanning-platens", "solid-reference"))
    assert _f(spanning["modes"]) == pytest.approx(_f(reference["modes"]), rel=EIGEN_REL)
    # strained like the platens: N = E_r A eps up to the sleeve's hold on the rod's Poisson expansion
    # (1.9e-7 in tests/test_cli_short_rod.py at eta = 1e4; measured 1.0e-6 here at eta = 5.4e4)
    assert spanning["short_rod_transfer_efficiency"] == pytest.approx(1.0, abs=1e-5)
    embedded = next(r for r in rows if r["label"] == "embedded-1.5L")
    assert embedded["short_rod_transfer_efficiency"] < 0.1  # shear lag in the paper's soft matrix


REFUSED = [
    ({"matrix_length_m": 0.12}, "case.0.matrix_length_m", "only with coupling solid"),
    ({"rod_start_m": 0.0, "model": "3d"}, "case.0.rod_start_m", "only with coupling solid"),
    ({"coupling": "solid", "model": "winkler"}, "case.0.coupling", "unset for model winkler"),
    ({"coupling": "line"}, "case.0.coupling", "surface or solid for model axisym"),
    ({"coupling": "solid", "rod_theory": "timoshenko"}, "case.0.rod_theory", "no beam theory"),
    ({"coupling": "solid", "matrix_length_m": 0.05}, "case.0.matrix_length_m", ">= the rod's length_m"),
    ({"coupling": "solid", "matrix_length_m": -1.0}, "case.0.matrix_length_m", "> 0"),
    ({"coupling": "solid", "matrix_length_m": 0.12, "rod_start_m": 0.05}, "case.0.rod_start_m", "in [0, 0.023]"),
    ({"coupling": "solid", "rod_start_m": 0.01}, "case.0.rod_start_m", "in [0, 0]"),
    ({"coupling": "solid", "matrix_length_m": 0.12, "rod_end_size_over_a": -1.0}, "case.0.rod_end_size_over_a", ">= 0"),
    ({"coupling": "solid", "matrix_length_m": 0.12, "matrix_ends": "free"}, "case.0.matrix_ends", "sliding, glued"),
    ({"coupling": "solid", "matrix_length_m": 0.12, "eta_values": [0.0, 1e4]}, "case.0.eta_values", "> 0"),
]


@pytest.mark.parametrize("case, name, fragment", REFUSED)
def test_refusals_name_the_case_key(case, name, fragment):
    with pytest.raises(ParameterError) as info:
        study_from_document(_doc([case]), "short")
    assert info.value.parameter == name, str(info.value)
    assert fragment in str(info.value) and "\n" not in str(info.value)


THICK = {"rod": {"radius_m": 0.005, "length_m": 0.1}, "matrix": {"radius_m": 0.025}}  # L/a = 20, R = 5 a
THICK_CLI = ["--rod-radius-m", "0.005", "--length-m", "0.1", "--matrix-radius-m", "0.025"]


def test_a_3d_short_rod_case_is_buckle_model_3d(tmp_path, capsys):
    """A model-3d short-rod case (fem/solid3d_short.py: an off-axis rod is the scene it is for; the
    concentric quarter here, to stay fast) gives buckle --model 3d --coupling solid's critical strain
    and f on the same mesh (the same computation: 1e-10); one solve serves both rod ends (embedded)."""
    document = {**_doc([{**SHORT, "model": "3d", "matrix_length_m": 0.15, "modes": 2}], ends=("pinned",),
                       etas=[1e3]), **THICK}
    rows = run_sweep(study_from_document(document, "short3d"), tmp_path, log=lambda *_: None)
    (row,) = rows
    out = cli_json(capsys, ["buckle", "--model", "3d", "--coupling", "solid", "--level", "coarse", "--modes", "2",
                            "--json", "--eta", "1e3", "--matrix-length-m", "0.15", *THICK_CLI])
    assert row["model"] == "3d" and row["short_rod_ends"] == "embedded"
    assert row["short_rod_critical_strain"] == pytest.approx(out["short_rod"]["critical_strain"], rel=1e-10)
    assert _f(row["modes"]) == pytest.approx(_f(out["modes"]), rel=1e-10)


def test_a_3d_solid_case_over_the_budget_is_refused_before_any_file(tmp_path):
    """The sweep's preflight refuses a 3D solid-rod case beyond buckle's budget (0.5 mm rod elements:
    1.13e6 dofs, over 1e6 on any machine), naming case.0.mesh, and writes nothing."""
    from fem_rodmatrix.commands.sweep import preflight

    document = {**_doc([{**SHORT, "model": "3d", "rod_element_size_m": 5e-4}], ends=("pinned",), etas=[1e3]), **THICK}
    with pytest.raises(ParameterError) as info:
        preflight(study_from_document(document, "short3d"))
    assert info.value.parameter == "case.0.mesh" and "dofs" in str(info.value)
    assert not any(tmp_path.iterdir())
