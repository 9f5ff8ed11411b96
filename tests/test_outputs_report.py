"""The sweep report (issue 11, sections 5 and 6): every row field it reads is checked before any file
is written; warnings and incomplete runs are reported; legends use readable case names.

One analytic (Winkler) sweep of the template study, 3 eta points, is the run directory (< 1 s).
"""

from __future__ import annotations

import json
import shutil

import pytest

from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.post.case_labels import describe_cases
from fem_rodmatrix.post.report import build_report
from fem_rodmatrix.study import load_study
from fem_rodmatrix.sweep import run_sweep


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    directory = tmp_path_factory.mktemp("run")
    run_sweep(load_study("template", ["eta.points=3"]), directory, log=lambda *_: None)
    return directory


@pytest.fixture
def copy(run_dir, tmp_path):
    target = tmp_path / "run"
    shutil.copytree(run_dir, target)
    for name in ("report.md", "delta_f_vs_eta.png", "f_vs_eta.png", "k_eff.png"):
        (target / name).unlink(missing_ok=True)
    return target


def _edit_rows(directory, edit):
    data = json.loads((directory / "results.json").read_text())
    edit(data["rows"])
    (directory / "results.json").write_text(json.dumps(data))
    return data["rows"]


@pytest.mark.parametrize("field, value", [
    ("f_cr", "abc"), ("eta", None), ("modes", "x"), ("modes", [{"f": "1"}]), ("label", 5), ("ends", "free"),
    ("winkler_eq7_f_cr", 0.0), ("delta_f_over_f_cr", [1]), ("critical_n", 2.5), ("global_modes", {}),
    ("global_critical", "yes"), ("k_eff", ["a"]), ("warnings", "text"), ("eta", True),
])
def test_wrong_typed_field_is_refused_naming_row_and_field_before_any_output(copy, field, value):
    rows = _edit_rows(copy, lambda rows: rows[-1].update({field: value}))
    before = sorted(p.name for p in copy.iterdir())
    with pytest.raises(ParameterError, match=f"row {len(rows) - 1} has {field}:") as info:
        build_report(copy)
    assert "\n" not in str(info.value)
    assert sorted(p.name for p in copy.iterdir()) == before  # no PNG rewritten, no report.md


def test_report_lists_each_distinct_warning_per_case(copy):
    def edit(rows):
        for i, r in enumerate(rows):
            if r["label"] == "winkler-eq7":
                r["warnings"] = ["under-resolved: test warning"] + (["second warning"] if i == 0 else [])

    rows = _edit_rows(copy, edit)
    text = build_report(copy).read_text()
    section = text.split("## Warnings")[1].split("\n## ")[0]
    n = sum(r["label"] == "winkler-eq7" for r in rows)
    assert f"- **winkler-eq7** ({n} of {n} points, eta 5.4e+04–2.69e+05): under-resolved: test warning" in section
    assert f"- **winkler-eq7** (1 of {n} points, eta 5.4e+04): second warning" in section
    assert "winkler-exact-finite" not in section  # its rows carry no warning


def test_report_says_when_the_run_is_incomplete(copy):
    total = len(_edit_rows(copy, lambda rows: None))
    assert "Incomplete" not in build_report(copy).read_text()
    _edit_rows(copy, lambda rows: rows.pop())
    text = build_report(copy).read_text()
    assert f"**Incomplete run: {total - 1} of {total} points**" in text
    assert f"| {total // 2 - 1} of {total // 2} (incomplete) |" in text  # the case that lost its row


def test_report_writes_every_file_atomically(copy):
    build_report(copy)
    assert not [p for p in copy.iterdir() if ".part" in p.name]
    for name in ("delta_f_vs_eta.png", "f_vs_eta.png", "k_eff.png"):
        assert (copy / name).read_bytes()[:4] == b"\x89PNG"


