r"""Solid-rod reference of the harmonic model (issue 14): the rod meshed as an elastic solid bonded to
the matrix, no beam theory at all.

Meridian ``0 <= r <= R``, ``0 <= x <= 1`` (lengths / L): the rod ``r < a`` (Young's modulus
``E_r = 4 / (pi a^4)``, so that ``E_r I_r = 1``, Poisson ratio nu_r) and the matrix ``a < r < R``
(Young's modulus eta, nu_m), one lateral harmonic (``u_x = U cos theta``, ``u_r = V cos theta``,
``u_theta = W sin theta``, the strains of :func:`fem_rodmatrix.fem.axisym.harmonic_strain`), P2 (or
Q2) displacements, bonded at r = a (one continuous field). On the axis the field is regular:
``U = 0`` and ``V + W = 0`` (a single lateral displacement), imposed exactly (W = -V on the axis dofs).

Load: a uniform uniaxial compressive pre-stress ``sigma_0 = P / (pi a^2)`` in the rod only (the matrix
unstressed), geometric stiffness ``K_G = int_rod sigma_0 u_{k,x} v_{k,x} dV
= (P / a^2) int_rod (U_x V'_x + V_x V'_x + W_x W'_x) r dr dx`` (theta integrated: pi). Buckling:
``(E_r A_rod + eta A_matrix) u = lambda K_G u`` with ``lambda = P L^2 / (E_r I_r) = pi^2 f``, the
lowest eigenvalues by shift-and-invert at 0 (scipy ARPACK; K is SPD after the constraints, K_G
semi-definite).

Ends: the rod's end faces ``pinned`` (V = W = 0: the section is held laterally, free to rotate) or
``clamped`` (U = V = W = 0); the matrix end faces ``sliding`` (V = W = 0), ``glued`` (all zero) or
``free``; the outer surface ``sleeve`` (V = W = 0), ``fixed`` or ``free``. The rod's own Poisson
expansion under the pre-stress and its stress concentration at the clamped faces are what a beam
theory leaves out: the difference to the Timoshenko rod is the rod theory's error
(docs/rod_theory.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, require_choice, require_integer_at_least
from ..solve.case import Geometry

ROD_CELLS, MATRIX_CELLS = 1, 2
_AXIS, _ROD_END, _MATRIX_END, _OUTER = 1, 2, 3, 4
U_, V_, W_ = 0, 1, 2


@dataclass(frozen=True)
class SolidRodMesh:
    """Structured quadrilateral meridian: ``n_x`` axial elements, ``n_rod`` uniform radial layers in
    the rod, ``n_r`` geometric layers ``a (R / a)^(j / n_r)`` in the matrix; displacement degree."""

    n_x: int = 100
    n_rod: int = 4
    n_r: int = 24
    degree: int = 2

    def __post_init__(self):
        require_integer_at_least("n_x", self.n_x, 4)
        require_integer_at_least("n_rod", self.n_rod, 1)
        require_integer_at_least("n_r", self.n_r, 2)
        if self.degree not in (2, 3):
            raise ParameterError("degree", self.degree, "2 or 3")

    def radii(self, a: float, r_out: float) -> np.ndarray:
        from ..mesh.meridian import radial_nodes

        return np.concatenate([np.linspace(0.0, a, self.n_rod + 1), radial_nodes(a, r_out, self.n_r)[1:]])


def quad_arrays(x: np.ndarray, r: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertices and quadrilaterals (dolfinx's tensor order (0,0), (1,0), (0,1), (1,1)) of the
    tensor grid x by r."""
    xx, rr = np.meshgrid(x, r)
    points = np.column_stack([xx.ravel(), rr.ravel()])
    nx = x.size - 1
    ii, jj = np.meshgrid(np.arange(nx), np.arange(r.size - 1))
    v00 = (jj * (nx + 1) + ii).ravel()
    return points, np.column_stack([v00, v00 + 1, v00 + nx + 1, v00 + nx + 2])


