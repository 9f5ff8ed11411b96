r"""Hermite-cubic Euler--Bernoulli beam in dimensionless units (one lateral direction).

Units (docs/theory.md section 4): the coordinate is ``x = X / L`` in [0, 1], the deflection is
``w = W / L`` and the bending stiffness is 1 (stiffness in units of ``E_r I_r / L^3``). The buckling
problem of a rod under a compressive force F, on its own or coupled to a foundation ``F_found``, is

.. math:: (K_{rod} + F_{found})\,\phi = \lambda\, K_G\, \phi, \qquad \lambda = \pi^2 f,

with ``K_rod = int w''^2``, ``K_G = int w'^2`` (geometric stiffness of a unit compressive force)
and ``f = F L^2 / (pi^2 E_r I_r)`` (Su et al. 2014, eqs 2-3 and S6). A Winkler foundation of
dimensionless modulus ``k = K L^4 / (pi^4 E_r I_r)`` contributes ``pi^4 k int w^2``, so that a pinned
rod has ``f_n = n^2 + k / n^2`` exactly in the continuum (Su et al. 2014, eq 4 / S11).

Degrees of freedom: two per node, ordered ``[w_0, w'_0, w_1, w'_1, ...]`` (``w'`` = dw/dx in
dimensionless units), so node ``i`` owns dofs ``2 i`` and ``2 i + 1``. The 3D model uses two copies,
one per lateral direction: :func:`two_planes` builds the block-diagonal matrices, dofs ordered
``[y-plane dofs, z-plane dofs]``.

Everything here is numpy/scipy only (no dolfinx, no PETSc), so it tests in milliseconds.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..config import ROD_ENDS
from ..errors import ParameterError, require_choice, require_integer_at_least

#: Dofs per node (deflection, slope).
DOFS_PER_NODE = 2

# 4-point Gauss-Legendre on [0, 1]: exact for polynomials of degree 7 (cubic x cubic = 6).
_GAUSS_POINTS, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(4)
_GAUSS_POINTS = 0.5 * (_GAUSS_POINTS + 1.0)
_GAUSS_WEIGHTS = 0.5 * _GAUSS_WEIGHTS


def hermite_basis(xi, h, derivative: int = 0) -> np.ndarray:
    """Hermite cubic shape functions on an element of length ``h``, local coordinate ``xi`` in [0, 1].

    Returns an array of shape ``(len(xi), 4)``: the functions (or their ``derivative``-th x
    derivative, 0 to 3) for the element dofs ``[w_left, w'_left, w_right, w'_right]``.
    """
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    one = np.ones_like(xi)
    if derivative == 0:
        n = [1 - 3 * xi**2 + 2 * xi**3, h * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
             h * (-(xi**2) + xi**3)]
    elif derivative == 1:
        n = [(-6 * xi + 6 * xi**2) / h, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / h,
             -2 * xi + 3 * xi**2]
    elif derivative == 2:
        n = [(-6 + 12 * xi) / h**2, (-4 + 6 * xi) / h, (6 - 12 * xi) / h**2, (-2 + 6 * xi) / h]
    elif derivative == 3:
        n = [12 * one / h**3, 6 * one / h**2, -12 * one / h**3, 6 * one / h**2]
    else:
        raise ParameterError("derivative", derivative, "0, 1, 2 or 3")
    return np.stack(n, axis=-1)


class HermiteBeam:
    r"""Euler--Bernoulli beam on the nodes ``0 = x_0 < x_1 < ... < x_N = 1`` (dimensionless).

    Parameters
    ----------
    nodes : array_like, shape (N + 1,)
        Strictly increasing node coordinates from 0 to 1 (x / L). The 3D model passes the axis
        nodes of its mesh; :meth:`uniform` builds equal elements.

    Notes
    -----
    All matrices are scipy CSR of shape ``(ndofs, ndofs)``, ``ndofs = 2 (N + 1)``, and exact for
    the Hermite cubic space (4-point Gauss per element):

    * :meth:`stiffness` ``int w'' v''`` (bending stiffness 1),
    * :meth:`geometric_stiffness` ``int w' v'`` (unit compressive force),
    * :meth:`foundation` ``pi^4 k int w v`` (Winkler, modulus k in Su et al. (2014) units),
    * :meth:`point_springs` ``sum_i c_i w(x_i) v(x_i)`` (discrete springs).
    """

    #: K_G positive definite on the free dofs (the Timoshenko rod's is singular on its rotations)
    kg_singular = False

    def __init__(self, nodes):
        x = np.asarray(nodes, dtype=float).ravel()
        if x.size < 2 or not np.all(np.isfinite(x)):
            raise ParameterError("rod nodes", nodes, "at least 2 finite coordinates")
        if not np.all(np.diff(x) > 0):
            raise ParameterError("rod nodes", "not increasing", "strictly increasing coordinates")
        if abs(x[0]) > 1e-12 or abs(x[-1] - 1.0) > 1e-12:
            raise ParameterError("rod nodes", (x[0], x[-1]), "first node 0 and last node 1 (x / L)")
        x[0], x[-1] = 0.0, 1.0
        self.nodes = x
        self.nodes.setflags(write=False)

    @classmethod
    def uniform(cls, n_elements: int) -> "HermiteBeam":
        """Beam of ``n_elements`` equal elements on [0, 1]."""
        n = require_integer_at_least("rod elements", n_elements, 1)
        return cls(np.linspace(0.0, 1.0, n + 1))

    # -- sizes -------------------------------------------------------------------------------
    @property
    def n_elements(self) -> int:
        return self.nodes.size - 1

    @property
    def ndofs(self) -> int:
        """Number of dofs of one lateral direction, ``2 (N + 1)``."""
        return DOFS_PER_NODE * self.nodes.size

    def element_dofs(self, e: int) -> np.ndarray:
        return np.arange(2 * e, 2 * e + 4)

    # -- assembly ----------------------------------------------------------------------------
    def _assemble(self, derivative: int, coefficient=None) -> sp.csr_matrix:
        rows, cols, vals = [], [], []
        for e in range(self.n_elements):
            x0, x1 = self.nodes[e], self.nodes[e + 1]
            h = x1 - x0
            n = hermite_basis(_GAUSS_POINTS, h, derivative)  # (4 points, 4 functions)
            wq = _GAUSS_WEIGHTS * h
            if coefficient is not None:
                wq = wq * np.broadcast_to(coefficient(x0 + h * _GAUSS_POINTS), wq.shape)
            ke = n.T @ (wq[:, None] * n)
            d = self.element_dofs(e)
            rows.append(np.repeat(d, 4))
            cols.append(np.tile(d, 4))
            vals.append(ke.ravel())
        m = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(self.ndofs, self.ndofs))
        return m.tocsr()

    def cached(self, key, build):
        """Memoised ``build()`` under ``key``: derived operators of this beam are built once (the
        nodes are read-only, so they never go stale); a sweep re-uses them at every eta."""
        cache = self.__dict__.setdefault("_cache", {})
        if key not in cache:
            cache[key] = build()
        return cache[key]

    def stiffness(self) -> sp.csr_matrix:
        """Bending stiffness ``K_rod[i, j] = int N_i'' N_j'' dx`` (E_r I_r = 1, L = 1)."""
        return self.cached("K_rod", lambda: self._assemble(2)).copy()

    def geometric_stiffness(self) -> sp.csr_matrix:
        """Geometric stiffness of a unit compressive force, ``K_G[i, j] = int N_i' N_j' dx``."""
        return self.cached("K_G", lambda: self._assemble(1)).copy()

    def mass(self) -> sp.csr_matrix:
        """``M[i, j] = int N_i N_j dx`` (consistent foundation matrix of unit modulus)."""
        return self.cached("M", lambda: self._assemble(0)).copy()

    def foundation(self, k) -> sp.csr_matrix:
        r"""Winkler foundation ``pi^4 k int w v`` (Su et al. 2014, eq S6: ``y'''' + pi^2 f y'' + pi^4 k y = 0``).

        ``k`` is a number or a callable ``k(x)`` (x / L); with a constant k and pinned ends the
        continuum answer is ``f_n = n^2 + k / n^2``.
        """
        if callable(k):
            return np.pi**4 * self._assemble(0, k)
        return np.pi**4 * float(k) * self.mass()

    def point_springs(self, positions, stiffnesses) -> sp.csr_matrix:
        r"""Discrete lateral springs: ``sum_i c_i w(x_i) v(x_i)``.

        ``positions`` (x / L) and ``stiffnesses`` ``c_i`` (units ``E_r I_r / L^3``) are arrays of
        equal length. Springs at the 4 Gauss points of every element with weights ``pi^4 k w_q h``
        reproduce :meth:`foundation` exactly (:meth:`gauss_spring_layout`).
        """
        x = np.atleast_1d(np.asarray(positions, dtype=float))
        c = np.broadcast_to(np.asarray(stiffnesses, dtype=float), x.shape)
        p = self.interpolation_matrix(x, 0)
        return (p.T @ sp.diags(c) @ p).tocsr()

    def gauss_spring_layout(self, k: float) -> tuple[np.ndarray, np.ndarray]:
        """Positions and stiffnesses of discrete springs that integrate ``pi^4 k int w v`` exactly."""
        h = np.diff(self.nodes)
        pos = (self.nodes[:-1, None] + h[:, None] * _GAUSS_POINTS[None, :]).ravel()
        c = (np.pi**4 * k * h[:, None] * _GAUSS_WEIGHTS[None, :]).ravel()
        return pos, c

    # -- boundary conditions -----------------------------------------------------------------
    def constrained_dofs(self, ends: str) -> np.ndarray:
        """Dofs fixed to zero by the rod end condition (docs/theory.md section 1).

        ``pinned`` ("free to rotate"): ``w(0) = w(1) = 0`` (``w'' = 0`` is natural).
        ``clamped`` ("fixed"): ``w = w' = 0`` at both ends.
        """
        require_choice("ends", ends, ROD_ENDS)
        last = self.nodes.size - 1
        if ends == "pinned":
            return np.array([0, 2 * last])
        return np.array([0, 1, 2 * last, 2 * last + 1])

    def free_dofs(self, ends: str) -> np.ndarray:
        """Complement of :meth:`constrained_dofs`, sorted."""
        return np.setdiff1d(np.arange(self.ndofs), self.constrained_dofs(ends))

    # -- evaluation --------------------------------------------------------------------------
    def locate(self, x) -> tuple[np.ndarray, np.ndarray]:
        """Element index and local coordinate xi in [0, 1] of each point x (x / L, in [0, 1])."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if np.any(x < -1e-12) or np.any(x > 1 + 1e-12):
            raise ParameterError("x", (float(x.min()), float(x.max())), "points in [0, 1] (x / L)")
        e = np.clip(np.searchsorted(self.nodes, x, side="right") - 1, 0, self.n_elements - 1)
        h = self.nodes[e + 1] - self.nodes[e]
        xi = np.clip((x - self.nodes[e]) / h, 0.0, 1.0)
        return e, xi

    def interpolation_matrix(self, x, derivative: int = 0) -> sp.csr_matrix:
        """Sparse ``P`` of shape ``(len(x), ndofs)`` with ``(P q)_i = w^(derivative)(x_i)``.

        This is the prolongation used to tie matrix dofs to the rod: e.g. the axisymmetric model
        sets ``V = w``, ``W = -w`` and ``U = -a w'`` at the boundary dofs on r = a.
        """
        return self.basis_matrix(x, lambda xi, h: hermite_basis(xi, h, derivative))

    def basis_matrix(self, x, basis) -> sp.csr_matrix:
        """Sparse ``(len(x), ndofs)`` matrix of an element basis at the points ``x``: ``basis(xi, h)``
        gives the 4 values on the element's dofs ``(2e, 2e+1, 2e+2, 2e+3)`` at local coordinates
        ``xi`` of elements of length ``h`` (shared by this beam and the Timoshenko rod)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        e, xi = self.locate(x)
        h = self.nodes[e + 1] - self.nodes[e]
        vals = np.empty((x.size, 4))
        for d in np.unique(h):  # vectorise by element length (few distinct values)
            sel = h == d
            vals[sel] = basis(xi[sel], d)
        cols = 2 * e[:, None] + np.arange(4)[None, :]
        rows = np.repeat(np.arange(x.size), 4)
        return sp.csr_matrix((vals.ravel(), (rows, cols.ravel())), shape=(x.size, self.ndofs))

    def section_rotation_matrix(self, x, derivative: int = 0) -> sp.csr_matrix:
        """Rows of the section rotation at ``x``: for this rod the slope ``w'`` (sections stay normal
        to the axis); the Timoshenko rod overrides it with its own rotation ``psi``."""
        return self.interpolation_matrix(x, 1 + derivative)

    def evaluate(self, q, x, derivative: int = 0) -> np.ndarray:
        """``w^(derivative)(x)`` for dof vector(s) ``q`` of shape ``(ndofs,)`` or ``(ndofs, m)``."""
        return self.interpolation_matrix(x, derivative) @ np.asarray(q)

    def interpolate(self, w, dw) -> np.ndarray:
        """Hermite interpolant dofs of a function: ``w``, ``dw`` callables of x (x / L)."""
        q = np.empty(self.ndofs)
        q[0::2] = w(self.nodes)
        q[1::2] = dw(self.nodes)
        return q

    def sine_dofs(self, n: int) -> np.ndarray:
        """Hermite interpolant of ``sin(n pi x)`` (unit amplitude): the pinned mode of n half-waves."""
        n = require_integer_at_least("n", n, 1)
        return self.interpolate(lambda x: np.sin(n * np.pi * x),
                                lambda x: n * np.pi * np.cos(n * np.pi * x))

    def quadrature(self, points_per_element: int = 8) -> tuple[np.ndarray, np.ndarray]:
        """Gauss points and weights on the rod mesh (for projections and norms)."""
        g, wg = np.polynomial.legendre.leggauss(points_per_element)
        g, wg = 0.5 * (g + 1.0), 0.5 * wg
        h = np.diff(self.nodes)
        x = (self.nodes[:-1, None] + h[:, None] * g[None, :]).ravel()
        w = (h[:, None] * wg[None, :]).ravel()
        return x, w


def two_planes(a) -> sp.csr_matrix:
    """Block-diagonal ``diag(A, A)``: the same beam operator in the y and z lateral planes.

    Dof ordering of the result: ``[y-plane dofs (w_y, w_y'), z-plane dofs (w_z, w_z')]``.
    """
    return sp.block_diag([a, a], format="csr")


def two_plane_dofs(dofs, ndofs_per_plane: int) -> np.ndarray:
    """Indices of ``dofs`` (of one plane) in both planes of a :func:`two_planes` system."""
    dofs = np.asarray(dofs, dtype=int)
    return np.concatenate([dofs, dofs + ndofs_per_plane])
