r"""A rod shorter than the matrix in the 3D solid-rod model (issue 16): fully embedded, loaded by the
compression of the matrix, for any one-rod scene the 3D solid-rod model meshes (the concentric
cylinder on its quarter section, an offset rod or a block on the full one).

The 3D counterpart of :mod:`fem_rodmatrix.fem.axisym_short`, step by step the same model:

* mesh: :func:`fem_rodmatrix.mesh.solid_rod3d.build_solid_rod_mesh` along an
  :class:`~fem_rodmatrix.mesh.solid_rod3d.AxialLayout` of the matrix ``0 <= x <= L_m`` (lengths / L,
  L the rod's length): the rod's ``n_x`` layers graded towards its ends and the graded layers of the
  matrix beyond them exactly as the harmonic :class:`~fem_rodmatrix.fem.axisym_short.ShortRodMesh`
  lays them out (:meth:`~fem_rodmatrix.fem.axisym_short.ShortRodMesh.for_placement`,
  :func:`fem_rodmatrix.mesh.meridian.short_rod_axial_nodes`); the butterfly holds rod cells on
  ``x0 <= x <= x0 + 1`` only, matrix cells beyond;
* static (:mod:`fem_rodmatrix.fem.solid3d_short_static`): the platens compress the matrix by a unit
  applied strain, ``K u = 0`` with the platen displacements held: the rod's axial stress
  ``sigma_xx`` and force ``N(x)``;
* buckling: ``K u = eps K_G u`` with, as the harmonic short rod, the static axial stress of the
  ROD only by default, ``K_G(u, v) = int_rod (-sigma_xx) sum_k u_{k,x} v_{k,x} dV`` (only
  sigma_xx, all three components: the harmonic model's ``pi int_rod (-sigma_xx) (U_x U'_x + V_x
  V'_x + W_x W'_x) r dr dx`` of its n = 1 field), and with ``matrix_prestress`` the matrix's
  ``int_matrix (-sigma_xx)`` too (its sigma_xx at modulus eta, ``eta (2 mu_m eps_xx + p)`` in the
  mixed form); the eigenvalue is the critical applied strain ``eps_cr``.

Buckling conditions: the solid-rod model's (:class:`~fem_rodmatrix.fem.solid3d_solidrod.SolidRod3D`)
with the rod ends held by the matrix alone unless a rod end lies on a platen: a platen the rod
does not reach takes ``matrix_ends`` over its whole face (the butterfly's part too). A rod spanning
the matrix is the solid-rod model's scene loaded by the platens instead of a uniform pre-stress.

Results: a :class:`~fem_rodmatrix.fem.axisym_short.ShortRodResult` as the harmonic short rod's
(critical applied strain, the rod's peak force ``N_max(eps_cr)``, ``f = N_max L^2 / (pi^2 E_r
I_r)``, ``f_eps = E_r A eps_cr L^2 / (pi^2 E_r I_r)``, the force profile), its BucklingResult of model
``3d``, coupling ``solid``, ends ``embedded`` when no rod end lies on a platen. Entry points:
:class:`ShortRod3D` and :func:`solve_short_rod_3d`.
"""

from __future__ import annotations

import time

import numpy as np

from ..config import RodPlacement
from ..errors import require_choice, require_integer_at_least
from ..mesh.solid_rod3d import MATRIX_CELLS, ROD_CELLS, ROD_END_X0, ROD_END_XL, AxialLayout, SolidRod3DMesh
from ..solve.case import MATRIX_END_CONSTRAINTS, Geometry
from .solid3d_solidrod import FORMULATIONS, TWIN_GAP, SolidRod3D, solid_rod_mesh

MODEL, COUPLING = "3d", "solid"


def short_rod_layout(geometry: Geometry, placement: RodPlacement, n_x: int,
                     end_size_over_a: float | None = None) -> tuple[AxialLayout, tuple, tuple, float, float]:
    """(the axial layout, the matrix's (left, right) end element counts, the rod's end grading, L_m,
    x0) of the harmonic short rod's mesh with ``n_x`` rod elements
    (:meth:`~fem_rodmatrix.fem.axisym_short.ShortRodMesh.for_placement`: graded to ``end_size_over_a``
    a at embedded rod ends, None: the default; uniform for a rod spanning the matrix). Refuses a
    placement that does not fit the rod before meshing."""
    from ..mesh.meridian import short_rod_axial_nodes
    from .axisym_short import ShortRodMesh

    length_m, start_m = placement.resolve(geometry.rod)
    scale = geometry.rod.length_m
    length, x0 = length_m / scale, start_m / scale
    x0 = 0.0 if abs(x0) < 1e-12 else x0
    if abs(x0 + 1.0 - length) < 1e-12 * length:
        length = x0 + 1.0
    mesh = ShortRodMesh.for_placement(geometry, placement, n_x, 2, 2, end_size_over_a)  # (radial counts unused)
    n_end = mesh.end_elements(x0, length - x0 - 1.0)
    grading = tuple(mesh.rod_end_grading)
    nodes = short_rod_axial_nodes(length, x0, n_x, n_end, grading)
    return AxialLayout(tuple(float(v) for v in nodes), (x0, x0 + 1.0)), tuple(n_end), grading, length_m, start_m


