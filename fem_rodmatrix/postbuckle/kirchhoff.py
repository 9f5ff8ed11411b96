r"""Discrete Kirchhoff rod with an isotropic section (a discrete elastic rod with its twist eliminated).

Nodes ``X_0 .. X_N`` (rows of an (N + 1, 3) array, axis x, units of L), edges ``e_i = X_{i+1} - X_i``
of rest length ``l_0 = 1 / N``. Energy in units of E_r I_r / L (Bergou et al., SIGGRAPH 2008; Su et
al. 2014 ref 29):

* stretching ``sum_i (EA / 2 l_0) (|e_i| - l_0)^2`` with ``EA = A L^2 / I = 4 (L / a)^2``;
* bending at each node between consecutive tangents ``t = e / |e|``, ``c = t_{i-1} . t_i``:
  ``(1 / l_b) 2 (1 - c) / (1 + c) = |kappa b|^2 / (2 l_b)``, ``|kappa b| = 2 tan(phi / 2)``, with the
  Voronoi length ``l_b = l_0``; a clamped end adds a ghost edge along x with ``l_b = l_0 / 2``;
* twist. For an isotropic, naturally straight rod the bending energy does not depend on the
  material frame and no load applies a distributed torque (the foundation acts on the centreline),
  so the twist rate is uniform and the twist angle is ``Phi = Phi_ends - T(X)``, where
  ``T = sum_i Omega(t_{i-1}, t_i)`` is the reference twist of the frames obtained by the minimal
  rotation of e_x onto each tangent, and ``Omega`` the signed solid angle of the spherical triangle
  (e_x, t_{i-1}, t_i) (Van Oosterom & Strackee 1983):
  ``Omega = 2 atan2(e_x . (t_{i-1} x t_i), 1 + e_x . t_{i-1} + e_x . t_i + t_{i-1} . t_i)``.
  ``T / 2 pi`` is Fuller's writhe relative to the straight rod (valid while no tangent points along
  -x), so Lk = Tw + Wr holds by construction. Clamped ends (frames fixed, Lk = 0): energy
  ``(GJ / 2) T^2``, ``GJ / EI = 1 / (1 + nu)``, end torque ``GJ T``. Ends free to turn about the
  axis under an applied torque M: energy ``M T`` (the end rotation eliminated). Pinned ends: no
  twist energy.

Gradients are written out; stencil Hessians come from the complex step of the gradients (exact
to round-off: Squire & Trapp 1998), the stretching Hessian in closed form.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

EX = np.array([1.0, 0.0, 0.0])
_STEP = 1e-30  # complex step: no subtractive cancellation, any tiny step is exact to round-off


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _length(e):
    return np.sqrt(_dot(e, e))  # complex-safe (no abs)


def bend_energy(e1, e2, l_b):
    """``2 (1 - c) / ((1 + c) l_b)`` per stencil (rows of e1, e2), with ``1 - c = |t1 - t2|^2 / 2``
    (no cancellation for nearly straight stencils)."""
    d = e1 / _length(e1)[:, None] - e2 / _length(e2)[:, None]
    one_minus_c = 0.5 * _dot(d, d)
    return 2.0 * one_minus_c / ((2.0 - one_minus_c) * l_b)


def bend_gradient(x, l_b):
    """d(bend energy)/d(e1, e2) for stencils ``x = [e1 | e2]`` (m, 6): ``f'(c) dc/de``,
    ``f'(c) = -4 / ((1 + c)^2 l_b)``, ``dc/de1 = (t2 - c t1) / |e1|``."""
    e1, e2 = x[:, :3], x[:, 3:]
    n1, n2 = _length(e1)[:, None], _length(e2)[:, None]
    t1, t2 = e1 / n1, e2 / n2
    c = _dot(t1, t2)[:, None]
    fp = -4.0 / ((1.0 + c) ** 2 * np.asarray(l_b).reshape(-1, 1))
    return np.hstack([fp * (t2 - c * t1) / n1, fp * (t1 - c * t2) / n2])


def solid_angle(e1, e2):
    """Signed solid angle Omega of the spherical triangle (e_x, t1, t2), per stencil."""
    t1, t2 = e1 / _length(e1)[:, None], e2 / _length(e2)[:, None]
    num = _dot(EX, np.cross(t1, t2))
    den = 1.0 + t1[:, 0] + t2[:, 0] + _dot(t1, t2)
    return 2.0 * np.arctan2(num, den)


