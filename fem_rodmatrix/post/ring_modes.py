r"""Degenerate pairs of a ring of rods: the modes its rotation symmetry C_N makes equal (docs/scenes.md).

N >= 3 rods equally spaced on a circle about the axis of the cylinder, meshed by turns
(:func:`fem_rodmatrix.mesh.spec.ring_order`): the turn T by 2 pi / N maps the discrete problem onto
itself, so every eigenspace is T-invariant. T's real irreducible representations are the
one-dimensional ones (T q = +-q: the singlets) and two-dimensional ones (T acts on a plane as a
rotation by 2 pi k / N, k != 0, N / 2): the degenerate pairs. Two eigenpairs i < j are one pair when
their eigenvalues agree to ``rel_tol`` and the span {q_i, q_j} holds T q_i but q_i alone does not
(to ``span_tol`` in the rods' K_G norm), so a singlet never merges with a neighbour, nor two singlets
that happen to lie close.

T acts on rod dofs by moving rod k's deflection to the rod its centre turns onto, turned:
``(w_y, w_z) -> (c w_y - s w_z, s w_y + c w_z)``, c, s = cos, sin(2 pi / N), on every dof of the
plane blocks (values and slopes or section rotations alike).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .modes import GLOBAL, PLANE_BOTH


def ring_permutation(centres: np.ndarray, count: int) -> np.ndarray:
    """``perm[k]``: the rod whose centre is the turn by 2 pi / ``count`` of rod k's centre."""
    centres = np.asarray(centres, dtype=float)
    c, s = np.cos(2 * np.pi / count), np.sin(2 * np.pi / count)
    turned = centres @ np.array([[c, s], [-s, c]])
    return np.argmin(np.linalg.norm(turned[:, None] - centres[None], axis=2), axis=1)


def turn_rod_vectors(q: np.ndarray, n_beam: int, perm: np.ndarray, count: int) -> np.ndarray:
    """T q for rod-dof columns ``q`` (rows: rod k's ``[w_y | w_z]``, ``n_beam`` dofs per plane)."""
    c, s = np.cos(2 * np.pi / count), np.sin(2 * np.pi / count)
    out = np.empty_like(q)
    for k, target in enumerate(perm):
        w_y, w_z = q[2 * n_beam * k:2 * n_beam * k + n_beam], q[2 * n_beam * k + n_beam:2 * n_beam * (k + 1)]
        out[2 * n_beam * target:2 * n_beam * target + n_beam] = c * w_y - s * w_z
        out[2 * n_beam * target + n_beam:2 * n_beam * (target + 1)] = s * w_y + c * w_z
    return out


def _span_residual(t: np.ndarray, basis: np.ndarray, gram: np.ndarray) -> float:
    """|t - P t| / |t| in the norm of ``gram``, P the ``gram``-orthogonal projector onto ``basis``'s columns."""
    gb = gram @ basis
    coefficients = np.linalg.solve(basis.T @ gb, gb.T @ t)
    r = t - basis @ coefficients
    return float(np.sqrt(max(r @ gram @ r, 0.0) / max(t @ gram @ t, np.finfo(float).tiny)))


def ring_pair_groups(values, q: np.ndarray, gram: np.ndarray, turn, rel_tol: float = 1e-8,
                     span_tol: float = 1e-3) -> list[tuple]:
    """Index groups (one or two eigenpairs), ascending, of the eigenpairs ``values`` (ascending),
    ``q`` (columns) of a ring: pairs by the rule of the module docstring. ``gram``: the K_G norm of
    all rods' dofs; ``turn``: q -> T q (:func:`turn_rod_vectors`)."""
    values = np.asarray(values, dtype=float)
    used = np.zeros(values.size, dtype=bool)
    groups = []
    for i in range(values.size):
        if used[i]:
            continue
        used[i] = True
        group = (i,)
        t = turn(q[:, [i]])[:, 0]
        if _span_residual(t, q[:, [i]], gram) > span_tol:  # not a singlet: look for its partner
            for j in range(i + 1, values.size):
                if abs(values[j] - values[i]) > rel_tol * abs(values[i]):
                    break
                if not used[j] and _span_residual(t, q[:, [i, j]], gram) <= span_tol:
                    used[j], group = True, (i, j)
                    break
        groups.append(group)
    return groups


def merge_pair_records(records, groups) -> tuple[tuple, float]:
    """(one ModeRecord per group, the largest relative split of a merged pair): a pair is its first
    record with plane ``"yz"``, global if either member is, the larger participation and residual."""
    merged, split = [], 0.0
    for group in groups:
        first = records[group[0]]
        if len(group) == 2:
            other = records[group[1]]
            split = max(split, abs(other.f - first.f) / abs(first.f))
            first = replace(first, plane=PLANE_BOTH, kind=GLOBAL if GLOBAL in (first.kind, other.kind) else first.kind,
                            participation=float(np.nanmax([first.participation, other.participation])),
                            residual=float(np.nanmax([first.residual, other.residual])))
        merged.append(first)
    return tuple(merged), split


def span_rod_amplitudes(q: np.ndarray, gram_rod: np.ndarray, n_rods: int) -> np.ndarray:
    r"""Each rod's amplitude in the span of the columns ``q`` (a degenerate pair), independent of the
    pair's basis: sqrt of rod k's share trace(M^-1 B_k^T g B_k) (M = sum_k B_k^T g B_k, B_k rod k's
    rows, g = ``gram_rod`` of one rod's two planes), over the largest (1 for every rod of a ring)."""
    m = q.shape[0] // n_rods
    blocks = [q[m * k:m * (k + 1)] for k in range(n_rods)]
    parts = [b.T @ gram_rod @ b for b in blocks]
    total = sum(parts)
    shares = np.array([np.trace(np.linalg.solve(total, p)) for p in parts])
    return np.sqrt(np.maximum(shares, 0.0) / shares.max())
