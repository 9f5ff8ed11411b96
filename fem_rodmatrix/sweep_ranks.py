"""A sweep under ``mpirun -n N``: every rank prepares and solves (the FE models are collective), rank 0
alone touches the run directory (lock, journal, tables, log, renders) and tells the others what it
found, so the ranks never disagree about which points are left.

Without an MPI launcher (no ``OMPI_COMM_WORLD_SIZE``/``PMI_SIZE``/``PMIX_RANK`` and mpi4py not
imported) nothing is imported and :class:`Ranks` is the serial case.
"""

from __future__ import annotations

import os
import sys

_LAUNCHER_VARIABLES = ("OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK", "MPI_LOCALNRANKS")


class FollowerExit(SystemExit):
    """A rank other than 0 leaves quietly with the status rank 0 reports (it said why)."""


def _world():
    if "mpi4py" not in sys.modules and not any(v in os.environ for v in _LAUNCHER_VARIABLES):
        return None
    try:
        from mpi4py import MPI
    except ImportError:
        return None
    return MPI.COMM_WORLD if MPI.COMM_WORLD.size > 1 else None


class Ranks:
    """``root``: whether this rank does the file work; :meth:`from_root` runs a function there and
    hands its result (or its failure) to every rank."""

    def __init__(self):
        self.comm = _world()
        self.root = self.comm is None or self.comm.rank == 0

    def from_root(self, function):
        if self.comm is None:
            return function()
        result, failed = None, None
        if self.root:
            try:
                result = function()
            except BaseException as exc:
                failed = exc
        result, status = self.comm.bcast((result, None if failed is None else _status(failed)), root=0)
        if failed is not None:
            raise failed
        if status is not None:
            raise FollowerExit(status)
        return result


    def abort_followers(self, exc: BaseException) -> None:
        """Rank 0 failed in its own file work (a full disk, a render) while the other ranks compute on:
        say why on stderr and stop every rank, which would otherwise wait for ever in their next
        collective (errors of the computation itself happen on every rank and end them all normally).
        Nothing to do in a serial run."""
        if self.comm is None or self.comm.size == 1:
            return
        from . import console, lifecycle

        console.notice(f"{console.program()}: error: {exc}")
        lifecycle.abort_other_ranks(_status(exc))


def _status(exc: BaseException) -> int:
    """The exit status the command gives for ``exc`` (ParameterError 2, Ctrl-C 130, else 1)."""
    from .errors import ParameterError

    if isinstance(exc, ParameterError):
        return 2
    if isinstance(exc, KeyboardInterrupt):
        return 130
    return 1
