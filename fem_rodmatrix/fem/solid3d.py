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

Coupling (a prolongation ``u_tied = T q``, never a penalty):

* ``surface`` (resolved radius): every displacement dof on the hole r = a/L follows the rigid
  section, ``u_y = w_y(x)``, ``u_z = w_z(x)``, ``u_x = -(y w_y'(x) + z w_z'(x))`` (plane sections
  normal to the deflected axis), evaluated at the dof's own coordinates.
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
``K_ff = A_ff``, ``K_fr = A_ft T``, ``K_rr = T^T A_tt T``; then
:class:`fem_rodmatrix.solve.condensation.Condensation` gives ``S_1 = K_rr - K_rf K_ff^{-1} K_fr``,
which depends neither on eta nor on the rod end conditions: one factorisation serves a sweep and
both end conditions. The full path (:func:`fem_rodmatrix.solve.condensation.full_system` + SLEPc
shift-and-invert) solves the same pencil without condensation; the two agree to round-off.

Entry points: :class:`Solid3DModel` (prepared model, ``.solve(eta, ends)`` costs one dense
eigensolve), :func:`solve_buckling` (one case, like ``fem.axisym.solve_buckling``),
:func:`run_buckle_3d` (the ``buckle --model 3d`` CLI back end) and :func:`mesh_spec_3d` (the named
mesh levels with the far field scaled to wide matrices).

Measured choices (benchmarks/bench_solid3d.py, eta = 1e5, sliding matrix ends; numbers in the
closing note of issue 4):

* formulation: ``mixed`` by default. The displacement form locks at nu = 0.495 (K_eff 3-4 % too
  stiff on the coarse O-grid, against 0.3 % for Taylor--Hood on the same mesh).
* condensation space: all rod dofs (``rod-dofs``) by default. On the coarse unbounded mesh the
  condensation over all 56 rod dofs costs 11.5 s against 166 s of factorisation, serves both rod
  end conditions and is exact in the FE space; a Ritz basis of 8 bare-beam modes per plane saves
  ~9 s but is per end condition and leaves f_1..8 too high by up to 7e-5 (pinned) / 4e-3
  (clamped), 16 modes per plane still 7e-5 (pinned). The factorisation dominates, so the
  smaller Ritz right-hand side count buys almost nothing.
* participation (global/local criterion): two rod-dof quadratic forms precomputed once (one more
  batch of 2 n_r right-hand sides, only for a free outer surface), so a sweep point needs no lift.
* ``line`` drifts by about -10 % per halving of the axial element size (both rod ends, R = 1 cm
  and R = L): f_cr(h) ~ f_0 + c ln h, the signature of the line load's log singularity.
* ``surface`` converges to the exact reference (R = 1 cm sleeve, pinned, sliding): f_cr error
  -1.8e-3 / +3.5e-4 / +1.75e-4 on the coarse / default / fine levels; along the axis alone
  (fixed cross-section, h = 8, 4, 2 mm) the observed order is 4.1-4.3; what remains is the
  cross-section error (12 or 16 sectors at the hole), positive (too stiff).
* cost: MUMPS with Debian's reference BLAS factorises the default structured mesh (88k dofs,
  R = 1 cm) in 60-160 s; the factorisation is > 80 % of the preparation. An optimised BLAS
  (libopenblas0) would cut it several-fold.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, require_choice, require_integer_at_least
from ..mesh.groups import Group
from ..mesh.spec import MeshSpec
from ..result import BucklingResult, FoundationStiffness, mode_records
from ..rod.beam import HermiteBeam, two_planes
from ..solve.case import AXIAL, LATERAL, BucklingCase, SolverSpec, constrained_faces

