r"""Direct factorisations of the matrix block K_ff (MKL PARDISO or MUMPS), chosen per factorisation
from one setting per process, and the checks that one succeeded.

Choice (:func:`configure`, or the environment variables ``FEM_RODMATRIX_LINEAR_SOLVER`` =
auto|mumps|pardiso and ``FEM_RODMATRIX_THREADS`` = N): ``auto`` is MUMPS (distributed, through
PETSc, with ``threads`` OpenBLAS threads set by threadpoolctl); ``pardiso`` is MKL PARDISO
(threaded, shared memory, one rank only; :mod:`fem_rodmatrix.solve.pardiso`). Threads:
``threads``, else ``FEM_RODMATRIX_THREADS``, else ``OMP_NUM_THREADS`` (``make`` sets 1), else the
cores this process may use on one MPI rank, 1 per rank under ``mpirun``.

Why MUMPS for ``auto`` (docs/benchmarks.md, "Factorisation of K_ff"; 2 cores shared with other
jobs): on the 3D blocks MUMPS with 2 OpenBLAS threads was 0.95-1.45x and PARDISO with 2 threads
1.05-1.10x as fast as MUMPS with 1 thread where a second core was free, PARDISO ahead in 1 of 5
side-by-side comparisons; on one thread PARDISO was 0.55-0.85x MUMPS's speed (3D) and 0.45-0.6x
(harmonic blocks). PARDISO stores 10 % fewer factor entries on the 3D default block.

Every factorisation is followed by a residual check (:func:`check_residual`): PETSc reports a
failed MUMPS factorisation only as a diverged solve with an infinite solution, and PARDISO with
MKL's default settings returns factors of the saddle-point blocks with relative residuals of
2e-3..2e-2 without any error; a Schur complement built from either would be garbage.
"""

from __future__ import annotations

import contextlib
import os

import numpy as np
from petsc4py import PETSc

from ..errors import ParameterError, require_choice, require_integer_at_least

LINEAR_SOLVERS = ("auto", "mumps", "pardiso")
ENV_SOLVER = "FEM_RODMATRIX_LINEAR_SOLVER"
ENV_THREADS = "FEM_RODMATRIX_THREADS"

#: largest relative residual ``||K_ff x - b|| / ||b||`` of a random right-hand side after a
#: factorisation. Measured (benchmarks/bench_factorize.py): MUMPS 5e-13..4e-12 and PARDISO with
#: matching 6e-13..4e-12 on the harmonic (3.7k..59.6k rows) and 3D (29.9k, 87.5k rows) blocks;
#: PARDISO with MKL's defaults 2.4e-3 (harmonic coarse) and 1.9e-2 (3D coarse). 1e-8 is above
#: round-off by more than the growth of the condition number over the mesh levels (~h^-2, x16
#: coarse -> fine) and far below a wrong factor.
RESIDUAL_LIMIT = 1e-8

_config = {"linear_solver": None, "threads": None}  # None: from the environment
_record: dict = {}  # the last factorisation's solver and threads


def configure(linear_solver: str | None = "auto", threads: int | None = None) -> None:
    """Choose the solver of every later factorisation (``auto``, ``mumps``, ``pardiso``) and its
    threads; either overrides its environment variable, ``None`` leaves the choice to it (and to the
    defaults of the module docstring)."""
    if linear_solver is not None:
        require_choice("linear_solver", linear_solver, LINEAR_SOLVERS)
    _config["linear_solver"] = linear_solver
    _config["threads"] = None if threads is None else require_integer_at_least("threads", threads, 1)


def _settings() -> tuple[str, int | None]:
    """(solver choice, threads or None) from :func:`configure`, else the environment
    (``FEM_RODMATRIX_THREADS``, else ``OMP_NUM_THREADS``, which ``make`` sets to 1)."""
    choice = _config["linear_solver"]
    if choice is None:
        choice = require_choice(ENV_SOLVER, os.environ.get(ENV_SOLVER, "auto").strip().lower(), LINEAR_SOLVERS)
    threads = _config["threads"]
    if threads is None and os.environ.get(ENV_THREADS, "").strip():
        text = os.environ[ENV_THREADS].strip()
        if not text.isdigit():
            raise ParameterError(ENV_THREADS, text, "an integer >= 1")
        threads = require_integer_at_least(ENV_THREADS, int(text), 1)
    if threads is None and os.environ.get("OMP_NUM_THREADS", "").strip().isdigit():
        threads = max(1, int(os.environ["OMP_NUM_THREADS"]))
    return choice, threads


