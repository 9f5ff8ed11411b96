"""Every study file runs, shrunk, end to end (sweep + report); a study without a shrink entry fails."""

import json

import pytest

from fem_rodmatrix.post.report import build_report
from fem_rodmatrix.study import STUDIES_DIR, load_study
from fem_rodmatrix.sweep import run_sweep

# Per study: overrides that keep its structure (every case, both ends) but cut the eta grid and meshes.
# Cases that differ only in their mesh would be one case on the coarse mesh (refused as duplicates):
# a 1-2 % smaller matrix radius keeps them distinct at the same cost.
SHRINK = {
    "paper_fe": ["eta.points=2", "case.mesh=coarse", "case.1.eta_values=[1.3e5]"],
    "unbounded": ["eta.points=2", "case.mesh=coarse"],
    "outer_bc": ["eta.points=2", "case.mesh=coarse"],
    "coupling": ["eta.points=1", "case.mesh=coarse", "case.1.matrix_radius_m=0.0099", "case.2.matrix_radius_m=0.0098"],
    "matrix_radius": ["eta.points=2", "case.mesh=coarse"],
    "paper_shift": ["eta.points=1", "case.mesh=coarse", "case.3.matrix_radius_m=0.0099"],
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
    render = name == "paper_fe"  # one study renders its mode shapes (pyvista off-screen)
    rows = run_sweep(study, tmp_path, log=lambda *_: None, vtk=render)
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
    if render:
        pngs = sorted(tmp_path.glob("vtk/*/*/render_*.png"))
        # two modes x two rod ends for each FE case (axisym and 3d)
        assert len(pngs) == 8, pngs
        for png in pngs:
            assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
        showcases = sorted(tmp_path.glob("vtk/*/*/"))
        assert len(showcases) == 4  # each written completely: the marker lists what is there
        for directory in showcases:
            listed = json.loads((directory / ".complete").read_text())["files"]
            assert sorted(p.name for p in directory.iterdir() if p.name != ".complete") == listed
            assert any(name.startswith("mode_00.") for name in listed), listed
        assert "render_00.png" in (tmp_path / "report.md").read_text()
    json.loads((tmp_path / "results.json").read_text())
