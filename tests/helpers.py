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
