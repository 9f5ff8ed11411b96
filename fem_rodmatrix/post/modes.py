r"""Mode identification: half-wave count, symmetry, lateral plane, local vs global.

Labels are for reporting (docs/theory.md sections 1 and 4); ``f_cr`` and ``Delta f / f_cr`` are computed
from the eigenvalues of the local modes alone (:func:`spectrum_summary`), never from labels.

* Half-wave count n: projection of the rod deflection on ``sin(n pi x)`` in the geometric-stiffness
  inner product ``(u, v) = int u' v'`` (the K_G norm, in which sines are orthogonal and complete on
  w(0) = w(1) = 0); n is the sine carrying the largest share of ``int w'^2`` and ``purity`` that
  share. For pinned rods with sliding matrix ends the FE modes are exact sines (purity 1). For
  clamped rods the same projection gives the bare clamped modes (f = 4, 8.18, 16, 24.2) the labels
  1, 2, 3, 4 (the analytic module uses the same rule); it agrees with a count of humps once the
  foundation dominates (k >~ 100), but at small k a hump count would label ``1 - cos(4 pi x)``
  (f = 16) as 2, this rule as 3.
* Symmetry about mid-span from the shape itself (``w(1 - x) = +-w(x)``), not from n.
* Plane (3D): twins, i.e. the same shape in the two lateral planes, are merged
  (:func:`merge_plane_twins`); a merged pair is reported with plane ``"yz"``. The harmonic model
  solves one plane of an exactly degenerate pair, so its modes are all ``"yz"``.
* Kind: ``global`` when the matrix column moves with the rod: the model supplies a participation
  (the least-squares co-motion of the outer surface with the rod deflection, ``sum u_lat w / sum w^2``);
  ``participation >= threshold`` (default 0.5) is global. Local rod-in-matrix modes decay away from
  the rod (participation ~ exp(-q (R - a))), the whole-column bending mode has participation ~ 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import ROD_ENDS
from ..errors import require_choice
from ..rod.beam import HermiteBeam

LOCAL = "local"
GLOBAL = "global"
PLANE_BOTH = "yz"


@dataclass(frozen=True)
class ModeLabel:
    """Label of one rod deflection: half-wave count, its K_G-energy share, symmetry."""

    n: int
    purity: float
    symmetry: str


def _sine_slope_projection(beam: HermiteBeam, n_max: int) -> np.ndarray:
    """``P[n-1] . q = int phi_n' w'`` for ``phi_n = sin(n pi x)``, n = 1..n_max (8-point Gauss per
    element)."""
    x, wq = beam.quadrature(8)
    n = np.arange(1, n_max + 1)
    dphi = (n[None, :] * np.pi) * np.cos(np.pi * np.outer(x, n))  # (nq, n_max)
    return np.asarray((beam.interpolation_matrix(x, 1).T @ (wq[:, None] * dphi)).T)


def sine_energy_fractions(beam: HermiteBeam, q, n_max: int | None = None) -> np.ndarray:
    r"""Share of ``int w'^2`` carried by each ``sin(n pi x)``, n = 1..n_max (columns of q: modes).

    ``c_n = int w' phi_n' / int phi_n'^2`` and the share is ``c_n^2 int phi_n'^2 / int w'^2``, with
    ``int w'^2 = q^T K_G q``. The projection operator is built once per beam and n_max.
    Returns an array of shape (n_max, m).
    """
    q = np.asarray(q, dtype=float).reshape(beam.ndofs, -1)
    if n_max is None:
        n_max = max(8, min(4 * beam.n_elements, 400))
    proj = beam.cached(("sine_slope_projection", n_max), lambda: _sine_slope_projection(beam, n_max)) @ q
    kg = beam.cached("K_G_dense", lambda: beam.geometric_stiffness().toarray())
    n = np.arange(1, n_max + 1)
    norm_phi = (n * np.pi) ** 2 / 2.0
    total = np.maximum(np.einsum("ij,ij->j", q, kg @ q), np.finfo(float).tiny)
    return proj**2 / norm_phi[:, None] / total[None, :]


def symmetry_of(beam: HermiteBeam, q) -> list[str]:
    """``symmetric`` / ``antisymmetric`` about x = 1/2 (or ``mixed``), from the shape itself."""
    q = np.asarray(q, dtype=float).reshape(beam.ndofs, -1)

    def mirror_pair():
        x = np.linspace(0.0, 1.0, 201)
        return beam.interpolation_matrix(x), beam.interpolation_matrix(1.0 - x)

    p, p_mirror = beam.cached("mirror_evaluation", mirror_pair)
    w, wr = p @ q, p_mirror @ q
    out = []
    for j in range(q.shape[1]):
        nrm = max(np.linalg.norm(w[:, j]), np.finfo(float).tiny)
        if np.linalg.norm(w[:, j] - wr[:, j]) < 1e-3 * nrm:
            out.append("symmetric")
        elif np.linalg.norm(w[:, j] + wr[:, j]) < 1e-3 * nrm:
            out.append("antisymmetric")
        else:
            out.append("mixed")
    return out


def label_modes(beam: HermiteBeam, q, ends: str) -> list[ModeLabel]:
    """Labels of the rod deflections ``q`` (shape (ndofs,) or (ndofs, m), one lateral plane)."""
    require_choice("ends", ends, ROD_ENDS)
    frac = sine_energy_fractions(beam, q)
    sym = symmetry_of(beam, q)
    best = np.argmax(frac, axis=0)
    return [ModeLabel(int(b + 1), float(frac[b, j]), sym[j]) for j, b in enumerate(best)]


def classify_kind(participation, threshold: float = 0.5) -> list[str]:
    """``global`` where the matrix column moves with the rod (participation >= threshold)."""
    p = np.atleast_1d(np.asarray(participation, dtype=float))
    return [GLOBAL if x >= threshold else LOCAL for x in p]


def merge_plane_twins(values, q_y, q_z, gram, rel_tol: float = 1e-3, span_tol: float = 1e-2):
    r"""Group the eigenpairs of a two-plane rod into distinct mode shapes (3D model).

    A lateral mode of an axisymmetric system appears twice, in two perpendicular planes (any
    rotation of the pair is also an eigenvector). Pairs i < j are twins when their eigenvalues
    agree to ``rel_tol`` and the shape of i rotated by 90 degrees about the axis,
    ``(w_y, w_z) -> (-w_z, w_y)``, lies in the span of the two shapes (to ``span_tol`` in the
    ``gram`` norm). Two different shapes with equal f (the clamped degeneracies, Delta f = 0)
    fail the span test and stay distinct.

    Parameters
    ----------
    values : array_like, shape (m,)
        Eigenvalues, ascending.
    q_y, q_z : ndarray, shape (n_rod_dofs, m)
        Rod dofs of each mode in the y and z planes.
    gram : array_like, shape (n_rod_dofs, n_rod_dofs)
        Inner product of one plane (K_G is a good choice).

    Returns
    -------
    list of tuple
        Index groups (1 or 2 members), in ascending order of eigenvalue.
    """
    values = np.asarray(values, dtype=float)
    g = np.asarray(gram.todense() if hasattr(gram, "todense") else gram, dtype=float)
    m = values.size

    def inner(i_y, i_z, j_y, j_z):
        return i_y @ g @ j_y + i_z @ g @ j_z

    used = np.zeros(m, dtype=bool)
    groups = []
    for i in range(m):
        if used[i]:
            continue
        used[i] = True
        group = (i,)
        ry, rz = -q_z[:, i], q_y[:, i]  # rotated shape
        for j in range(i + 1, m):
            if used[j] or abs(values[j] - values[i]) > rel_tol * abs(values[i]):
                continue
            basis = [(q_y[:, i], q_z[:, i]), (q_y[:, j], q_z[:, j])]
            gm = np.array([[inner(*a, *b) for b in basis] for a in basis])
            rhs = np.array([inner(*a, ry, rz) for a in basis])
            c = np.linalg.lstsq(gm, rhs, rcond=None)[0]
            res_y = ry - c[0] * basis[0][0] - c[1] * basis[1][0]
            res_z = rz - c[0] * basis[0][1] - c[1] * basis[1][1]
            if inner(res_y, res_z, res_y, res_z) <= span_tol**2 * inner(ry, rz, ry, rz):
                used[j] = True
                group = (i, j)
                break
        groups.append(group)
    return groups


def plane_of(q_y, q_z, gram, tol: float = 1e-3) -> str:
    """``y`` or ``z`` when one plane carries all but ``tol`` of the energy, else ``yz``."""
    g = np.asarray(gram.todense() if hasattr(gram, "todense") else gram, dtype=float)
    ey, ez = q_y @ g @ q_y, q_z @ g @ q_z
    tot = max(ey + ez, np.finfo(float).tiny)
    if ez <= tol * tot:
        return "y"
    if ey <= tol * tot:
        return "z"
    return PLANE_BOTH


def spectrum_summary(f, kinds):
    """``(f_cr, delta_f_over_f_cr, index_of_critical)`` over the local modes of a distinct-mode list.

    ``f`` are the eigenvalues of distinct mode shapes (twins merged), ascending; Delta f/f_cr is
    ``(f_second - f_cr) / f_cr`` with f_second the next local eigenvalue (docs/theory.md section 1).
    NaN where fewer than one / two local modes are available.
    """
    f = np.asarray(f, dtype=float)
    local = [i for i, k in enumerate(kinds) if k == LOCAL]
    if not local:
        return float("nan"), float("nan"), None
    f_cr = float(f[local[0]])
    delta = float((f[local[1]] - f_cr) / f_cr) if len(local) > 1 else float("nan")
    return f_cr, delta, local[0]
