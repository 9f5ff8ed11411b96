r"""Static condensation of the matrix onto the rod dofs, and the full coupled system.

docs/theory.md section 4. Partition the FE dofs into rod dofs ``r`` (Hermite beam dofs) and the remaining
free matrix dofs ``f`` (after tying the rod surface to the rod and removing Dirichlet dofs). The
matrix stiffness is linear in its Young's modulus, which is ``eta`` in dimensionless units, so with
the blocks assembled at eta = 1

.. math::

    K(\eta) = \begin{pmatrix} K_{rod} + \eta K_{rr} & \eta K_{rf} \\ \eta K_{fr} & \eta K_{ff}
              \end{pmatrix},\qquad
    S(\eta) = K_{rod} + \eta S_1,\quad S_1 = K_{rr} - K_{rf} K_{ff}^{-1} K_{fr}.

K_G lives on the rod dofs only, so the condensed pencil ``S(eta) q = lambda K_G q`` has exactly the
finite eigenvalues of the full pencil, and the matrix part of an eigenvector is recovered by
``u_f = -K_ff^{-1} K_fr q`` (independent of eta). One factorisation of K_ff serves a whole
eta sweep; S_1 costs one solve per rod dof (``n_rod`` right-hand sides, done in column chunks).
The factorisation is PARDISO's or MUMPS's (:func:`~fem_rodmatrix.solve.factorize.factorize` chooses);
the multi-right-hand-side solves, the kept rows and the lifts all use it.

A Ritz basis ``B`` of rod deflections (columns in rod-dof space) can replace the rod dofs:
``S_1 -> B^T S_1 B`` costs ``B.shape[1]`` right-hand sides instead of ``n_rod`` (``basis=`` argument).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
from petsc4py import PETSc

from .eigen import EigenPairs, dense_buckling_modes, inverted_buckling_modes
from .factorize import factorize
from .linalg import petsc_local_csr, rod_layout, scipy_to_petsc


def _as_petsc(a, comm=None) -> PETSc.Mat:
    if isinstance(a, PETSc.Mat):
        return a
    return scipy_to_petsc(a, comm)


def _local_rows(k_fr, k_ff: PETSc.Mat) -> sp.csr_matrix:
    """This rank's rows of ``k_fr`` (in the layout of ``k_ff``) as scipy CSR."""
    if isinstance(k_fr, PETSc.Mat):
        return petsc_local_csr(k_fr)
    r0, r1 = k_ff.getOwnershipRange()
    return sp.csr_matrix(k_fr)[r0:r1]