def choose(ranks: int) -> tuple[str, int]:
    """(solver, threads) for a matrix on ``ranks`` ranks (``auto`` is MUMPS). ``pardiso`` asked
    for where it cannot run is refused (:class:`~fem_rodmatrix.errors.ParameterError`)."""
    from .pardiso import unavailable_reason

    choice, threads = _settings()
    if choice == "pardiso":
        reason = unavailable_reason()
        if reason or ranks > 1:
            why = f"not installed here ({reason})" if reason else f"shared-memory only, the matrix is on {ranks} ranks"
            raise ParameterError("linear_solver", "pardiso", f"auto or mumps: PARDISO is {why}")
    return ("pardiso" if choice == "pardiso" else "mumps"), _threads(threads, ranks)


def _threads(threads: int | None, ranks: int) -> int:
    """The threads asked for, else the cores this process may use when it is alone (one rank of
    K_ff and of the whole run), else 1 (under ``mpirun`` every rank has its own core)."""
    if threads is not None:
        return threads
    return len(os.sched_getaffinity(0)) if ranks == 1 and _world_size() == 1 else 1


def _world_size() -> int:
    return PETSc.COMM_WORLD.getSize()


def linear_solver_record() -> dict:
    """``{"linear_solver": name, "linear_solver_threads": "N"}`` of the last factorisation in this
    process, or before any the configured choice (``auto``, ``mumps``, ``pardiso``) and threads
    (for the result metadata)."""
    if _record:
        return dict(_record)
    choice, threads = _settings()
    return {"linear_solver": choice, "linear_solver_threads": str(_threads(threads, _world_size()))}


def factorize(k_ff: PETSc.Mat, factor: str = "cholesky"):
    """Factorise K_ff with the configured solver (:func:`choose`) and check the factor
    (:func:`check_residual`). ``factor``: ``cholesky`` (LDL^T, also for the indefinite mixed u-p
    block) or ``lu``. Returns a :class:`MumpsFactorisation` or
    :class:`~fem_rodmatrix.solve.pardiso.PardisoFactorisation` (``solve_block``, ``destroy``,
    ``name``, ``threads``)."""
    name, threads = choose(k_ff.getComm().getSize())
    if name == "pardiso":
        return _checked(k_ff, _pardiso(k_ff, factor, threads))
    return _checked(k_ff, MumpsFactorisation(k_ff, factor, threads))


def _pardiso(k_ff: PETSc.Mat, factor: str, threads: int):
    from .linalg import petsc_local_csr
    from .pardiso import PardisoFactorisation

    return PardisoFactorisation(petsc_local_csr(k_ff), factor, threads)


def _checked(k_ff: PETSc.Mat, fact):
    """``fact`` after its residual check, recorded as the last factorisation (destroyed if it fails)."""
    try:
        check_residual(k_ff, fact)
    except RuntimeError:
        fact.destroy()
        raise
    _record.update(linear_solver=fact.name, linear_solver_threads=str(fact.threads))
    return fact


def check_residual(k_ff: PETSc.Mat, fact, limit: float = RESIDUAL_LIMIT) -> float:
    """Relative residual ``||K_ff x - b||_2 / ||b||_2`` of ``x = fact.solve_block(b)`` for a random
    ``b`` (uniform in [-1, 1), seeded per rank); raises RuntimeError above ``limit``. Returns it."""
    rank = k_ff.getComm().getRank()
    b = k_ff.createVecLeft()
    r0, r1 = b.getOwnershipRange()
    b.setArray(np.random.default_rng(20261221 + rank).uniform(-1.0, 1.0, r1 - r0))
    x = k_ff.createVecRight()
    x.setArray(fact.solve_block(b.getArray().reshape(-1, 1))[:, 0])
    r = k_ff.createVecLeft()
    k_ff.mult(x, r)
    r.axpy(-1.0, b)
    residual = r.norm() / b.norm()
    if not residual <= limit:  # also NaN
        raise RuntimeError(f"{fact.name} factorisation of the matrix block is wrong: relative residual "
                           f"{residual:.2e} of a random right-hand side (limit {limit:.0e}); try the other "
                           f"linear solver ({ENV_SOLVER}=mumps or pardiso)")
    return residual