def short_rod_mesh_size(geometry: Geometry, placement: RodPlacement, mesh: SolidRod3DMesh | None = None,
                        end_size_over_a: float | None = None, mixed: bool = True) -> tuple[int, float]:
    """(dofs, peak memory in GB) of :class:`ShortRod3D` on ``mesh`` (default
    :func:`~fem_rodmatrix.fem.solid3d_solidrod.solid_rod_mesh`), before any meshing:
    :meth:`~fem_rodmatrix.mesh.solid_rod3d.SolidRod3DMesh.estimated_dofs` with the short rod's axial
    layers (exact) and its memory fit (one factorisation at a time: the static solve's and the
    eigensolver's come one after the other)."""
    from dataclasses import replace

    mesh = mesh or solid_rod_mesh(geometry)
    layout = short_rod_layout(geometry, placement, mesh.n_x, end_size_over_a)[0]
    layered = replace(mesh, n_x=len(layout.nodes) - 1)
    return layered.estimated_dofs(mixed), layered.estimated_memory_gb(mixed)


class ShortRod3D(SolidRod3D):
    """The assembled 3D short-rod scene (module docstring): ``prestress(eta)``,
    ``eigenpairs(eta, ends, n)``, ``result(eta, ends, n_modes)``. ``mesh``: the section's counts and
    the rod's ``n_x`` (default :func:`~fem_rodmatrix.fem.solid3d_solidrod.solid_rod_mesh`: the
    quarter for the concentric cylinder)."""

    def __init__(self, geometry: Geometry, placement: RodPlacement | None = None, mesh: SolidRod3DMesh | None = None,
                 *, end_size_over_a: float | None = None, formulation: str = "mixed", comm=None):
        from mpi4py import MPI

        from ..mesh.solid_rod3d import build_solid_rod_mesh
        from .axisym_short_static import STATIC_MATRIX_ENDS, STATIC_OUTER
        from .solid3d_short_static import StaticProblem3D

        require_choice("matrix_ends", geometry.matrix_ends, STATIC_MATRIX_ENDS)
        require_choice("outer", geometry.outer, STATIC_OUTER)
        require_choice("formulation", formulation, FORMULATIONS)
        self.placement = placement or RodPlacement()
        mesh = mesh or solid_rod_mesh(geometry)
        layout = short_rod_layout(geometry, self.placement, mesh.n_x, end_size_over_a)
        self.axial, self.n_end, self.rod_end_grading, self.matrix_length_m, self.rod_start_m = layout
        self.rod_span, self.matrix_length = self.axial.rod_span, self.axial.length
        comm = MPI.COMM_WORLD if comm is None else comm
        data = build_solid_rod_mesh(geometry.rod, geometry.matrix, mesh, comm, self.axial)
        super().__init__(geometry, mesh, formulation=formulation, comm=comm, mesh_data=data)
        self.static = StaticProblem3D(self, geometry.matrix_ends, geometry.outer)

    # -- the scene's hooks ---------------------------------------------------------------------------
    def _assemble(self) -> None:
        """The solid-rod model's A_rod and A_matrix; no uniform K_G (it follows from the static field)."""
        from ..dolfinx_compat import fem as fem_compat

        super()._assemble()
        self.k_g.destroy()
        self.k_g = None
        self.dx = fem_compat.measure_dx_tagged(self.mesh_data.mesh, 4, self.mesh_data.cell_tags)

    def _rod_pressure_dofs(self, fem3d) -> np.ndarray:
        """Owned pressure dofs on the rod's cells only: strictly inside its radius, and strictly
        inside its span or on a rod end face that lies on a platen (there no matrix cell shares them)."""
        dofs, xyz = fem3d.pressure_dofs(self.space)
        yc, zc = self.mesh_data.hole_centre
        (x0, x1), (start, end) = self.axial.rod_span, self.touches()
        x = xyz[:, 0]
        inside = (np.hypot(xyz[:, 1] - yc, xyz[:, 2] - zc) < self.a * (1 - 1e-6)) & (start | (x > x0 + 1e-9)) \
            & (end | (x < x1 - 1e-9)) & (x >= x0 - 1e-9) & (x <= x1 + 1e-9)
        return dofs[inside]

    def touches(self) -> tuple[bool, bool]:
        """Whether the rod's start / end lies on the platen x = 0 / x = L_m."""
        x0, x1 = self.axial.rod_span
        return x0 == 0.0, x1 == self.axial.length

    def constrained_faces(self, ends: str) -> list[tuple[int, tuple]]:
        """The solid-rod model's, the butterfly's face on a platen the rod does not reach held as the
        matrix's end faces."""
        faces = super().constrained_faces(ends)
        matrix_ends = MATRIX_END_CONSTRAINTS[self.geometry.matrix_ends]
        touches = dict(zip((ROD_END_X0, ROD_END_XL), self.touches()))
        return [(face, kinds if touches.get(face, True) else matrix_ends) for face, kinds in faces]

    def node_planes(self) -> np.ndarray:
        """x of the Q2 node planes: the axial nodes and their layers' midpoints."""
        x = np.asarray(self.axial.nodes)
        return np.sort(np.concatenate([x, 0.5 * (x[1:] + x[:-1])]))

    def ends_label(self, ends: str) -> str:
        """``ends`` where a rod end lies on a platen, ``embedded`` where none does."""
        return ends if any(self.touches()) else "embedded"

    # -- per eta -------------------------------------------------------------------------------------
    def prestress(self, eta: float):
        """The static solution per unit applied strain at ``eta`` (a
        :class:`~fem_rodmatrix.fem.axisym_short_static.StaticPrestress`; ``u`` the owned dofs)."""
        from .axisym_short import require_matrix_eta

        return self.static.solve(require_matrix_eta(eta))

    def geometric_stiffness(self, static, eta: float | None = None):
        """``K_G = int_rod (-sigma_xx) sum_k u_{k,x} v_{k,x}`` per unit applied strain (PETSc); with
        ``eta`` the matrix's axial pre-stress too (module docstring)."""
        import ufl

        from ..dolfinx_compat import fem as fem_compat
        from ..dolfinx_compat import fem3d
        from .solid3d_short_static import axial_stress

        w = fem3d.displacement_function(self.space, False, static.u, name="static")
        w_u, w_p = fem_compat.split_mixed(w, self.mixed)
        (u, _), (v, _) = (fem_compat.split_mixed(t, self.mixed) for t in fem_compat.trial_test(self.space))
        grad = ufl.inner(u.dx(0), v.dx(0))
        g = self.geometry
        form = -axial_stress(w_u, self.rod_modulus, g.rod.poisson) * grad * self.dx(ROD_CELLS)
        if eta is not None:
            s_m = axial_stress(w_u, float(eta), g.matrix.poisson, w_p * float(eta) if self.mixed else None)
            form = form - s_m * grad * self.dx(MATRIX_CELLS)
        return fem3d.assemble_petsc(form)

    def eigenpairs(self, eta: float, ends: str, n_pairs: int, static=None, matrix_prestress: bool = False):
        """(eps ascending: the lowest positive critical applied strains, owned dof fields (n_owned, m),
        backward errors). K_G is semi-definite only while the stress it carries is compressive
        everywhere: the pencil is solved as non-Hermitian (SLEPc GNHEP, shift-and-invert at 0) and
        the negative (tensile) eigenvalues dropped."""
        from ..solve.eigen import check_residuals
        from .solid3d_solidrod import cholesky_buckling_modes

        n_pairs = require_integer_at_least("modes", n_pairs, 1)
        static = static if static is not None else self.prestress(eta)
        k_g = self.geometric_stiffness(static, float(eta) if matrix_prestress else None)
        k_ff, g_ff, free = self.operators(eta, ends, k_g)
        pairs = cholesky_buckling_modes(k_ff, g_ff, n_pairs + 4, definite=not self.mixed, symmetric=False)
        keep = [j for j, value in enumerate(pairs.values) if value > 0][:n_pairs]
        if len(keep) < n_pairs:
            raise RuntimeError(f"short rod 3D: fewer than {n_pairs} compressive buckling modes ({pairs.values})")
        check_residuals(np.asarray(pairs.residuals)[keep])
        fields = np.zeros((self.n_owned, len(keep)))
        for col, j in enumerate(keep):
            fields[free, col] = pairs.vectors[j].getArray()
        for obj in (k_ff, g_ff, k_g, *pairs.vectors):
            obj.destroy()
        return np.asarray(pairs.values)[keep], fields, np.asarray(pairs.residuals)[keep]

    def solve_strains(self, eta: float, ends: str = "pinned", n_modes: int = 4) -> np.ndarray:
        """The lowest ``n_modes`` distinct critical applied strains (a degenerate pair once)."""
        values = self.eigenpairs(eta, ends, 2 * n_modes + 1 if self.twins else n_modes)[0]
        return np.array([values[g[0]] for g in self.distinct_groups(values)])[:n_modes]

    def solve(self, eta: float, ends: str = "pinned", n_modes: int = 4) -> np.ndarray:
        """The lowest ``n_modes`` distinct f = N_max(eps) L^2 / (pi^2 E_r I_r) (the BucklingResult's
        mode f: the rod's peak force at each critical strain; the solid-rod model's ``solve``)."""
        static = self.prestress(eta)
        values = self.eigenpairs(eta, ends, 2 * n_modes + 1 if self.twins else n_modes, static)[0]
        strains = np.array([values[g[0]] for g in self.distinct_groups(values)])[:n_modes]
        return strains * float(np.max(static.force)) / np.pi ** 2

    def result(self, eta: float, ends: str = "pinned", n_modes: int = 4, matrix_prestress: bool = False):
        """The :class:`~fem_rodmatrix.fem.axisym_short.ShortRodResult` of one solve."""
        t0 = time.perf_counter()
        n_modes = require_integer_at_least("modes", n_modes, 1)
        static = self.prestress(eta)
        n_pairs = 2 * n_modes + 1 if self.twins else n_modes
        strains, fields, residuals = self.eigenpairs(eta, ends, n_pairs, static, matrix_prestress)
        groups = self.distinct_groups(strains)[:n_modes]
        return self._result(eta, ends, static, strains, fields, residuals, groups, time.perf_counter() - t0)

    def _result(self, eta, ends, static, strains, fields, residuals, groups, wall):
        from ..result import BucklingResult
        from .axisym_short import ShortRodResult
        from .solid3d_solidrod_modes import mode_records

        require_choice("ends", ends, ("pinned", "clamped"))
        peak = float(np.max(static.force))
        modes = mode_records(self, strains * peak, fields, residuals, groups, ends if any(self.touches()) else
                             "pinned", TWIN_GAP)
        g = self.geometry
        mesh = {**self.mesh_spec.as_dict(), "rod_theory": "solid", "cells": self.mesh_data.num_cells,
                "cell_type": "hexahedron", "degree": 2, "formulation": self.formulation,
                "rod_offset_m": g.matrix.rod_offset_m, "matrix_shape": g.matrix.shape, "n_end": list(self.n_end),
                "rod_end_grading": list(self.rod_end_grading), "axial_layers": len(self.axial.nodes) - 1,
                "matrix_length_m": self.matrix_length_m, "rod_start_m": self.rod_start_m}
        buckling = BucklingResult(model=MODEL, coupling=COUPLING, eta=float(eta), ends=self.ends_label(ends),
                                  outer=g.outer, matrix_ends=g.matrix_ends, modes=modes, dofs=int(self.n_all),
                                  wall_time_s=wall, residual_max=float(np.max(residuals)), solver="full", rod=g.rod,
                                  matrix=g.matrix, mesh=tuple(sorted(mesh.items())),
                                  timings_s=(("static_and_eigen", wall),), prepare_time_s=self.prepare_time_s)
        out = ShortRodResult(buckling=buckling, strains=tuple(float(strains[gr[0]]) for gr in groups),
                             placement=(self.matrix_length_m, self.rod_start_m), static=static,
                             axial_stiffness=self.rod_modulus * np.pi * self.a ** 2, rod_start=self.rod_span[0])
        return out.with_strain_warning()


