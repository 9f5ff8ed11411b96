"""Sweeps: resume after interruption, outputs that parse with units in names, report rebuilt from rows,
and study-file validation."""

import csv
import json

import numpy as np
import pytest

from fem_rodmatrix import backends
from fem_rodmatrix.cli import main
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.post.report import build_report
from fem_rodmatrix.solve.case import SolverSpec
from fem_rodmatrix.study import CaseSpec, EtaGrid, load_study, point_id
from fem_rodmatrix.sweep import read_rows, run_sweep

SMALL = ["eta.points=4"]


def quiet(*_):
    pass


def test_sweep_writes_parsable_outputs_with_units(tmp_path):
    study = load_study("template", SMALL)
    rows = run_sweep(study, tmp_path, log=quiet)
    assert len(rows) == len(study.cases) * len(study.ends) * 4
    table = list(csv.DictReader(open(tmp_path / "results.csv")))
    assert len(table) == len(rows)
    assert {"eta", "ends", "model", "coupling", "k_eq7", "f_cr", "delta_f_over_f_cr", "critical_n",
            "matrix_youngs_modulus_pa", "mode1_f", "mode1_n", "winkler_eq7_f_cr"} <= set(table[0])
    data = json.loads((tmp_path / "results.json").read_text())
    assert len(data["rows"]) == len(rows) and "eta" in data["columns"]
    assert json.loads((tmp_path / "study.json").read_text())["name"] == "template"
    assert "numpy" in json.loads((tmp_path / "versions.json").read_text())
    # pinned winkler-eq7 rows against eq 4 by brute force: f = min_n n^2 + k_n / n^2, k_n from eq 7
    # (closed form, foundation.k_from_eta); scalar round-off only, so 1e-10 leaves > 1e4 margin
    from fem_rodmatrix.analytic.foundation import k_from_eta

    pinned = [r for r in rows if r["label"] == "winkler-eq7" and r["ends"] == "pinned"]
    assert len(pinned) == 4
    n = np.arange(1, 400)
    for r in pinned:
        f = n**2 + np.array([float(k_from_eta(r["eta"], m, study.rod, study.matrix, "eq7")) for m in n]) / n**2
        assert r["f_cr"] == pytest.approx(f.min(), rel=1e-10) and r["critical_n"] == n[np.argmin(f)]
    assert not list(tmp_path.glob("*.part"))


def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    study = load_study("template", SMALL)
    calls = []
    original = backends.SweepModel.solve

    def counting(self, eta, ends):
        calls.append(eta)
        if len(calls) == 5:
            raise KeyboardInterrupt  # the user kills the sweep during point 5
        return original(self, eta, ends)

    monkeypatch.setattr(backends.SweepModel, "solve", counting)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, tmp_path, log=quiet)
    assert len(read_rows(tmp_path)) == 4  # lost only the running point
    # a half-written journal line (killed while writing) is cut off on resume, so the rows appended
    # after it are lines of their own
    with open(tmp_path / "results.jsonl", "a") as fh:
        fh.write('{"point_id": "trunc')
    calls.clear()
    monkeypatch.setattr(backends.SweepModel, "solve", lambda self, eta, ends: (calls.append(eta), original(self, eta, ends))[1])
    rows = run_sweep(study, tmp_path, log=quiet)
    total = len(study.cases) * len(study.ends) * 4
    assert len(calls) == total - 4 and len(rows) == total
    assert len({r["point_id"] for r in rows}) == total
    journal = [json.loads(line) for line in (tmp_path / "results.jsonl").read_text().splitlines()]
    assert all(len(r.pop("checksum")) == 64 for r in journal)  # sha256 of each row, hex
    assert journal == rows == json.loads((tmp_path / "results.json").read_text())["rows"]
    calls.clear()
    assert run_sweep(study, tmp_path, log=quiet) == rows and calls == []  # a second resume recomputes nothing


