r"""Graded structured mesh of the meridian half-plane [0, 1] x [a/L, R/L] for the harmonic model.

Coordinates are dimensionless (x / L, r / L). Axial nodes are uniform (the modes are sin / cos of
n pi x, and with sliding matrix ends exactly so). Radial nodes are geometric,
``r_j = a (R / a)^(j / n_r)``, i.e. uniform in ln r: near the rod the field behaves like
``A + B ln r`` (the log singularity of a line force is resolved by the rod radius), further out it
decays like ``exp(-q r)``, and a uniform ln r spacing gives every radial layer the same relative
resolution. Cells: each (x, r) rectangle split into two triangles (default), or kept as a
quadrilateral.

Boundary groups (``fem_rodmatrix.mesh.groups.Group``): ``END_X0`` (x = 0), ``END_XL`` (x = 1),
``ROD_SURFACE`` (r = a), ``OUTER`` (r = R). The mesh itself is built by dolfinx from the arrays
(:func:`build_meridian_mesh`), so no gmsh model or cache is involved.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace

import numpy as np

from ..errors import ParameterError, require_choice, require_integer_at_least, require_positive
from .groups import Group

#: Named refinement levels: (axial elements, radial elements). ``refine`` doubles both.
MERIDIAN_LEVELS = {"coarse": (24, 12), "default": (48, 24), "fine": (96, 48)}
MERIDIAN_CELLS = ("triangle", "quadrilateral")
#: largest meridian mesh accepted: axial elements (the condensation costs 2 (n_x + 1) solves) and
#: rectangles (~13 mixed P2/P1 dofs each: 1.5e5 rectangles ~ 2e6 dofs, a few GB for MUMPS)
MAX_AXIAL_ELEMENTS = 4096
MAX_RECTANGLES = 150_000


@dataclass(frozen=True)
class MeridianMeshSpec:
    """Mesh parameters of the harmonic model.

    Parameters
    ----------
    level : {"coarse", "default", "fine"}
        Named resolution (:data:`MERIDIAN_LEVELS`).
    n_x, n_r : int, optional
        Override the level's axial / radial element counts.
    rod_element_size_m : float, optional
        Axial element length in metres (overrides ``n_x``; converted with the rod length).
    refine : int
        Uniform refinement steps: each halves the axial and radial element sizes.
    cell : {"triangle", "quadrilateral"}
    """

    level: str = "default"
    n_x: int | None = None
    n_r: int | None = None
    rod_element_size_m: float | None = None
    refine: int = 0
    cell: str = "triangle"

    def __post_init__(self):
        require_choice("mesh level", self.level, tuple(MERIDIAN_LEVELS))
        require_choice("cell", self.cell, MERIDIAN_CELLS)
        if self.n_x is not None:
            require_integer_at_least("n_x", self.n_x, 4)
        if self.n_r is not None:
            require_integer_at_least("n_r", self.n_r, 2)
        if self.rod_element_size_m is not None:
            require_positive("rod_element_size_m", self.rod_element_size_m)
        r = self.refine
        if isinstance(r, bool) or not isinstance(r, int) or not 0 <= r <= 6:
            raise ParameterError("refine", r, "an integer in [0, 6]")

    def counts(self, length_m: float) -> tuple[int, int]:
        """(axial, radial) element counts after overrides and refinement."""
        nx, nr = MERIDIAN_LEVELS[self.level]
        if self.n_x is not None:
            nx = self.n_x
        if self.rod_element_size_m is not None:
            if self.rod_element_size_m >= length_m:
                raise ParameterError("rod_element_size_m", self.rod_element_size_m, f"< length_m = {length_m}")
            nx = max(4, math.ceil(length_m / self.rod_element_size_m - 1e-9))
        if self.n_r is not None:
            nr = self.n_r
        nx, nr = nx * 2**self.refine, nr * 2**self.refine
        if self.refine:
            culprit = ("refine", self.refine)
        elif self.rod_element_size_m is not None:
            culprit = ("rod_element_size_m", self.rod_element_size_m)
        elif self.n_x is None and self.n_r is not None:
            culprit = ("n_r", self.n_r)
        else:
            culprit = ("n_x", self.n_x if self.n_x is not None else nx)
        if nx > MAX_AXIAL_ELEMENTS:
            if culprit[0] == "n_r":
                culprit = ("n_x", nx)
            raise ParameterError(culprit[0], culprit[1], f"a mesh with <= {MAX_AXIAL_ELEMENTS} axial elements "
                                 f"(this one has {nx}: {2 * (nx + 1)} condensation solves)")
        if nx * nr > MAX_RECTANGLES:
            raise ParameterError(culprit[0], culprit[1], f"a meridian mesh of <= {MAX_RECTANGLES} rectangles "
                                 f"(this one: {nx} x {nr} = {nx * nr}, ~{13 * nx * nr:.2g} dofs)")
        return nx, nr

    def with_changes(self, **changes) -> "MeridianMeshSpec":
        unknown = sorted(set(changes) - set(asdict(self)))
        if unknown:
            raise ParameterError("mesh option", unknown[0], "one of " + ", ".join(asdict(self)))
        return replace(self, **changes)


def radial_nodes(a_over_l: float, r_over_l: float, n_r: int) -> np.ndarray:
    """Geometric radial nodes ``a (R/a)^(j/n_r)``, j = 0..n_r (exact end points)."""
    if not 0 < a_over_l < r_over_l:
        raise ParameterError("matrix_radius_m", r_over_l, "> rod radius (R > a)")
    r = a_over_l * (r_over_l / a_over_l) ** (np.arange(n_r + 1) / n_r)
    r[0], r[-1] = a_over_l, r_over_l
    return r


def meridian_arrays(a_over_l: float, r_over_l: float, n_x: int, n_r: int, cell: str = "triangle"):
    """Vertices (num_points, 2) and cells of the structured meridian mesh.

    Vertex ``(i, j)`` (x_i, r_j) has index ``j (n_x + 1) + i``. Triangles split each rectangle
    along the diagonal (i, j)-(i + 1, j + 1) for x < 1/2 and its mirror image for x > 1/2.
    """
    x = np.linspace(0.0, 1.0, n_x + 1)
    r = radial_nodes(a_over_l, r_over_l, n_r)
    xx, rr = np.meshgrid(x, r)
    points = np.column_stack([xx.ravel(), rr.ravel()])
    ii, jj = np.meshgrid(np.arange(n_x), np.arange(n_r))
    v00 = (jj * (n_x + 1) + ii).ravel()
    v10, v01, v11 = v00 + 1, v00 + n_x + 1, v00 + n_x + 2
    if cell == "quadrilateral":
        cells = np.column_stack([v00, v10, v01, v11])
    else:
        # diagonals mirrored about x = 1/2, so the mesh has the mirror symmetry of the problem
        # (symmetric / antisymmetric modes stay exactly so)
        left = (ii.ravel() + 0.5) < 0.5 * n_x
        t1 = np.where(left[:, None], np.column_stack([v00, v10, v11]), np.column_stack([v00, v10, v01]))
        t2 = np.where(left[:, None], np.column_stack([v00, v11, v01]), np.column_stack([v10, v11, v01]))
        cells = np.vstack([t1, t2])
    return points, cells


def boundary_markers(a_over_l: float, r_over_l: float) -> dict:
    """``{Group: marker(x)}`` for the four meridian edges (x has shape (3, n))."""
    tol = 1e-10
    return {
        Group.ROD_SURFACE: lambda p: np.abs(p[1] - a_over_l) < tol * max(1.0, a_over_l),
        Group.OUTER: lambda p: np.abs(p[1] - r_over_l) < tol * max(1.0, r_over_l),
        Group.END_X0: lambda p: np.abs(p[0]) < tol,
        Group.END_XL: lambda p: np.abs(p[0] - 1.0) < tol,
    }


def build_meridian_mesh(a_over_l: float, r_over_l: float, spec: MeridianMeshSpec, length_m: float,
                        comm=None):
    """The dolfinx mesh and its facet tags (``Group`` values); serial (COMM_SELF) by default.

    Returns
    -------
    (mesh, facet_tags, info) : info holds n_x, n_r, the smallest radial size and cell counts.
    """
    from mpi4py import MPI

    from ..dolfinx_compat.fem import create_mesh_from_arrays, tag_boundary_facets

    n_x, n_r = spec.counts(length_m)
    points, cells = meridian_arrays(a_over_l, r_over_l, n_x, n_r, spec.cell)
    mesh = create_mesh_from_arrays(MPI.COMM_SELF if comm is None else comm, cells, points, spec.cell)
    tags = tag_boundary_facets(mesh, boundary_markers(a_over_l, r_over_l))
    r = radial_nodes(a_over_l, r_over_l, n_r)
    info = {"n_x": n_x, "n_r": n_r, "cell": spec.cell, "cells": int(cells.shape[0]),
            "dr_min_over_l": float(r[1] - r[0]), "dx_over_l": 1.0 / n_x,
            "radial_ratio": float(r[2] / r[1]) if n_r > 1 else 1.0, "level": spec.level,
            "refine": spec.refine}
    return mesh, tags, info


#: largest element-to-element size ratio of the automatic grading beyond a short rod's ends
END_GROWTH = 1.15


def graded_segment(length: float, first_size: float, n_elements: int) -> np.ndarray:
    r"""Nodes ``0 = s_0 < ... < s_n = length`` of a segment graded away from s = 0:
    ``s(xi) = length (e^{c xi} - 1) / (e^c - 1)`` at ``xi = k / n``, with c fixed by
    ``s'(0) / n = first_size`` (so doubling n and halving first_size keeps c: nested refinements);
    uniform when ``length / n <= first_size``."""
    from scipy.optimize import brentq

    require_integer_at_least("n_end", n_elements, 1)
    xi = np.arange(n_elements + 1) / n_elements
    t = first_size * n_elements / length  # c / (e^c - 1), in (0, 1) for a graded segment
    if t >= 1.0:
        return length * xi
    c = brentq(lambda c: c / np.expm1(c) - t, 1e-12, 700.0, xtol=1e-14, rtol=1e-15)
    s = length * np.expm1(c * xi) / np.expm1(c)
    s[-1] = length
    return s


def auto_end_elements(length: float, first_size: float, growth: float = END_GROWTH) -> int:
    """Elements of a segment graded from ``first_size`` with ratio ``growth`` (0 for an empty one):
    ``n = ceil(ln(1 + length ln(growth) / first_size) / ln(growth))``."""
    if length <= 0.0:
        return 0
    return max(1, math.ceil(math.log1p(length * math.log(growth) / first_size) / math.log(growth) - 1e-9))


def rod_end_grading(n_x: int, first_size: float, growth: float = 1.2) -> tuple[int, int]:
    """``(m, n_g)`` for :func:`rod_nodes`: the m uniform rod elements (size 1 / n_x) at each end to
    be replaced by n_g graded ones whose smallest, at the rod end, is about ``first_size`` and whose
    size ratio is at most about ``growth``; (0, 0) when ``first_size >= 1 / n_x``."""
    h = 1.0 / n_x
    if first_size >= h:
        return 0, 0
    c = math.log(h / first_size)
    n_g = max(2, math.ceil(c / math.log(growth)))
    m = max(1, round(n_g * math.expm1(c) / (c * math.exp(c))))
    if 2 * m >= n_x:
        raise ParameterError("rod_end_size", first_size, f"a grading that fits the rod's {n_x} elements "
                             f"(it would replace {m} at each end)")
    return m, max(n_g, m + 1)


def rod_nodes(n_x: int, grading: tuple[int, int] = (0, 0)) -> np.ndarray:
    r"""Nodes of the rod [0, 1]: ``n_x`` uniform elements, or with ``grading = (m, n_g)`` the first
    and last m of them (a zone of length ``D = m / n_x``) replaced by n_g elements graded towards the
    rod's end, ``s(xi) = D (e^{c xi} - 1) / (e^c - 1)`` from the end, c fixed by the last graded
    element matching the uniform ones, ``s'(1) / n_g = 1 / n_x``, i.e.
    ``c e^c / (e^c - 1) = n_g / m``: (k m, k n_g, k n_x) keeps c, so refinements are nested."""
    from scipy.optimize import brentq

    m, n_g = grading
    uniform = np.linspace(0.0, 1.0, n_x + 1)
    if m == 0:
        return uniform
    if n_g <= m:
        raise ParameterError("rod_end_grading", grading, "(m, n_g) with n_g > m (more, smaller elements)")
    ratio = n_g / m
    c = brentq(lambda c: c * np.exp(c) / np.expm1(c) - ratio, 1e-9, 700.0, xtol=1e-14, rtol=1e-15)
    zone = m / n_x
    from_end = zone * np.expm1(c * np.arange(n_g + 1) / n_g) / np.expm1(c)
    core = uniform[m:n_x - m + 1]
    return np.concatenate([from_end[:-1], core, (1.0 - from_end[::-1])[1:]])


def short_rod_axial_nodes(matrix_length: float, rod_start: float, n_x: int, n_end: tuple[int, int],
                          grading: tuple[int, int] = (0, 0)) -> np.ndarray:
    """Axial nodes (lengths / L, L the rod's length) of a matrix [0, matrix_length] holding the rod
    [rod_start, rod_start + 1]: the rod's :func:`rod_nodes` (``n_x`` uniform elements, graded towards
    its ends with ``grading``), ``n_end = (left, right)`` graded elements on the matrix beyond each rod
    end (:func:`graded_segment`, first element = the rod's end element); the rod ends are nodes. With no
    matrix beyond the rod and no grading: ``linspace(0, 1, n_x + 1)`` exactly."""
    rod_local = rod_nodes(n_x, grading)
    h = float(rod_local[1] - rod_local[0])
    rod = rod_local if rod_start == 0.0 else rod_start + rod_local
    parts = []
    left, right = rod_start, matrix_length - rod_start - 1.0
    if n_end[0] > 0 and left > 0.0:
        parts.append(rod_start - graded_segment(left, h, n_end[0])[::-1][:-1])
    parts.append(rod)
    if n_end[1] > 0 and right > 0.0:
        parts.append(rod[-1] + graded_segment(right, h, n_end[1])[1:])
    nodes = np.concatenate(parts)
    nodes[0] = 0.0
    if right > 0.0:
        nodes[-1] = matrix_length
    return nodes