class Condensation:
    r"""Schur complement ``S_1 = K_rr - K_rf K_ff^{-1} K_fr`` of the matrix at eta = 1.

    Parameters
    ----------
    k_ff : PETSc.Mat or scipy sparse, shape (n_f, n_f)
        Free matrix dofs (symmetric; SPD for the displacement formulation, indefinite for u-p).
    k_fr : PETSc.Mat or scipy sparse, shape (n_f, n_rod)
        Coupling to the rod dofs, rows laid out like ``k_ff``.
    k_rr : ndarray, shape (n_rod, n_rod)
        Matrix energy of the rod-surface motion with the other dofs held (replicated on all ranks).
    basis : ndarray, shape (n_rod, m), optional
        Ritz basis of rod deflections; then ``S1`` is ``B^T S_1 B`` (m x m) and ``lift`` takes
        basis coefficients.
    chunk : int
        Right-hand sides per multi-RHS solve.
    keep_rows : array_like of int, optional
        This rank's rows (local indices in the layout of K_ff) of ``K_ff^{-1} K_fr`` to keep, e.g.
        the outer-surface dofs: :meth:`response_form` then measures the lifted response there
        without another solve.
    factorisation : optional
        An existing factorisation of the same ``k_ff`` (another condensation's ``factorisation``,
        :func:`~fem_rodmatrix.solve.factorize.factorize`): re-used, so a second basis costs only its
        right-hand sides (``factorisation`` time 0).

    Attributes
    ----------
    S1 : ndarray
        Symmetric condensed matrix stiffness (replicated on all ranks).
    factorisation : MumpsFactorisation or PardisoFactorisation
        The factorisation of ``k_ff`` (``name``: ``mumps`` or ``pardiso``, ``threads``).
    timings : dict
        Wall time in seconds of ``factorisation`` (absent when re-used) and ``condensation``.
    """

    def __init__(self, k_ff, k_fr, k_rr, *, basis=None, chunk: int = 96, factor: str = "cholesky",
                 keep_rows=None, factorisation=None):
        comm = k_ff.getComm() if isinstance(k_ff, PETSc.Mat) else None
        self.k_ff = _as_petsc(k_ff, comm)
        comm = self.k_ff.getComm()
        mpi = comm.tompi4py()
        kfr_local = _local_rows(k_fr, self.k_ff)
        k_rr = np.asarray(k_rr, dtype=float)
        if basis is not None:
            basis = np.asarray(basis, dtype=float)
            kfr_local = sp.csr_matrix(kfr_local @ basis)
            k_rr = basis.T @ k_rr @ basis
        self.basis = basis
        self._kfr_local = sp.csr_matrix(kfr_local)
        t0 = time.perf_counter()
        self.factorisation = factorize(self.k_ff, factor) if factorisation is None else factorisation
        t1 = time.perf_counter()
        m = self._kfr_local.shape[1]
        schur = np.zeros((m, m))
        self.keep_rows = np.zeros(0, dtype=np.int64) if keep_rows is None else np.asarray(keep_rows, dtype=np.int64)
        self._kept = np.zeros((self.keep_rows.size, m))  # rows of K_ff^{-1} K_fr
        for j0 in range(0, m, chunk):
            j1 = min(m, j0 + chunk)
            x = self.solve_columns(self._kfr_local[:, j0:j1].toarray())
            schur[:, j0:j1] = self._kfr_local.T @ x
            self._kept[:, j0:j1] = x[self.keep_rows]
        if mpi.size > 1:
            schur = mpi.allreduce(schur)
        s1 = k_rr - schur
        self.S1 = 0.5 * (s1 + s1.T)
        t2 = time.perf_counter()
        # a re-used factorisation was counted where it was made
        self.timings = ({} if factorisation is not None else {"factorisation": t1 - t0}) | {"condensation": t2 - t1}

    def solve_columns(self, rhs_local) -> np.ndarray:
        """``K_ff^{-1} B`` for a block of right-hand sides (one multi-RHS solve with the existing
        factorisation). ``rhs_local``: this rank's rows of B (the layout of K_ff), shape
        (n_local, m); returns this rank's rows of the solution."""
        return self.factorisation.solve_block(rhs_local)

    @property
    def ksp(self):
        """The factorisation (:attr:`factorisation`), under the name of the MUMPS KSP it replaced
        (``core/prepared.py`` and the benchmarks pass it back as ``factorisation=``)."""
        return self.factorisation

    def response_form(self, g_rows) -> np.ndarray:
        r"""Rod-dof matrix ``C`` of a linear functional of the lifted matrix response on the kept rows:
        ``q^T C q = (G q)^T u_f(q)[keep_rows]`` with ``u_f = -K_ff^{-1} K_fr q``, i.e.
        ``C = -sym(G^T (K_ff^{-1} K_fr)[keep_rows])``, from the rows kept during the condensation (no
        solve). Lets a sweep evaluate outer-surface measures of every eigenvector without lifting
        any. ``g_rows``: shape (len(keep_rows), n_rod), this rank's part. With a Ritz basis B the
        kept rows are per basis coefficient and ``C`` is mapped back to rod dofs by ``B^+`` (exact
        for the deflections in span(B), which are the only ones this condensation produces)."""
        g_rows = g_rows.toarray() if sp.issparse(g_rows) else np.asarray(g_rows, dtype=float)
        if g_rows.shape[0] != self.keep_rows.size:
            raise ValueError(f"g has {g_rows.shape[0]} rows, the condensation kept {self.keep_rows.size}")
        c = -(g_rows.T @ self._kept)  # (n_rod, m)
        mpi = self.k_ff.getComm().tompi4py()
        if mpi.size > 1:
            c = mpi.allreduce(np.asarray(c))
        if self.basis is not None:
            c = c @ np.linalg.pinv(self.basis)
        return 0.5 * (c + c.T)

    @property
    def n_rhs(self) -> int:
        """Number of right-hand sides the condensation cost."""
        return self._kfr_local.shape[1]

    def lift(self, q) -> PETSc.Vec:
        """Matrix dofs of the static response to rod dofs (or basis coefficients) q:
        ``u_f = -K_ff^{-1} K_fr q`` (eta-independent). Returns a vector laid out like K_ff."""
        rhs = -(self._kfr_local @ np.asarray(q, dtype=float))
        u = self.k_ff.createVecRight()
        u.setArray(self.factorisation.solve_block(rhs.reshape(-1, 1))[:, 0])
        return u

    def stiffness(self, eta: float, k_rod) -> np.ndarray:
        """Condensed stiffness ``S(eta) = K_rod + eta S_1`` (dense, rod dofs or basis)."""
        k_rod = np.asarray(k_rod.todense() if sp.issparse(k_rod) else k_rod, dtype=float)
        if self.basis is not None and k_rod.shape[0] != self.S1.shape[0]:
            k_rod = self.basis.T @ k_rod @ self.basis
        return k_rod + eta * self.S1


