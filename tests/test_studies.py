"""Every study file runs, shrunk, end to end (sweep + report); a study without a shrink entry fails."""

import json

import pytest

from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.post.report import build_report
from fem_rodmatrix.study import STUDIES_DIR, load_study, point_id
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
    "short_rod": ["eta.points=1", "case.mesh=coarse"],
}
# The scene studies (docs/scenes.md) at eta = 1e4 (critical n = 3) on the coarse level with rod elements
# of 8 mm (its far-field size, ~L/12): 13 axial layers instead of 25, a few seconds a 3D preparation.
_TINY_SCENE = ["eta.points=1", "eta.start=1e4", "eta.stop=1e4", "case.mesh=coarse", "case.rod_element_size_m=0.008"]
SHRINK |= {name: _TINY_SCENE for name in ("scene_offset", "scene_two_rods", "scene_ring", "scene_block")}


def test_every_study_file_has_a_shrunk_run():
    assert {p.stem for p in STUDIES_DIR.glob("*.toml")} == set(SHRINK)


def test_every_study_file_says_what_question_it_answers():
    for path in STUDIES_DIR.glob("*.toml"):
        head = path.read_text().splitlines()[:3]
        assert head[0].startswith(f"# {path.stem}:") and any("Question" in line for line in head), path.name


#: shrunk runs over ~20 s: the slow tier (scene_ring: two 3D preparations of 3 and 4 rods, each
#: condensing onto every rod's dofs, 36 s at load 1.7 and 124 s at load 5; scene_two_rods with its
#: renders 27 s and 71 s)
SLOW_SHRUNK = ("scene_ring", "scene_two_rods")


@pytest.mark.parametrize("name", [pytest.param(n, marks=pytest.mark.slow) if n in SLOW_SHRUNK else n
                                  for n in sorted(SHRINK)])
def test_study_runs_shrunk(name, tmp_path):
    study = load_study(name, SHRINK[name])
    # two studies render their mode shapes: the concentric pictures and a scene's 3D ones
    render = name in ("paper_fe", "scene_two_rods")
    rows = run_sweep(study, tmp_path, log=lambda *_: None, vtk=render)
    expected = sum(len(study.eta_values(c)) for c in study.cases) * len(study.ends)
    assert len(rows) == expected
    for r in rows:
        # the solid-rod eigensolves stop at a backward error of ~1e-6 (tests/test_studies_short_rod.py)
        assert r["residual_max"] < (1e-4 if r["coupling"] == "solid" else 1e-8)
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
        # two modes x two rod ends for each FE case (one axisym and one 3d in both studies)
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


def _scene_study(scene, model="3d"):
    from fem_rodmatrix.study import study_from_document

    document = {"study": {"name": "s", "ends": ["pinned"]}, "eta": {"start": 1e4, "stop": 1e4, "points": 1},
                "case": [{"model": "axisym"}, {"model": model, "scene": scene}]}
    return study_from_document(document, "s")


def test_case_scene_overrides_the_study_matrix():
    """``scene`` of a case sets that case's rods and section (the other case keeps the study's)."""
    study = _scene_study({"shape": "block", "block_half_width_m": 0.015, "block_half_width_z_m": 0.01})
    plain, block = (study.matrix_for(c) for c in study.cases)
    assert plain.axisymmetric and block.half_widths_m == (0.015, 0.01) and block.radius_m == 0.01
    pair = study.matrix_for(_scene_study({"rod_positions_m": [[-5e-4, 0], [5e-4, 0]]}).cases[1])
    assert pair.rod_centres_m == ((-5e-4, 0.0), (5e-4, 0.0))


@pytest.mark.parametrize("scene, model, message", [
    ({"rod_offset_m": -1e-3}, "3d", r"case\.1\.scene\.rod_offset_m = -0\.001"),
    ({"radius_m": 0.02}, "3d", r"case\.1\.scene\.radius_m = 0\.02: allowed a scene key: rod_offset_m"),
    ({"rod_offset_m": 0.0099}, "3d", r"case\.1\.scene\.rod_offset_m = 0\.0099: allowed in \[0, 0\.0098985\)"),
    ({"rod_positions_m": [[0, 0], [1e-4, 0]]}, "3d", r"case\.1\.scene\.rod_positions_m.*rods apart"),
    ({"shape": "cube"}, "3d", r"case\.1\.scene\.shape = 'cube': allowed one of cylinder, block"),
    ("offset", "3d", r"case\.1\.scene = 'offset': allowed a table of"),
    ({"rod_offset_m": 1e-3}, "axisym", r"case\.1\.model = 'axisym': allowed 3d for this scene \(case\.1\.scene\."),
])
def test_case_scene_refusals_name_the_case(scene, model, message):
    with pytest.raises(ParameterError, match=message):
        _scene_study(scene, model)


def test_point_ids_without_case_scenes_are_those_of_before_the_field():
    """A study whose cases set no scene keeps its point ids (the earlier key's recipe, without the
    later fields: rod_theory, scene, accuracy, the short rod's placement)."""
    import hashlib
    from dataclasses import asdict

    study = load_study("paper_fe")
    for case in study.cases:
        later = ("rod_theory", "scene", "accuracy", "matrix_length_m", "rod_start_m", "rod_end_size_over_a")
        old = {k: v for k, v in asdict(case).items() if k not in later} | {"eta_values": None}
        key = {"rod": asdict(study.rod), "matrix": {"radius_m": study.matrix.radius_m,
                                                    "poisson": study.matrix.poisson},
               "case": old, "ends": "pinned", "eta": 1e5}
        expected = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
        assert point_id(study, case, "pinned", 1e5) == expected


def test_a_ring_scene_is_stored_as_its_rod_positions():
    """``ring = { rods = N, radius_m = r }``: N centres r (cos t_k, sin t_k), t_k = 2 pi k / N, neighbours
    2 r sin(pi / N) apart (scene_ring's 10 a); stored (and hashed) as the explicit positions."""
    import math

    ring = _scene_study({"ring": {"rods": 3, "radius_m": 5.860105e-4}}).cases[1]
    explicit = _scene_study({"rod_positions_m": ring.scene["rod_positions_m"]}).cases[1]
    assert ring == explicit
    centres = ring.scene["rod_positions_m"]
    assert centres[0] == [5.860105e-4, 0.0]
    for k in range(3):
        gap = math.dist(centres[k], centres[(k + 1) % 3])
        assert gap == pytest.approx(10 * 101.5e-6, rel=1e-6)  # the radius is given to 7 digits
    with pytest.raises(ParameterError, match=r"case\.1\.scene\.ring = .*allowed a table \{ rods = N"):
        _scene_study({"ring": {"rods": 3}})
    with pytest.raises(ParameterError, match=r"case\.1\.scene\.ring\.rods = 9: allowed an integer in 2\.\.8"):
        _scene_study({"ring": {"rods": 9, "radius_m": 1e-3}})
