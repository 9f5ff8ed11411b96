"""Sweeps spread over ranks (issue 15): under ``mpirun -n 2`` the harmonic and Winkler cases are dealt
to the ranks (each rank prepares and solves its own on COMM_SELF), rank 0 alone writes.

Checked against a serial run of the same study (same driver and environment, one BLAS thread): the
rows' numbers (every field but the timings, the checksum that covers them and the eigen-residuals,
which are round-off) to 1e-12 relative, the brief's bound. Both runs take the same serial code path
per case (COMM_SELF), so they agree exactly (measured); with different BLAS thread counts the
clamped Winkler reference's Delta f/f_cr, a difference of close eigenvalues, moved by 2e-12 (this
is why the serial run is not made in the pytest process). Resume
after an interrupted parallel run recomputes nothing (journal line count and unchanged first lines);
a refusal on rank 1 ends every rank with rank 0's one error line. Renders are replaced by a stub
that records the rank that ran it (the real render is a child process of ~4 s CPU each, covered by
tests/test_outputs_vtk.py); the VTK files themselves are written for real.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from fem_rodmatrix.study import load_study, point_id
from fem_rodmatrix.sweep import read_rows, run_sweep, spread_tasks
from helpers import mpirun

REPO = Path(__file__).resolve().parents[1]
TIMEOUT_S = 300  # a run takes 10-40 s on this shared 2-core machine; a hang never ends
#: row fields that differ between runs by nature (times, and the checksum over them)
TIMING_FIELDS = {"wall_time_s", "prepare_time_s", "timings_s", "checksum"}
#: eigen-residuals are round-off themselves (~2e-17, they moved by 1e-17 between two runs with
#: different BLAS threading): compared as "both tiny", to an absolute 1e-14 (the solver's check
#: refuses > 1e-8)
RESIDUAL_FIELDS = {"residual", "residual_max"}

STUDY = """[study]
name = "spread"
ends = ["pinned", "clamped"]
[eta]
start = 5e4
stop = 2e5
points = 3
[[case]]
model = "axisym"
mesh = "coarse"
[[case]]
model = "axisym"
mesh = "coarse"
outer = "free"
[[case]]
model = "axisym"
mesh = "coarse"
matrix_radius_m = 0.005
[[case]]
model = "winkler"
foundation = "eq7"
"""
POINTS = 4 * 2 * 3  # cases x ends x eta values

#: runs the CLI's sweep on every rank; renders stubbed (the file ``rendered_by`` names the rank),
#: optionally a Ctrl-C on rank 0 before its N+1-th journal line or a refusal of every case on rank 1
DRIVER = r"""
import sys
from pathlib import Path
from mpi4py import MPI
import fem_rodmatrix.post.render as render
from fem_rodmatrix import backends, journal
from fem_rodmatrix.cli import main
from fem_rodmatrix.errors import ParameterError

study, out, mode = sys.argv[1:4]
rank = MPI.COMM_WORLD.rank

def stub(directory, n_modes, titles):
    (Path(directory) / "rendered_by").write_text(str(rank))
    return []

render.render_modes_isolated = stub
if mode.startswith("interrupt=") and rank == 0:
    limit, append, count = int(mode.split("=")[1]), journal.Journal.append, [0]

    def counted(self, row):
        if count[0] == limit:
            raise KeyboardInterrupt
        count[0] += 1
        append(self, row)

    journal.Journal.append = counted
if mode == "refuse" and rank == 1:
    def refuse(study, case):
        raise ParameterError("case.mesh", case.mesh, "a refusal made by the test on rank 1")

    backends.prepare = refuse
