"""Shared by several test files: the ``mpirun`` command line and a CLI run's JSON output."""

from __future__ import annotations

import json
import os
import shutil
import subprocess

import pytest


def mpirun(ranks: int = 2) -> list[str]:
    """``mpirun -n ranks`` (or mpiexec), with ``--allow-run-as-root`` when run as root and
    ``--oversubscribe`` under Open MPI (CI may offer fewer slots than ranks). Fails the test when no
    launcher is installed: ``make setup`` installs mpi-default-bin."""
    exe = shutil.which("mpirun") or shutil.which("mpiexec")
    if exe is None:
        pytest.fail("mpirun not found: the MPI tests need it (make setup installs mpi-default-bin)")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    extra = (["--allow-run-as-root"] if os.geteuid() == 0 else []) + (["--oversubscribe"] if "Open MPI" in version else [])
    return [exe, *extra, "-n", str(ranks)]


def cli_json(capsys, argv) -> dict:
    """The JSON that ``fem-rodmatrix ARGV`` prints on stdout (the run must succeed)."""
    from fem_rodmatrix.cli import main

    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


MPI_RESULT = "MPI-RESULT "  # the line a test file's __main__ prints on rank 0: this prefix, then JSON


def run_under_mpi(script, ranks: int = 2, timeout_s: float = 600) -> dict:
    """Run the test file ``script`` under :func:`mpirun` (one BLAS thread per rank, cwd the repository);
    its ``__main__`` prints :data:`MPI_RESULT` + JSON on rank 0: that JSON, parsed. Fails the test
    with the run's stderr (or stdout) tail when it exits non-zero or prints no result."""
    import sys
    from pathlib import Path

    script = Path(script).resolve()
    proc = subprocess.run([*mpirun(ranks), sys.executable, str(script)], capture_output=True, text=True,
                          timeout=timeout_s, env=dict(os.environ, OMP_NUM_THREADS="1"), cwd=script.parents[1])
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith(MPI_RESULT)]
    assert lines, proc.stdout[-3000:]
    return json.loads(lines[-1][len(MPI_RESULT):])


def gmsh_cells(sizes, spec) -> tuple:
    """(corner connectivity, node coordinates / L) of the mesh ``fem_rodmatrix.mesh.geometry.add_model``
    builds for ``sizes``, ``spec`` in a fresh gmsh session (no cache, no file)."""
    import gmsh

    from fem_rodmatrix.mesh import geometry

    gmsh.initialize()
    try:
        geometry._quiet_options()
        gmsh.model.add("test")
        geometry.add_model(sizes, spec)
        _, conn, points = geometry.volume_cells()
    finally:
        gmsh.finalize()
    return conn, points
