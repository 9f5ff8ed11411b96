r"""Axisymmetric-harmonic buckling model: the exact 3D problem at 2D cost (docs/theory.md section 4).

Matrix (a <= r <= R, 0 <= x <= 1, lengths / L). A lateral mode in the y direction is one Fourier
harmonic in the angle theta (y = r cos theta):

.. math:: u_x = U(x, r)\cos\theta,\quad u_r = V(x, r)\cos\theta,\quad u_\theta = W(x, r)\sin\theta.

Strain amplitudes (cos-theta terms: xx, rr, tt, xr; sin-theta terms: rt, xt):

.. math::

    \varepsilon_{xx} = U_{,x},\ \varepsilon_{rr} = V_{,r},\ \varepsilon_{\theta\theta} = (V + W)/r,\
    2\varepsilon_{xr} = U_{,r} + V_{,x},\ 2\varepsilon_{r\theta} = W_{,r} - (V + W)/r,\
    2\varepsilon_{x\theta} = W_{,x} - U/r.

With ``int cos^2 = int sin^2 = pi`` over theta the energy is
``(1/2) a(u, u)``, ``a(u, v) = pi int [2 mu eps(u):eps(v) + lam tr eps(u) tr eps(v)] r dr dx``
(``mu = eta / (2 (1 + nu))``, ``lam = eta nu / ((1 + nu)(1 - 2 nu))``: the matrix Young's modulus is
eta in units ``E_r I_r / L^4``). Zero-energy checks (tests): the rigid lateral translation
``V = 1, W = -1, U = 0`` and the rigid rotation ``V = x, W = -x, U = -r``. The mixed option adds a
pressure amplitude ``p cos theta`` (Taylor--Hood P2/P1):
``a = pi int [2 mu eps:eps + p tr eps(v) + q tr eps(u) - p q / lam] r``, well behaved as nu -> 1/2.

Rod (Euler--Bernoulli, Hermite cubic, bending stiffness 1) tied to the hole r = a by a prolongation
(not a penalty): the section translates by w(x) and rotates by w'(x), so at every boundary dof

.. math:: V = w,\quad W = -w,\quad U = -a\,w'.

With ``rod_theory="timoshenko"`` (docs/rod_theory.md) the rod is a
:class:`~fem_rodmatrix.rod.timoshenko.TimoshenkoBeam` (dofs ``[w, psi]``) and the section rotates by
its own rotation: ``U = -a psi`` (``section_rotation_matrix``), V and W still follow w; K_G carries
the section term, and is singular on psi, so the condensed solve takes the inverted pencil.

Boundary conditions (names shared with the 3D model, :mod:`fem_rodmatrix.solve.case`): matrix ends
``sliding`` (V = W = 0, U free), ``glued`` (all zero), ``free``; outer surface ``free``, ``sleeve``
(V = W = 0), ``fixed``; rod ends ``pinned`` / ``clamped``. The matrix pre-stress from the overall
compression (~ eps_cr E_m, eps_cr ~ 1e-4) is neglected.

The harmonic solves one lateral plane; the other plane (the sin/cos swapped harmonic) is its exact
twin, so every mode here stands for a degenerate pair (plane ``"yz"``) and Delta f/f_cr is taken
between consecutive eigenvalues of this one plane (docs/theory.md section 1).

Parallel: the meridian problem is small; under ``mpirun`` every rank builds and solves it on
COMM_SELF (identical results on all ranks).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from ..core import Blocks, OuterForms, PreparedModel
from ..core.stages import report_stage
from ..errors import ParameterError, require_choice
from ..mesh.groups import Group
from ..mesh.meridian import MeridianMeshSpec, build_meridian_mesh
from ..models import ROD_THEORIES
from ..result import BucklingResult
from ..rod.beam import HermiteBeam
from ..rod.timoshenko import TimoshenkoBeam
from ..solve.case import AXIAL, LATERAL, BucklingCase, Geometry, SolverSpec, as_geometry, constrained_faces

if TYPE_CHECKING:
    import dolfinx
    import ufl

MODEL = "axisym"
COUPLING = "surface"
FORMULATIONS = ("mixed", "displacement")

U_, V_, W_ = 0, 1, 2  # displacement components of the harmonic
_COMPONENTS = {LATERAL: (V_, W_), AXIAL: (U_,)}


def lame_parameters(nu: float, youngs_modulus: float = 1.0) -> tuple[float, float]:
    """(mu, lambda) for Young's modulus and Poisson ratio nu."""
    mu = youngs_modulus / (2.0 * (1.0 + nu))
    lam = youngs_modulus * nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    return mu, lam


