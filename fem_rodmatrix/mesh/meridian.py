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
