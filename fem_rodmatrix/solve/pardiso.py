r"""MKL PARDISO factorisation of the matrix block K_ff (one MPI rank, threaded), through pypardiso.

pypardiso (``pip install -e .[pardiso]``, which ``make setup`` runs) is a ctypes wrapper of MKL's
``pardiso`` that exposes ``iparm``; MKL comes as PyPI's ``mkl`` wheel (x86_64 only). Where either is
missing, :func:`unavailable_reason` says why and asking for PARDISO is refused; MUMPS, the default
(:mod:`fem_rodmatrix.solve.factorize`), needs neither.

Settings (:data:`IPARM`, 1-based as in the MKL reference). With MKL's defaults (``iparm(1) = 0``)
the symmetric indefinite factorisation of the mixed u-p block is *wrong*: measured on the coarse 3D
K_ff (n = 29 880), 33 perturbed pivots and a relative residual of 1.9e-2 for random right-hand sides.
Symmetric weighted matching and scaling (``iparm(11) = iparm(13) = 1``) pair the pressure dofs with
displacement dofs in 2x2 pivots: 0 perturbed pivots, residual 2.8e-12.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

#: iparm values (1-based index: value) of the factorisations here; every other entry 0 (= MKL's default)
IPARM = {
    1: 1,   # use the values below instead of MKL's defaults
    2: 2,   # fill-in reducing ordering: METIS nested dissection
    10: 8,  # pivot perturbation 1e-8 (only a fallback: with matching no pivot needs it here)
    11: 1,  # symmetric scaling ...
    13: 1,  # ... and weighted matching (2x2 pivots for the saddle-point pressure dofs)
    18: -1,  # report the non-zeros of the factor in iparm(18)
    21: 1,  # Bunch-Kaufman 1x1 and 2x2 pivoting (symmetric indefinite)
}

#: MKL matrix types: real symmetric indefinite (factor ``cholesky``: LDL^T) and real unsymmetric (``lu``)
MATRIX_TYPES = {"cholesky": -2, "lu": 11}

#: PARDISO's error codes (MKL reference, pardiso "error" argument)
_ERRORS = {-1: "input inconsistent", -2: "not enough memory", -3: "reordering problem",
           -4: "zero pivot, numerical factorisation or iterative refinement problem",
           -7: "diagonal matrix is singular", -8: "32-bit integer overflow problem",
           -9: "not enough memory for the out-of-core solver", -12: "reordering failed"}

_state: dict = {}


def unavailable_reason() -> str | None:
    """``None`` when PARDISO can be used here, else why not (pypardiso not installed, or MKL's
    ``mkl_rt`` library not found). Decided once per process."""
    if "reason" not in _state:
        try:
            import pypardiso

            pypardiso.PyPardisoSolver()  # loads libmkl_rt (ImportError when it is missing)
            _state["reason"] = None
        except (ImportError, OSError) as exc:
            _state["reason"] = f"{type(exc).__name__}: {exc}"
    return _state["reason"]


def mkl_version() -> str:
    """MKL's version string as the loaded library reports it (``mkl_get_version_string``)."""
    import ctypes

    import pypardiso

    buf = ctypes.create_string_buffer(256)
    pypardiso.PyPardisoSolver().libmkl.mkl_get_version_string(buf, len(buf))
    return buf.value.decode(errors="replace").strip()