def condensed_buckling_modes(s1, k_rod, k_g, eta: float, free_dofs, n_modes: int,
                             basis=None, inverted: bool = False) -> EigenPairs:
    r"""Lowest buckling pairs of ``(K_rod + eta S_1) q = lambda K_G q`` on the free rod dofs.

    Parameters
    ----------
    s1 : ndarray, shape (n_rod, n_rod) or (m, m) with a basis
        Condensed matrix stiffness at eta = 1 (:class:`Condensation`).
    k_rod, k_g : array_like, shape (n_rod, n_rod)
        Rod bending and geometric stiffness (:class:`~fem_rodmatrix.rod.HermiteBeam`).
    eta : float
        Dimensionless matrix stiffness (Su et al. 2014, eq 1).
    free_dofs : array_like of int
        Rod dofs not fixed by the end conditions (ignored with a basis that already satisfies them).
    basis : ndarray, shape (n_rod, m), optional
        Ritz basis (columns satisfy the rod end conditions).
    inverted : bool
        K_G only semi-definite on the free dofs (the Timoshenko rod: no K_G on the section
        rotations): solve ``K_G q = mu S q`` for the largest mu
        (:func:`~fem_rodmatrix.solve.eigen.inverted_buckling_modes`; S is SPD on the free dofs).

    Returns
    -------
    EigenPairs
        ``vectors`` of shape (n_rod, n): full rod-dof vectors (zeros on the constrained dofs).
    """
    k_rod = np.asarray(k_rod.todense() if sp.issparse(k_rod) else k_rod, dtype=float)
    k_g = np.asarray(k_g.todense() if sp.issparse(k_g) else k_g, dtype=float)
    if basis is not None:
        basis = np.asarray(basis, dtype=float)
        a = basis.T @ k_rod @ basis + eta * s1
        b = basis.T @ k_g @ basis
        pairs = (inverted_buckling_modes if inverted else dense_buckling_modes)(a, b, n_modes)
        return EigenPairs(pairs.values, basis @ pairs.vectors, pairs.residuals)
    free = np.asarray(free_dofs, dtype=int)
    a = (k_rod + eta * s1)[np.ix_(free, free)]
    b = k_g[np.ix_(free, free)]
    pairs = (inverted_buckling_modes if inverted else dense_buckling_modes)(a, b, n_modes)
    vec = np.zeros((k_rod.shape[0], pairs.vectors.shape[1]))
    vec[free] = pairs.vectors
    return EigenPairs(pairs.values, vec, pairs.residuals)