@pytest.mark.parametrize(
    "damage, message",
    [
        (lambda d: (d / "study.json").unlink(), "containing study.json"),
        (lambda d: (d / "study.json").write_text('{"name": "x"'), "study.json is complete JSON"),
        (lambda d: (d / "study.json").write_text('{"name": "x", "rod": {}, "matrix": {}}'), "resolved study"),
        (lambda d: (d / "results.json").write_text('{"rows": [{}]}'), "row 0 lacks label, ends, eta, f_cr, modes"),
        (lambda d: (d / "results.json").write_text('{"rows": 5}'), "holds a list of rows"),
        (lambda d: (d / "results.json").write_text('{"rows": []}'), "at least one result row"),
    ],
)
def test_report_refuses_an_incomplete_run_directory_before_any_output(tmp_path, damage, message):
    run_sweep(load_study("template", ["eta.points=2"]), tmp_path, log=quiet)
    damage(tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(ParameterError, match=message) as info:
        build_report(tmp_path)
    assert info.value.parameter == "run directory" and str(tmp_path) in str(info.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # no plot, no report.md


def test_report_refuses_a_row_without_modes(tmp_path):
    run_sweep(load_study("template", ["eta.points=2"]), tmp_path, log=quiet)
    data = json.loads((tmp_path / "results.json").read_text())
    del data["rows"][-1]["modes"]
    (tmp_path / "results.json").write_text(json.dumps(data))
    with pytest.raises(ParameterError, match=f"row {len(data['rows']) - 1} lacks modes"):
        build_report(tmp_path)
    assert not list(tmp_path.glob("*.png")) and not (tmp_path / "report.md").exists()


def test_report_rebuilds_from_stored_results(tmp_path, monkeypatch):
    run_sweep(load_study("template", SMALL), tmp_path, log=quiet)
    monkeypatch.setattr(backends, "prepare", lambda *a: pytest.fail("report must not recompute"))
    assert main(["report", str(tmp_path)]) == 0
    text = (tmp_path / "report.md").read_text()
    assert "Minima of Delta f" in text and "winkler-eq7" in text
    for png in ("delta_f_vs_eta.png", "f_vs_eta.png", "k_eff.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize(
    "overrides, parameter",
    [
        (["eta.start=3e5"], "eta.stop"),  # reversed range
        (["eta.points=0"], "eta.points"),
        (["eta.points=2.5"], "eta.points"),
        (["case.modes=2.5"], "case.0.modes"),
        (["eta.stop=abc"], "eta.stop"),  # non-numeric
        (["eta.colour=3"], "eta.colour"),  # unknown key
        (["rod.radius_m=-1"], "rod_radius_m"),
        (["matrix.poisson=0.5"], "matrix_poisson"),
        (["case.model=abaqus"], "case.0.model"),
        (["case.outer=glass"], "case.0.outer"),
        (["case.mesh=huge"], "case.0.mesh"),
        (["case.outer=fixed"], "case.1.outer"),  # case 1 is winkler exact-finite: free or sleeve only
        (["study.ends=[\"welded\"]"], "study.ends"),
        (["nonsense"], "--set"),
    ],
)
def test_bad_study_values_are_refused(overrides, parameter):
    with pytest.raises(ParameterError) as info:
        load_study("template", overrides)
    assert info.value.parameter == parameter


def test_integral_counts_are_stored_as_ints_and_fractions_refused(tmp_path):
    study = load_study("template", ["eta.points=2.0", "case.modes=3.0"])
    assert type(study.eta.points) is int and study.eta.points == 2
    assert all(type(c.modes) is int and c.modes == 3 for c in study.cases)
    assert type(SolverSpec(n_modes=4.0).n_modes) is int and SolverSpec(n_modes=4.0).n_modes == 4
    ints = load_study("template", ["eta.points=2", "case.modes=3"])
    assert point_id(study, study.cases[0], "pinned", 1e5) == point_id(ints, ints.cases[0], "pinned", 1e5)
    assert len(run_sweep(study, tmp_path, log=quiet)) == len(study.cases) * len(study.ends) * 2
    for make, parameter in ((lambda: EtaGrid(points=2.5), "eta.points"), (lambda: CaseSpec(modes=2.5), "case.modes"),
                            (lambda: SolverSpec(n_modes=2.5), "modes")):
        with pytest.raises(ParameterError) as info:
            make()
        assert info.value.parameter == parameter


def test_winkler_outer_fixed_is_refused_only_for_the_exact_finite_foundation():
    assert load_study("template", ["case.0.outer=fixed"]).cases[0].outer == "fixed"  # eq7 ignores the outer surface
    with pytest.raises(ParameterError, match="free or sleeve for the exact-finite foundation"):
        load_study("template", ["case.1.outer=fixed"])
    assert CaseSpec(model="axisym", outer="fixed").outer == "fixed"  # the FE models have a fixed outer surface


CASE = '[[case]]\nmodel = "winkler"\n'


@pytest.mark.parametrize(
    "text, overrides, parameter, allowed",
    [
        ("rod = 5\n" + CASE, [], "rod", "a table ([rod])"),
        ('rod = "x"\n' + CASE, [], "rod", "a table ([rod])"),
        ("study = 5\n" + CASE, [], "study", "a table ([study])"),
        ('eta = ["a"]\n' + CASE, [], "eta", "a table ([eta])"),
        ("case = [1]\n", [], "case", "an array of tables ([[case]])"),
        ("case = [1]\n", ["case.0.mesh=coarse"], "case", "an array of tables ([[case]])"),
        ('[case]\nmodel = "winkler"\n', ["case.modes=3"], "case", "an array of tables ([[case]])"),
        ("rod = 5\n" + CASE, ["rod.length_m=0.1"], "rod", "a table ([rod])"),
    ],
)
def test_study_sections_that_are_not_tables_are_refused(tmp_path, text, overrides, parameter, allowed):
    path = tmp_path / "study.toml"
    path.write_text(text)
    with pytest.raises(ParameterError) as info:
        load_study(str(path), overrides)
    assert (info.value.parameter, info.value.allowed) == (parameter, allowed)


def test_malformed_and_missing_study_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\nname = 1")
    with pytest.raises(ParameterError, match="valid TOML"):
        load_study(str(bad))
    bad.write_bytes("[study]\n".encode("utf-16"))  # starts with the byte-order mark \xff\xfe
    with pytest.raises(ParameterError, match="UTF-8") as info:
        load_study(str(bad))
    assert info.value.parameter == "--study"
    with pytest.raises(ParameterError) as info:
        load_study("no_such_study")
    assert "paper_fe" in info.value.allowed or "template" in info.value.allowed


def test_unwritable_output_directory_is_refused(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(ParameterError) as info:
        run_sweep(load_study("template", SMALL), blocker / "sub", log=quiet)
    assert info.value.parameter == "--out"


def test_local_minima_refines_a_v_shaped_crossing():
    from fem_rodmatrix.post.report import local_minima

    # pinned Winkler Delta f/f_cr on a coarse k grid around the degeneracy k = 36 (Su et al. 2014, eq 6)
    from fem_rodmatrix.analytic.winkler import pinned_delta_f_over_f_cr

    k = np.linspace(20.0, 50.0, 11)
    (found,) = local_minima(k, pinned_delta_f_over_f_cr(k))
    assert abs(found - 36.0) < 0.5  # grid spacing 3, nearest grid point 35: refined to < 1/6 spacing