def solve_short_rod_3d(geometry: Geometry, placement: RodPlacement, eta: float, ends: str = "pinned",
                       mesh: SolidRod3DMesh | None = None, n_modes: int = 4, *, formulation: str = "mixed",
                       end_size_over_a: float | None = None, matrix_prestress: bool = False, comm=None):
    """A rod shorter than the matrix in the 3D solid-rod model (module docstring): the static
    platen compression, then the buckling strains; ``eta = E_m L^4 / (E_r I_r)``, L the rod's
    length. Returns a :class:`~fem_rodmatrix.fem.axisym_short.ShortRodResult`. Refusals (one
    ParameterError each, before meshing): eta <= 0, ends, modes < 1, formulation, matrix_ends not
    sliding/glued, the placement (``matrix_length_m``, ``rod_start_m``), ``rod_end_size_over_a`` < 0
    or a grading that does not fit ``n_x``; then the mesh's (rod_positions_m set, a quarter section
    of a scene without its mirror planes)."""
    from .axisym_short import require_matrix_eta

    require_matrix_eta(eta)
    require_choice("ends", ends, ("pinned", "clamped"))
    require_integer_at_least("modes", n_modes, 1)
    model = ShortRod3D(geometry, placement, mesh, end_size_over_a=end_size_over_a, formulation=formulation,
                       comm=comm)
    return model.result(eta, ends, n_modes, matrix_prestress)