sys.exit(main(["sweep", "--study", study, "--out", out, "--no-report", "-q"]))
"""


def _run(tmp_path: Path, out: Path, mode: str = "plain", ranks: int = 2) -> subprocess.CompletedProcess:
    """The driver under ``mpirun -n 2`` (``ranks=1``: as a plain serial process, same environment)."""
    (tmp_path / "driver.py").write_text(DRIVER)
    (tmp_path / "spread.toml").write_text(STUDY)
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1", OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
    prefix = mpirun() if ranks == 2 else []
    command = [*prefix, sys.executable, str(tmp_path / "driver.py"), str(tmp_path / "spread.toml"), str(out), mode]
    try:
        return subprocess.run(command, capture_output=True, text=True, cwd=REPO, env=env, timeout=TIMEOUT_S)
    except subprocess.TimeoutExpired:
        pytest.fail(f"sweep on {ranks} rank(s) ({mode}) did not end within {TIMEOUT_S} s")


def _serial(tmp_path: Path) -> dict:
    """The rows of the same study run serially (renders stubbed the same way)."""
    out = tmp_path / "serial"
    proc = _run(tmp_path, out, ranks=1)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return {r["point_id"]: r for r in read_rows(out)}


def _assert_same_numbers(a, b, where: str) -> None:
    """Equal structure; numbers to 1e-12 relative; everything else equal; timing fields skipped."""
    if isinstance(a, dict):
        assert set(a) == set(b), where
        for key in set(a) - TIMING_FIELDS:
            if key in RESIDUAL_FIELDS and a[key] is not None:  # None: an analytic model's modes
                assert abs(a[key]) < 1e-14 and abs(b[key]) < 1e-14, f"{where}.{key}"
                continue
            _assert_same_numbers(a[key], b[key], f"{where}.{key}")
    elif isinstance(a, list):
        assert len(a) == len(b), where
        for k, (x, y) in enumerate(zip(a, b)):
            _assert_same_numbers(x, y, f"{where}[{k}]")
    elif isinstance(a, float) and not isinstance(b, bool):
        assert b == pytest.approx(a, rel=1e-12, abs=0.0), where
    else:
        assert a == b, where


def _showcases(out: Path) -> dict:
    """showcase directory (relative) -> the rank that rendered it, for complete directories."""
    return {str(m.parent.relative_to(out)): (m.parent / "rendered_by").read_text()
            for m in out.glob("vtk/*/*/.complete")}


def test_spread_tasks_are_whole_cases_largest_first_and_split_by_rod_end_when_ranks_would_idle():
    """Task planning (no MPI): one preparation serves both rod ends, so a case is one task; with
    fewer such tasks than ranks each rod end is its own; the costliest (fine harmonic mesh) first;
    finished points (by point id) are left out."""
    study = load_study("template", ["eta.points=3", "case.1.model=axisym", "case.1.mesh=fine"])
    both = ("pinned", "clamped")
    assert spread_tasks(study, [0, 1], [], ranks=2) == [(1, both), (0, both)]
    assert spread_tasks(study, [0, 1], [], ranks=4) == [(1, ("pinned",)), (1, ("clamped",)),
                                                         (0, ("pinned",)), (0, ("clamped",))]
    winkler, fine = study.cases
    done = [{"point_id": point_id(study, fine, "pinned", x)} for x in study.eta_values(fine)]
    assert spread_tasks(study, [0, 1], done, ranks=2) == [(1, ("clamped",)), (0, both)]
    done += [{"point_id": point_id(study, winkler, e, x)} for e in both for x in study.eta_values(winkler)]
    assert spread_tasks(study, [0, 1], done, ranks=2) == [(1, ("clamped",))]


@pytest.mark.mpi
@pytest.mark.slow
def test_two_ranks_give_the_serial_rows_and_rank_0_writes_every_output(tmp_path):
    serial = _serial(tmp_path)
    out = tmp_path / "parallel"
    proc = _run(tmp_path, out)
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = (out / "results.jsonl").read_text().splitlines()
    parallel = {r["point_id"]: r for r in read_rows(out)}
    assert len(lines) == len(parallel) == len(serial) == POINTS  # each point once
    assert set(parallel) == set(serial)
    for key, row in serial.items():
        _assert_same_numbers(row, parallel[key], f"{row['label']} {row['ends']} eta={row['eta']}")
    log = (out / "sweep.log").read_text()
    assert "rank 1: prepared" in log  # rank 1 did cases of its own
    shapes = _showcases(out)
    assert set(shapes) == set(_showcases(tmp_path / "serial")) and len(shapes) == 3 * 2  # harmonic x ends
    assert set(shapes.values()) == {"0"}  # rank 0 alone rendered
    table = json.loads((out / "results.json").read_text())["rows"]
    assert [r["point_id"] for r in table] == list(serial)  # tables in the study's order


@pytest.mark.mpi
@pytest.mark.slow
def test_an_interrupted_parallel_sweep_resumes_without_recomputing(tmp_path):
    serial = _serial(tmp_path)
    out = tmp_path / "parallel"
    stopped = _run(tmp_path, out, "interrupt=7")
    assert stopped.returncode == 130, stopped.stderr[-3000:]
    assert "interrupted: 7 of 24 points saved" in stopped.stderr
    assert "Traceback" not in stopped.stderr, stopped.stderr[-3000:]
    first = (out / "results.jsonl").read_text().splitlines()
    assert len(first) == 7
    resumed = _run(tmp_path, out)
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    lines = (out / "results.jsonl").read_text().splitlines()
    assert lines[:7] == first and len(lines) == POINTS  # the 7 kept, the 17 others once each
    assert "resuming: 7 of 24 points already in" in (out / "sweep.log").read_text()
    rows = {r["point_id"]: r for r in read_rows(out)}
    assert set(rows) == set(serial)
    for key, row in serial.items():
        _assert_same_numbers(row, rows[key], f"{row['label']} {row['ends']} eta={row['eta']}")
    assert len(_showcases(out)) == 6


@pytest.mark.mpi
def test_a_refusal_on_rank_1_ends_every_rank_with_one_error_line(tmp_path):
    """rank 1 refuses every case it is dealt: rank 0 raises the same ParameterError (exit 2, its
    one line), the ranks leave together (no hang in the exit's collectives)."""
    out = tmp_path / "parallel"
    proc = _run(tmp_path, out, "refuse")
    assert proc.returncode == 2, proc.stderr[-3000:]
    errors = [line for line in proc.stderr.splitlines() if ": error: " in line]
    assert len(errors) == 1 and "a refusal made by the test on rank 1" in errors[0], proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
