"""Every study file runs, shrunk, end to end (sweep + report); a study without a shrink entry fails."""

import json

import pytest

from fem_rodmatrix.post.report import build_report
from fem_rodmatrix.study import STUDIES_DIR, load_study
from fem_rodmatrix.sweep import run_sweep

# Per study: overrides that keep its structure (every case, both ends) but cut the eta grid and meshes.
SHRINK = {
    "paper_fe": ["eta.points=2", "case.mesh=coarse", "case.1.eta_values=[1.3e5]"],
    "unbounded": ["eta.points=2", "case.mesh=coarse"],
    "outer_bc": ["eta.points=2", "case.mesh=coarse"],
    "coupling": ["eta.points=1", "case.mesh=coarse"],
    "matrix_radius": ["eta.points=2", "case.mesh=coarse"],
    "template": ["eta.points=2"],
}


def test_every_study_file_has_a_shrunk_run():
    assert {p.stem for p in STUDIES_DIR.glob("*.toml")} == set(SHRINK)


def test_every_study_file_says_what_question_it_answers():
    for path in STUDIES_DIR.glob("*.toml"):
        head = path.read_text().splitlines()[:3]
        assert head[0].startswith(f"# {path.stem}:") and any("Question" in line for line in head), path.name


@pytest.mark.parametrize("name", sorted(SHRINK))
def test_study_runs_shrunk(name, tmp_path):
    study = load_study(name, SHRINK[name])
    rows = run_sweep(study, tmp_path, log=lambda *_: None)
    expected = sum(len(study.eta_values(c)) for c in study.cases) * len(study.ends)
    assert len(rows) == expected
    for r in rows:
        assert r["residual_max"] < 1e-8
        if r["delta_f_over_f_cr"] is None:  # e.g. every mode found is a column mode (thin, free matrix)
            assert any("Delta f/f_cr undefined" in w for w in r["warnings"])
        else:
            assert r["f_cr"] > 0 and r["delta_f_over_f_cr"] >= 0
    text = (tmp_path / "results.csv").read_text()
    assert "nan" not in text.lower()
    build_report(tmp_path)
    assert (tmp_path / "report.md").stat().st_size > 0
    json.loads((tmp_path / "results.json").read_text())