def solid_angle_gradient(x, _unused=None):
    """dOmega/d(e1, e2): ``dOmega = 2 (D dN - N dD) / (N^2 + D^2)`` with ``N = e_x . (t1 x t2)``,
    ``D = 1 + e_x.t1 + e_x.t2 + t1.t2``, then ``d/de = (I - t t^T) d/dt / |e|``."""
    e1, e2 = x[:, :3], x[:, 3:]
    n1, n2 = _length(e1)[:, None], _length(e2)[:, None]
    t1, t2 = e1 / n1, e2 / n2
    ex = np.broadcast_to(EX, t1.shape)
    num = (t1[:, 1] * t2[:, 2] - t1[:, 2] * t2[:, 1])[:, None]
    den = (1.0 + t1[:, 0] + t2[:, 0] + _dot(t1, t2))[:, None]
    scale = 2.0 / (num ** 2 + den ** 2)
    g_t1 = scale * (den * np.cross(t2, ex) - num * (ex + t2))
    g_t2 = scale * (den * np.cross(ex, t1) - num * (ex + t1))
    g1 = (g_t1 - _dot(t1, g_t1)[:, None] * t1) / n1
    g2 = (g_t2 - _dot(t2, g_t2)[:, None] * t2) / n2
    return np.hstack([g1, g2])


def complex_step_hessian(gradient, x, *args):
    """Per-stencil Hessians (m, d, d) of ``gradient(x, *args)`` by the complex step:
    ``H[:, :, j] = Im g(x + i h e_j) / h``."""
    m, d = x.shape
    probe = np.repeat(x[None, :, :].astype(complex), d, axis=0)  # (d, m, d)
    probe[np.arange(d), :, np.arange(d)] += 1j * _STEP
    rep = [np.tile(np.asarray(a), d) if np.ndim(a) else a for a in args]
    g = gradient(probe.reshape(d * m, d), *rep).reshape(d, m, d)
    h = g.imag / _STEP  # h[j, stencil, i] = d g_i / d x_j
    return 0.5 * (h.transpose(1, 2, 0) + h.transpose(1, 0, 2))


@dataclass(frozen=True)
class RodProperties:
    """Dimensionless rod stiffnesses and ends: ``stretch`` = EA L^2 / EI, ``twist`` = GJ / EI;
    ``clamped``: end tangents held along x (ghost edges); ``end_torque`` = M L / EI: None holds the
    end frames of a clamped rod (twist energy, Lk = 0) and leaves a pinned rod's twist free, a number
    lets both ends turn about the axis under that torque (energy ``M T``)."""

    n_elements: int
    stretch: float
    twist: float = 0.0
    clamped: bool = False
    end_torque: float | None = None
    matrix_twist: float = 0.0

    def __post_init__(self):
        if self.matrix_twist and self.end_torque is not None:
            raise ValueError("an applied end torque (ends free to turn) and the matrix's torsional resistance "
                             "are not combined")

    @property
    def rest_length(self) -> float:
        return 1.0 / self.n_elements

    @property
    def frames_held(self) -> bool:
        """Both end frames fixed (clamped, no applied torque): the twist energy ``GJ T^2 / 2``."""
        return self.clamped and self.end_torque is None

    @property
    def twist_resisted(self) -> bool:
        """The matrix resists the material frame's rotation (``matrix_twist`` = k_t L^2 / EI > 0): the
        twist is no longer uniform and its energy a quadratic form in the solid angles (:func:`twist_form`)."""
        return self.matrix_twist > 0.0 and self.end_torque is None