MODEL = "3d"
FORMULATIONS = ("displacement", "mixed")
#: Rod-dof spaces for the condensation: every rod dof (exact in the FE space, serves both rod end
#: conditions) or a Ritz basis of bare-beam buckling modes (fewer right-hand sides, one end condition,
#: upper bounds). Measured in benchmarks/bench_solid3d.py; ``rod-dofs`` is the default (see there).
BASES = ("rod-dofs", "ritz")
X_, Y_, Z_ = 0, 1, 2
#: (relative eigenvalue gap, span residual) below which two pairs are one y/z twin
TWIN_TOL_STRUCTURED = (1e-3, 1e-2)
TWIN_TOL_UNSTRUCTURED = (5e-2, 0.5)
_COMPONENTS = {LATERAL: (Y_, Z_), AXIAL: (X_,)}
#: measured (eta = 1e5, sleeve, pinned): line f_cr 70.50 coarse / 63.18 default against surface 63.36 coarse
LINE_COUPLING_WARNING = (
    "line coupling: its loads drift with the element size at the line (a line force in 3D is "
    "logarithmically singular; f_cr falls ~10 % per halving of the element size and does not converge: at "
    "eta = 1e5 the coarse level is 11 % above the surface coupling); use coupling surface for converged "
    "values (README, docs/theory.md section 3.3)")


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


def ritz_basis(beam: HermiteBeam, ends: str, modes_per_plane: int) -> np.ndarray:
    """Ritz basis of rod deflections: the lowest bare-beam buckling modes of one end condition, in
    both planes (shape ``(2 n_r, 2 m)``; columns vanish on the constrained dofs)."""
    from ..solve.eigen import dense_buckling_modes

    m = require_integer_at_least("ritz_modes", modes_per_plane, 1)
    free = beam.free_dofs(ends)
    k = beam.stiffness().toarray()[np.ix_(free, free)]
    g = beam.geometric_stiffness().toarray()[np.ix_(free, free)]
    pairs = dense_buckling_modes(k, g, min(m, free.size))
    b1 = np.zeros((beam.ndofs, pairs.vectors.shape[1]))
    b1[free] = pairs.vectors
    return np.asarray(sp.block_diag([b1, b1]).todense())


def _stage(name: str, seconds: float, detail: str = "") -> None:
    """A finished preparation stage on stderr (``factorisation: 4.1 s``; the slowest rank's time)."""
    from .. import console

    shown = f"{seconds:.2f} s" if seconds < 10 else console.format_seconds(seconds)
    console.info(f"{name}: {shown}" + (f" ({detail})" if detail else ""))


@dataclass
class _Partition:
    """Dof bookkeeping of one rank (local = owned rows of the assembled matrix)."""

    free: np.ndarray  # owned local dofs that are free matrix unknowns (sorted)
    tied: np.ndarray  # owned local dofs tied to the rod (sorted)
    t_local: sp.csr_matrix  # rows of T for ``tied`` (shape (len(tied), 2 n_r))
    dirichlet: np.ndarray  # owned local dofs fixed to zero
    n_free_global: int
    n_tied_global: int


