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
from fem_rodmatrix.study import load_study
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
    # the winkler-eq7 case must equal its own Winkler column (same theory, two code paths)
    for r in rows:
        if r["label"] == "winkler-eq7":
            assert r["f_cr"] == pytest.approx(r["winkler_eq7_f_cr"], rel=1e-12)
    assert not list(tmp_path.glob("*.part"))


def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    study = load_study("template", SMALL)
    calls = []
    original = backends.WinklerPrepared.solve

    def counting(self, eta, ends):
        calls.append(eta)
        if len(calls) == 5:
            raise KeyboardInterrupt  # the user kills the sweep during point 5
        return original(self, eta, ends)

    monkeypatch.setattr(backends.WinklerPrepared, "solve", counting)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(study, tmp_path, log=quiet)
    assert len(read_rows(tmp_path)) == 4  # lost only the running point
    # a half-written journal line (killed while writing) is ignored on resume
    with open(tmp_path / "results.jsonl", "a") as fh:
        fh.write('{"point_id": "trunc')
    calls.clear()
    monkeypatch.setattr(backends.WinklerPrepared, "solve", lambda self, eta, ends: (calls.append(eta), original(self, eta, ends))[1])
    rows = run_sweep(study, tmp_path, log=quiet)
    total = len(study.cases) * len(study.ends) * 4
    assert len(calls) == total - 4 and len(rows) == total
    assert len({r["point_id"] for r in rows}) == total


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
        (["eta.stop=abc"], "eta.stop"),  # non-numeric
        (["eta.colour=3"], "eta.colour"),  # unknown key
        (["rod.radius_m=-1"], "rod_radius_m"),
        (["matrix.poisson=0.5"], "matrix_poisson"),
        (["case.model=abaqus"], "case.model"),
        (["case.outer=glass"], "case.outer"),
        (["case.mesh=huge"], "case.mesh"),
        (["study.ends=[\"welded\"]"], "study.ends"),
        (["nonsense"], "--set"),
    ],
)
def test_bad_study_values_are_refused(overrides, parameter):
    with pytest.raises(ParameterError) as info:
        load_study("template", overrides)
    assert info.value.parameter == parameter


def test_malformed_and_missing_study_files(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[study\nname = 1")
    with pytest.raises(ParameterError, match="valid TOML"):
        load_study(str(bad))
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

    # pinned Winkler Delta f/f_cr on a coarse k grid around the degeneracy k = 36 (paper 001, eq 6)
    from fem_rodmatrix.analytic.winkler import pinned_delta_f_over_f_cr

    k = np.linspace(20.0, 50.0, 11)
    (found,) = local_minima(k, pinned_delta_f_over_f_cr(k))
    assert abs(found - 36.0) < 0.5  # grid spacing 3, nearest grid point 35: refined to < 1/6 spacing
