"""Element quality of the straight-sided (corner-node) cells, in numpy.

- tetrahedra: the mean ratio ``12 (3 |V|)^(2/3) / sum(l_i^2)`` over the six edges (1 for the regular
  tet, -> 0 for a flat one). It penalises anisotropy: a tet of aspect ratio 10 scores ~0.2.
- hexahedra: the minimum over the eight corners of the scaled Jacobian
  ``det(e1, e2, e3) / (|e1| |e2| |e3|)`` of the three edges leaving the corner (1 for any rectangular
  box, whatever its aspect ratio; <= 0 for an inverted corner).

The two measures are not comparable across cell types; ``max_edge_ratio`` (longest / shortest edge
of a cell, the aspect ratio) is, and is reported beside them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_TET_EDGES = np.array([(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)])
_HEX_EDGES = np.array([(0, 1), (1, 2), (2, 3), (3, 0), (4, 5), (5, 6), (6, 7), (7, 4),
                       (0, 4), (1, 5), (2, 6), (3, 7)])
# corner -> its three neighbours, right-handed for gmsh/VTK hexahedron ordering
_HEX_CORNERS = np.array([(0, 1, 3, 4), (1, 2, 0, 5), (2, 3, 1, 6), (3, 0, 2, 7),
                         (4, 7, 5, 0), (5, 4, 6, 1), (6, 5, 7, 2), (7, 6, 4, 3)])


@dataclass(frozen=True)
class Quality:
    measure: str  # "mean ratio" (tetrahedra) or "scaled Jacobian" (hexahedra)
    min: float
    mean: float
    max_edge_ratio: float
    mean_edge_ratio: float


def _edge_ratio(x: np.ndarray, edges: np.ndarray) -> np.ndarray:
    lengths = np.linalg.norm(x[:, edges[:, 1]] - x[:, edges[:, 0]], axis=2)
    return lengths.max(axis=1) / lengths.min(axis=1)


def tet_mean_ratio(x: np.ndarray) -> np.ndarray:
    """Mean-ratio quality of tetrahedra with corner coordinates ``x`` of shape (n, 4, 3)."""
    e = x[:, 1:] - x[:, :1]
    volume = np.linalg.det(e) / 6.0
    sum_sq = (np.linalg.norm(x[:, _TET_EDGES[:, 1]] - x[:, _TET_EDGES[:, 0]], axis=2) ** 2).sum(axis=1)
    return np.sign(volume) * 12.0 * np.cbrt(3.0 * np.abs(volume)) ** 2 / sum_sq


def hex_scaled_jacobian(x: np.ndarray) -> np.ndarray:
    """Minimum corner scaled Jacobian of hexahedra with corner coordinates ``x`` of shape (n, 8, 3)."""
    c = _HEX_CORNERS
    e = x[:, c[:, 1:]] - x[:, c[:, :1]]  # (n, 8, 3 edges, 3)
    det = np.linalg.det(e)
    norms = np.linalg.norm(e, axis=3).prod(axis=2)
    return (det / norms).min(axis=1)


def cell_quality(conn: np.ndarray, points: np.ndarray) -> Quality:
    """Quality of cells with corner connectivity ``conn`` (n, 4 or 8) into ``points`` (N, 3)."""
    x = points[conn]
    if conn.shape[1] == 4:
        q, measure, edges = tet_mean_ratio(x), "mean ratio", _TET_EDGES
    elif conn.shape[1] == 8:
        q, measure, edges = hex_scaled_jacobian(x), "scaled Jacobian", _HEX_EDGES
    else:
        raise ValueError(f"cells with {conn.shape[1]} corners are not supported")
    ratio = _edge_ratio(x, edges)
    return Quality(measure, float(q.min()), float(q.mean()), float(ratio.max()), float(ratio.mean()))