class SolidRodHarmonic:
    """The assembled solid-rod problem of one geometry (module docstring): ``solve(eta, ends)``."""

    def __init__(self, geometry: Geometry, mesh: SolidRodMesh | None = None):
        from mpi4py import MPI

        from ..dolfinx_compat import fem as fem_compat

        import time

        t0 = time.perf_counter()
        self.geometry, self.mesh_spec = geometry, mesh or SolidRodMesh()
        a, r_out = geometry.a_over_l, geometry.r_over_l
        self.a = a
        points, cells = quad_arrays(self._axial_nodes(), self.mesh_spec.radii(a, r_out))
        self.mesh = fem_compat.create_mesh_from_arrays(MPI.COMM_SELF, cells, points, "quadrilateral")
        self.space = fem_compat.vector_space(self.mesh, self.mesh_spec.degree)
        self._assemble(fem_compat)
        self._facet_dofs(fem_compat)
        self.prepare_time_s = time.perf_counter() - t0

    # -- hooks of the scene (the short rod of fem.axisym_short overrides them) ----------------------
    def _axial_nodes(self) -> np.ndarray:
        """Axial mesh nodes (lengths / L): the rod spans the matrix, ``n_x`` uniform elements."""
        return np.linspace(0.0, 1.0, self.mesh_spec.n_x + 1)

    def _is_rod(self, p: np.ndarray) -> np.ndarray:
        """Cell midpoints ``p`` (3, n) inside the rod: r < a."""
        return p[1] < self.a

    def _end_markers(self, tol: float) -> tuple:
        """(rod end faces, matrix end faces) markers of the boundary x = 0, x = 1."""
        a = self.a
        ends = lambda p: (np.abs(p[0]) < tol) | (np.abs(p[0] - 1.0) < tol)  # noqa: E731
        return (lambda p: ends(p) & (p[1] <= a * (1 + tol)), lambda p: ends(p) & (p[1] >= a * (1 - tol)))

    def _geometric_form(self, fem_compat, dx):
        """UFL K_G at P = 1: the uniform uniaxial pre-stress ``P / (pi a^2)`` in the rod (theta: pi)."""
        import ufl

        r = fem_compat.spatial_coordinate(self.mesh)[1]
        u, v = fem_compat.trial_test(self.space)
        return (1.0 / self.a ** 2) * ufl.inner(u.dx(0), v.dx(0)) * r * dx(ROD_CELLS)

    def _assemble(self, fem_compat) -> None:
        """``A_rod``, ``A_matrix`` at unit Young's modulus and ``K_G`` at P = 1 (scipy CSR)."""
        from .axisym import harmonic_strain, meridian_energy_form

        a, mesh = self.a, self.mesh
        self.cell_tags = fem_compat.tag_cells(mesh, self._is_rod, ROD_CELLS, MATRIX_CELLS)
        dx = fem_compat.measure_dx_tagged(mesh, 2 * self.mesh_spec.degree + 2, self.cell_tags)

        def energy(nu: float, tag: int):
            return meridian_energy_form(self.space, nu, False, dx(tag), harmonic_strain, np.pi)

        self.a_rod = fem_compat.assemble_csr(energy(self.geometry.rod.poisson, ROD_CELLS))
        self.a_matrix = fem_compat.assemble_csr(energy(self.geometry.matrix.poisson, MATRIX_CELLS))
        self.rod_modulus = 4.0 / (np.pi * a ** 4)
        self.k_g = self._assemble_geometric(fem_compat, dx)

    def _assemble_geometric(self, fem_compat, dx) -> sp.csr_matrix | None:
        """K_G at P = 1 (the short rod's depends on eta: built per solve, None here)."""
        return fem_compat.assemble_csr(self._geometric_form(fem_compat, dx))

    def _facet_dofs(self, fem_compat) -> None:
        r_out, tol = self.geometry.r_over_l, 1e-10
        rod_end, matrix_end = self._end_markers(tol)
        markers = {_AXIS: lambda p: np.abs(p[1]) < tol, _ROD_END: rod_end, _MATRIX_END: matrix_end,
                   _OUTER: lambda p: np.abs(p[1] - r_out) < tol * r_out}
        facets = fem_compat.tag_boundary_facets(self.mesh, markers)
        self.dofs = {(g, c): fem_compat.component_dofs(self.space, False, c, fem_compat.tagged_facets(facets, g))
                     for g in markers for c in (U_, V_, W_)}
        self.n_all = self.a_rod.shape[0]

    def _held(self, ends: str) -> np.ndarray:
        """Dofs held at zero by the rod ends, the matrix ends, the outer surface and the axis (U = 0)."""
        from ..solve.case import AXIAL, LATERAL, MATRIX_END_CONSTRAINTS, OUTER_CONSTRAINTS

        require_choice("ends", ends, ("pinned", "clamped"))
        g = self.geometry
        kinds = {LATERAL: (V_, W_), AXIAL: (U_,)}
        rod = (LATERAL, AXIAL) if ends == "clamped" else (LATERAL,)
        faces = ((_ROD_END, rod), (_MATRIX_END, MATRIX_END_CONSTRAINTS[g.matrix_ends]),
                 (_OUTER, OUTER_CONSTRAINTS[g.outer]), (_AXIS, (AXIAL,)))
        held = [self.dofs[face, c][0] for face, face_kinds in faces for k in face_kinds for c in kinds[k]]
        return np.unique(np.concatenate(held))

    def reduction(self, ends: str) -> sp.csr_matrix:
        """``T`` (all dofs x kept dofs): the held dofs removed, each axis W dof = -(its V dof)."""
        held = self._held(ends)
        v_axis, xv = self.dofs[_AXIS, V_]
        w_axis, xw = self.dofs[_AXIS, W_]
        v_axis, w_axis = v_axis[np.argsort(xv[:, 0], kind="stable")], w_axis[np.argsort(xw[:, 0], kind="stable")]
        if not np.allclose(np.sort(xv[:, 0]), np.sort(xw[:, 0]), atol=1e-12):
            raise RuntimeError("V and W axis dofs do not pair up")
        slave_of = dict(zip(w_axis.tolist(), v_axis.tolist()))
        keep = np.setdiff1d(np.setdiff1d(np.arange(self.n_all), held), w_axis)
        column = {d: j for j, d in enumerate(keep.tolist())}
        rows, cols, vals = list(keep), list(range(keep.size)), [1.0] * keep.size
        for w, v in slave_of.items():
            if v in column:  # a held V holds its W too
                rows.append(w)
                cols.append(column[v])
                vals.append(-1.0)
        return sp.csr_matrix((vals, (rows, cols)), shape=(self.n_all, keep.size))

    def solve(self, eta: float, ends: str, n_modes: int = 4) -> np.ndarray:
        """The lowest ``n_modes`` critical forces f = lambda / pi^2 (units pi^2 E_r I_r / L^2) of one
        lateral plane (each stands for a degenerate pair)."""
        return self.eigenpairs(eta, ends, n_modes)[0] / np.pi ** 2

    def eigenpairs(self, eta: float, ends: str, n_modes: int) -> tuple[np.ndarray, np.ndarray, float]:
        """(lambda ascending, eigenvectors on every dof (n_all, m), largest backward error
        ``|K u - lambda K_G u| / (|K u| + lambda |K_G u|)``)."""
        from scipy.sparse.linalg import eigsh

        t = self.reduction(ends)
        k = (t.T @ (self.rod_modulus * self.a_rod + float(eta) * self.a_matrix) @ t).tocsc()
        g = (t.T @ self.k_g @ t).tocsc()
        values, vectors = eigsh(k, k=n_modes, M=g, sigma=0.0, which="LM")
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        return values, t @ vectors, backward_error(k, g, values, vectors)

    def result(self, eta: float, ends: str, n_modes: int = 4):
        """A :class:`~fem_rodmatrix.result.BucklingResult` (model axisym, coupling solid): modes labelled
        by the rod axis's deflection (the axis V dofs fitted by the Hermite rod of the axial nodes),
        their participation from the outer surface's lateral motion, as the beam models do."""
        import time

        from ..post.modes import classify_kind, label_modes
        from ..result import BucklingResult, ModeRecord
        from ..rod.beam import HermiteBeam

        t0 = time.perf_counter()
        values, vectors, backward = self.eigenpairs(eta, ends, n_modes)
        beam = HermiteBeam.uniform(self.mesh_spec.n_x)
        axis, x_axis = self.dofs[_AXIS, V_]
        fit = beam.interpolation_matrix(x_axis[:, 0]).toarray()
        q = np.linalg.lstsq(fit, vectors[axis], rcond=None)[0]
        labels = label_modes(beam, q, ends)
        participation = self._participation(vectors, beam, q)
        modes = tuple(ModeRecord(f=float(v / np.pi ** 2), n=lab.n, plane="yz", kind=kind, symmetry=lab.symmetry,
                                 purity=lab.purity, participation=float(p), residual=backward)
                      for v, lab, kind, p in zip(values, labels, classify_kind(participation), participation))
        g, m = self.geometry, self.mesh_spec
        mesh = (("n_x", m.n_x), ("n_rod", m.n_rod), ("n_r", m.n_r), ("degree", m.degree), ("rod_theory", "solid"))
        wall = time.perf_counter() - t0
        return BucklingResult(model="axisym", coupling="solid", eta=float(eta), ends=ends, outer=g.outer,
                              matrix_ends=g.matrix_ends, modes=modes, dofs=int(self.n_all), wall_time_s=wall,
                              residual_max=backward, solver="full", rod=g.rod, matrix=g.matrix, mesh=mesh,
                              timings_s=(("eigen", wall),), prepare_time_s=self.prepare_time_s)

    def _participation(self, vectors: np.ndarray, beam, q: np.ndarray) -> np.ndarray:
        """``sum u_y(R, x_i) w(x_i) / sum w(x_i)^2`` over the outer-surface dofs, ``u_y = (V - W) / 2``."""
        dv, xv = self.dofs[_OUTER, V_]
        dw, _ = self.dofs[_OUTER, W_]
        w = beam.interpolation_matrix(xv[:, 0]) @ q
        u_y = 0.5 * (vectors[dv] - vectors[dw])
        return np.abs(np.sum(u_y * w, axis=0)) / np.maximum(np.sum(w * w, axis=0), np.finfo(float).tiny)


def backward_error(k, g, values: np.ndarray, vectors: np.ndarray) -> float:
    """The largest normwise backward error of the pencil's eigenpairs,
    ``|K u - lambda G u| / (|K u| + lambda |G u|)``."""
    ku, gu = k @ vectors, g @ vectors
    scale = np.linalg.norm(ku, axis=0) + values * np.linalg.norm(gu, axis=0)
    backward = np.linalg.norm(ku - gu * values, axis=0) / scale
    return float(backward.max())

