"""Runs under ``mpirun -n 2`` end (issue 11 section 5) with the serial answer.

Before the fix, ``buckle`` printed the right answer and never exited: rank 0 had imported slepc4py
(for its version in the JSON) and rank 1 had not, so at exit rank 0 waited in PetscGarbageCleanup
-> MPI_Comm_dup while rank 1 sat in MPI_Finalize (both models). Each run here has a timeout; f_cr
must equal the serial one to 1e-6 relative (measured agreement: 1e-14; MUMPS orders the parallel
factorisation differently, so not bit for bit).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from helpers import mpirun

pytestmark = pytest.mark.mpi

REPO = Path(__file__).resolve().parents[1]
TIMEOUT_S = 120  # a coarse run takes 2-15 s; a hang never ends
ENV = {**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def _cli(*args, ranks: int = 1, cwd=None) -> subprocess.CompletedProcess:
    prefix = mpirun() if ranks == 2 else []
    command = [*prefix, sys.executable, "-m", "fem_rodmatrix.cli", *args]
    try:
        return subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S, env=ENV, cwd=cwd or REPO)
    except subprocess.TimeoutExpired as exc:
        pytest.fail(f"{' '.join(args)} under mpirun -n {ranks} did not exit within {TIMEOUT_S} s "
                    f"(stdout so far: {(exc.stdout or b'')[-300:]!r})")


def _f_cr(proc) -> float:
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    return json.loads(proc.stdout)["f_cr"]


BUCKLE = ["buckle", "--level", "coarse", "--eta", "1e5", "--json", "-q"]


def test_buckle_axisym_two_ranks_exits_with_the_serial_answer():
    parallel = _f_cr(_cli(*BUCKLE, ranks=2))
    serial = _f_cr(_cli(*BUCKLE))
    assert parallel == pytest.approx(serial, rel=1e-6)
    assert 60 < serial < 66  # the coarse harmonic f_cr at eta = 1e5 (63.49; exact reference 63.47)


@pytest.mark.slow
def test_buckle_3d_two_ranks_exits_with_the_serial_answer():
    args = [*BUCKLE, "--model", "3d"]
    parallel_proc = _cli(*args, ranks=2)
    parallel = _f_cr(parallel_proc)
    serial = _f_cr(_cli(*args))
    assert parallel == pytest.approx(serial, rel=1e-6)
    assert 60 < serial < 66  # coarse structured 3D mesh: 63.36


@pytest.mark.slow
def test_sweep_two_ranks_exits_with_the_serial_rows(tmp_path):
    """A tiny sweep (Winkler + a coarse harmonic case, 2 eta x 2 ends) under mpirun -n 2: it ends and
    its rows equal the serial run's."""
    study = ["sweep", "--study", "template", "--set", "eta.points=2", "--set", "case.1.model=axisym",
             "--set", "case.1.mesh=coarse", "--no-report", "-q"]
    runs = {}
    for ranks in (2, 1):
        out = tmp_path / f"ranks{ranks}"
        proc = _cli(*study, "--out", str(out), ranks=ranks)
        assert proc.returncode == 0, proc.stderr[-3000:]
        rows = json.loads((out / "results.json").read_text())["rows"]
        runs[ranks] = {(r["label"], r["ends"], r["eta"]): r["f_cr"] for r in rows}
    assert len(runs[1]) == 8 and set(runs[2]) == set(runs[1])
    for key, f_cr in runs[1].items():
        assert runs[2][key] == pytest.approx(f_cr, rel=1e-6), key


_FAILING_RANK0 = """
import errno, os, sys
from mpi4py import MPI
from fem_rodmatrix.cli import main

if MPI.COMM_WORLD.rank == 0:  # rank 0 alone writes: its disk fills up at the third journal row
    original, rows = os.fsync, []

    def fsync(fd):
        if os.readlink(f"/proc/self/fd/{fd}").endswith("results.jsonl"):
            rows.append(fd)
            if len(rows) == 3:
                raise OSError(errno.ENOSPC, "No space left on device")
        original(fd)

    os.fsync = fsync
sys.exit(main(["sweep", "--study", sys.argv[1], "--out", sys.argv[2], "--no-report", "-q"]))
"""

_STUDY = """[study]
name = "rank0-full"
ends = ["pinned"]
[eta]
start = 5e4
stop = 1e5
points = 3
[[case]]
model = "axisym"
mesh = "coarse"
"""


def test_a_full_disk_on_rank_0_mid_sweep_stops_every_rank(tmp_path):
    """Rank 0 fails in its own file work while rank 1 is in the next collective solve: every rank
    must stop (one error line, exit 1), not wait for ever (review of issue 11)."""
    (tmp_path / "driver.py").write_text(_FAILING_RANK0)
    (tmp_path / "s.toml").write_text(_STUDY)
    command = [*mpirun(), sys.executable, str(tmp_path / "driver.py"), str(tmp_path / "s.toml"), str(tmp_path / "out")]
    try:
        proc = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S, env=ENV, cwd=REPO)
    except subprocess.TimeoutExpired:
        pytest.fail(f"the 2-rank sweep did not stop within {TIMEOUT_S} s after rank 0's write failed")
    assert proc.returncode != 0
    errors = [line for line in proc.stderr.splitlines() if ": error: " in line]
    assert errors and "no space left" in errors[0] and "results.jsonl" in errors[0], proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr, proc.stderr[-2000:]