def twist_form(pairs: np.ndarray, l_b: np.ndarray, n_edges: int, gj: float, k_t: float, l_0: float) -> np.ndarray:
    r"""The twist energy ``m^T Q m / 2`` of the solid angles m (one per bending stencil), the material
    angles theta_e of the edges eliminated: with the twist of stencil j ``tau_j = theta_right - theta_left
    + m_j`` (a ghost edge's angle held at 0) and the matrix resisting each edge's rotation,

    .. math:: E = \sum_j rac{GJ}{2 l_{b,j}} 	au_j^2 + \sum_e rac{k_t l_0}{2} 	heta_e^2,
       \qquad Q = W - W D (D^T W D + K)^{-1} D^T W,

    ``W = diag(GJ / l_b)``, ``K = k_t l_0 I``, D the stencil-edge difference matrix. ``k_t = 0`` with
    held end frames gives ``Q = GJ 1 1^T`` (uniform twist, the energy ``GJ T^2 / 2``); ``k_t -> inf``
    gives W (no edge turns). ``W tau = Q m``: the torque in each stencil."""
    d = np.zeros((pairs.shape[0], n_edges))
    rows = np.arange(pairs.shape[0])
    for side, sign in ((1, 1.0), (0, -1.0)):
        real = pairs[:, side] >= 0
        d[rows[real], pairs[real, side]] += sign
    w = gj / l_b
    wd = w[:, None] * d
    s = d.T @ wd + k_t * l_0 * np.eye(n_edges)
    q = np.diag(w) - wd @ np.linalg.solve(s, wd.T)
    return 0.5 * (q + q.T)