def _upper_with_diagonal(a: sp.csr_matrix) -> sp.csr_matrix:
    """Upper triangle of ``a`` (CSR, sorted indices) with every diagonal entry stored (explicit
    zeros where ``a`` has none), as PARDISO's symmetric matrix types require. Masks the CSR arrays
    directly (scipy's ``triu`` goes through COO: 4x slower on the 3D K_ff)."""
    n = a.shape[0]
    rows = np.repeat(np.arange(n, dtype=a.indices.dtype), np.diff(a.indptr))
    keep = a.indices >= rows
    indptr = np.concatenate([[0], np.cumsum(np.bincount(rows[keep], minlength=n))])
    upper = sp.csr_matrix((a.data[keep], a.indices[keep], indptr), shape=a.shape)
    has_diagonal = np.zeros(n, dtype=bool)
    has_diagonal[rows[keep & (a.indices == rows)]] = True
    if has_diagonal.all():
        return upper
    missing = np.flatnonzero(~has_diagonal)
    coo = upper.tocoo()
    rows, cols = np.concatenate([coo.row, missing]), np.concatenate([coo.col, missing])
    return sp.csr_matrix((np.concatenate([coo.data, np.zeros(missing.size)]), (rows, cols)), shape=a.shape)


class PardisoFactorisation:
    """PARDISO factorisation of a serial sparse matrix: analysis + numeric factorisation on
    construction, then any number of solves (phase 33) with one or many right-hand sides.

    Parameters
    ----------
    a : scipy sparse, shape (n, n)
        The whole matrix (for ``cholesky`` it must be symmetric: only its upper triangle is passed).
    factor : {"cholesky", "lu"}
        Symmetric indefinite LDL^T (mtype -2) or unsymmetric LU (mtype 11).
    threads : int
        MKL (OpenMP) threads for the factorisation and the solves.
    iparm : dict, optional
        ``{index: value}`` (1-based) replacing :data:`IPARM` (``{}``: MKL's defaults, as a test of
        the residual check does).
    """

    name = "pardiso"

    def __init__(self, a, factor: str, threads: int, iparm: dict | None = None):
        import pypardiso

        a = sp.csr_matrix(a, dtype=float)
        a.sort_indices()
        self.threads = int(threads)
        if not np.diff(a.indptr).all():  # PARDISO would crash on it (pypardiso refuses)
            raise RuntimeError("PARDISO cannot factorise the matrix block: it has an empty row (a dof "
                               "held by nothing), so it is singular")
        self.matrix = _upper_with_diagonal(a) if factor == "cholesky" else a.copy()
        self.matrix.sort_indices()
        self._solver = pypardiso.PyPardisoSolver(mtype=MATRIX_TYPES[factor])
        for index, value in (IPARM if iparm is None else iparm).items():
            self._solver.set_iparm(index, value)
        self._call(self._solver.factorize, self.matrix)

    def _call(self, method, *args):
        """Run a pypardiso call with this factorisation's MKL thread count, PARDISO errors as
        RuntimeError. The count is MKL's thread-local one (``mkl_set_num_threads_local``, restored
        afterwards): it overrides the global one, which threadpoolctl would otherwise have pinned."""
        import pypardiso

        mkl = self._solver.libmkl
        previous = mkl.MKL_Set_Num_Threads_Local(self.threads)
        try:
            return method(*args)
        except pypardiso.PyPardisoError as exc:
            raise RuntimeError(f"PARDISO failed on the matrix block: error {exc.value}: "
                               f"{_ERRORS.get(exc.value, 'see the MKL reference')}") from None
        finally:
            mkl.MKL_Set_Num_Threads_Local(previous)

    @property
    def perturbed_pivots(self) -> int:
        """Pivots PARDISO perturbed (iparm(14)): each one makes the factor inexact."""
        return int(self._solver.get_iparm(14))

    @property
    def factor_nonzeros(self) -> int:
        """Non-zeros of the factor (iparm(18))."""
        return int(self._solver.get_iparm(18))

    def solve_block(self, rhs) -> np.ndarray:
        """``A^{-1} B`` for ``rhs`` of shape (n,) or (n, m) (one PARDISO call for all columns)."""
        return self._call(self._solver.solve, self.matrix, np.asarray(rhs, dtype=float))

    def destroy(self) -> None:
        """Release PARDISO's memory (factor and analysis)."""
        if getattr(self, "_solver", None) is not None:
            self._solver.free_memory(everything=True)
            self._solver = None