def harmonic_strain(u: ufl.core.expr.Expr, r: ufl.core.expr.Expr) -> ufl.core.expr.Expr:
    """Symmetric 3x3 strain amplitude tensor of (U, V, W) (rows/cols x, r, theta), UFL."""
    import ufl

    uu, vv, ww = u[0], u[1], u[2]
    exx, err, ett = uu.dx(0), vv.dx(1), (vv + ww) / r
    exr = 0.5 * (uu.dx(1) + vv.dx(0))
    ert = 0.5 * (ww.dx(1) - (vv + ww) / r)
    ext = 0.5 * (ww.dx(0) - uu / r)
    return ufl.as_matrix([[exx, exr, ext], [exr, err, ert], [ext, ert, ett]])


def harmonic_energy_form(space: dolfinx.fem.FunctionSpace, nu: float, mixed: bool,
                         quadrature_degree: int) -> ufl.Form:
    """UFL bilinear form of the matrix at unit Young's modulus (theta integrated: factor pi)."""
    from ..dolfinx_compat import fem as fem_compat

    dx = fem_compat.measure_dx(space.mesh, quadrature_degree)
    return meridian_energy_form(space, nu, mixed, dx, harmonic_strain, np.pi)


def meridian_energy_form(space, nu: float, mixed: bool, dx, strain, weight: float) -> ufl.Form:
    """``weight int [2 mu eps(u):eps(v) + lam tr eps(u) tr eps(v)] r dx`` with ``eps = strain(u, r)``
    (mixed: ``2 mu eps:eps + p tr eps(v) + q tr eps(u) - p q / lam``), at unit Young's modulus; the
    harmonic's and the axisymmetric (n = 0) problem's matrix energy, ``weight`` the theta integral.

    mu and lambda enter as constants of the form, not as literals: one JIT-compiled form serves
    every Poisson ratio (a literal made each new nu a new form, compiled again)."""
    import ufl

    from ..dolfinx_compat import fem as fem_compat

    mesh = space.mesh
    r = fem_compat.spatial_coordinate(mesh)[1]
    mu, lam = (fem_compat.constant(mesh, value) for value in lame_parameters(nu))
    trial, test = fem_compat.trial_test(space)
    u, p = fem_compat.split_mixed(trial, mixed)
    v, q = fem_compat.split_mixed(test, mixed)
    eu, ev = strain(u, r), strain(v, r)
    if mixed:
        density = 2 * mu * ufl.inner(eu, ev) + p * ufl.tr(ev) + q * ufl.tr(eu) - p * q / lam
    else:
        density = 2 * mu * ufl.inner(eu, ev) + lam * ufl.tr(eu) * ufl.tr(ev)
    return weight * density * r * dx