class Solid3DModel:
    """Prepared 3D model of one geometry: mesh, assembly at eta = 1, constraints, condensation.

    Mirrors :class:`fem_rodmatrix.fem.axisym.AxisymModel`: ``solve(eta, ends)`` is then a dense
    eigensolve on the rod dofs (``condensed``), or a SLEPc solve of the whole pencil (``full``).

    Parameters
    ----------
    case : BucklingCase
        Geometry, matrix boundary conditions; its ``eta`` and ``ends`` are the defaults of
        :meth:`solve`.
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
    method : {"condensed", "full"}
        ``condensed``: factorise K_ff once, build S_1; ``full``: keep the blocks, solve the whole
        pencil with SLEPc at each :meth:`solve` (the condensation can still be built later by
        :meth:`condense`).
    basis : {"rod-dofs", "ritz"}
        Condensation space (see ``BASES``). ``ritz`` uses ``ritz_modes`` bare-beam modes per plane of
        ``case.ends`` and then serves that end condition only.
    comm : MPI communicator (default COMM_WORLD); every rank must construct the model.
    mesh_data : MeshData, optional
        An already built mesh of this geometry (skips the mesh stage).
    """

    def __init__(self, case: BucklingCase, mesh: MeshSpec | None = None, *, formulation: str = "mixed",
                 degree: int = 2, method: str = "condensed", basis: str = "rod-dofs", ritz_modes: int = 16,
                 comm=None, mesh_data=None, use_cache: bool = True):
        from ..dolfinx_compat import fem3d as dfc
        from ..mesh import build_mesh

        require_choice("solver", method, ("condensed", "full"))
        require_choice("formulation", formulation, FORMULATIONS)
        require_choice("basis", basis, BASES)
        from ..solve.resolution import check_formulation

        check_formulation(formulation, case.matrix.poisson)
        if degree not in (1, 2, 3) or isinstance(degree, bool):
            raise ParameterError("degree", degree, "1, 2 or 3")
        if formulation == "mixed" and degree < 2:
            raise ParameterError("degree", degree, ">= 2 with the mixed formulation")
        self.case = case
        self.mesh_spec = mesh or MeshSpec()
        self.coupling = self.mesh_spec.coupling
        if self.coupling == "line" and case.matrix_ends == "free" and case.outer == "free":
            raise ParameterError(
                "matrix_ends", case.matrix_ends,
                "sliding or glued with line coupling and a free outer surface (with free ends and a "
                "free outer surface nothing holds the rotation of the matrix about the rod axis: a "
                "line has no torsional grip; use coupling surface, or hold an end or the outer surface)")
        self.comm = _comm_default(comm)
        self.formulation, self.mixed, self.degree = formulation, formulation == "mixed", degree
        self.method, self.basis_kind, self.ritz_modes = method, basis, ritz_modes
        self.timings = {}

        t0 = time.perf_counter()
        if mesh_data is None:
            mesh_data = build_mesh(case.rod, case.matrix, self.mesh_spec, self.comm, use_cache=use_cache)
        self.mesh_data = mesh_data
        self.timings["mesh"] = self._max_time(t0)
        _stage("mesh", self.timings["mesh"], f"{mesh_data.stats.num_cells} {mesh_data.stats.cell_type} cells, "
               + ("from the cache" if getattr(mesh_data, "cache_hit", False) else "built"))

        t0 = time.perf_counter()
        self.space = dfc.solid_space(mesh_data.mesh, degree, self.mixed)
        form = dfc.elasticity_form(self.space, case.matrix.poisson, self.mixed, 2 * degree)
        self.a1 = dfc.assemble_petsc(form)
        self.timings["assembly"] = self._max_time(t0)
        _stage("assembly", self.timings["assembly"], f"{dfc.global_dof_count(self.space)} dofs, "
               f"{self.comm.size} rank(s)")

        t0 = time.perf_counter()
        self.beam = HermiteBeam(beam_nodes(mesh_data))
        self.k_rod = two_planes(self.beam.stiffness())
        self.k_g = two_planes(self.beam.geometric_stiffness())
        self.n_r = self.k_rod.shape[0]
        self._locate(dfc)
        self._blocks()
        self.timings["constraints"] = self._max_time(t0)

        self.condensation = None
        self._ritz_ends = None
        if method == "condensed":
            self.condense()

    # -- helpers ---------------------------------------------------------------------------------
    def _max_time(self, t0) -> float:
        from mpi4py import MPI

        return self.comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)

    def _constrained_rod_dofs(self, ends: str) -> np.ndarray:
        c = self.beam.constrained_dofs(ends)
        return np.concatenate([c, c + self.beam.ndofs])

    def _free_rod_dofs(self, ends: str) -> np.ndarray:
        return np.setdiff1d(np.arange(self.n_r), self._constrained_rod_dofs(ends))

    # -- constraints -----------------------------------------------------------------------------
    def _locate(self, dfc):
        md = self.mesh_data
        fdim = md.mesh.topology.dim - 1
        ft = md.facet_tags
        self._on = {}
        for g in (Group.END_X0, Group.END_XL, Group.OUTER):
            facets = np.asarray(ft.find(int(g)), dtype=np.int32)
            for c in (X_, Y_, Z_):
                self._on[g, c] = dfc.component_dofs(self.space, self.mixed, c, fdim, facets)
        nb = self.beam.ndofs
        rows, tied, fixed = [], [], []
        if self.coupling == "surface":
            holes = np.asarray(md.hole_facets, dtype=np.int32)
            for c in (X_, Y_, Z_):
                dofs, xyz = dfc.component_dofs(self.space, self.mixed, c, fdim, holes)
                x = np.clip(xyz[:, 0], 0.0, 1.0)
                tied.append(dofs)
                if c == X_:  # u_x = -(y w_y' + z w_z')
                    p1 = self.beam.interpolation_matrix(x, 1)
                    rows.append(sp.hstack([-sp.diags(xyz[:, 1]) @ p1, -sp.diags(xyz[:, 2]) @ p1]))
                else:
                    p0 = self.beam.interpolation_matrix(x, 0)
                    z = sp.csr_matrix(p0.shape)
                    rows.append(sp.hstack([p0, z] if c == Y_ else [z, p0]))
        else:
            edges = np.asarray(md.rod_edges, dtype=np.int32)
            for c in (Y_, Z_):
                dofs, xyz = dfc.component_dofs(self.space, self.mixed, c, 1, edges)
                p0 = self.beam.interpolation_matrix(np.clip(xyz[:, 0], 0.0, 1.0), 0)
                z = sp.csr_matrix(p0.shape)
                tied.append(dofs)
                rows.append(sp.hstack([p0, z] if c == Y_ else [z, p0]))
            axial, _ = dfc.component_dofs(self.space, self.mixed, X_, 1, edges)
            fixed.append(axial)  # u_x = 0 on the axis
            self._axis_count = self.comm.allreduce(int(tied[0].size))
        tied = np.concatenate(tied)
        t_local = sp.vstack(rows).tocsr() if rows else sp.csr_matrix((0, 2 * nb))
        order = np.argsort(tied)
        tied, t_local = tied[order], t_local[order]
        for g, kind in constrained_faces(self.case.matrix_ends, self.case.outer):
            for c in _COMPONENTS[kind]:
                fixed.append(self._on[g, c][0])
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
        dirichlet = np.setdiff1d(fixed, tied)  # the tie wins
        n_owned = dfc.owned_dof_count(self.space)
        mask = np.ones(n_owned, dtype=bool)
        mask[tied] = False
        mask[dirichlet] = False
        free = np.flatnonzero(mask)
        from mpi4py import MPI

        self.part = _Partition(free, tied, t_local, dirichlet,
                               self.comm.allreduce(int(free.size), op=MPI.SUM),
                               self.comm.allreduce(int(tied.size), op=MPI.SUM))
        self._offset = dfc.owned_global_offset(self.space)
        self._n_owned = n_owned
        self.n_all = dfc.global_dof_count(self.space)

    def _blocks(self):
        """K_ff (PETSc, distributed like the free dofs), K_fr (PETSc AIJ) and K_rr (dense)."""
        from petsc4py import PETSc

        from ..solve.linalg import petsc_local_csr, rod_layout

        p = self.part
        is_f = PETSc.IS().createGeneral((p.free + self._offset).astype(PETSc.IntType), comm=self.comm)
        is_t = PETSc.IS().createGeneral((p.tied + self._offset).astype(PETSc.IntType), comm=self.comm)
        self.k_ff = self.a1.createSubMatrix(is_f, is_f)
        a_ft = self.a1.createSubMatrix(is_f, is_t)
        a_tt = self.a1.createSubMatrix(is_t, is_t)
        # T in the global order of the tied IS (concatenation of the ranks' owned tied dofs)
        t_global = sp.vstack(self.comm.allgather(p.t_local)).tocsr()
        kfr_local = (petsc_local_csr(a_ft) @ t_global).tocsr()
        krr = np.asarray((p.t_local.T @ (petsc_local_csr(a_tt) @ t_global)).todense())
        krr = self.comm.allreduce(krr)
        self.k_rr = 0.5 * (krr + krr.T)
        n_loc = kfr_local.shape[0]
        kfr_local.sort_indices()
        self.k_fr = PETSc.Mat().createAIJ(
            size=((n_loc, p.n_free_global), rod_layout(self.comm, self.n_r)),
            csr=(kfr_local.indptr.astype(PETSc.IntType), kfr_local.indices.astype(PETSc.IntType),
                 kfr_local.data), comm=self.comm)
        self.k_fr.assemble()
        self._kfr_local = kfr_local
        for obj in (a_ft, a_tt, is_f, is_t):
            obj.destroy()

    # -- condensation ----------------------------------------------------------------------------
    def condense(self, basis: str | None = None, ends: str | None = None):
        """Factorise K_ff (once per model) and build the condensed S_1 (rod dofs or a Ritz basis of
        ``ends``)."""
        from ..solve.condensation import Condensation

        basis = basis or self.basis_kind
        require_choice("basis", basis, BASES)
        b = None
        if basis == "ritz":
            ends = ends or self.case.ends
            b = ritz_basis(self.beam, ends, self.ritz_modes)
            self._ritz_ends = ends
        previous = self.condensation.ksp if self.condensation is not None else None
        self.condensation = Condensation(self.k_ff, self.k_fr, self.k_rr, basis=b, factor="cholesky",
                                         keep_rows=self._outer_lateral_rows()[1], factorisation=previous)
        self._pforms = None  # participation forms belong to a condensation
        self.basis_kind = basis
        self.timings.update(self.condensation.timings)
        for name in ("factorisation", "condensation"):
            if name in self.condensation.timings:
                _stage(name, self.condensation.timings[name])
        return self.condensation

    # -- sizes -----------------------------------------------------------------------------------
    @property
    def dofs(self) -> int:
        """Unknowns of the coupled FE system: free matrix dofs + rod dofs."""
        return int(self.part.n_free_global + self.n_r)

    @property
    def s1(self) -> np.ndarray:
        """Condensed matrix stiffness at eta = 1 (rod dofs, or the Ritz basis)."""
        if self.condensation is None:
            raise ParameterError("solver", self.method, "condensed (S_1 is built by the condensed path)")
        return self.condensation.S1

    @property
    def twin_tolerances(self) -> tuple[float, float]:
        """(eigenvalue, span) tolerances of the y/z twin merge: tight on the structured O-grid, whose
        90-degree symmetry makes twins exact to round-off; loose on tetrahedral meshes (``line``,
        ``surface-tet``), whose asymmetry splits twins by up to ~1-2 % on coarse meshes (measured:
        split 0.3-1.2 %, span residual 0.01-0.37 for twins vs > 0.99 for distinct shapes)."""
        if self.mesh_spec.variant == "surface-hex":
            return TWIN_TOL_STRUCTURED
        return TWIN_TOL_UNSTRUCTURED

    # -- fields ----------------------------------------------------------------------------------
    def owned_field(self, q, u_free_local) -> np.ndarray:
        """Owned dof values of the whole FE space (local ordering) from rod dofs q and this rank's
        free matrix values (the layout of K_ff)."""
        u = np.zeros(self._n_owned)
        u[self.part.tied] = self.part.t_local @ np.asarray(q)
        u[self.part.free] = u_free_local
        return u

    def lift_fields(self, q) -> list:
        """Owned FE fields of rod eigenvectors (columns of q) by the static lift
        ``u_f = -K_ff^{-1} K_fr q`` (one solve each, with the condensation's factorisation)."""
        basis = self.condensation.basis
        fields = []
        for j in range(q.shape[1]):
            coef = q[:, j] if basis is None else np.linalg.lstsq(basis, q[:, j], rcond=None)[0]
            u_f = self.condensation.lift(coef)
            fields.append(self.owned_field(q[:, j], u_f.getArray(readonly=True).copy()))
            u_f.destroy()
        return fields

    def _outer_lateral_rows(self):
        """``(W, rows)``: W (sparse, n_outer_free x n_r) evaluates the rod deflection at this rank's
        free outer-surface lateral dofs (u_y from the y plane, u_z from the z plane), ``rows`` are
        those dofs' positions among the free dofs (rows of K_ff; end-face corners may be held)."""
        if getattr(self, "_outer_rows", None) is None:
            nb = self.beam.ndofs
            pos = np.full(self._n_owned, -1, dtype=np.int64)
            pos[self.part.free] = np.arange(self.part.free.size)
            rows_w, free_pos = [], []
            for c, cols in ((Y_, slice(0, nb)), (Z_, slice(nb, 2 * nb))):
                dofs, xyz = self._on[Group.OUTER, c]
                p0 = self.beam.interpolation_matrix(np.clip(xyz[:, 0], 0, 1), 0) if dofs.size else sp.csr_matrix((0, nb))
                w = sp.lil_matrix((dofs.size, self.n_r))
                w[:, cols] = p0
                rows_w.append(w.tocsr())
                free_pos.append(pos[dofs])
            w, fp = sp.vstack(rows_w).tocsr(), np.concatenate(free_pos)
            self._outer_rows = (w[fp >= 0], fp[fp >= 0])
        return self._outer_rows

    def _participation_forms(self):
        r"""Rod-dof matrices ``(C, D)`` with ``participation(q) = |q^T C q| / q^T D q`` (condensed path).

        ``D = W^T W`` over the outer-surface lateral dofs and ``C`` the rod-dof form of
        ``(W q)^T u_f(q)`` from the outer-surface rows of ``K_ff^{-1} K_fr`` that the condensation
        kept (no extra solve); every eta of a sweep then gets the participations without a lift.
        Outer ``sleeve``/``fixed``: zero."""
        if getattr(self, "_pforms", None) is None:
            w, _ = self._outer_lateral_rows()
            d = self.comm.allreduce(np.asarray((w.T @ w).todense()))
            self._pforms = (self.condensation.response_form(w), d)
        return self._pforms

    def participation_condensed(self, q) -> np.ndarray:
        """Participations of rod eigenvectors (columns of q) without lifting them."""
        if self.case.outer != "free":
            return np.zeros(q.shape[1])  # outer surface held laterally: no column motion at all
        c, d = self._participation_forms()
        num = np.einsum("ij,ij->j", q, c @ q)
        den = np.einsum("ij,ij->j", q, d @ q)
        return np.abs(num) / np.maximum(den, np.finfo(float).tiny)

    def participation(self, q, u_owned) -> float:
        r"""Outer-surface lateral displacement relative to the rod's: the least-squares factor
        ``alpha = sum_i u_lat(X_i) . w(x_i) / sum_i |w(x_i)|^2`` over the outer-surface dofs (its
        rigid co-motion with the rod; ``|alpha| ~ 1`` for whole-column bending, ~ exp(-q (R - a))
        for local modes). Collective."""
        from mpi4py import MPI

        dy, xy = self._on[Group.OUTER, Y_]
        dz, xz = self._on[Group.OUTER, Z_]
        nb = self.beam.ndofs
        q = np.asarray(q)
        wy = self.beam.evaluate(q[:nb], np.clip(xy[:, 0], 0, 1)) if dy.size else np.zeros(0)
        wz = self.beam.evaluate(q[nb:], np.clip(xz[:, 0], 0, 1)) if dz.size else np.zeros(0)
        num = float(u_owned[dy] @ wy + u_owned[dz] @ wz)
        den = float(wy @ wy + wz @ wz)
        num, den = self.comm.allreduce(np.array([num, den]), op=MPI.SUM)
        return abs(num) / max(den, np.finfo(float).tiny)

    def k_eff(self, eta: float, n_max: int = 12) -> tuple:
        """K_eff(n), n = 1..n_max: the condensed matrix energy of ``sin(n pi x)`` in the y plane over
        ``int sin^2`` (:func:`fem_rodmatrix.solve.condensation.sine_foundation_k_over_eta`)."""
        from ..solve.condensation import sine_foundation_k_over_eta

        if self.condensation is None or self.basis_kind != "rod-dofs":
            return ()
        nb = self.beam.ndofs
        n = np.arange(1, n_max + 1)
        per_eta = sine_foundation_k_over_eta(self.s1[:nb, :nb], self.beam, n)
        nu = self.case.matrix.poisson
        return tuple(FoundationStiffness(int(m), float(eta * k), float(k), float(k * 2 * np.pi**4 * (1 + nu)))
                     for m, k in zip(n, per_eta))

    # -- solve -----------------------------------------------------------------------------------
    def eigenpairs(self, eta: float, ends: str, n_eig: int, method: str):
        """Eigenvalues lambda, rod eigenvectors q (2 n_r x m, replicated), residuals and this rank's
        owned fields (``None`` on the condensed path: :meth:`lift_fields` computes them on demand)."""
        from ..solve.linalg import vec_to_numpy_all

        if method == "condensed":
            from ..solve.condensation import condensed_buckling_modes

            if self.condensation is None:
                self.condense()
            if self.basis_kind == "ritz" and ends != self._ritz_ends:
                raise ParameterError("ends", ends, f"{self._ritz_ends} (the Ritz basis of this model)")
            basis = self.condensation.basis
            pairs = condensed_buckling_modes(self.s1, self.k_rod, self.k_g, eta, self._free_rod_dofs(ends),
                                             n_eig, basis=basis)
            return pairs.values, pairs.vectors, pairs.residuals, None
        from ..solve.condensation import full_system
        from ..solve.eigen import slepc_buckling_modes

        kk, kg, n_r = full_system(self.k_ff, self.k_fr, self.k_rr, self.k_rod, self.k_g, eta,
                                  self._constrained_rod_dofs(ends))
        pairs = slepc_buckling_modes(kk, kg, n_eig)
        q, fields = [], []
        for v in pairs.vectors:
            local = v.getArray(readonly=True)
            rod_part = local[:n_r] if self.comm.rank == 0 else np.zeros(n_r)
            rod_part = self.comm.bcast(np.array(rod_part), root=0)
            q.append(rod_part)
            fields.append(self.owned_field(rod_part, local[n_r:] if self.comm.rank == 0 else local.copy()))
        del vec_to_numpy_all
        kk.destroy()
        kg.destroy()
        q = np.column_stack(q) if q else np.zeros((n_r, 0))
        return pairs.values, q, pairs.residuals, fields

    def solve(self, eta: float | None = None, ends: str | None = None, n_modes: int = 6,
              global_threshold: float = 0.5, method: str | None = None) -> BucklingResult:
        """Buckling modes at ``eta`` for rod ``ends`` (defaults: the case's); ``n_modes`` distinct
        mode shapes are reported (2 n_modes + 2 eigenpairs are computed: every lateral mode comes
        as a y/z twin)."""
        from ..config import require_eta

        t_start = time.perf_counter()
        eta = self.case.eta if eta is None else require_eta(eta)
        ends = self.case.ends if ends is None else ends
        require_choice("ends", ends, ("pinned", "clamped"))
        method = method or self.method
        require_choice("solver", method, ("condensed", "full"))
        n_modes = require_integer_at_least("modes", n_modes, 1)
        if method == "full" and eta == 0.0:
            raise ParameterError("eta", eta, "> 0 with solver full (at eta = 0 the matrix block of the full "
                                 "pencil vanishes and K is singular; the condensed solver gives the bare rod "
                                 "exactly)")
        timings = dict(self.timings)
        t0 = time.perf_counter()
        values, q, residuals, fields = self.eigenpairs(eta, ends, 2 * n_modes + 2, method)
        timings["eigen"] = self._max_time(t0)
        if values.size < 2:
            raise RuntimeError(f"only {values.size} eigenpair(s) converged")
        from ..solve.eigen import check_residuals

        check_residuals(residuals)
        if fields is None:
            part = self.participation_condensed(q)
        else:
            part = [self.participation(q[:, j], fields[j]) for j in range(q.shape[1])]
        f = values / np.pi**2
        twin_tol, span_tol = self.twin_tolerances
        modes, split = mode_records(self.beam, ends, f, q, part, residuals, planes=2, threshold=global_threshold,
                                    twin_tol=twin_tol, span_tol=span_tol, return_split=True)
        from ..solve.resolution import check_modes

        # refuse (ParameterError) or warn when the rod elements do not resolve the critical modes
        resolution = check_modes(self.beam.nodes, modes, self.case, eta, ends, self.formulation)
        modes = modes[:n_modes]
        self.last_fields, self.last_rod, self.last_f = fields, q, f
        setup = sum(v for k, v in self.timings.items())
        st = self.mesh_data.stats
        info = {"variant": self.mesh_spec.variant, "cells": st.num_cells, "cell_type": st.cell_type,
                "axial_elements": self.beam.n_elements, "rod_element_size": float(np.max(np.diff(self.beam.nodes))),
                "degree": self.degree, "formulation": self.formulation, "basis": self.basis_kind,
                "ranks": self.comm.size, "matrix_dofs_total": self.n_all, "twin_split_max": split,
                **{k: v for k, v in self.mesh_spec.as_dict().items()}}
        result = BucklingResult(
            model=MODEL, coupling=self.coupling, eta=eta, ends=ends, outer=self.case.outer,
            matrix_ends=self.case.matrix_ends, modes=modes, dofs=self.dofs,
            wall_time_s=setup + time.perf_counter() - t_start,
            residual_max=float(np.max(residuals)), k_eff=self.k_eff(eta), solver=method,
            rod=self.case.rod, matrix=self.case.matrix, mesh=tuple(sorted(info.items())),
            timings_s=tuple(timings.items()))
        extra = resolution.warnings + ((LINE_COUPLING_WARNING,) if self.coupling == "line" else ())
        if extra:  # keep the global-mode warnings BucklingResult derives
            result = replace(result, warnings=tuple(result.warnings) + extra)
        return result

    # -- output ----------------------------------------------------------------------------------
    def write_vtk(self, directory, result: BucklingResult, n_modes: int = 4) -> list:
        """Write the lowest ``n_modes`` distinct modes of ``result`` (this model's last :meth:`solve`)
        as VTK in metres (:mod:`fem_rodmatrix.post.vtk_files`: the matrix at full P2/Q2 resolution,
        the rod axis, ``modes.pvd``). One eigenpair per y/z twin. Collective; rank 0 writes and
        returns the paths."""
        from ..dolfinx_compat import fem3d as dfc
        from ..dolfinx_compat.mesh_io import function_vtk_piece
        from ..post import vtk_files as vf

        if getattr(self, "last_rod", None) is None:
            raise ParameterError("vtk", str(directory), "a model that has been solved first")
        out = vf.prepare_directory(directory, self.comm)
        modes = list(result.modes[:n_modes])
        picks = [int(np.argmin(np.abs(self.last_f - m.f))) for m in modes]  # the twin's first pair
        fields = ([self.last_fields[j] for j in picks] if self.last_fields is not None
                  else self.lift_fields(self.last_rod[:, picks]))
        x = np.linspace(0.0, 1.0, 20 * self.beam.n_elements + 1)
        nb, length = self.beam.ndofs, self.case.rod.length_m
        written = []  # gather every mode first (collective), then rank 0 writes
        for k, (j, mode) in enumerate(zip(picks, modes)):
            wy, wz = self.beam.evaluate(self.last_rod[:nb, j], x), self.beam.evaluate(self.last_rod[nb:, j], x)
            scale = 1.0 / max(np.max(np.hypot(wy, wz)), np.finfo(float).tiny)  # unit peak rod deflection
            u = dfc.displacement_function(self.space, self.mixed, fields[k] * scale)
            piece = vf.gather_pieces(self.comm, *function_vtk_piece(u))
            written.append((piece, wy * scale, wz * scale, vf.mode_field_data(result, mode, k)))
        if self.comm.rank != 0:
            return []
        paths = []
        for k, ((pts, conn, offs, types, vals), wy, wz, meta) in enumerate(written):
            paths.append(vf.write_matrix(out / vf.matrix_name(k), pts * length, conn, offs, types, vals, meta))
            paths.append(vf.write_rod(out / vf.rod_name(k), x * length, wy, wz, meta))
        return paths + [vf.write_collection(out, [w[3] for w in written])]


