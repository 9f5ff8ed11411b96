r"""Solid-rod reference of the 3D model (issue 14): the rod meshed as an elastic solid bonded to the
matrix (shared nodes), no beam theory at all; the 3D counterpart of
:mod:`fem_rodmatrix.fem.axisym_solid` for any one-rod scene (concentric or offset rod, cylinder or
block).

Dimensionless as everywhere (lengths / L): the rod (Young's modulus ``E_r = 4 / (pi a^4)``, so that
``E_r I_r = 1``, Poisson ratio nu_r) and the matrix (Young's modulus eta, nu_m) on the mesh of
:func:`fem_rodmatrix.mesh.solid_rod3d.build_solid_rod_mesh`; Q2 displacements in both (one
continuous field: bonded). ``K = E_r A_rod + eta A_matrix`` with ``A(u, v) = int 2 mu eps(u):eps(v)
+ lam div u div v`` at unit Young's modulus.

Load: a uniform uniaxial compressive pre-stress ``sigma_xx = -P / (pi a^2)`` in the rod only (the
matrix unstressed); its geometric stiffness at P = 1 is
``K_G(u, v) = (1 / (pi a^2)) int_rod sum_k u_{k,x} v_{k,x} dV`` (all three components). Buckling:
``K u = lambda K_G u``, ``lambda = P L^2 / (E_r I_r) = pi^2 f``; the lowest finite eigenvalues by
SLEPc shift-and-invert at 0 (MUMPS LU, :func:`fem_rodmatrix.solve.eigen.slepc_buckling_modes`).

Boundary conditions (those of the harmonic solid-rod model and of the 3D model): rod end faces
``pinned`` (u_y = u_z = 0: the section is held laterally, free to rotate) or ``clamped`` (u = 0);
matrix end faces ``sliding`` (u_y = u_z = 0) / ``glued`` (u = 0) / ``free``; outer surface
``sleeve`` (u_y = u_z = 0) / ``fixed`` / ``free``. Where nothing holds u_x (pinned rod, matrix ends
not glued, outer surface not fixed) the rigid axial translation is a null vector of both K and K_G:
one u_x dof on a rod end face is held, which picks a representative of every mode without changing
any eigenvalue (the held dof's subspace is a complement of the translation).

Formulation: ``mixed`` (the default, as the 3D model's): Taylor--Hood Q2/Q1 in the matrix,
``int 2 mu eps:eps + p div v + q div u - p q / lam`` (eliminating p = lam div u gives the
displacement form back), free of volumetric locking as nu_m -> 1/2; the rod stays
displacement-only and the pressure dofs strictly inside it are held (the rod's form has none);
or ``displacement``: Q2 in both materials (the harmonic solid-rod model's choice, where 48
radial layers hide its locking). On the section meshes this
model can afford the displacement form locks at nu_m = 0.49: on 12 elements around, f_1 / f_2 are
1.1e-3 / 3.4e-3 too stiff, the mixed form 1.5e-4 / 3.5e-4 (docs/solid_rod3d.md; at nu_m = 0.45
the displacement form's section error is still 4x the mixed one's).

Entry points: :class:`SolidRod3D` (``solve(eta, ends)``: f of the distinct modes; ``result``: a
:class:`~fem_rodmatrix.result.BucklingResult`) and :func:`solve_solid_rod_3d`.
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import ParameterError, require_choice, require_integer_at_least
from ..mesh.groups import Group
from ..mesh.solid_rod3d import (MATRIX_CELLS, MIRROR_Y0, MIRROR_Z0, ROD_CELLS, ROD_END_X0, ROD_END_XL,
                                 SolidRod3DMesh)
from ..solve.case import AXIAL, LATERAL, MATRIX_END_CONSTRAINTS, OUTER_CONSTRAINTS, Geometry

MODEL, COUPLING = "3d", "solid"
X_, Y_, Z_ = 0, 1, 2
_COMPONENTS = {LATERAL: (Y_, Z_), AXIAL: (X_,)}
#: the quarter section's mirror conditions: the y-plane family of the concentric scene (u_y even in
#: y and z; u_x, u_z odd in y; u_z odd in z)
_MIRRORS = ((MIRROR_Y0, (X_, Z_)), (MIRROR_Z0, (Z_,)))
#: relative eigenvalue gap below which two eigenpairs of a quarter-turn symmetric scene are one
#: degenerate (y/z) pair: the butterfly O-grid's 90-degree symmetry splits pairs by < 1e-8 (measured)
TWIN_GAP = 1e-6


def require_solid_eta(eta) -> float:
    """eta as :func:`fem_rodmatrix.config.require_eta`, and > 0 (at eta = 0 the matrix has no
    stiffness: its dofs are singular)."""
    from ..config import require_eta

    x = require_eta(eta)
    if x <= 0.0:
        raise ParameterError("eta", eta, "> 0 for the solid-rod 3D model (at eta = 0 the matrix dofs are "
                             "singular; take a tiny eta such as 1e-9 for a bare rod)")
    return x


FORMULATIONS = ("displacement", "mixed")


def _elastic_density(u, v, nu: float, pressures=None):
    """``2 mu eps(u):eps(v) + lam div u div v`` at unit Young's modulus; with ``pressures = (p, q)``
    the mixed form ``2 mu eps(u):eps(v) + p div v + q div u - p q / lam``."""
    import ufl

    mu, lam = 1.0 / (2.0 * (1.0 + nu)), nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    shear = 2.0 * mu * ufl.inner(ufl.sym(ufl.grad(u)), ufl.sym(ufl.grad(v)))
    if pressures is None:
        return shear + lam * ufl.div(u) * ufl.div(v)
    p, q = pressures
    return shear + p * ufl.div(v) + q * ufl.div(u) - p * q / lam


class SolidRod3D:
    """The assembled solid-rod problem of one geometry (module docstring)."""

    def __init__(self, geometry: Geometry, mesh: SolidRod3DMesh | None = None, *, formulation: str = "mixed",
                 comm=None, mesh_data=None):
        from mpi4py import MPI

        from ..mesh.solid_rod3d import build_solid_rod_mesh

        t0 = time.perf_counter()
        require_choice("formulation", formulation, FORMULATIONS)
        self.geometry, self.formulation, self.mixed = geometry, formulation, formulation == "mixed"
        self.comm = MPI.COMM_WORLD if comm is None else comm
        if geometry.matrix.rod_positions_m is not None:
            raise ParameterError("rod_positions_m", geometry.matrix.rod_positions_m,
                                 "unset for coupling solid in model 3d (one rod: the rod's own solid mesh)")
        self.mesh_data = mesh_data or build_solid_rod_mesh(geometry.rod, geometry.matrix, mesh, self.comm)
        self.mesh_spec = self.mesh_data.spec
        self.quarter = self.mesh_spec.section == "quarter"
        #: whether the eigenpairs come as degenerate y/z pairs (the full concentric section)
        self.twins = geometry.matrix.quarter_turn_symmetric and not self.quarter
        self.a = self.mesh_data.hole_radius
        self.rod_modulus = 4.0 / (np.pi * self.a ** 4)
        self.timings = {"mesh": self.mesh_data.build_seconds}
        t1 = time.perf_counter()
        self._assemble()
        self._locate()
        self.timings["assembly"] = time.perf_counter() - t1
        self.prepare_time_s = time.perf_counter() - t0

    def _assemble(self) -> None:
        """``A_rod``, ``A_matrix`` (unit Young's modulus) and ``K_G`` (P = 1) as PETSc matrices."""
        import ufl

        from ..dolfinx_compat import fem as fem_compat
        from ..dolfinx_compat import fem3d

        mesh = self.mesh_data.mesh
        self.space = fem3d.solid_space(mesh, 2, self.mixed)
        dx = fem_compat.measure_dx_tagged(mesh, 4, self.mesh_data.cell_tags)
        (u, p), (v, q) = (fem_compat.split_mixed(w, self.mixed) for w in fem_compat.trial_test(self.space))
        g = self.geometry
        self.a_rod = fem3d.assemble_petsc(_elastic_density(u, v, g.rod.poisson) * dx(ROD_CELLS))
        pressures = (p, q) if self.mixed else None
        self.a_matrix = fem3d.assemble_petsc(_elastic_density(u, v, g.matrix.poisson, pressures) * dx(MATRIX_CELLS))
        area = np.pi * self.a ** 2
        self.k_g = fem3d.assemble_petsc((1.0 / area) * ufl.inner(u.dx(0), v.dx(0)) * dx(ROD_CELLS))

    def _locate(self) -> None:
        """``dofs_on[(group, component)]``: owned dofs (local rows) of each boundary face; the owned
        dofs of every component with their coordinates."""
        from ..dolfinx_compat import fem3d

        mesh, tags = self.mesh_data.mesh, self.mesh_data.facet_tags
        fdim = mesh.topology.dim - 1
        self.dofs_on = {}
        for group in (int(Group.END_X0), int(Group.END_XL), int(Group.OUTER), ROD_END_X0, ROD_END_XL, MIRROR_Y0,
                      MIRROR_Z0):
            facets = np.asarray(tags.find(group), dtype=np.int32)
            for c in (X_, Y_, Z_):
                self.dofs_on[group, c] = fem3d.component_dofs(self.space, self.mixed, c, fdim, facets)
        self.all_dofs = {c: fem3d.component_dofs(self.space, self.mixed, c) for c in (X_, Y_, Z_)}
        self.rod_pressure_dofs = self._rod_pressure_dofs(fem3d) if self.mixed else np.zeros(0, dtype=np.int64)
        self.n_owned = fem3d.owned_dof_count(self.space)
        self.offset = fem3d.owned_global_offset(self.space)
        self.n_all = fem3d.global_dof_count(self.space)

    def _rod_pressure_dofs(self, fem3d) -> np.ndarray:
        """Owned pressure dofs strictly inside the rod (the rod's form has no pressure)."""
        dofs, xyz = fem3d.pressure_dofs(self.space)
        yc, zc = self.mesh_data.hole_centre
        return dofs[np.hypot(xyz[:, 1] - yc, xyz[:, 2] - zc) < self.a * (1 - 1e-6)]

    def held(self, ends: str) -> np.ndarray:
        """Owned dofs held at zero by the rod ends, the matrix ends, the outer surface, the pressure dofs
        inside the rod (mixed), and one u_x
        dof of a rod end face where nothing else holds the axial translation (module docstring); on the
        quarter section the mirror conditions of :data:`_MIRRORS` (u_x = u_z = 0 on y = 0 holds the
        translation)."""
        faces = self.constrained_faces(ends)
        held = [self.dofs_on[face, c][0] for face, kinds in faces for k in kinds for c in _COMPONENTS[k]]
        held.append(self.rod_pressure_dofs)
        if self.quarter:
            held += [self.dofs_on[face, c][0] for face, components in _MIRRORS for c in components]
        elif not any(AXIAL in kinds for _, kinds in faces):
            held.append(self._one_axial_dof())
        return np.unique(np.concatenate(held)).astype(np.int64)

    def constrained_faces(self, ends: str) -> list[tuple[int, tuple]]:
        """(facet tag, component kinds held) of the buckling problem: the rod's end faces by ``ends``,
        the matrix's end faces by ``matrix_ends``, the outer surface by ``outer``."""
        require_choice("ends", ends, ("pinned", "clamped"))
        g = self.geometry
        rod = (LATERAL, AXIAL) if ends == "clamped" else (LATERAL,)
        matrix_ends = MATRIX_END_CONSTRAINTS[g.matrix_ends]
        return [(ROD_END_X0, rod), (ROD_END_XL, rod), (int(Group.END_X0), matrix_ends),
                (int(Group.END_XL), matrix_ends), (int(Group.OUTER), OUTER_CONSTRAINTS[g.outer])]

    #: the rod's span along x (lengths / L): the whole matrix here, a part of it for a short rod
    rod_span = (0.0, 1.0)

    def node_planes(self) -> np.ndarray:
        """x of the Q2 node planes (all ranks): 2 n_x + 1 uniform ones on [0, 1]."""
        return np.linspace(0.0, 1.0, 2 * self.mesh_spec.n_x + 1)

    def _one_axial_dof(self) -> np.ndarray:
        """The first u_x dof of the rod's x = 0 face on the lowest rank that owns one (collective)."""
        dofs = self.dofs_on[ROD_END_X0, X_][0]
        owners = self.comm.allgather(int(dofs.size > 0))
        first = owners.index(1)
        return dofs[:1] if self.comm.rank == first else dofs[:0]

    def stiffness(self, eta: float):
        """``K = E_r A_rod + eta A_matrix`` (a new PETSc matrix)."""
        from petsc4py import PETSc

        k = self.a_rod.copy()
        k.scale(self.rod_modulus)
        k.axpy(require_solid_eta(eta), self.a_matrix, structure=PETSc.Mat.Structure.DIFFERENT_NONZERO_PATTERN)
        return k

    def operators(self, eta: float, ends: str, k_g=None):
        """``(K_ff, K_G,ff, free)``: the pencil on the free dofs (PETSc) and their owned local indices;
        ``k_g`` (default: the uniform pre-stress's) the geometric stiffness."""
        from petsc4py import PETSc

        eta = require_solid_eta(eta)
        mask = np.ones(self.n_owned, dtype=bool)
        mask[self.held(ends)] = False
        free = np.flatnonzero(mask)
        k = self.stiffness(eta)
        index = PETSc.IS().createGeneral((free + self.offset).astype(PETSc.IntType), comm=self.comm)
        k_ff = k.createSubMatrix(index, index)
        g_ff = (self.k_g if k_g is None else k_g).createSubMatrix(index, index)
        k.destroy()
        index.destroy()
        return k_ff, g_ff, free

    def eigenpairs(self, eta: float, ends: str, n_pairs: int):
        """(lambda ascending, owned dof fields (n_owned, m), backward errors) of the ``n_pairs``
        lowest eigenpairs (every member of a degenerate pair counts)."""
        from ..solve.eigen import check_residuals

        n_pairs = require_integer_at_least("modes", n_pairs, 1)
        k_ff, g_ff, free = self.operators(eta, ends)
        pairs = cholesky_buckling_modes(k_ff, g_ff, n_pairs, definite=not self.mixed)
        check_residuals(pairs.residuals)
        fields = np.zeros((self.n_owned, len(pairs.vectors)))
        for j, vec in enumerate(pairs.vectors):
            fields[free, j] = vec.getArray()
        for obj in (k_ff, g_ff, *pairs.vectors):
            obj.destroy()
        return np.asarray(pairs.values), fields, np.asarray(pairs.residuals)

    def distinct_groups(self, values: np.ndarray) -> list[list[int]]:
        """Indices of the eigenpairs grouped into distinct modes: in a quarter-turn symmetric scene
        neighbours within :data:`TWIN_GAP` are one degenerate pair, elsewhere each pair is its own."""
        twins = self.twins
        groups = []
        for j, v in enumerate(values):
            if twins and groups and len(groups[-1]) == 1 and (v - values[groups[-1][0]]) < TWIN_GAP * v:
                groups[-1].append(j)
            else:
                groups.append([j])
        return groups

    def solve(self, eta: float, ends: str, n_modes: int = 4) -> np.ndarray:
        """The lowest ``n_modes`` distinct critical forces f = lambda / pi^2 (a degenerate pair once)."""
        n_modes = require_integer_at_least("modes", n_modes, 1)
        values, _, _ = self.eigenpairs(eta, ends, 2 * n_modes + 1 if self.twins else n_modes)
        f = np.array([values[g[0]] for g in self.distinct_groups(values)]) / np.pi ** 2
        return f[:n_modes]

    def result(self, eta: float, ends: str, n_modes: int = 4):
        """A :class:`~fem_rodmatrix.result.BucklingResult` (model 3d, coupling solid), modes labelled
        by the rod's mean lateral deflection (:mod:`fem_rodmatrix.fem.solid3d_solidrod_modes`)."""
        from ..result import BucklingResult
        from .solid3d_solidrod_modes import mode_records

        t0 = time.perf_counter()
        n_modes = require_integer_at_least("modes", n_modes, 1)
        values, fields, residuals = self.eigenpairs(eta, ends, 2 * n_modes + 1 if self.twins else n_modes)
        groups = self.distinct_groups(values)[:n_modes]
        modes = mode_records(self, values, fields, residuals, groups, ends, TWIN_GAP)
        wall = time.perf_counter() - t0
        g, m = self.geometry, self.mesh_spec
        mesh = tuple(sorted({**m.as_dict(), "rod_theory": "solid", "cells": self.mesh_data.num_cells,
                             "cell_type": "hexahedron", "degree": 2, "formulation": self.formulation,
                             "rod_offset_m": g.matrix.rod_offset_m, "matrix_shape": g.matrix.shape}.items()))
        return BucklingResult(model=MODEL, coupling=COUPLING, eta=float(eta), ends=ends, outer=g.outer,
                              matrix_ends=g.matrix_ends, modes=modes, dofs=int(self.n_all), wall_time_s=wall,
                              residual_max=float(np.max(residuals)), solver="full", rod=g.rod, matrix=g.matrix,
                              mesh=mesh, timings_s=(("eigen", wall),), prepare_time_s=self.prepare_time_s)


def cholesky_buckling_modes(k, kg, n_modes: int, tol: float = 1e-12, definite: bool = True,
                            symmetric: bool = True):
    """:func:`fem_rodmatrix.solve.eigen.slepc_buckling_modes` with a MUMPS Cholesky factorisation of
    the SPD K instead of LU (measured on 54k dofs: factorisation 5.6 s against 9.0 s, half the
    factor's memory); ``definite=False`` (the mixed form's indefinite K): MUMPS LDL^T. The same
    EPS, checks and backward errors; ``symmetric=False``: the non-Hermitian EPS (GNHEP), for a K_G
    that need not be semi-definite (the short rod's)."""
    from petsc4py import PETSc

    from ..solve import eigen
    from ..solve.factorize import check_mumps

    k.setOption(PETSc.Mat.Option.SYMMETRIC, True)
    k.setOption(PETSc.Mat.Option.SPD, bool(definite))
    eps, pc = eigen._shift_invert_eps(k, kg, n_modes, tol, 500, symmetric)
    pc.setType(PETSc.PC.Type.CHOLESKY)
    pc.setFactorSolverType("mumps")
    eps.solve()
    check_mumps(pc.getFactorMatrix())
    values, vectors = eigen._converged_pairs(eps, k)
    eps.destroy()
    order = np.argsort(values)[:n_modes]
    values, vectors = np.asarray(values, dtype=float)[order], [vectors[i] for i in order]
    return eigen.EigenPairs(values, vectors, eigen._backward_errors(k, kg, values, vectors))


def solid_rod_mesh(geometry: Geometry, symmetry: str = "auto", **counts) -> SolidRod3DMesh:
    """The mesh of ``counts`` (:class:`~fem_rodmatrix.mesh.solid_rod3d.SolidRod3DMesh` fields) with
    its section: ``symmetry="auto"`` meshes the concentric cylinder's quarter (the y-plane family:
    every lateral pair once, ~3.5x fewer dofs and ~10x faster, docs/solid_rod3d.md), every other
    scene and ``"off"`` the full section."""
    require_choice("symmetry", symmetry, ("auto", "off"))
    quarter = symmetry == "auto" and geometry.matrix.axisymmetric
    return SolidRod3DMesh(**counts, section="quarter" if quarter else "full")


def solve_solid_rod_3d(geometry: Geometry, eta: float, ends: str = "pinned", mesh: SolidRod3DMesh | None = None,
                       n_modes: int = 4, formulation: str = "mixed", comm=None):
    """One solve of the solid-rod 3D model (module docstring): a BucklingResult whose modes are the
    lowest ``n_modes`` distinct ones (a concentric scene's degenerate pair once); ``mesh`` default:
    :func:`solid_rod_mesh` of the geometry with the default counts."""
    require_solid_eta(eta)
    require_choice("ends", ends, ("pinned", "clamped"))
    require_integer_at_least("modes", n_modes, 1)
    require_choice("formulation", formulation, FORMULATIONS)
    mesh = mesh or solid_rod_mesh(geometry)
    return SolidRod3D(geometry, mesh, formulation=formulation, comm=comm).result(eta, ends, n_modes)