class RodEnergy:
    """Energy, gradient and dense Hessian of the discrete rod in the node coordinates
    ``X.ravel()`` (node-major: x0, y0, z0, x1, ...)."""

    def __init__(self, props: RodProperties):
        self.props = props
        n = props.n_elements
        l0 = props.rest_length
        # bending stencils: pairs of edge indices; -1 is a ghost edge l_0 e_x (clamped ends)
        first, second = list(range(0, n - 1)), list(range(1, n))
        l_b = [l0] * (n - 1)
        if props.clamped:
            first, second, l_b = [-1] + first + [n - 1], [0] + second + [-1], [l0 / 2] + l_b + [l0 / 2]
        self.pairs = np.array([first, second]).T
        self.l_b = np.array(l_b)
        self.ndof = 3 * (n + 1)
        self.q_twist = twist_form(self.pairs, self.l_b, n, props.twist, props.matrix_twist, l0) \
            if props.twist_resisted else None

    # -- edges ---------------------------------------------------------------------------------
    def _stencils(self, X):
        edges = np.diff(X, axis=0)
        ghost = self.props.rest_length * EX
        ext = np.vstack([edges, ghost])  # index -1 -> ghost
        return edges, np.hstack([ext[self.pairs[:, 0]], ext[self.pairs[:, 1]]])

    def reference_twist(self, X) -> float:
        """T(X) = sum of the solid angles (2 pi times Fuller's writhe relative to the straight rod)."""
        _, s = self._stencils(X)
        return float(np.sum(solid_angle(s[:, :3], s[:, 3:])))

    def energy(self, X) -> float:
        p = self.props
        edges, s = self._stencils(X)
        lengths = np.linalg.norm(edges, axis=1)
        e = 0.5 * p.stretch / p.rest_length * np.sum((lengths - p.rest_length) ** 2)
        e += float(np.sum(bend_energy(s[:, :3], s[:, 3:], self.l_b)))
        if self.q_twist is not None:
            m = solid_angle(s[:, :3], s[:, 3:])
            return e + 0.5 * float(m @ self.q_twist @ m)
        return e + self._twist_energy(self.reference_twist(X))

    def twist_state(self, X) -> tuple[float, float]:
        """(twist angle ``-sum_j tau_j``, end torque at the far end ``-(W tau)_last``), dimensionless
        (torque in EI / L): the sign of Tw = -Wr for held frames; both 0 where the twist is free."""
        if self.q_twist is not None:
            _, s = self._stencils(X)
            torque = self.q_twist @ solid_angle(s[:, :3], s[:, 3:])
            return -float(np.sum(self.l_b * torque) / self.props.twist), -float(torque[-1])
        if self.props.frames_held:
            t = self.reference_twist(X)
            return -t, -self.props.twist * t
        return 0.0, 0.0

    def _twist_energy(self, t: float) -> float:
        if self.props.frames_held:
            return 0.5 * self.props.twist * t * t
        return (self.props.end_torque or 0.0) * t

    def twist_factors(self, t: float) -> tuple[float, float]:
        """(dE/dT, d2E/dT2) of the twist energy."""
        if self.props.frames_held:
            return self.props.twist * t, self.props.twist
        return self.props.end_torque or 0.0, 0.0

    # -- derivatives ---------------------------------------------------------------------------
    def gradient_hessian(self, X) -> tuple[np.ndarray, "Hessian"]:
        """(g, H) in the node coordinates: stretching + bending + twist; H is a banded part (node
        stencils) plus, with twist energy, the rank-one term ``E''(T) grad T grad T^T``."""
        edges, s = self._stencils(X)
        hess = Hessian(self.ndof)
        g = self._stretch(edges, hess)
        g_b = bend_gradient(s, self.l_b)
        g += self._stencil_to_nodes(g_b)
        hess.add_stencils(self.centres, self._stencil_hessian_to_nodes(complex_step_hessian(bend_gradient, s, self.l_b)))
        if self.q_twist is not None:
            g += self._resisted_twist(s, hess)
            return g, hess
        d1, d2 = self.twist_factors(self.reference_twist(X))
        if d1 != 0.0 or d2 != 0.0:
            g_twist = self._stencil_to_nodes(solid_angle_gradient(s, None))
            g += d1 * g_twist
            if d1 != 0.0:
                h_t = complex_step_hessian(solid_angle_gradient, s, None)
                hess.add_stencils(self.centres, d1 * self._stencil_hessian_to_nodes(h_t))
            if d2 != 0.0:
                hess.rank_one.append((d2, g_twist))
        return g, hess

    def _resisted_twist(self, s, hess: "Hessian") -> np.ndarray:
        """Gradient ``J^T Q m`` of ``m^T Q m / 2`` (J: the solid angles' node gradients, one sparse row
        per stencil); Hessian ``sum_j (Q m)_j grad^2 m_j`` (stencils) plus the dense ``J^T Q J``."""
        m = solid_angle(s[:, :3], s[:, 3:])
        torque = self.q_twist @ m
        rows = self._stencil_rows(solid_angle_gradient(s, None))
        h_t = complex_step_hessian(solid_angle_gradient, s, None)
        hess.add_stencils(self.centres, self._stencil_hessian_to_nodes(torque[:, None, None] * h_t))
        hess.dense_parts.append((np.arange(self.ndof), rows.T @ (rows.T @ self.q_twist).T))
        return rows.T @ torque

    def _stencil_rows(self, g) -> sp.csr_matrix:
        """Stencil gradients (m, 6) in (e1, e2) to one sparse node-coordinate row per stencil, (m, ndof):
        ``e1 = X_j - X_{j-1}``, ``e2 = X_{j+1} - X_j`` about the centre node j (nodes j-1, j, j+1);
        ghost edges carry no node."""
        g = self._drop_ghosts(g)
        values = np.concatenate([-g[:, :3], g[:, :3] - g[:, 3:], g[:, 3:]], axis=1)
        cols = 3 * (self.centres[:, None] - 1) + np.arange(9)[None, :]
        rows = np.broadcast_to(np.arange(g.shape[0])[:, None], cols.shape)
        keep = (cols >= 0) & (cols < self.ndof)
        return sp.csr_matrix((values[keep], (rows[keep], cols[keep])), shape=(g.shape[0], self.ndof))

    def _stretch(self, edges, hess: "Hessian") -> np.ndarray:
        """Stretching gradient; its edge Hessians ``k (t t^T + (1 - l_0 / l)(I - t t^T))`` into ``hess``."""
        p = self.props
        lengths = np.linalg.norm(edges, axis=1)
        t = edges / lengths[:, None]
        k = p.stretch / p.rest_length
        g_e = (k * (lengths - p.rest_length))[:, None] * t
        tt = t[:, :, None] * t[:, None, :]
        ratio = ((lengths - p.rest_length) / lengths)[:, None, None]
        block = k * (tt + ratio * (np.eye(3) - tt))
        hess.add_edges(block)
        g = np.zeros((edges.shape[0] + 1, 3))
        g[1:] += g_e
        g[:-1] -= g_e
        return g.ravel()

    @property
    def centres(self) -> np.ndarray:
        """Shared node of each bending stencil (its edges join there)."""
        a = self.pairs[:, 0]
        return np.where(a >= 0, a + 1, 0)

    def _drop_ghosts(self, values: np.ndarray, hessian: bool = False) -> np.ndarray:
        """Zero the parts of stencil gradients (m, 6) or Hessians (m, 6, 6) that belong to a ghost edge."""
        values = values.copy()
        for side in (0, 1):
            ghost = self.pairs[:, side] < 0
            cut = slice(3 * side, 3 * side + 3)
            values[ghost, cut] = 0.0
            if hessian:
                values[ghost, :, cut] = 0.0
        return values

    def _stencil_to_nodes(self, g) -> np.ndarray:
        """Stencil gradients (m, 6) in (e1, e2) to the node coordinates: ``e1 = X_j - X_{j-1}``,
        ``e2 = X_{j+1} - X_j`` about the centre node j; ghost edges carry no node."""
        return np.asarray(self._stencil_rows(g).sum(axis=0)).ravel()

    def _stencil_hessian_to_nodes(self, h) -> np.ndarray:
        """(m, 6, 6) edge-pair Hessians to (m, 9, 9) on the nodes (j-1, j, j+1): ``B^T H B``."""
        b = np.zeros((6, 9))
        b[0:3, 0:3], b[0:3, 3:6] = -np.eye(3), np.eye(3)
        b[3:6, 3:6], b[3:6, 6:9] = -np.eye(3), np.eye(3)
        return np.einsum("ai,mab,bj->mij", b, self._drop_ghosts(h, hessian=True), b, optimize=True)


