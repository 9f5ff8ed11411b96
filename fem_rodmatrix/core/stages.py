"""Preparation stages: wall times (the slowest rank's) and their one line on stderr."""

from __future__ import annotations

import time


def max_time(comm, t0: float) -> float:
    """Seconds since ``t0`` on the slowest rank of ``comm``."""
    from mpi4py import MPI

    return comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)


def report_stage(name: str, seconds: float, detail: str = "") -> None:
    """A finished stage on stderr (``mesh: 0.2 s (48 x 16 meridian elements)``)."""
    from .. import console

    shown = f"{seconds:.2f} s" if seconds < 10 else console.format_seconds(seconds)
    console.info(f"{name}: {shown}" + (f" ({detail})" if detail else ""))