def solve_buckling(case: BucklingCase, mesh: MeshSpec | None = None, solver: SolverSpec | None = None, *,
                   formulation: str = "mixed", comm=None) -> BucklingResult:
    """One buckling solve of the 3D model (mirrors ``fem.axisym.solve_buckling``)."""
    solver = solver or SolverSpec()
    model = Solid3DModel(case, mesh, formulation=formulation, method=solver.method, comm=comm)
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


def run_buckle_3d(args, case: BucklingCase, solver: SolverSpec) -> BucklingResult:
    """Runner of ``fem-rodmatrix buckle --model 3d`` (``commands/buckle.py``: ``MODEL_RUNNERS``).

    Reads ``args.coupling``, ``args.level``, ``args.rod_element_size_m``, ``args.formulation`` and
    ``args.vtk``; runs under ``mpirun -n N`` (only rank 0 prints)."""
    formulation = getattr(args, "formulation", "mixed") or "mixed"
    require_choice("formulation", formulation, FORMULATIONS)
    overrides = {}
    size = getattr(args, "rod_element_size_m", None)
    if size is not None:
        overrides["rod_element_size_m"] = size
    spec = mesh_spec_3d(getattr(args, "level", "default"), getattr(args, "coupling", "surface"), case.matrix,
                        **overrides)
    model = Solid3DModel(case, spec, formulation=formulation, method=solver.method)
    result = model.solve(case.eta, case.ends, solver.n_modes, solver.global_threshold)
    if getattr(args, "vtk", None):
        model.write_vtk(args.vtk, result, n_modes=min(solver.n_modes, 4))
    return result