#: half bandwidth of the node-stencil Hessian in node-major coordinates (nodes j-1..j+1)
BANDWIDTH = 8


@functools.lru_cache(maxsize=64)
def _band_positions(ndof: int, d: int, first_dof: tuple) -> tuple[np.ndarray, np.ndarray]:
    """Flat positions in the lower band storage of the lower-triangle entries of (m, d, d) blocks,
    and which block entries they are (the structure is fixed for a rod, so this is cached)."""
    first = np.asarray(first_dof)
    rows = np.broadcast_to(first[:, None, None] + np.arange(d)[None, :, None], (first.size, d, d)).ravel()
    cols = np.broadcast_to(first[:, None, None] + np.arange(d)[None, None, :], (first.size, d, d)).ravel()
    keep = np.flatnonzero((rows >= cols) & (cols >= 0) & (rows < ndof))
    return (rows[keep] - cols[keep]) * ndof + cols[keep], keep


class Hessian:
    """Sum of a banded symmetric part (lower band storage ``band[i - j, j] = H[i, j]``), dense
    additions and rank-one terms ``c u u^T``, in the node coordinates."""

    def __init__(self, ndof: int):
        self.ndof = ndof
        self.band = np.zeros((BANDWIDTH + 1, ndof))
        self.dense_parts: list[tuple[np.ndarray, np.ndarray]] = []  # (dof indices, matrix)
        self.rank_one: list[tuple[float, np.ndarray]] = []

    def add_block(self, first_dof: np.ndarray, blocks: np.ndarray) -> None:
        """Add (m, d, d) blocks on the contiguous dofs ``first_dof[i] .. first_dof[i] + d - 1``
        (rows and columns outside 0..ndof-1 are dropped)."""
        flat, keep = _band_positions(self.ndof, blocks.shape[1], tuple(int(f) for f in first_dof))
        self.band.ravel()[:] += np.bincount(flat, blocks.reshape(-1)[keep], minlength=self.band.size)

    def add_edges(self, blocks: np.ndarray) -> None:
        """Edge Hessians (n, 3, 3) of ``e_i = X_{i+1} - X_i``: ``[[K, -K], [-K, K]]`` on nodes i, i+1."""
        full = np.concatenate([np.concatenate([blocks, -blocks], axis=2),
                               np.concatenate([-blocks, blocks], axis=2)], axis=1)
        self.add_block(3 * np.arange(blocks.shape[0]), full)

    def add_stencils(self, centres: np.ndarray, blocks: np.ndarray) -> None:
        self.add_block(3 * (centres - 1), blocks)

    def add_diagonal(self, dofs: np.ndarray, values: np.ndarray) -> None:
        self.band[0, dofs] += values

    def dense(self) -> np.ndarray:
        """The whole matrix, dense."""
        n = self.ndof
        h = np.zeros((n, n))
        for k in range(BANDWIDTH + 1):
            idx = np.arange(n - k)
            h[idx + k, idx] += self.band[k, : n - k]
            if k:
                h[idx, idx + k] += self.band[k, : n - k]
        for dofs, m in self.dense_parts:
            h[np.ix_(dofs, dofs)] += m
        for c, u in self.rank_one:
            h += c * np.outer(u, u)
        return h