def test_readable_case_names():
    study = {"cases": [
        {"model": "axisym", "coupling": "surface", "outer": "sleeve", "matrix_ends": "sliding", "mesh": "default",
         "label": "axisym-sleeve-sliding-default"},
        {"model": "3d", "coupling": "surface", "outer": "sleeve", "matrix_ends": "sliding", "mesh": "coarse",
         "eta_values": [1e5], "label": "3d-surface-sleeve-sliding-coarse"},
        {"model": "winkler", "foundation": "eq7", "label": "winkler-eq7"},
        {"model": "axisym", "outer": "free", "label": "my own name"},
    ]}
    labels = [c["label"] for c in study["cases"]]
    short, full, shared = describe_cases(study, labels)
    assert short == {"axisym-sleeve-sliding-default": "harmonic FE, default mesh",
                     "3d-surface-sleeve-sliding-coarse": "3D FE, surface coupling, coarse mesh",
                     "winkler-eq7": "Winkler, eq 7 foundation", "my own name": "my own name"}
    assert shared == "outer sleeve, sliding matrix ends"
    assert full["3d-surface-sleeve-sliding-coarse"] == \
        "3D FE, surface coupling, outer sleeve, sliding matrix ends, coarse mesh"


def test_case_scenes_are_named_in_labels_and_settings():
    """A case's scene (docs/scenes.md) enters its generated label and its readable settings."""
    from fem_rodmatrix.study import study_from_document

    document = {"study": {"name": "s", "ends": ["pinned"]}, "eta": {"start": 1e4, "stop": 1e4, "points": 1},
                "case": [{"model": "axisym"}, {"model": "3d", "scene": {"rod_offset_m": 0.0025}},
                         {"model": "3d", "scene": {"rod_positions_m": [[-5e-4, 0], [5e-4, 0]]}},
                         {"model": "3d", "scene": {"shape": "block", "block_half_width_m": 0.015}}]}
    study = study_from_document(document, "s").resolved()
    labels = [c["label"] for c in study["cases"]]
    assert labels[1:] == ["3d-surface-sleeve-sliding-default-offset0.0025", "3d-surface-sleeve-sliding-default-rods2",
                          "3d-surface-sleeve-sliding-default-block"]
    short, full, _ = describe_cases(study, labels)
    assert short[labels[1]].endswith("rod offset 2.5 mm")
    assert full[labels[2]].endswith("2 rods at (y, z) = (-0.5, 0); (0.5, 0) mm")
    assert full[labels[3]].endswith("block 30 x 30 mm")


def test_accuracy_rod_theory_and_short_rod_cases_are_named():
    """The newer case settings are spelled out: a mesh chosen for an accuracy, the Timoshenko rod, the
    solid rod of a matrix longer than the rod (the report's legends; they all were "default mesh")."""
    study = {"cases": [
        {"model": "axisym", "coupling": "surface", "outer": "sleeve", "matrix_ends": "sliding", "mesh": "default",
         "accuracy": 1e-3, "label": "axisym-sleeve-sliding-default-acc0.001"},
        {"model": "3d", "coupling": "surface", "outer": "sleeve", "matrix_ends": "sliding", "mesh": "coarse",
         "rod_theory": "timoshenko", "label": "3d-surface-sleeve-sliding-coarse-timoshenko"},
        {"model": "axisym", "coupling": "solid", "outer": "sleeve", "matrix_ends": "sliding", "mesh": "default",
         "matrix_length_m": 0.15, "rod_start_m": 0.02, "label": "axisym-solid-sleeve-sliding-default-Lm0.15-x00.02"},
    ]}
    labels = [c["label"] for c in study["cases"]]
    _, full, _ = describe_cases(study, labels)
    assert full[labels[0]] == "harmonic FE, outer sleeve, sliding matrix ends, mesh for accuracy 0.001", full
    assert full[labels[1]].endswith("coarse mesh, Timoshenko rod"), full
    assert full[labels[2]] == ("harmonic FE, solid rod, outer sleeve, sliding matrix ends, default mesh, matrix 150 mm "
                               "long, rod from x = 20 mm"), full
