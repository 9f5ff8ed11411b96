"""The end of a command under ``mpirun``: every rank leaves through the same collective steps.

Why: petsc4py 3.18 and slepc4py each register an exit handler that calls ``PetscGarbageCleanup``,
which duplicates the communicator (``MPI_Comm_dup``, collective) once no PETSc object holds it any
more. A library imported on one rank only (rank 0 imported slepc4py to record its version in the
JSON output) gave rank 0 one more collective at exit than rank 1: rank 0 waited in
``MPI_Comm_dup`` while rank 1 sat in ``MPI_Finalize``, for ever. :func:`finish` makes the ranks agree
on the PETSc-family modules (importing on every rank what any rank imported), collects the Python
garbage and destroys the PETSc objects collectively, so the exit handlers run the same steps on
every rank.
"""

from __future__ import annotations

import gc
import importlib
import os
import sys

#: modules whose import initialises a library with collective exit handlers (in import order)
_COLLECTIVE_MODULES = ("petsc4py.PETSc", "slepc4py.SLEPc")


def launched_rank() -> int:
    """This process's rank as the MPI launcher tells it (0 without one), without initialising MPI."""
    for name in ("OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "MV2_COMM_WORLD_RANK"):
        value = os.environ.get(name)
        if value and value.isdigit():
            return int(value)
    return 0


def _world():
    """COMM_WORLD if mpi4py is already initialised and runs more than one rank, else None."""
    if "mpi4py.MPI" not in sys.modules:
        return None
    from mpi4py import MPI

    if not MPI.Is_initialized() or MPI.Is_finalized() or MPI.COMM_WORLD.size == 1:
        return None
    return MPI.COMM_WORLD


def finish() -> None:
    """Collective clean-up before the interpreter exits (call on every rank, also after a refused
    input); a no-op in a serial run."""
    comm = _world()
    if comm is None:
        return
    here = {name for name in _COLLECTIVE_MODULES if name in sys.modules}
    wanted = set().union(*comm.allgather(here))
    for name in _COLLECTIVE_MODULES:
        if name in wanted and name not in here:
            importlib.import_module(name)
    gc.collect()  # model objects in reference cycles would otherwise be freed at random times
    if "petsc4py.PETSc" in wanted:
        from petsc4py import PETSc

        PETSc.garbage_cleanup()  # collective: destroys what the collection queued, on every rank
    comm.barrier()


def abort_other_ranks(status: int = 1) -> None:
    """After an unexpected exception on one rank of a parallel run: stop every rank (the others may
    wait in a collective that this rank will never reach)."""
    comm = _world()
    if comm is not None:
        sys.stderr.flush()
        comm.Abort(status)
