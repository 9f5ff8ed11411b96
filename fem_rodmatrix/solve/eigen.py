r"""Buckling eigenproblems ``K phi = lambda K_G phi`` (docs/theory.md section 4).

Sign convention: K is the (positive) stiffness, K_G the geometric stiffness of a unit compressive
force (``int w'^2`` on the rod, zero on every matrix dof), lambda > 0 the critical force in units
of ``E_r I_r / L^2``; the dimensionless force of Su et al. (2014) is ``f = lambda / pi^2``.

Two solvers:

* :func:`dense_buckling_modes`: the condensed system on the free rod dofs (K_G is SPD there), a
  dense symmetric-definite ``eigh`` (LAPACK); all eigenvalues are finite.
* :func:`slepc_buckling_modes`: the full FE system, SLEPc Krylov--Schur with shift-and-invert at
  target 0 (MUMPS LU). K_G is singular (zero on the matrix dofs), so almost all eigenvalues are
  infinite; shift-and-invert maps them to 0 and returns the smallest finite ones. Dirichlet dofs
  must have 1 on the diagonal of K and a zero row and column in K_G (as
  :func:`~fem_rodmatrix.solve.condensation.full_system` builds them), so they only carry infinite
  eigenvalues.

Every returned pair is checked by its normwise backward error (SLEPc's ``BACKWARD`` measure)
``||K x - lambda K_G x|| / ((||K||_inf + |lambda| ||K_G||_inf) ||x||)``: round-off gives ~1e-15;
anything above :data:`RESIDUAL_LIMIT` (1e-8) means a wrong pair, and the models refuse to report it
(:func:`check_residuals`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from petsc4py import PETSc

from ..errors import require_integer_at_least


#: largest normwise backward error of a reported eigenpair (round-off gives ~1e-15; every stress-test
#: case, eta 1..1e8 and E_r/E_m up to 1e9, passes it)
RESIDUAL_LIMIT = 1e-8


def check_residuals(residuals) -> None:
    """Raise RuntimeError when an eigenpair's backward error is above :data:`RESIDUAL_LIMIT` or not
    finite: a wrong answer is not reported."""
    r = np.asarray(residuals, dtype=float)
    if r.size and not (np.all(np.isfinite(r)) and float(np.max(r)) <= RESIDUAL_LIMIT):
        raise RuntimeError(f"eigenpair backward error {float(np.max(r)):.3g} > {RESIDUAL_LIMIT:g}: the "
                           "eigensolver returned a wrong pair (ill-conditioned or failed factorisation)")


@dataclass(frozen=True)
class EigenPairs:
    """Eigenvalues lambda (ascending), eigenvectors (columns or PETSc Vecs) and relative residuals."""

    values: np.ndarray
    vectors: object
    residuals: np.ndarray

    @property
    def f(self) -> np.ndarray:
        """Dimensionless forces f = lambda / pi^2 (Su et al. 2014, eq 3)."""
        return self.values / np.pi**2


def _inf_norm(a) -> float:
    return float(abs(a).sum(axis=1).max()) if a.shape[0] else 0.0


def relative_residuals(a, b, values, vectors) -> np.ndarray:
    """Backward errors ``||A x - lam B x|| / ((||A|| + |lam| ||B||) ||x||)`` (2-norms of vectors,
    infinity norms of the matrices) for each column x of ``vectors``; dense or sparse A, B."""
    vectors = np.asarray(vectors).reshape(a.shape[0], -1)
    values = np.atleast_1d(values)
    r = a @ vectors - (b @ vectors) * values[None, :]
    scale = (_inf_norm(a) + np.abs(values) * _inf_norm(b)) * np.linalg.norm(vectors, axis=0)
    return np.linalg.norm(r, axis=0) / np.maximum(scale, np.finfo(float).tiny)


def dense_buckling_modes(a, b, n_modes: int) -> EigenPairs:
    """Lowest ``n_modes`` pairs of the symmetric-definite pencil ``A x = lambda B x`` (B SPD).

    Parameters
    ----------
    a, b : array_like, shape (m, m)
        Symmetric; ``b`` positive definite (K_G restricted to the free rod dofs).
    n_modes : int
        Number of pairs (clipped to m).

    Returns
    -------
    EigenPairs
        ``vectors`` has shape (m, n), B-orthonormal columns.
    """
    n_modes = require_integer_at_least("modes", n_modes, 1)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a = 0.5 * (a + a.T)
    b = 0.5 * (b + b.T)
    n = min(n_modes, a.shape[0])
    values, vectors = sla.eigh(a, b, subset_by_index=[0, n - 1])
    return EigenPairs(values, vectors, relative_residuals(a, b, values, vectors))


def inverted_buckling_modes(a, b, n_modes: int) -> EigenPairs:
    """Lowest ``n_modes`` pairs of ``A x = lambda B x`` with ``A`` SPD and ``B`` only positive
    semi-definite (the Timoshenko K_G, singular on the section rotations): the inverted pencil
    ``B x = mu A x`` (symmetric-definite in A) for the largest ``mu``, ``lambda = 1 / mu``. Pairs with
    ``mu <= 0`` (infinite lambda) are dropped. Vectors B-orthonormal as :func:`dense_buckling_modes`;
    the residuals are those of the original pencil (:func:`relative_residuals`)."""
    n_modes = require_integer_at_least("modes", n_modes, 1)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    a = 0.5 * (a + a.T)
    b = 0.5 * (b + b.T)
    m = a.shape[0]
    n = min(n_modes, m)
    mu, vectors = sla.eigh(b, a, subset_by_index=[m - n, m - 1])
    order = np.argsort(-mu)
    mu, vectors = mu[order], vectors[:, order]
    keep = mu > np.finfo(float).eps * max(float(mu[0]), 0.0) if mu.size else mu > 0
    mu, vectors = mu[keep], vectors[:, keep] / np.sqrt(mu[keep])[None, :]
    values = 1.0 / mu
    return EigenPairs(values, vectors, relative_residuals(a, b, values, vectors))


def _shift_invert_eps(k: PETSc.Mat, kg: PETSc.Mat, n_modes: int, tol: float, max_it: int, symmetric: bool):
    """Krylov--Schur EPS for ``K x = lambda K_G x`` with shift-and-invert at 0 (MUMPS LU); returns
    ``(eps, pc)``, ``pc`` the preconditioner holding the factorisation."""
    from slepc4py import SLEPc

    eps = SLEPc.EPS().create(k.getComm())
    eps.setOperators(k, kg)
    eps.setProblemType(SLEPc.EPS.ProblemType.GHEP if symmetric else SLEPc.EPS.ProblemType.GNHEP)
    eps.setType(SLEPc.EPS.Type.KRYLOVSCHUR)
    eps.setDimensions(nev=n_modes, ncv=max(2 * n_modes + 10, 30))
    eps.setTarget(0.0)
    eps.setWhichEigenpairs(SLEPc.EPS.Which.TARGET_MAGNITUDE)
    eps.setTolerances(tol=tol, max_it=max_it)
    st = eps.getST()
    st.setType(SLEPc.ST.Type.SINVERT)
    st.setShift(0.0)
    ksp = st.getKSP()
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    pc.setType(PETSc.PC.Type.LU)
    pc.setFactorSolverType("mumps")
    return eps, pc


def _converged_pairs(eps, k: PETSc.Mat) -> tuple[list, list]:
    """Real parts of the converged eigenvalues and their eigenvectors (as Vecs), in SLEPc's order."""
    values, vectors = [], []
    for i in range(eps.getConverged()):
        xr = k.createVecRight()
        lam = eps.getEigenpair(i, xr)
        values.append(lam.real)
        vectors.append(xr)
    return values, vectors


