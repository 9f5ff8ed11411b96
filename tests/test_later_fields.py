"""Run directories written before a field existed (issue 16 added scene fields to MatrixSpec, issue 14
rod_theory to the cases): they resume without --force, keep their rows, and their report reads them
(fem_rodmatrix.later_fields)."""

from __future__ import annotations

import json

from fem_rodmatrix.later_fields import LATER_FIELDS, complete_stored
from fem_rodmatrix.post.report_input import load_run
from fem_rodmatrix.study import load_study
from fem_rodmatrix.sweep import read_rows, run_sweep

SMALL = ["eta.points=3", "case.mesh=coarse", "case.model=winkler"]


def quiet(*_args, **_kwargs):
    pass


def _strip_later_fields(study: dict) -> dict:
    """The study.json of a run made before the later fields existed."""
    out = {k: v for k, v in study.items()}
    out["matrix"] = {k: v for k, v in study["matrix"].items() if k not in LATER_FIELDS}
    out["cases"] = [{k: v for k, v in c.items() if k not in LATER_FIELDS} for c in study["cases"]]
    return out


def test_an_older_run_directory_resumes_and_reports(tmp_path):
    study = load_study("template", SMALL)
    rows = run_sweep(study, tmp_path, log=quiet)
    path = tmp_path / "study.json"
    stored = json.loads(path.read_text())
    old = _strip_later_fields(stored)
    assert old != stored  # the fields did exist in this run
    path.write_text(json.dumps(old))
    again = run_sweep(study, tmp_path, log=quiet)  # no --force: the same study
    assert [r["point_id"] for r in again] == [r["point_id"] for r in rows]
    assert len(read_rows(tmp_path)) == len(rows)  # nothing recomputed or set aside
    report_rows, resolved = load_run(tmp_path)
    assert len(report_rows) == len(rows) and resolved["matrix"].rod_offset_m == 0.0


def test_a_real_difference_still_shows():
    """complete_stored fills only missing later fields at their default, never changes a stored value."""
    current = {"matrix": {"radius_m": 0.01, "rod_offset_m": 0.0}, "cases": [{"rod_theory": "timoshenko"}]}
    stored = {"matrix": {"radius_m": 0.01}, "cases": [{}]}
    done = complete_stored(stored, current)
    assert done["matrix"] == current["matrix"]  # the default filled in
    assert done["cases"] == [{}]  # not at its default in the current study: a difference that stays
    assert complete_stored({"matrix": {"radius_m": 0.02}}, current)["matrix"]["radius_m"] == 0.02  # kept
