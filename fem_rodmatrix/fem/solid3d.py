r"""3D solid buckling model: the matrix cylinder as 3D elasticity, the rod as a two-plane Hermite beam.

docs/theory.md sections 3-4, issue 4. Dimensionless units throughout: lengths / L (the mesh of
:func:`fem_rodmatrix.mesh.build_mesh` is already scaled), rod bending stiffness 1, matrix Young's
modulus ``eta = E_m L^4 / (E_r I_r)`` (Su et al. 2014, eq 1), eigenvalue ``lambda = pi^2 f``.

Matrix. Small-strain isotropic elasticity at unit Young's modulus, ``a(u, v) = int 2 mu eps:eps +
lam div u div v`` (P2 tetrahedra or Q2 hexahedra), or the mixed Taylor--Hood form (P2/P1, Q2/Q1)
for nu -> 1/2 (:func:`fem_rodmatrix.dolfinx_compat.fem3d.elasticity_form`). The matrix stiffness is
``eta A``. The pre-stress of the matrix from the overall axial compression (~ eps_cr E_m with
eps_cr ~ 1e-4) is neglected: its geometric stiffness is O(eps_cr) relative to the matrix's own.

Rod. Euler--Bernoulli, Hermite cubic, in the two lateral planes y and z, dofs
``q = [w_y, w_y', ... | w_z, w_z', ...]`` (:func:`fem_rodmatrix.rod.two_planes`):
``K_rod = int w_y''^2 + w_z''^2``, ``K_G = int w_y'^2 + w_z'^2`` (unit compressive force).
Buckling pencil: ``(K_rod + eta S_1) q = lambda K_G q`` (condensed) or the full FE pencil.
With ``rod_theory="timoshenko"`` (docs/rod_theory.md sections 1 and 9) each plane is a
:class:`~fem_rodmatrix.rod.timoshenko.TimoshenkoBeam`, dofs ``[w, psi]`` per node (the section
rotation ``psi`` in place of the slope): ``K_rod = int psi'^2 + (1/phi) int (w' - psi)^2`` per
plane, ``K_G = int w'^2 + (a^2/4) int psi'^2`` (with the section term), semi-definite on ``psi``
(the inverted pencil); the section is tied through ``psi`` (below).

Scenes (docs/scenes.md): the matrix is the cylinder r <= R or a block |y| <= W_y, |z| <= W_z; the
rod's centre is on the axis or at (e, 0) (``MatrixSpec.rod_offset_m``), or several rods stand at given
centres (``MatrixSpec.rod_positions_m``), each a two-plane beam with its own ends: rod dofs
``[rod 0: y | z, rod 1: y | z, ...]``, ``K_rod`` and ``K_G`` block-diagonal (each rod carries the
compressive force f). Only a scene that a quarter turn maps onto itself has y/z twins.

Coupling (a prolongation ``u_tied = T q``, never a penalty):

* ``surface`` (resolved radius): every displacement dof on a hole of radius a/L about (y_k, z_k)
  follows rod k's rigid section, ``u_y = w_y(x)``, ``u_z = w_z(x)``,
  ``u_x = -((y - y_k) w_y'(x) + (z - z_k) w_z'(x))`` (plane sections normal to the deflected axis),
  evaluated at the dof's own coordinates; the Timoshenko rod's section rotates by its own rotation,
  ``u_x = -((y - y_k) psi_y(x) + (z - z_k) psi_z(x))`` (plane, no longer normal to the axis).
* ``line`` (Abaqus *EMBEDDED style): the axis line is a chain of mesh edges; every P2 dof on it
  (vertices and edge midpoints) has ``u_y = w_y(x)``, ``u_z = w_z(x)``, and ``u_x = 0`` (the
  lateral modes are odd in the lateral coordinate, so this only removes the axial rigid motion).
  A line load in 3D elasticity has a logarithmic singularity: the stiffness the rod feels depends
  on the element size at the line and does NOT converge under refinement (measured in
  tests/test_solid3d.py and benchmarks/bench_solid3d.py).

Boundary conditions (shared names, :mod:`fem_rodmatrix.solve.case`): matrix end faces ``sliding``
(u_y = u_z = 0) / ``glued`` (u = 0) / ``free``; outer surface ``free`` / ``sleeve`` (u_y = u_z = 0,
i.e. u_r = u_theta = 0) / ``fixed``; rod ends ``pinned`` / ``clamped`` on the beam dofs. Where a
tied dof lies on a face with a condition, the tie wins.

Partition (dofs at eta = 1): ``f`` free matrix dofs, ``t`` tied dofs, Dirichlet dofs removed:
``K_ff = A_ff``, ``K_fr = A_ft T``, ``K_rr = T^T A_tt T`` (only ``T``, so ``K_fr`` and ``K_rr``,
depend on the rod theory: :meth:`Solid3DDiscretisation.with_rod_theory` keeps ``K_ff``); then
:class:`fem_rodmatrix.solve.condensation.Condensation` gives ``S_1 = K_rr - K_rf K_ff^{-1} K_fr``,
which depends neither on eta nor on the rod end conditions: one factorisation serves a sweep and
both end conditions. The full path (:func:`fem_rodmatrix.solve.condensation.full_system` + SLEPc
shift-and-invert) solves the same pencil without condensation; the two agree to round-off.

Entry points: :class:`Solid3DDiscretisation` (what this model supplies to the core,
:mod:`fem_rodmatrix.core`), :func:`prepare_model` (alias ``Solid3DModel``: a prepared model whose
``.solve(eta, ends)`` costs one dense eigensolve), :func:`prepare` / :func:`mesh_spec` (the registry's
entry, :mod:`fem_rodmatrix.models`), :func:`solve_buckling` and :func:`mesh_spec_3d` (the named mesh
levels with the far field scaled to wide matrices).

Why the defaults are what they are (formulation, condensation space, participation forms, line
coupling drift, surface convergence) is measured in docs/benchmarks.md, "3D model: measured choices".
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from ..core import Blocks, OuterForms, PreparedModel
from ..core.envelope import Attempt
from ..core.prepared import BASES, Solution, ritz_basis  # noqa: F401  (ritz_basis: part of this module's API)
from ..core.stages import max_time, report_stage
from ..errors import ParameterError, require_choice
from ..mesh.groups import Group
from ..mesh.spec import MeshSpec, ring_order
from ..models import ROD_THEORIES
from ..post.ring_modes import merge_pair_records, span_rod_amplitudes
from ..result import BucklingResult, mode_records
from ..rod.beam import HermiteBeam, two_planes
from ..rod.timoshenko import TimoshenkoBeam
from ..solve.case import AXIAL, LATERAL, BucklingCase, Geometry, SolverSpec, as_geometry, constrained_faces
from .symmetry3d import SymmetryReduction, TwinCondensation

MODEL = "3d"
FORMULATIONS = ("displacement", "mixed")
# BASES (core.prepared): every rod dof, or a Ritz basis of bare-beam modes; measured in
# benchmarks/bench_solid3d.py, ``rod-dofs`` is the default (see there).
X_, Y_, Z_ = 0, 1, 2
#: (relative eigenvalue gap, span residual) below which two pairs are one y/z twin
TWIN_TOL_STRUCTURED = (1e-3, 1e-2)
TWIN_TOL_UNSTRUCTURED = (5e-2, 0.5)
NO_TWINS = (0.0, 0.0)
_COMPONENTS = {LATERAL: (Y_, Z_), AXIAL: (X_,)}
#: measured (eta = 1e5, sleeve, pinned): line f_cr 70.50 coarse / 63.18 default against surface 63.36 coarse
LINE_COUPLING_WARNING = (
    "line coupling: its loads drift with the element size at the line (a line force in 3D is "
    "logarithmically singular; f_cr falls ~10 % per halving of the element size and does not converge: at "
    "eta = 1e5 the coarse level is 11 % above the surface coupling); use coupling surface for converged "
    "values (README, docs/theory.md section 3.3)")


#: below this relative gap the two lowest modes of several rods may be one mesh-split pair (warned)
SPLIT_PAIR_GAP = 2e-3


def _comm_default(comm):
    if comm is None:
        from mpi4py import MPI

        return MPI.COMM_WORLD
    return comm


def beam_nodes(mesh_data) -> np.ndarray:
    """Rod nodes of the beam: the axis vertices (``line``), the axial layers (structured
    ``surface``) or, for an unstructured hole mesh, uniform nodes at the axial element size."""
    x = np.asarray(mesh_data.rod_node_x, dtype=float)
    if x.size >= 2:
        return x
    return np.linspace(0.0, 1.0, int(mesh_data.sizes.axial_layers) + 1)


@dataclass
class _Partition:
    """Dof bookkeeping of one rank (local = owned rows of the assembled matrix)."""

    free: np.ndarray  # owned local dofs that are free matrix unknowns (sorted)
    tied: np.ndarray  # owned local dofs tied to the rod (sorted)
    t_local: sp.csr_matrix  # rows of T for ``tied`` (shape (len(tied), n_rod_dofs))
    dirichlet: np.ndarray  # owned local dofs fixed to zero
    n_free_global: int
    n_tied_global: int


class Solid3DDiscretisation:
    """The 3D model of one geometry as a :class:`~fem_rodmatrix.core.Discretisation`: mesh,
    assembly at eta = 1, the tie to the two-plane beam and the dof partition.

    Parameters
    ----------
    geometry : Geometry
    mesh : MeshSpec
        Mesh parameters; ``mesh.coupling`` selects ``surface`` or ``line``
        (:func:`fem_rodmatrix.mesh.mesh_spec_for_level`). Default: ``MeshSpec()`` (surface).
    formulation : {"mixed", "displacement"}
        ``mixed`` (default): Taylor--Hood u-p, P2/P1 or Q2/Q1 (free of volumetric locking as
        nu -> 1/2; indefinite K_ff, factorised by MUMPS LDL^T); ``displacement``: P2/Q2 only. At the
        paper's nu = 0.495 the displacement form locks: on the coarse structured mesh (R = 1 cm,
        sleeve) K_eff(n = 1..4) is 3-4 % too stiff against the exact K(q), the mixed form 0.3 %
        (same mesh, ~5 % more dofs, ~30 % more factorisation time).
    degree : int
        Displacement degree (2).
    comm : MPI communicator (default COMM_WORLD); every rank must construct the model.
    mesh_data : MeshData, optional
        An already built mesh of this geometry (skips the mesh stage).
    rod_theory : {"euler-bernoulli", "timoshenko"}
        ``timoshenko``: the shear-deformable rod (Cowper kappa of a solid circle, ``G_r`` from
        ``geometry.rod.poisson``), tied through its section rotation, K_G with the section term;
        :meth:`with_rod_theory` switches a built model without touching K_ff.
    """

    name = MODEL
    refuses_full_at_zero_eta = True
    #: the part of the section meshed (:data:`fem_rodmatrix.mesh.geometry.SECTIONS`); the
    #: symmetry-reduced model (:mod:`fem_rodmatrix.fem.symmetry3d`) meshes a quarter or a half
    section = "full"

    def __init__(self, geometry: Geometry, mesh: MeshSpec | None = None, *, formulation: str = "mixed",
                 degree: int = 2, comm=None, mesh_data=None, use_cache: bool = True,
                 rod_theory: str = "euler-bernoulli"):
        from ..dolfinx_compat import fem3d as fem_compat
        from ..solve.resolution import check_formulation

        require_choice("formulation", formulation, FORMULATIONS)
        self.rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES)
        check_formulation(formulation, geometry.matrix.poisson)
        if degree not in (1, 2, 3) or isinstance(degree, bool):
            raise ParameterError("degree", degree, "1, 2 or 3")
        if formulation == "mixed" and degree < 2:
            raise ParameterError("degree", degree, ">= 2 with the mixed formulation")
        self.geometry = geometry
        self.mesh_spec = mesh or MeshSpec()
        self.coupling = self.mesh_spec.coupling
        if self.coupling == "line" and geometry.matrix_ends == "free" and geometry.outer == "free":
            raise ParameterError(
                "matrix_ends", geometry.matrix_ends,
                "sliding or glued with line coupling and a free outer surface (with free ends and a "
                "free outer surface nothing holds the rotation of the matrix about the rod axis: a "
                "line has no torsional grip; use coupling surface, or hold an end or the outer surface)")
        self.comm = _comm_default(comm)
        self.formulation, self.mixed, self.degree = formulation, formulation == "mixed", degree
        self.timings = {}
        self._mesh_and_assembly(fem_compat, mesh_data, use_cache)
        t0 = time.perf_counter()
        #: rod centres (y, z) / L; rod k's dofs are [w_y | w_z] at 2 k n_b .. 2 (k + 1) n_b
        self.rod_centres = np.array(geometry.matrix.rod_centres_m) / geometry.rod.length_m
        self.n_rods = len(self.rod_centres)
        self.planes = 2 * self.n_rods  # two lateral planes per rod
        self._build_rod()
        self._locate(fem_compat)
        self.outer_evaluation, outer_rows = self._outer_lateral_rows()
        self.blocks = self._blocks(outer_rows)
        self.timings["constraints"] = max_time(self.comm, t0)

    def _build_rod(self) -> None:
        r"""``beam``, ``k_rod``, ``k_g`` of ``rod_theory`` on the axis nodes (:func:`beam_nodes`), block
        diagonal over the rods' planes ``[rod 0: y | z, rod 1: ...]``. Per plane, Euler--Bernoulli:
        ``K_rod = int w''^2``, ``K_G = int w'^2``; Timoshenko (dofs ``[w, psi]``, ``phi = E_r I_r /
        (kappa G_r A L^2)``, Cowper kappa): ``K_rod = int psi'^2 + (1/phi) int (w' - psi)^2``,
        ``K_G = int w'^2 + (a^2 / 4) int psi'^2`` (Engesser plus the axial stress on the tilting
        section, docs/rod_theory.md section 1)."""
        nodes = beam_nodes(self.mesh_data)
        if self.rod_theory == "euler-bernoulli":
            self.beam = HermiteBeam(nodes)
            k_g = self.beam.geometric_stiffness()
        else:
            rod = self.geometry.rod
            self.beam = TimoshenkoBeam.solid_circle(nodes, rod.length_m, rod.radius_m, rod.poisson)
            k_g = self.beam.geometric_stiffness(section_term=True)
        self.k_rod = sp.block_diag([two_planes(self.beam.stiffness())] * self.n_rods, format="csr")
        self.k_g = sp.block_diag([two_planes(k_g)] * self.n_rods, format="csr")
        self.n_rod_dofs = self.k_rod.shape[0]

    def _mesh_and_assembly(self, fem_compat, mesh_data, use_cache: bool) -> None:
        """Mesh (built or given) and the matrix stiffness at unit Young's modulus (PETSc)."""
        from ..mesh import build_mesh

        t0 = time.perf_counter()
        if mesh_data is None:
            mesh_data = build_mesh(self.geometry.rod, self.geometry.matrix, self.mesh_spec, self.comm,
                                   use_cache=use_cache, section=self.section)
        self.mesh_data = mesh_data
        self.timings["mesh"] = max_time(self.comm, t0)
        report_stage("mesh", self.timings["mesh"], f"{mesh_data.stats.num_cells} {mesh_data.stats.cell_type} "
                     "cells, " + ("from the cache" if getattr(mesh_data, "cache_hit", False) else "built"))
        t0 = time.perf_counter()
        self.space = fem_compat.solid_space(mesh_data.mesh, self.degree, self.mixed)
        form = fem_compat.elasticity_form(self.space, self.geometry.matrix.poisson, self.mixed, 2 * self.degree)
        self.a1 = fem_compat.assemble_petsc(form)
        self.timings["assembly"] = max_time(self.comm, t0)
        report_stage("assembly", self.timings["assembly"], f"{fem_compat.global_dof_count(self.space)} dofs, "
                     f"{self.comm.size} rank(s)")

    # -- constraints -----------------------------------------------------------------------------
    def _tie_rows(self, fem_compat, fdim: int) -> tuple[list, list, list]:
        """(tied dofs, their rows of T, dofs fixed by the coupling) per component."""
        mesh_data = self.mesh_data
        rows, tied, fixed = [], [], []
        if self.coupling == "surface":
            holes = np.asarray(mesh_data.hole_facets, dtype=np.int32)
            for c in (X_, Y_, Z_):
                dofs, xyz = fem_compat.component_dofs(self.space, self.mixed, c, fdim, holes)
                tied.append(dofs)
                rows.append(self._surface_tie(c, xyz))
        else:
            edges = np.asarray(mesh_data.rod_edges, dtype=np.int32)
            for c in (Y_, Z_):
                dofs, xyz = fem_compat.component_dofs(self.space, self.mixed, c, 1, edges)
                p0 = self.beam.interpolation_matrix(np.clip(xyz[:, 0], 0.0, 1.0), 0)
                z = sp.csr_matrix(p0.shape)
                tied.append(dofs)
                rows.append(sp.hstack([p0, z] if c == Y_ else [z, p0]))
            axial, _ = fem_compat.component_dofs(self.space, self.mixed, X_, 1, edges)
            fixed.append(axial)  # u_x = 0 on the axis
        return tied, rows, fixed

    def _surface_tie(self, c: int, xyz: np.ndarray) -> sp.csr_matrix:
        """Rows of T for hole dofs of component ``c`` at ``xyz``: each follows the rigid section of
        the rod whose centre (y_k, z_k) is nearest, ``u_y = w_y(x)``, ``u_z = w_z(x)``,
        ``u_x = -((y - y_k) w_y'(x) + (z - z_k) w_z'(x))`` (plane sections about the rod's own axis),
        Timoshenko ``u_x = -((y - y_k) psi_y(x) + (z - z_k) psi_z(x))`` (``section_rotation_matrix``)."""
        x = np.clip(xyz[:, 0], 0.0, 1.0)
        rod = np.argmin(np.linalg.norm(xyz[:, None, 1:] - self.rod_centres[None], axis=2), axis=1)
        if c == X_:  # the section rotation: w' (Euler-Bernoulli) or psi (Timoshenko)
            p1 = self.beam.section_rotation_matrix(x)
            y_rel, z_rel = (xyz[:, 1:] - self.rod_centres[rod]).T
            planes = (-sp.diags(y_rel) @ p1, -sp.diags(z_rel) @ p1)
        else:
            p0 = self.beam.interpolation_matrix(x, 0)
            zero = sp.csr_matrix(p0.shape)
            planes = (p0, zero) if c == Y_ else (zero, p0)
        blocks = []
        for k in range(self.n_rods):  # rows of rod k's dofs only
            mask = sp.diags((rod == k).astype(float))
            blocks += [mask @ planes[0], mask @ planes[1]]
        return sp.hstack(blocks).tocsr()

    def rod_block(self, q: np.ndarray, k: int) -> np.ndarray:
        """Rod k's rows ``[w_y | w_z]`` of rod-dof vectors ``q`` (rows: all rods' dofs)."""
        nb = self.beam.ndofs
        return q[2 * nb * k:2 * nb * (k + 1)]

    def _locate_boundary_dofs(self, fem_compat) -> int:
        """``dofs_on``: (group, component) -> (this rank's dofs on the end faces and the outer surface,
        their coordinates / L); returns the facet dimension."""
        fdim = self.mesh_data.mesh.topology.dim - 1
        facet_tags = self.mesh_data.facet_tags
        self.dofs_on = {}
        for g in (Group.END_X0, Group.END_XL, Group.OUTER):
            facets = np.asarray(facet_tags.find(int(g)), dtype=np.int32)
            for c in (X_, Y_, Z_):
                self.dofs_on[g, c] = fem_compat.component_dofs(self.space, self.mixed, c, fdim, facets)
        return fdim

    def _sorted_tie(self, fem_compat, fdim: int) -> tuple[np.ndarray, sp.csr_matrix, list]:
        """(this rank's tied dofs, sorted; their rows of T, ``u_tied = T q``; the dofs the coupling
        fixes): :meth:`_tie_rows` in dof order."""
        tied, rows, fixed = self._tie_rows(fem_compat, fdim)
        tied = np.concatenate(tied)
        t_local = sp.vstack(rows).tocsr() if rows else sp.csr_matrix((0, self.n_rod_dofs))
        order = np.argsort(tied)
        return tied[order], t_local[order], fixed

    def _locate(self, fem_compat) -> None:
        from mpi4py import MPI

        fdim = self._locate_boundary_dofs(fem_compat)
        tied, t_local, fixed = self._sorted_tie(fem_compat, fdim)
        for g, kind in constrained_faces(self.geometry.matrix_ends, self.geometry.outer):
            for c in _COMPONENTS[kind]:
                fixed.append(self.dofs_on[g, c][0])
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
        dirichlet = np.setdiff1d(fixed, tied)  # the tie wins
        n_owned = fem_compat.owned_dof_count(self.space)
        mask = np.ones(n_owned, dtype=bool)
        mask[tied] = False
        mask[dirichlet] = False
        free = np.flatnonzero(mask)
        self.part = _Partition(free, tied, t_local, dirichlet, self.comm.allreduce(int(free.size), op=MPI.SUM),
                               self.comm.allreduce(int(tied.size), op=MPI.SUM))
        self.owned_offset = fem_compat.owned_global_offset(self.space)
        self.n_owned = n_owned
        self.n_all = fem_compat.global_dof_count(self.space)

    def _blocks(self, outer_rows: np.ndarray, k_ff=None) -> Blocks:
        """K_ff = A_ff (PETSc, distributed like the free dofs; a given ``k_ff``, the same partition's,
        is kept as it is), K_fr = A_ft T (PETSc AIJ) and K_rr = T^T A_tt T (dense)."""
        from petsc4py import PETSc

        from ..solve.linalg import petsc_local_csr, rod_layout

        p = self.part
        is_f = PETSc.IS().createGeneral((p.free + self.owned_offset).astype(PETSc.IntType), comm=self.comm)
        is_t = PETSc.IS().createGeneral((p.tied + self.owned_offset).astype(PETSc.IntType), comm=self.comm)
        k_ff = self.a1.createSubMatrix(is_f, is_f) if k_ff is None else k_ff
        a_ft = self.a1.createSubMatrix(is_f, is_t)
        a_tt = self.a1.createSubMatrix(is_t, is_t)
        # T in the global order of the tied IS (concatenation of the ranks' owned tied dofs)
        t_global = sp.vstack(self.comm.allgather(p.t_local)).tocsr()
        kfr_local = (petsc_local_csr(a_ft) @ t_global).tocsr()
        krr = np.asarray((p.t_local.T @ (petsc_local_csr(a_tt) @ t_global)).todense())
        krr = self.comm.allreduce(krr)
        n_loc = kfr_local.shape[0]
        kfr_local.sort_indices()
        k_fr = PETSc.Mat().createAIJ(
            size=((n_loc, p.n_free_global), rod_layout(self.comm, self.n_rod_dofs)),
            csr=(kfr_local.indptr.astype(PETSc.IntType), kfr_local.indices.astype(PETSc.IntType),
                 kfr_local.data), comm=self.comm)
        k_fr.assemble()
        for obj in (a_ft, a_tt, is_f, is_t):
            obj.destroy()
        return Blocks(k_ff, k_fr, 0.5 * (krr + krr.T), outer_rows)

    @property
    def dofs(self) -> int:
        """Unknowns of the coupled FE system: free matrix dofs + rod dofs."""
        return int(self.part.n_free_global + self.n_rod_dofs)

    def with_rod_theory(self, rod_theory: str) -> "Solid3DDiscretisation":
        r"""This model with another rod theory (a copy; the same theory: this model). The mesh, the
        assembly, the dof partition and the K_ff object are shared (a prepared model re-uses its
        factorisation, :meth:`Solid3DPrepared.with_rod_theory`); only the rod (:meth:`_build_rod`),
        the tie ``T`` (its ``u_x`` rows ``-(y - y_k) w_y' - (z - z_k) w_z'`` become ``-(y - y_k) psi_y
        - (z - z_k) psi_z``, its lateral rows the Timoshenko element's ``w``), ``K_fr = A_ft T``,
        ``K_rr = T^T A_tt T`` and the outer-surface rows are rebuilt (:meth:`_retie`), so
        ``S(eta) = K_rod + eta S_1`` with the new rod's ``S_1``."""
        from ..dolfinx_compat import fem3d as fem_compat

        rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES)
        if rod_theory == self.rod_theory:
            return self
        other = copy.copy(self)
        other.rod_theory = rod_theory
        t0 = time.perf_counter()
        other._build_rod()
        other._retie(fem_compat)
        # mesh and assembly were done by the model it comes from
        other.timings = {"mesh": 0.0, "assembly": 0.0, "constraints": max_time(self.comm, t0)}
        return other

    def _retie(self, fem_compat) -> None:
        """After :meth:`_build_rod` on a copy: T, K_fr, K_rr and the outer-surface rows of the new rod;
        the tied, free and Dirichlet dofs are the copied model's (checked), so is K_ff (kept)."""
        tied, t_local, _ = self._sorted_tie(fem_compat, self.mesh_data.mesh.topology.dim - 1)
        if not np.array_equal(tied, self.part.tied):
            raise RuntimeError("the tied dofs changed with the rod theory")  # the tie's dofs are the mesh's
        self.part = replace(self.part, t_local=t_local)
        self.outer_evaluation, outer_rows = self._outer_lateral_rows()
        self.blocks = self._blocks(outer_rows, k_ff=self.blocks.k_ff)

    @property
    def has_twins(self) -> bool:
        """Whether every lateral mode comes as a degenerate y/z pair: the scene maps onto itself under
        a 90-degree turn about the rod (concentric cylinder, centred square block)."""
        return self.geometry.matrix.quarter_turn_symmetric

    @property
    def twin_tolerances(self) -> tuple[float, float]:
        """(eigenvalue, span) tolerances of the y/z twin merge: tight on the structured O-grid, whose
        90-degree symmetry makes twins exact to round-off; loose on tetrahedral meshes (``line``,
        ``surface-tet``), whose asymmetry splits twins by up to ~1-2 % on coarse meshes (measured:
        split 0.3-1.2 %, span residual 0.01-0.37 for twins vs > 0.99 for distinct shapes). A scene
        that a quarter turn does not map onto itself (off-axis rod, rectangular block, several rods)
        has no twins: nothing is merged (0, 0), so its modes in the two planes are reported apart,
        however close their f; a centred square block's O-grid has the 90-degree symmetry: tight."""
        if not self.has_twins:
            return NO_TWINS
        if self.mesh_spec.variant == "surface-hex":
            return TWIN_TOL_STRUCTURED
        return TWIN_TOL_UNSTRUCTURED

    def mode_plane_angles_deg(self, q: np.ndarray) -> list[float]:
        r"""Angle (degrees, in [0, 90]) between each mode's dominant deflection direction and the
        offset direction +y (columns of ``q``: rod dofs ``[y-plane | z-plane]``).

        The direction is the principal axis of ``M = [[<w_y, w_y>, <w_y, w_z>], [<w_z, w_y>,
        <w_z, w_z>]]`` in the K_G inner product ``<u, v> = int u' v'``:
        ``theta = 1/2 atan2(2 M_yz, M_yy - M_zz)``, folded into [0, 90] (a direction and its opposite,
        and its mirror image in z = 0, are one plane): 0 = in the offset direction, 90 = across it."""
        nb = self.beam.ndofs
        g = self.beam.cached("K_G_dense", lambda: self.beam.geometric_stiffness().toarray())
        qy, qz = q[:nb], q[nb:]
        myy = np.einsum("ij,ij->j", qy, g @ qy)
        mzz = np.einsum("ij,ij->j", qz, g @ qz)
        myz = np.einsum("ij,ij->j", qy, g @ qz)
        theta = np.degrees(0.5 * np.arctan2(2.0 * myz, myy - mzz))
        return [float(t) for t in np.abs(theta)]

    def _rod_gram(self) -> np.ndarray:
        """K_G of one rod's two planes (dense): the norm ``int |w'|^2`` of its deflection."""
        return self.beam.cached("K_G_two_planes", lambda: two_planes(self.beam.geometric_stiffness()).toarray())

    def rod_amplitudes(self, q: np.ndarray) -> np.ndarray:
        """(rods, m): each rod's ``sqrt(int |w_k'|^2)`` in every column of ``q``."""
        g = self._rod_gram()
        return np.sqrt([np.einsum("ij,ij->j", self.rod_block(q, k), g @ self.rod_block(q, k))
                        for k in range(self.n_rods)])

    def dominant_blocks(self, q: np.ndarray) -> np.ndarray:
        """(2 n_b, m): per column of ``q``, the ``[w_y | w_z]`` dofs of its most deflected rod."""
        top = np.argmax(self.rod_amplitudes(q), axis=0)
        return np.column_stack([self.rod_block(q, k)[:, j] for j, k in enumerate(top)]) if q.shape[1] else q[:0]

    def rod_correlations(self, q: np.ndarray) -> np.ndarray:
        r"""(rods, m): ``<w_k, w_top> / (|w_k| |w_top|)`` in the K_G inner product (both planes), w_top
        the column's most deflected rod: +1 in phase, -1 in opposition."""
        g, top = self._rod_gram(), self.dominant_blocks(q)
        norm_top = np.sqrt(np.einsum("ij,ij->j", top, g @ top))
        out = []
        for k in range(self.n_rods):
            block = self.rod_block(q, k)
            norm = np.sqrt(np.einsum("ij,ij->j", block, g @ block))
            out.append(np.einsum("ij,ij->j", block, g @ top) / np.maximum(norm * norm_top, np.finfo(float).tiny))
        return np.array(out)

    # -- fields and participation ----------------------------------------------------------------
    def full_field(self, q: np.ndarray, u_free_local: np.ndarray) -> np.ndarray:
        """Owned dof values of the whole FE space (local ordering) from rod dofs q and this rank's
        free matrix values (the layout of K_ff)."""
        u = np.zeros(self.n_owned)
        u[self.part.tied] = self.part.t_local @ np.asarray(q)
        u[self.part.free] = u_free_local
        return u

    def _outer_lateral_rows(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """``(W, rows)``: W (sparse, n_outer_free x n_rod_dofs) evaluates the rod deflection (several
        rods: their mean) at this rank's free outer-surface lateral dofs (u_y from the y plane, u_z from
        the z plane), ``rows``
        are those dofs' positions among the free dofs (rows of K_ff; end-face corners may be held)."""
        nb = self.beam.ndofs
        pos = np.full(self.n_owned, -1, dtype=np.int64)
        pos[self.part.free] = np.arange(self.part.free.size)
        rows_w, free_pos = [], []
        for c, plane in ((Y_, 0), (Z_, 1)):
            dofs, xyz = self.dofs_on[Group.OUTER, c]
            p0 = self.beam.interpolation_matrix(np.clip(xyz[:, 0], 0, 1), 0) if dofs.size else sp.csr_matrix((0, nb))
            w = sp.lil_matrix((dofs.size, self.n_rod_dofs))
            for k in range(self.n_rods):  # several rods: their mean deflection
                start = 2 * nb * k + plane * nb
                w[:, start:start + nb] = p0 / self.n_rods
            rows_w.append(w.tocsr())
            free_pos.append(pos[dofs])
        w, fp = sp.vstack(rows_w).tocsr(), np.concatenate(free_pos)
        return w[fp >= 0], fp[fp >= 0]

    def outer_forms(self, condensation) -> OuterForms | None:
        r"""``D = W^T W`` over the outer-surface lateral dofs and ``C`` the rod-dof form of
        ``(W q)^T u_f(q)`` from the outer-surface rows of ``K_ff^{-1} K_fr`` that the condensation
        kept (no extra solve). Several rods: D is the rods' mean ``1/N sum_k |W_k q_k|^2`` (N times the
        rod-diagonal blocks of W^T W, W being the mean deflection), so rods in opposition, whose mean
        deflection vanishes, do not count as column motion. Outer ``sleeve``/``fixed``: None (every
        participation is 0)."""
        if self.geometry.outer != "free":
            return None
        w = self.outer_evaluation
        d = self.comm.allreduce(np.asarray((w.T @ w).todense()))
        if self.n_rods > 1:
            d = self.n_rods * d * np.kron(np.eye(self.n_rods), np.ones((2 * self.beam.ndofs,) * 2))
        return OuterForms(condensation.response_form(w), d)

    def field_participation(self, q: np.ndarray, field: np.ndarray) -> float:
        r"""Outer-surface lateral displacement relative to the rod's: the least-squares factor
        ``alpha = sum_i u_lat(X_i) . w(x_i) / sum_i |w(x_i)|^2`` over the outer-surface dofs (its
        rigid co-motion with the rod; ``|alpha| ~ 1`` for whole-column bending, ~ exp(-q (R - a))
        for local modes; several rods: w in the numerator is their mean deflection, |w|^2 in the
        denominator the mean of theirs, as :meth:`outer_forms`). ``field``: this rank's owned dofs.
        Collective."""
        from mpi4py import MPI

        dy, xy = self.dofs_on[Group.OUTER, Y_]
        dz, xz = self.dofs_on[Group.OUTER, Z_]
        nb = self.beam.ndofs
        w = []  # per rod: its deflection at the outer-surface y and z dofs
        for k in range(self.n_rods):
            qk = self.rod_block(np.asarray(q), k)
            w.append(np.concatenate([self.beam.evaluate(qk[:nb], np.clip(xy[:, 0], 0, 1)) if dy.size else [],
                                     self.beam.evaluate(qk[nb:], np.clip(xz[:, 0], 0, 1)) if dz.size else []]))
        num = float(np.concatenate([field[dy], field[dz]]) @ np.mean(w, axis=0))
        den = float(np.mean([wk @ wk for wk in w]))
        num, den = self.comm.allreduce(np.array([num, den]), op=MPI.SUM)
        return abs(num) / max(den, np.finfo(float).tiny)

    # -- checks, description, output -------------------------------------------------------------
    def check_resolution(self, eta: float, ends: str, modes) -> tuple[tuple, dict]:
        """Refuse (ParameterError) or warn when the rod elements do not resolve the critical modes;
        the line coupling's drift warning."""
        from ..solve.resolution import check_modes

        resolution = check_modes(self.beam.nodes, modes, self.geometry, eta, ends, self.formulation,
                                 rod_theory=self.rod_theory)
        line = (LINE_COUPLING_WARNING,) if self.coupling == "line" else ()
        return tuple(resolution.warnings) + line + self._split_pair_warning(modes), {}

    def _split_pair_warning(self, modes) -> tuple:
        """Several rods not in a ring meshed by turns (whose pairs are merged: :meth:`ring_groups`):
        nothing is merged as a degenerate pair, so when the two lowest local modes lie closer than
        :data:`SPLIT_PAIR_GAP` their Delta f/f_cr is likely a symmetric arrangement's pair split by the
        section mesh's asymmetry; the warning names the gap to the next distinct mode."""
        if self.n_rods < 2 or self.ring:
            return ()
        f = sorted(m.f for m in modes if m.kind == "local")
        if len(f) < 2 or (f[1] - f[0]) / f[0] >= SPLIT_PAIR_GAP:
            return ()
        distinct = [x for x in f if (x - f[0]) / f[0] >= SPLIT_PAIR_GAP]
        after = (f"; the next distinct mode is {(distinct[0] - f[0]) / f[0]:.3g} above" if distinct
                 else "; no distinct mode among those solved")
        return (f"Delta f/f_cr = {(f[1] - f[0]) / f[0]:.2g} between the two lowest modes of several rods: below "
                f"{SPLIT_PAIR_GAP:g} this is likely one degenerate pair of a symmetric arrangement split by the mesh "
                f"(only a ring's pairs are merged){after} (docs/scenes.md)",)

    @property
    def ring(self) -> int:
        """N for a ring of rods meshed by turns (:func:`fem_rodmatrix.mesh.spec.ring_order`), else 0."""
        return ring_order(self.mesh_data.sizes, self.mesh_spec) if self.n_rods > 1 else 0

    def ring_groups(self, values, q: np.ndarray) -> list[tuple]:
        """The eigenpairs (``values`` ascending, rod vectors ``q``) grouped into distinct modes: a ring's
        C_N pairs merged (:func:`fem_rodmatrix.post.ring_modes.ring_pair_groups`), otherwise one
        eigenpair each."""
        from ..post.ring_modes import ring_pair_groups, ring_permutation, turn_rod_vectors

        if not self.ring:
            return [(j,) for j in range(len(values))]
        perm, nb = ring_permutation(self.rod_centres, self.ring), self.beam.ndofs
        gram = np.kron(np.eye(self.n_rods), self._rod_gram())
        return ring_pair_groups(values, q, gram, lambda v: turn_rod_vectors(v, nb, perm, self.ring))

    def mesh_description(self, resolution_info: dict, twin_split: float, basis: str = "rod-dofs") -> dict:
        """Mesh variant and sizes, cells, rod elements, degree, formulation, basis, ranks, dofs."""
        st = self.mesh_data.stats
        matrix = self.geometry.matrix
        scene = {} if matrix.axisymmetric else {
            "rod_offset_m": matrix.rod_offset_m, "matrix_shape": matrix.shape,
            "block_half_widths_m": list(matrix.half_widths_m) if matrix.shape == "block" else None}
        return scene | {
            "variant": self.mesh_spec.variant, "cells": st.num_cells, "cell_type": st.cell_type,
            "axial_elements": self.beam.n_elements, "rod_element_size": float(np.max(np.diff(self.beam.nodes))),
            "degree": self.degree, "formulation": self.formulation, "basis": basis, "rod_theory": self.rod_theory,
            "ranks": self.comm.size, "matrix_dofs_total": self.n_all, "twin_split_max": twin_split,
            **resolution_info, **self.mesh_spec.as_dict()}

    def write_modes(self, directory, result: BucklingResult, picks: list) -> list[Path]:
        """The picked modes as VTK in metres (:mod:`fem_rodmatrix.post.vtk_files`: the matrix at full
        P2/Q2 resolution, the rod axes at their centres, ``modes.pvd``). Collective; rank 0 writes,
        returns the paths."""
        from ..post import vtk_files as vf

        out = vf.prepare_directory(directory, self.comm)
        x = np.linspace(0.0, 1.0, 20 * self.beam.n_elements + 1)
        nb, length = self.beam.ndofs, self.geometry.rod.length_m
        written = []  # gather every mode first (collective), then rank 0 writes
        for k, (mode, q, field) in enumerate(picks):
            w = np.array([[self.beam.evaluate(self.rod_block(q, r)[p * nb:(p + 1) * nb], x) for p in (0, 1)]
                          for r in range(self.n_rods)])  # (rods, 2, points)
            scale = 1.0 / max(np.max(np.hypot(w[:, 0], w[:, 1])), np.finfo(float).tiny)  # unit peak deflection
            piece = vf.gather_pieces(self.comm, *self.vtk_piece(field * scale))
            written.append((piece, w * scale, vf.mode_field_data(result, mode, k)))
        if self.comm.rank != 0:
            return []
        paths = []
        for k, ((pts, conn, offs, types, vals), w, meta) in enumerate(written):
            paths.append(vf.write_matrix(out / vf.matrix_name(k), pts * length, conn, offs, types, vals, meta))
            if self.geometry.matrix.axisymmetric:
                paths.append(vf.write_rod(out / vf.rod_name(k), x * length, w[0, 0], w[0, 1], meta))
            else:
                paths.append(write_rods(out / vf.rod_name(k), x * length, self.rod_centres * length, w, meta))
        return paths + [vf.write_collection(out, [w[2] for w in written])]

    def vtk_piece(self, field: np.ndarray) -> tuple:
        """This rank's VTK piece (points, connectivity, offsets, types, displacement values) of a field
        (:meth:`full_field`'s layout)."""
        from ..dolfinx_compat import fem3d as fem_compat
        from ..dolfinx_compat.mesh_io import function_vtk_piece

        return function_vtk_piece(fem_compat.displacement_function(self.space, self.mixed, field))


def write_rods(path, x_m: np.ndarray, centres_m: np.ndarray, w: np.ndarray, field_data: dict) -> Path:
    """Every rod's axis as line segments at its centre (y_k, z_k), displacement (0, w_y, w_z) (the
    scene's counterpart of :func:`fem_rodmatrix.post.vtk_files.write_rod`, which draws one rod on the
    x axis); ``w``: (rods, 2, points)."""
    from ..atomic import write_text
    from ..post import vtk_files as vf

    n = x_m.size
    points = np.vstack([np.column_stack([x_m, np.full(n, y), np.full(n, z)]) for y, z in centres_m])
    disp = np.vstack([np.column_stack([np.zeros(n), wy, wz]) for wy, wz in w])
    conn = np.concatenate([np.column_stack([np.arange(n - 1), np.arange(1, n)]).ravel() + r * n
                           for r in range(len(centres_m))])
    segments = len(centres_m) * (n - 1)
    text = vf.vtu_text(points, conn, 2 * np.arange(1, segments + 1), np.full(segments, vf.VTK_LINE),
                       {vf.DISPLACEMENT: disp}, {**field_data, "part": "rod"})
    return write_text(path, text, "vtk")


def prepare_model(case: Geometry | BucklingCase, mesh: MeshSpec | None = None, *, formulation: str = "mixed",
                  degree: int = 2, method: str = "condensed", basis: str = "rod-dofs", ritz_modes: int = 16,
                  comm=None, mesh_data=None, use_cache: bool = True, symmetry: str = "auto",
                  rod_theory: str = "euler-bernoulli") -> PreparedModel:
    """The 3D model of ``case`` prepared for solves (a BucklingCase also gives the default eta and
    ends; ``basis="ritz"`` condenses on ``ritz_modes`` bare-beam modes per plane of its ends).

    ``symmetry="auto"`` (default) solves a scene with mirror planes through the rod axis on the
    quarter or half of its section they make redundant, its symmetry families side by side
    (:mod:`fem_rodmatrix.fem.symmetry3d`, docs/symmetry.md: the full model's spectrum to round-off,
    on the mirror-built mesh); where the scene or mesh does not allow it
    (:func:`fem_rodmatrix.fem.symmetry.symmetry_plan`) and with ``"off"``: the full model.
    ``rod_theory``: ``euler-bernoulli`` or ``timoshenko`` (:class:`Solid3DDiscretisation`; a prepared
    model switches with :meth:`Solid3DPrepared.with_rod_theory`, keeping its factorisation)."""
    from .symmetry import symmetry_plan

    require_choice("solver", method, ("condensed", "full"))
    require_choice("basis", basis, BASES)
    require_choice("rod_theory", rod_theory, ROD_THEORIES)
    defaults = case if isinstance(case, BucklingCase) else None
    geometry, mesh = as_geometry(case), mesh or MeshSpec()
    plan = symmetry_plan(geometry, mesh, symmetry, mesh_given=mesh_data is not None)
    common = dict(formulation=formulation, degree=degree, comm=comm, use_cache=use_cache, rod_theory=rod_theory)
    if plan is None:
        discretisation = Solid3DDiscretisation(geometry, mesh, mesh_data=mesh_data, **common)
    else:
        discretisation = SymmetricSolid3DDiscretisation(geometry, mesh, plan=plan, twins=method == "condensed",
                                                        **common)
    return Solid3DPrepared(discretisation, method, basis=basis, ritz_modes=ritz_modes, defaults=defaults,
                           ritz_ends=defaults.ends if defaults is not None else None)


class SymmetricSolid3DDiscretisation(SymmetryReduction, Solid3DDiscretisation):
    """The 3D model on the quarter or half of the section that its mirror planes make redundant, its
    symmetry families side by side (:class:`fem_rodmatrix.fem.symmetry3d.SymmetryReduction`,
    docs/symmetry.md): ``SymmetricSolid3DDiscretisation(geometry, mesh, plan=...)``."""


class Solid3DPrepared(PreparedModel):
    """A prepared 3D model whose results of a scene without y/z twins (off-axis rod, block, several
    rods) also say, per reported mode (in their order), in ``mesh``:

    * ``mode_plane_angles_deg``: the plane of the (most deflected) rod's deflection,
      :meth:`Solid3DDiscretisation.mode_plane_angles_deg` (0 = along +y: the offset direction, the
      block's W_y axis; 90 = along z);
    * several rods: ``mode_rod_amplitudes`` (each rod's K_G norm over the largest) and
      ``mode_rod_correlations`` (:meth:`Solid3DDiscretisation.rod_correlations`: +1 in phase with the
      most deflected rod, -1 in opposition, ~0 for a rod that does not move with it).

    Several rods are labelled (n, plane, symmetry) by their most deflected rod."""

    def condense(self, basis=None, ends=None):
        """:meth:`PreparedModel.condense`; a reduced model with its y/z twins reduced wraps the first
        family's condensation (:class:`fem_rodmatrix.fem.symmetry3d.TwinCondensation`)."""
        condensation = super().condense(basis, ends)
        if getattr(self.discretisation, "twins", False):
            self.condensation = TwinCondensation(condensation, self.discretisation)
        return self.condensation

    def _full_eigenpairs(self, eta, ends, n_pairs):
        """The full pencil; of a twin-reduced model with both families' blocks (built on first use)."""
        d = self.discretisation
        if not getattr(d, "twins", False):
            return super()._full_eigenpairs(eta, ends, n_pairs)
        condensed_blocks, self.blocks = self.blocks, d.stacked_blocks()
        try:
            return super()._full_eigenpairs(eta, ends, n_pairs)
        finally:
            self.blocks = condensed_blocks

    def with_rod_theory(self, rod_theory: str) -> "Solid3DPrepared":
        """This model with another rod theory (docs/rod_theory.md section 9): the discretisation's
        copy (:meth:`Solid3DDiscretisation.with_rod_theory`: same mesh, assembly and K_ff object)
        prepared as a Solid3DPrepared (the twin condensation, the several-rod labels kept) whose
        condensation re-uses this model's factorisation of K_ff: only S_1 = K_rr - K_rf K_ff^-1 K_fr
        of the new tie is solved for. The same theory: this model."""
        other = self.discretisation.with_rod_theory(rod_theory)
        if other is self.discretisation:
            return self
        factorisation = self.condensation.ksp if self.condensation is not None else self._factorisation
        return Solid3DPrepared(other, self.method, basis=self.basis_kind, ritz_modes=self.ritz_modes,
                               ritz_ends=self.ritz_ends, defaults=self.defaults, factorisation=factorisation)

    def _attempt(self, eta, ends, n_pairs, method, threshold) -> Attempt:
        d = self.discretisation
        if d.n_rods == 1:
            return super()._attempt(eta, ends, n_pairs, method, threshold)
        values, q, residuals, fields = self.eigenpairs(eta, ends, n_pairs, method)
        if eta == 0:  # the matrix carries no load (as the one-rod labelling)
            part = np.full(q.shape[1], np.nan)
        elif fields is None:
            part = self.participation_condensed(q)
        else:
            part = np.array([self.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
        modes = mode_records(self.beam, ends, values / np.pi**2, d.dominant_blocks(q), part, residuals, planes=2,
                             threshold=threshold, twin_tol=NO_TWINS[0], span_tol=NO_TWINS[1])
        modes, split = merge_pair_records(modes, d.ring_groups(values, q))
        return Attempt(values, q, residuals, fields, modes, split, n_pairs)

    def solve_with_vectors(self, *args, **kwargs) -> Solution:
        solution = super().solve_with_vectors(*args, **kwargs)
        d = self.discretisation
        if d.has_twins:
            return solution
        result = solution.result
        # no y/z twins are merged in such a scene: the k-th distinct mode is the k-th group of eigenpairs
        # (one each, or a ring's pair: its first vector, and the pair's rod amplitudes from its span)
        groups = d.ring_groups(solution.f, solution.rod_vectors)[:len(result.modes)]
        q = solution.rod_vectors[:, [g[0] for g in groups]]
        info = {"mode_plane_angles_deg": d.mode_plane_angles_deg(d.dominant_blocks(q))}
        if d.n_rods > 1:
            amplitudes = d.rod_amplitudes(q)
            amplitudes = (amplitudes / np.max(amplitudes, axis=0)).T
            for k, g in enumerate(groups):
                if len(g) == 2:
                    amplitudes[k] = span_rod_amplitudes(solution.rod_vectors[:, list(g)], d._rod_gram(), d.n_rods)
            info["mode_rod_amplitudes"] = amplitudes.round(6).tolist()
            info["mode_rod_correlations"] = d.rod_correlations(q).T.round(6).tolist()
        mesh = dict(result.mesh) | info
        return replace(solution, result=replace(result, mesh=tuple(sorted(mesh.items()))))


#: the name existing callers use: ``Solid3DModel(case, mesh).solve(eta, ends)``
Solid3DModel = prepare_model


def solve_buckling(case: BucklingCase, mesh: MeshSpec | None = None, solver: SolverSpec | None = None, *,
                   formulation: str = "mixed", comm=None) -> BucklingResult:
    """One buckling solve of the 3D model (mirrors ``fem.axisym.solve_buckling``)."""
    solver = solver or SolverSpec()
    model = prepare_model(case, mesh, formulation=formulation, method=solver.method, comm=comm)
    return model.solve(case.eta, case.ends, solver.n_modes, solver.global_threshold)


#: Matrix radius (m) of the paper's geometry, for which the named mesh levels are sized.
_LEVEL_MATRIX_RADIUS_M = 0.01


def mesh_spec_3d(level: str = "default", coupling: str = "surface", matrix=None, **overrides) -> MeshSpec:
    """The named mesh level for the 3D model, with the far-field size scaled to the matrix radius.

    The levels of :func:`fem_rodmatrix.mesh.mesh_spec_for_level` are sized for R = 1 cm; for a wider
    matrix (the ``unbounded`` study, R >= L) their far-field cap would fill the whole cylinder with
    near-field elements (235k dofs at the coarse level for R = L). Here the cap grows like
    ``far_field_size_m * R / 1 cm`` (the local modes decay like exp(-n pi r / L) and the grading
    already resolves the near field); explicit ``overrides`` win.
    """
    from ..mesh import mesh_spec_for_level

    spec = mesh_spec_for_level(level, coupling=coupling)
    changes = {}
    if matrix is not None and matrix.radius_m > _LEVEL_MATRIX_RADIUS_M and "far_field_size_m" not in overrides:
        changes["far_field_size_m"] = spec.far_field_size_m * matrix.radius_m / _LEVEL_MATRIX_RADIUS_M
    changes.update(overrides)
    return spec.with_changes(**changes) if changes else spec


def mesh_spec(geometry: Geometry, options) -> MeshSpec:
    """The 3D mesh of registry ``options`` (:class:`fem_rodmatrix.models.ModelOptions`)."""
    if getattr(options, "mesh_spec", None) is not None:  # chosen whole (--accuracy)
        return options.mesh_spec
    overrides = {} if options.rod_element_size_m is None else {"rod_element_size_m": options.rod_element_size_m}
    return mesh_spec_3d(options.level, options.coupling, geometry.matrix, **overrides)


def prepare(geometry: Geometry, options, defaults: BucklingCase | None = None) -> PreparedModel:
    """Registry entry (:mod:`fem_rodmatrix.models`): the 3D model of ``geometry``."""
    require_choice("formulation", options.formulation, FORMULATIONS)
    return prepare_model(defaults if defaults is not None else geometry, mesh_spec(geometry, options),
                         formulation=options.formulation, method=options.method,
                         symmetry=getattr(options, "symmetry", "auto"),
                         rod_theory=getattr(options, "rod_theory", "euler-bernoulli"))