def _rod_blocks(k_rod, k_g, k_rr, eta: float, constrained: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Dense rod blocks ``K_rod + eta K_rr`` and ``K_G`` with Dirichlet rows on ``constrained``
    (1 on K's diagonal, zero row and column elsewhere and in K_G)."""
    k_rod = np.asarray(k_rod.todense() if sp.issparse(k_rod) else k_rod, dtype=float)
    k_g = np.asarray(k_g.todense() if sp.issparse(k_g) else k_g, dtype=float).copy()
    a_rr = k_rod + eta * np.asarray(k_rr, dtype=float)
    a_rr[constrained, :] = 0.0
    a_rr[:, constrained] = 0.0
    a_rr[constrained, constrained] = 1.0
    k_g[constrained, :] = 0.0
    k_g[:, constrained] = 0.0
    return a_rr, k_g


def _scaled_coupling(k_fr, k_ff: PETSc.Mat, n_rod: int, constrained: np.ndarray, eta: float) -> sp.csr_matrix:
    """This rank's rows of ``eta K_fr`` with the constrained rod columns removed (explicit zeros dropped)."""
    keep = np.ones(n_rod)
    keep[constrained] = 0.0
    kfr_local = sp.csr_matrix(_local_rows(k_fr, k_ff) @ sp.diags(keep * eta))
    kfr_local.eliminate_zeros()
    return kfr_local


def _serial_pencil(k_ff: PETSc.Mat, a_rr, k_g, kfr_local, eta: float):
    """One rank: ``[[A_rr, eta K_rf], [eta K_fr, eta K_ff]]`` and ``[[K_G, 0], [0, 0]]`` assembled in scipy
    (identity for the matrix block at eta = 0)."""
    comm = k_ff.getComm()
    kff = sp.csr_matrix(petsc_local_csr(k_ff) * eta)
    if eta == 0.0:
        kff = sp.identity(kff.shape[0], format="csr")
    big = sp.bmat([[sp.csr_matrix(a_rr), kfr_local.T], [kfr_local, kff]], format="csr")
    kgbig = sp.bmat([[sp.csr_matrix(k_g), None], [None, sp.csr_matrix(kff.shape)]], format="csr")
    return scipy_to_petsc(big, comm), scipy_to_petsc(kgbig, comm)


def _coupling_aij(kfr_local, k_ff: PETSc.Mat, rod_lay) -> PETSc.Mat:
    """Distributed AIJ of the (already scaled) coupling block, rows laid out like ``k_ff``, columns ``rod_lay``."""
    comm = k_ff.getComm()
    n_loc, n_f = k_ff.getLocalSize()[0], k_ff.getSize()[0]
    fr = PETSc.Mat().createAIJ(size=((n_loc, n_f), rod_lay), comm=comm)
    fr.setPreallocationNNZ((0, 0))
    fr.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
    r0 = k_ff.getOwnershipRange()[0]
    coo = kfr_local.tocoo()
    for i, j, v in zip(coo.row, coo.col, coo.data):
        fr.setValue(r0 + i, j, v)
    fr.assemble()
    return fr


def _parallel_pencil(k_ff: PETSc.Mat, a_rr, k_g, kfr_local, eta: float):
    """Several ranks: the same block pencil as :func:`_serial_pencil` through MatNest, converted to AIJ
    (rod block owned by rank 0)."""
    from .linalg import dense_rod_matrix

    comm = k_ff.getComm()
    lay = rod_layout(comm.tompi4py(), a_rr.shape[0])
    rr = dense_rod_matrix(a_rr, comm)
    gg = dense_rod_matrix(k_g, comm)
    fr = _coupling_aij(kfr_local, k_ff, lay)
    rf = fr.copy()
    rf = rf.transpose()
    ff = k_ff.copy()
    if eta == 0.0:
        ff.zeroEntries()
        ff.shift(1.0)
    else:
        ff.scale(eta)
    zero_ff = k_ff.duplicate()
    zero_ff.zeroEntries()
    k = PETSc.Mat().createNest([[rr, rf], [fr, ff]], comm=comm).convert("aij")
    kg = PETSc.Mat().createNest([[gg, None], [None, zero_ff]], comm=comm).convert("aij")
    return k, kg


def full_system(k_ff, k_fr, k_rr, k_rod, k_g, eta: float, rod_constrained):
    r"""Full coupled pencil (K(eta), K_G) as PETSc AIJ, dofs ordered ``[rod dofs, free matrix dofs]``.

    .. math:: K = \begin{pmatrix} K_{rod} + \eta K_{rr} & \eta K_{rf} \\ \eta K_{fr} & \eta K_{ff}
              \end{pmatrix},\qquad K_G = \begin{pmatrix} K_G^{rod} & 0 \\ 0 & 0 \end{pmatrix}.

    The rod block (rows and columns) is owned by rank 0; the matrix block keeps the layout of
    ``k_ff``. Rod end conditions are Dirichlet rows: 1 on K's diagonal, zero row/column in K_G.
    At eta = 0 (bare rod) the matrix block is replaced by the identity (decoupled dofs with
    infinite eigenvalues), since a zero-modulus matrix block would be singular.

    Returns
    -------
    (K, K_G, n_rod) : PETSc.Mat, PETSc.Mat, int
        In the global numbering rod dof i is row i and free matrix dof j is row ``n_rod + j``.
    """
    k_ff = _as_petsc(k_ff)
    constrained = np.asarray(rod_constrained, dtype=int)
    a_rr, k_g = _rod_blocks(k_rod, k_g, k_rr, eta, constrained)
    n_rod = a_rr.shape[0]
    kfr_local = _scaled_coupling(k_fr, k_ff, n_rod, constrained, eta)
    if k_ff.getComm().tompi4py().size == 1:
        k, kg = _serial_pencil(k_ff, a_rr, k_g, kfr_local, eta)
    else:
        k, kg = _parallel_pencil(k_ff, a_rr, k_g, kfr_local, eta)
    return k, kg, n_rod


def sine_foundation_k_over_eta(s1, beam, n_values) -> np.ndarray:
    r"""Effective Winkler modulus felt by ``sin(n pi x)``, per unit eta (docs/theory.md section 4).

    ``K_eff(n) = q_n^T S(eta) q_n / int w_n^2`` (condensed matrix energy of the unit sine deflection
    over its integral of sin^2), in Su et al. (2014) units ``k = K L^4 / (pi^4 E_r I_r)``:

    .. math:: k_n / \eta = q_n^T S_1 q_n / (\pi^4\, q_n^T M q_n),

    ``q_n`` the Hermite interpolant of sin(n pi x), ``M`` the beam mass matrix. With pinned rod ends
    and sliding matrix ends the sines are exact modes and ``f_n = n^2 + k_n / n^2``.
    ``s1`` is one lateral plane's block (n_rod x n_rod). Multiply by ``2 pi^4 (1 + nu)`` for K / G_m.
    """
    s1 = np.asarray(s1, dtype=float)
    m = beam.mass()
    out = []
    for n in np.atleast_1d(n_values):
        q = beam.sine_dofs(int(n))
        out.append(float(q @ s1 @ q) / (np.pi**4 * float(q @ (m @ q))))
    return np.array(out)