class MumpsFactorisation:
    """MUMPS factorisation through PETSc (a preonly KSP), with ``threads`` OpenBLAS threads in the
    factorisation and the solves (threadpoolctl; without it, whatever OPENBLAS_NUM_THREADS says).

    MUMPS sizes its workspace from the analysis plus ICNTL(14) percent; the pivoting of the
    indefinite u-p matrix in parallel can exceed that (INFOG(1) = -9 in about 1 of 4 ``mpirun -n 2``
    coarse 3D runs): then the factorisation is repeated with the margin doubled (20 -> 40 -> 80 -> 160 %).
    INFOG is global, so every rank takes the same decision."""

    name = "mumps"

    def __init__(self, k_ff: PETSc.Mat, factor: str, threads: int):
        self.k_ff, self.threads = k_ff, int(threads)
        margin = None  # MUMPS's own default first
        with self._blas_threads():
            for _ in range(4):
                self.ksp = _mumps_ksp(k_ff, factor, margin)
                info = int(self.ksp.getPC().getFactorMatrix().getMumpsInfog(1))
                if info not in (-8, -9) or margin == 160:
                    break
                self.ksp.destroy()
                margin = 40 if margin is None else 2 * margin
                from .. import console

                console.debug(f"MUMPS workspace too small (INFOG(1) = {info}): factorising again with "
                              f"ICNTL(14) = {margin} %")
        check_mumps(self.ksp.getPC().getFactorMatrix())

    def _blas_threads(self):
        try:
            from threadpoolctl import threadpool_limits
        except ImportError:
            return contextlib.nullcontext()
        return threadpool_limits(limits={"libopenblas": self.threads})  # not MKL: PARDISO sets its own

    def solve_block(self, rhs_local) -> np.ndarray:
        """``K_ff^{-1} B`` for this rank's rows of B (layout of K_ff), shape (n_local, m): one MUMPS
        multi-right-hand-side solve (``MatMatSolve``); returns this rank's rows of the solution."""
        comm = self.k_ff.getComm()
        block = np.asfortranarray(rhs_local, dtype=float)
        n_loc, m = block.shape
        n_f = self.k_ff.getSize()[0]
        b = PETSc.Mat().createDense(((n_loc, n_f), (PETSc.DECIDE, m)), array=block, comm=comm)
        x = PETSc.Mat().createDense(((n_loc, n_f), (PETSc.DECIDE, m)), comm=comm)
        x.setUp()
        b.assemble()
        x.assemble()
        with self._blas_threads():
            self.ksp.getPC().getFactorMatrix().matSolve(b, x)
        out = x.getDenseArray().copy()
        b.destroy()
        x.destroy()
        return out

    def destroy(self) -> None:
        """Free the MUMPS factor."""
        self.ksp.destroy()


def _mumps_ksp(k_ff: PETSc.Mat, factor: str, workspace_margin_percent: int | None) -> PETSc.KSP:
    """A preonly KSP holding the MUMPS factorisation (``cholesky`` = LDL^T, ``lu``)."""
    ksp = PETSc.KSP().create(k_ff.getComm())
    ksp.setOperators(k_ff)
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    if factor == "cholesky":
        k_ff.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        pc.setType(PETSc.PC.Type.CHOLESKY)
    else:
        pc.setType(PETSc.PC.Type.LU)
    pc.setFactorSolverType("mumps")
    if workspace_margin_percent is not None:
        pc.setFactorSetUpSolverType()
        pc.getFactorMatrix().setMumpsIcntl(14, int(workspace_margin_percent))
    ksp.setUp()
    return ksp


#: what MUMPS's INFOG(1) error codes mean here (MUMPS 5 user guide, section 8)
_MUMPS_ERRORS = {
    -8: "integer workspace too small (raise ICNTL(14))",
    -9: "real workspace too small (raise ICNTL(14))",
    -10: "the matrix is numerically singular: some matrix dofs are held by nothing (a rigid motion "
         "or a detached part of the mesh); check the boundary conditions",
    -13: "memory allocation failed (the mesh is too large for this machine)",
    -38: "parallel analysis requested but not available in this MUMPS build",
}


def check_mumps(factor: PETSc.Mat) -> None:
    """Raise when a MUMPS factorisation failed. PETSc does not: the failure only shows later as a
    DIVERGED_PC_FAILED solve with an infinite solution, and a Schur complement built from it would be
    garbage."""
    info = int(factor.getMumpsInfog(1))
    if info < 0:
        what = _MUMPS_ERRORS.get(info, "see the MUMPS user guide")
        raise RuntimeError(f"MUMPS factorisation of the matrix block failed: INFOG(1) = {info}, "
                           f"INFOG(2) = {int(factor.getMumpsInfog(2))}: {what}")