def _backward_errors(k: PETSc.Mat, kg: PETSc.Mat, values, vectors) -> np.ndarray:
    """``||K x - lam K_G x|| / ((||K||_inf + |lam| ||K_G||_inf) ||x||)`` for each pair."""
    residuals = np.empty(len(vectors))
    norm_k = k.norm(PETSc.NormType.INFINITY)
    norm_kg = kg.norm(PETSc.NormType.INFINITY)
    for i, (lam, x) in enumerate(zip(values, vectors)):
        kx = k.createVecLeft()
        bx = kg.createVecLeft()
        k.mult(x, kx)
        kg.mult(x, bx)
        kx.axpy(-lam, bx)
        scale = (norm_k + abs(lam) * norm_kg) * x.norm()
        residuals[i] = kx.norm() / max(scale, np.finfo(float).tiny)
    return residuals


def slepc_buckling_modes(k: PETSc.Mat, kg: PETSc.Mat, n_modes: int, *, tol: float = 1e-12,
                         max_it: int = 500, symmetric: bool = True) -> EigenPairs:
    r"""Smallest finite eigenvalues of ``K x = lambda K_G x`` by SLEPc shift-and-invert (target 0).

    Parameters
    ----------
    k, kg : PETSc.Mat
        Full-system stiffness and geometric stiffness (same layout, any communicator); Dirichlet
        rows already applied (:func:`fem_rodmatrix.solve.condensation.full_system` does it).
    n_modes : int
        Number of converged pairs wanted.
    tol : float
        SLEPc convergence tolerance.
    symmetric : bool
        Solve as GHEP (K, K_G symmetric; K_G semi-definite is fine with shift-and-invert, SLEPc
        purifies the vectors). ``False`` uses GNHEP.

    Returns
    -------
    EigenPairs
        ``values`` ascending (lambda), ``vectors`` a list of PETSc Vecs, ``residuals`` the relative
        backward error of each pair (:func:`relative_residuals`, computed here from K and K_G).
    """
    n_modes = require_integer_at_least("modes", n_modes, 1)
    eps, pc = _shift_invert_eps(k, kg, n_modes, tol, max_it, symmetric)
    eps.solve()
    from .factorize import check_mumps

    check_mumps(pc.getFactorMatrix())  # a failed factorisation would otherwise pass silently
    values, vectors = _converged_pairs(eps, k)
    eps.destroy()
    order = np.argsort(values)
    values = np.asarray(values, dtype=float)[order][:n_modes]
    vectors = [vectors[i] for i in order][:n_modes]
    return EigenPairs(values, vectors, _backward_errors(k, kg, values, vectors))