class AxisymDiscretisation:
    """The harmonic model of one geometry as a :class:`~fem_rodmatrix.core.Discretisation`: the
    meridian mesh, the assembly at eta = 1, the tie to the rod and the dof partition.

    Parameters
    ----------
    geometry : Geometry
    mesh : MeridianMeshSpec
    formulation : {"mixed", "displacement"}
        ``mixed`` (default): Taylor--Hood P2 displacement / P1 pressure, free of volumetric locking;
        ``displacement``: P2 displacement only. At the paper's nu = 0.495 the displacement form is
        ~20x less accurate on the same mesh (1.3e-3 vs 6e-5 on f_cr at 48 x 16 elements, sleeve,
        R = 1 cm) and its error grows like 1/(1 - 2 nu); measured, see tests/test_axisym.py.
    degree : int
        Displacement degree (2 by default).
    rod_theory : {"euler-bernoulli", "timoshenko"}
        ``timoshenko``: shear-deformable rod (Cowper kappa of a solid circle, ``G_r`` from
        ``geometry.rod.poisson``), tied through its section rotation, K_G with the section term
        ``(a^2/4) int psi'^2`` (the axial stress on the tilting section; issue 14 attributes ~30 % of
        the fat-rod shift to it).
    """

    name = MODEL
    coupling = COUPLING
    planes = 1  # one plane of an exactly degenerate pair (plane "yz")
    twin_tolerances = (1e-3, 1e-2)  # unused with one plane
    refuses_full_at_zero_eta = False

    def __init__(self, geometry: Geometry, mesh: MeridianMeshSpec | None = None, *,
                 formulation: str = "mixed", degree: int = 2, rod_theory: str = "euler-bernoulli"):
        from mpi4py import MPI

        from ..dolfinx_compat import fem as fem_compat
        from ..solve.resolution import check_formulation

        require_choice("formulation", formulation, FORMULATIONS)
        self.rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES)
        check_formulation(formulation, geometry.matrix.poisson)
        mixed = formulation == "mixed"
        if degree not in (1, 2, 3) or isinstance(degree, bool):
            raise ParameterError("degree", degree, "1, 2 or 3")
        if mixed and degree < 2:
            raise ParameterError("degree", degree, ">= 2 with the mixed formulation")
        self.geometry, self.formulation = geometry, formulation
        self.mesh_spec = mesh or MeridianMeshSpec()
        self.mixed, self.degree = mixed, degree
        self.comm = MPI.COMM_SELF  # every rank builds and solves the small meridian problem
        self.timings = {}
        self._k1 = self._mesh_and_assembly(fem_compat)
        self._tie_rod(fem_compat)

    def _tie_rod(self, fem_compat) -> None:
        """The rod of ``rod_theory``, its tie to the hole and the dof partition (the rod's share of
        the preparation)."""
        t0 = time.perf_counter()
        self._build_rod()
        self._locate_dofs(fem_compat)
        self.blocks = self._partition(self._k1)
        self.timings["constraints"] = time.perf_counter() - t0
        self.outer_operator, self.outer_norm = self._outer_lateral_operators()

    def with_rod_theory(self, rod_theory: str) -> "AxisymDiscretisation":
        """A copy with another rod theory sharing the mesh, the assembly and so K_ff (the tie differs:
        ``U = -a w'`` or ``-a psi``; the free dofs are the same)."""
        import copy

        from ..dolfinx_compat import fem as fem_compat

        other = copy.copy(self)
        other.rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES)
        other.timings = {k: 0.0 for k in ("mesh", "assembly")}  # done by the model it comes from
        other._tie_rod(fem_compat)
        return other

    def _mesh_and_assembly(self, fem_compat):
        """Mesh and the matrix stiffness at unit Young's modulus (CSR, every harmonic dof)."""
        t0 = time.perf_counter()
        g = self.geometry
        self.mesh, self.facets, self.mesh_info = build_meridian_mesh(g.a_over_l, g.r_over_l, self.mesh_spec,
                                                                     g.rod.length_m)
        self.timings["mesh"] = time.perf_counter() - t0
        report_stage("mesh", self.timings["mesh"],
                     f"{self.mesh_info['n_x']} x {self.mesh_info['n_r']} meridian elements")
        t0 = time.perf_counter()
        self.space = fem_compat.vector_space(self.mesh, self.degree, self.mixed)
        form = harmonic_energy_form(self.space, g.matrix.poisson, self.mixed, 2 * self.degree + 2)
        k1 = fem_compat.assemble_csr(form)
        self.n_all = k1.shape[0]
        self.timings["assembly"] = time.perf_counter() - t0
        report_stage("assembly", self.timings["assembly"], f"{self.n_all} dofs")
        return k1

    def _build_rod(self) -> None:
        """beam, k_rod, k_g of the rod theory (uniform rod mesh: the axial meridian nodes)."""
        n_x = self.mesh_info["n_x"]
        if self.rod_theory == "euler-bernoulli":
            self.beam = HermiteBeam.uniform(n_x)
            self.k_rod, self.k_g = self.beam.stiffness(), self.beam.geometric_stiffness()
            return
        rod = self.geometry.rod
        self.beam = TimoshenkoBeam.solid_circle(np.linspace(0.0, 1.0, n_x + 1), rod.length_m, rod.radius_m,
                                                rod.poisson)
        self.k_rod = self.beam.stiffness()
        self.k_g = self.beam.geometric_stiffness(section_term=True)

    # -- constraints -----------------------------------------------------------------------------
    def _locate_dofs(self, fem_compat) -> None:
        facets = {g: fem_compat.tagged_facets(self.facets, g) for g in Group if g in (
            Group.END_X0, Group.END_XL, Group.OUTER, Group.ROD_SURFACE)}
        #: (group, component) -> (dofs, their meridian coordinates)
        self.dofs_on = {}
        for g, f in facets.items():
            for c in (U_, V_, W_):
                self.dofs_on[g, c] = fem_compat.component_dofs(self.space, self.mixed, c, f)
        # tied dofs on r = a: V = w, W = -w, U = -a w' (Timoshenko: U = -a psi)
        rows, tied = [], []
        a = self.geometry.a_over_l
        for comp, deriv, scale in ((V_, 0, 1.0), (W_, 0, -1.0), (U_, 1, -a)):
            dofs, xy = self.dofs_on[Group.ROD_SURFACE, comp]
            tied.append(dofs)
            p = self.beam.interpolation_matrix(xy[:, 0]) if deriv == 0 else self.beam.section_rotation_matrix(xy[:, 0])
            rows.append(scale * p)
        self.tied = np.concatenate(tied)
        self.tie = sp.vstack(rows).tocsr()  # tied dofs = tie @ rod dofs
        # Dirichlet dofs of the matrix ends and outer surface (the tie wins on r = a)
        fixed = []
        for g, kind in constrained_faces(self.geometry.matrix_ends, self.geometry.outer):
            for c in _COMPONENTS[kind]:
                fixed.append(self.dofs_on[g, c][0])
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
        self.dirichlet = np.setdiff1d(fixed, self.tied)

    def _partition(self, k1) -> Blocks:
        mask = np.ones(k1.shape[0], dtype=bool)
        mask[self.tied] = False
        mask[self.dirichlet] = False
        self.free = np.nonzero(mask)[0]
        k1 = k1.tocsr()
        k_f = k1[self.free]
        k_ff = k_f[:, self.free].tocsr()
        k_fr = (k_f[:, self.tied] @ self.tie).tocsr()
        k_rr = (self.tie.T @ (k1[self.tied][:, self.tied] @ self.tie)).toarray()
        return Blocks(k_ff, k_fr, 0.5 * (k_rr + k_rr.T), self._outer_free_rows())

    def _outer_free_rows(self) -> np.ndarray:
        """Positions in the free-dof list (the rows of K_ff) of the outer-surface V and W dofs that are
        free (none when the outer surface is held laterally)."""
        outer = np.concatenate([self.dofs_on[Group.OUTER, c][0] for c in (V_, W_)])
        return np.flatnonzero(np.isin(self.free, outer))

    @property
    def dofs(self) -> int:
        """FE unknowns of the coupled system: free matrix dofs + rod dofs."""
        return int(self.free.size + self.beam.ndofs)

    # -- participation -------------------------------------------------------------------------------
    def _outer_lateral_operators(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """``(G, D)`` with ``sum_i u_y(R, x_i) w(x_i) = (G^T u) . q`` (G: all harmonic dofs x rod
        dofs, from ``u_y = (V - W) / 2`` at the outer-surface dofs) and ``sum_i w(x_i)^2 = q^T D q``."""
        dv, xv = self.dofs_on[Group.OUTER, V_]
        dw, xw = self.dofs_on[Group.OUTER, W_]
        pv = self.beam.interpolation_matrix(xv[:, 0])
        pw = self.beam.interpolation_matrix(xw[:, 0])

        def pick(dofs):
            return sp.csr_matrix((np.ones(dofs.size), (dofs, np.arange(dofs.size))), shape=(self.n_all, dofs.size))

        g = (0.5 * (pick(dv) @ pv - pick(dw) @ pw)).tocsr()
        return g, (pv.T @ pv).toarray()

    def field_participation(self, q: np.ndarray, field: np.ndarray) -> float:
        """Least-squares co-motion of the outer surface with the rod (same definition as the 3D model).

        ``alpha = sum_i u_y(R, x_i) w(x_i) / sum_i w(x_i)^2`` over the outer-surface nodes, with the
        circle-averaged lateral displacement ``u_y = (V - W) / 2``: ~1 for whole-column bending,
        ~exp(-q (R - a)) for a local mode. A projection rather than an RMS ratio, so a clamped local
        mode whose small n = 1 sine content reaches the outer surface is not mistaken for a
        column mode. ``field``: the whole harmonic dof vector (:meth:`full_field`)."""
        num = float((self.outer_operator.T @ field) @ q)
        return abs(num) / max(float(q @ self.outer_norm @ q), np.finfo(float).tiny)

    def outer_forms(self, condensation) -> OuterForms:
        r"""``C`` from the outer-surface rows of ``K_ff^{-1} K_fr`` kept by the condensation
        (:meth:`fem_rodmatrix.solve.condensation.Condensation.response_form`), ``D`` the rod norm."""
        rows = condensation.keep_rows
        g, d = self.outer_operator, self.outer_norm
        c = condensation.response_form(g[self.free[rows]]) if rows.size else np.zeros_like(d)
        return OuterForms(c, d)

    # -- fields, checks, output ------------------------------------------------------------------------
    def full_field(self, q: np.ndarray, u_free_local: np.ndarray) -> np.ndarray:
        """Dof vector of the whole harmonic space from rod dofs q and free matrix dofs."""
        u = np.zeros(self.n_all)
        u[self.tied] = self.tie @ q
        u[self.free] = u_free_local
        return u

    def check_resolution(self, eta: float, ends: str, modes) -> tuple[tuple, dict]:
        """Refuse (ParameterError) or warn when the rod elements do not resolve the modes that define
        the critical load (:func:`fem_rodmatrix.solve.resolution.check_modes`), or the radial mesh the
        field around the rod (:func:`~fem_rodmatrix.solve.resolution.check_radial_resolution`)."""
        from ..solve.resolution import check_modes, check_radial_resolution

        g = self.geometry
        res = check_modes(self.beam.nodes, modes, g, eta, ends, self.formulation, rod_theory=self.rod_theory)
        radial_error, radial_warnings = check_radial_resolution(
            self.mesh_info["n_r"], g.r_over_l / g.a_over_l, half_wave_count=res.half_wave_count,
            a_over_l=g.a_over_l)
        info = {"elements_per_half_wave": round(res.elements_per_half_wave, 3),
                "resolution_error_estimate": float(f"{res.estimated_error:.3g}"),
                "radial_error_estimate": float(f"{radial_error:.3g}")}
        return tuple(res.warnings) + tuple(radial_warnings), info

    def mesh_description(self, resolution_info: dict, twin_split: float, basis: str = "rod-dofs") -> dict:
        """Meridian mesh counts, degree, formulation, rod theory and the resolution estimates (one
        plane: no twin split; the basis is always the rod dofs' here)."""
        return dict(self.mesh_info, degree=self.degree, formulation=self.formulation, rod_theory=self.rod_theory,
                    **resolution_info)

    def write_modes(self, directory, result: BucklingResult, picks: list) -> list[Path]:
        """Revolved 3D fields and rod polylines (:mod:`fem_rodmatrix.post.vtk_axisym`)."""
        from ..post.vtk_axisym import write_revolved_modes

        return write_revolved_modes(directory, self, result, picks)


def prepare_model(case: Geometry | BucklingCase, mesh: MeridianMeshSpec | None = None, *,
                  formulation: str = "mixed", degree: int = 2, method: str = "condensed",
                  rod_theory: str = "euler-bernoulli") -> PreparedModel:
    """The harmonic model of ``case`` prepared for solves (a BucklingCase also gives the default
    eta and ends of :meth:`~fem_rodmatrix.core.PreparedModel.solve`)."""
    require_choice("solver", method, ("condensed", "full"))
    defaults = case if isinstance(case, BucklingCase) else None
    disc = AxisymDiscretisation(as_geometry(case), mesh, formulation=formulation, degree=degree,
                                rod_theory=rod_theory)
    return PreparedModel(disc, method, defaults=defaults)


#: the name existing callers use: ``AxisymModel(case, mesh).solve(...)``
AxisymModel = prepare_model


def mesh_spec(geometry: Geometry, options) -> MeridianMeshSpec:
    """The meridian mesh of registry ``options`` (:class:`fem_rodmatrix.models.ModelOptions`)."""
    return MeridianMeshSpec(level=options.level, n_x=options.n_x, n_r=options.n_r,
                            rod_element_size_m=options.rod_element_size_m, refine=options.refine,
                            cell=options.cell)


def prepare(geometry: Geometry, options, defaults: BucklingCase | None = None) -> PreparedModel:
    """Registry entry (:mod:`fem_rodmatrix.models`): the harmonic model of ``geometry``."""
    require_choice("formulation", options.formulation, FORMULATIONS)
    return prepare_model(defaults if defaults is not None else geometry, mesh_spec(geometry, options),
                         formulation=options.formulation, method=options.method,
                         rod_theory=options.rod_theory)


def solve_buckling(case: BucklingCase, mesh: MeridianMeshSpec | None = None,
                   solver: SolverSpec | None = None, *, formulation: str = "mixed") -> BucklingResult:
    """One buckling solve of the harmonic model."""
    solver = solver or SolverSpec()
    model = prepare_model(case, mesh, formulation=formulation, method=solver.method)
    return model.solve(case.eta, case.ends, solver.n_modes, solver.global_threshold)
