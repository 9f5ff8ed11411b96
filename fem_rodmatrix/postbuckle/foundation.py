r"""Foundations of the post-buckling rod. Lateral: a symmetric matrix K on the nodal lateral
positions of one plane, the same in y and in z, energy ``(y^T K y + z^T K z) / 2`` (units
E_r I_r / L^3 per L^2). Axial (optional): a symmetric matrix K_a on the nodal axial slips
``d_i = x_i - (1 - Delta) s_i``, energy ``d^T K_a d / 2``. Both act on the displacement of the rod's
material point (node i sits at arc length s_i = i / N) relative to the matrix, which is compressed
uniformly along the axis (so its point s is at x = (1 - Delta) s and does not move laterally); the
matrix stays linear (small matrix strains) and resists no twist of the rod here
(docs/postbuckling.md).

Lateral:

* ``radial-springs``: ``pi^4 k`` per unit length (Su et al. 2014 eq S6), lumped on the nodes with
  trapezoid weights — the paper's rod simulations;
* ``eq7`` / ``exact-finite``: the matrix response diagonal in ``sin(n pi s)`` with one k_n per
  half-wave count (:func:`fem_rodmatrix.analytic.foundation.k_from_eta`), on the nodal values by the
  discrete sine transform (:func:`sine_diagonal`);
* ``axisym``: the condensed matrix stiffness ``eta S_1`` of the harmonic FE model on its Hermite
  rod dofs (:attr:`~fem_rodmatrix.core.prepared.PreparedModel.foundation_s1`), mapped to the nodes
  by ``w_i = y_i`` and second-order finite-difference slopes ``w'_i``;
* ``3d``: the same of the 3D model meshed with this rod's nodes (two planes, averaged:
  :func:`from_two_plane_hermite`).

Axial: lumped springs ``pi^4 k_a`` (:func:`axial_springs`), the exact axisymmetric response per
half-wave count (:func:`sine_diagonal` of :func:`fem_rodmatrix.analytic.foundation_axial.axial_k_per_eta`)
or the n = 0 harmonic FE condensation (:mod:`fem_rodmatrix.fem.axisym_axial`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class Foundation:
    """``matrix``: (N + 1)^2, one lateral plane; ``axial``: (N + 1)^2 on the axial slips, or None
    (axially free, the paper's springs); ``axisymmetric``: the energy is invariant under rotations
    about the axis (every foundation here); ``label``: what it is, for reports."""

    matrix: np.ndarray
    label: str
    axisymmetric: bool = True
    axial: np.ndarray | None = None

    def with_axial(self, axial: np.ndarray, label: str) -> "Foundation":
        """This lateral foundation with the axial one ``axial`` (its label appended)."""
        return replace(self, axial=0.5 * (axial + axial.T), label=f"{self.label}; axial: {label}")

    def axial_energy(self, slips: np.ndarray) -> float:
        """``d^T K_a d / 2`` (0 without an axial foundation)."""
        return 0.0 if self.axial is None else 0.5 * float(slips @ (self.axial @ slips))

    @cached_property
    def diagonal(self) -> np.ndarray | None:
        """The lateral matrix's diagonal if it is diagonal (lumped springs), else None (once)."""
        return _diagonal_or_none(self.matrix)

    @cached_property
    def axial_diagonal(self) -> np.ndarray | None:
        """The same for the axial matrix (None also without one)."""
        return None if self.axial is None else _diagonal_or_none(self.axial)

    def energy(self, lateral: np.ndarray) -> float:
        """``sum over planes q^T K q / 2`` for ``lateral`` of shape (N + 1, 2)."""
        return 0.5 * float(np.sum(lateral * (self.matrix @ lateral)))


def _diagonal_or_none(k: np.ndarray) -> np.ndarray | None:
    d = np.diag(k)
    return d if np.array_equal(np.diag(d), k) else None


def trapezoid_weights(n_elements: int) -> np.ndarray:
    """Nodal weights of the trapezoid rule on N equal elements of [0, 1]."""
    w = np.full(n_elements + 1, 1.0 / n_elements)
    w[[0, -1]] *= 0.5
    return w


def radial_springs(n_elements: int, k: float) -> Foundation:
    """Lumped springs ``pi^4 k`` per unit length (k in Su et al. 2014 units)."""
    return Foundation(np.diag(np.pi ** 4 * k * trapezoid_weights(n_elements)), f"radial springs, k = {k:g}")


def axial_springs(n_elements: int, k_axial: float) -> np.ndarray:
    """Lumped axial springs ``pi^4 k_a`` per unit length (k_a in the units of Su et al.'s k)."""
    return np.diag(np.pi ** 4 * k_axial * trapezoid_weights(n_elements))


def bare(n_elements: int) -> Foundation:
    """No foundation (the bare rod)."""
    return Foundation(np.zeros((n_elements + 1, n_elements + 1)), "bare rod")


def sine_diagonal(n_elements: int, k_n: np.ndarray, label: str) -> Foundation:
    r"""The foundation energy ``(pi^4 / 4) sum_n k_n c_n^2`` (= ``int pi^4 k w^2 ds / 2`` for a constant k) with ``w(s_i) = sum_{n=1}^{N-1} c_n sin(n pi s_i)``
    on the interior nodes (the discrete sine transform: ``c = (2 / N) Phi w``, Phi symmetric)."""
    n = n_elements
    idx = np.arange(1, n)
    phi = np.sin(np.pi * np.outer(idx, idx) / n)
    kn = np.asarray(k_n, dtype=float)[: n - 1]
    to_c = (2.0 / n) * phi
    k = np.zeros((n + 1, n + 1))
    k[1:-1, 1:-1] = to_c.T @ ((0.5 * np.pi ** 4 * kn)[:, None] * to_c)
    return Foundation(k, label)


def slope_matrix(n_elements: int) -> np.ndarray:
    """Second-order finite-difference slopes ``w'_i`` from nodal values (one-sided at the ends)."""
    n, h = n_elements, 1.0 / n_elements
    d = np.zeros((n + 1, n + 1))
    for i in range(1, n):
        d[i, i - 1], d[i, i + 1] = -0.5 / h, 0.5 / h
    d[0, :3] = np.array([-3.0, 4.0, -1.0]) / (2 * h)
    d[n, -3:] = np.array([1.0, -4.0, 3.0]) / (2 * h)
    return d


def from_two_plane_hermite(s_matrix: np.ndarray, n_elements: int, label: str) -> tuple[Foundation, float]:
    """The 3D model's foundation ``[y-plane | z-plane]`` on the Hermite dofs of this rod's nodes
    (:func:`from_hermite` per plane), the two planes and their coupling averaged into one isotropic K
    (the scene is axisymmetric up to the mesh). Returns it and the relative size of what the average
    drops (``|K_yy - K_zz| + 2 |K_yz|`` over ``|K|``, Frobenius)."""
    m2 = 2 * (n_elements + 1)
    if s_matrix.shape != (2 * m2, 2 * m2):
        raise ValueError(f"foundation has {s_matrix.shape[0]} dofs, expected {2 * m2} (two planes)")
    t = hermite_map(n_elements)
    k_yy = t.T @ s_matrix[:m2, :m2] @ t
    k_zz = t.T @ s_matrix[m2:, m2:] @ t
    k_yz = t.T @ s_matrix[:m2, m2:] @ t
    k = 0.25 * (k_yy + k_yy.T + k_zz + k_zz.T)
    dropped = (np.linalg.norm(k_yy - k_zz) + 2 * np.linalg.norm(k_yz)) / np.linalg.norm(k)
    return Foundation(k, label), float(dropped)


def hermite_map(n_elements: int) -> np.ndarray:
    """(2 (N + 1), N + 1): Hermite dofs ``[w_i, w'_i]`` from nodal values (finite-difference slopes)."""
    n = n_elements + 1
    t = np.zeros((2 * n, n))
    t[0::2] = np.eye(n)
    t[1::2] = slope_matrix(n_elements)
    return t


def from_hermite(s_matrix: np.ndarray, n_elements: int, label: str) -> Foundation:
    """``T^T S T`` for a one-plane Hermite foundation S on ``[w_0, w_0', w_1, ...]`` of the same N + 1
    equally spaced nodes, ``T`` = values and finite-difference slopes."""
    n = n_elements + 1
    if s_matrix.shape != (2 * n, 2 * n):
        raise ValueError(f"foundation has {s_matrix.shape[0]} Hermite dofs, expected {2 * n} (one plane)")
    t = hermite_map(n_elements)
    k = t.T @ s_matrix @ t
    return Foundation(0.5 * (k + k.T), label)
