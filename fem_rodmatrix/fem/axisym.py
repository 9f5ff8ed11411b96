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
from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..errors import ParameterError, require_choice
from ..mesh.groups import Group
from ..mesh.meridian import MeridianMeshSpec, build_meridian_mesh
from ..result import BucklingResult, FoundationStiffness, mode_records
from ..rod.beam import HermiteBeam
from ..solve.case import AXIAL, LATERAL, BucklingCase, SolverSpec, constrained_faces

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


def harmonic_strain(u, r):
    """Symmetric 3x3 strain amplitude tensor of (U, V, W) (rows/cols x, r, theta), UFL."""
    import ufl

    uu, vv, ww = u[0], u[1], u[2]
    exx, err, ett = uu.dx(0), vv.dx(1), (vv + ww) / r
    exr = 0.5 * (uu.dx(1) + vv.dx(0))
    ert = 0.5 * (ww.dx(1) - (vv + ww) / r)
    ext = 0.5 * (ww.dx(0) - uu / r)
    return ufl.as_matrix([[exx, exr, ext], [exr, err, ert], [ext, ert, ett]])


def harmonic_energy_form(space, nu: float, mixed: bool, quadrature_degree: int):
    """UFL bilinear form of the matrix at unit Young's modulus (theta integrated: factor pi).

    mu and lambda enter as constants of the form, not as literals: one JIT-compiled form serves
    every Poisson ratio (a literal made each new nu a new form, compiled again)."""
    import ufl

    from ..dolfinx_compat import fem as dfc

    mesh = space.mesh
    r = dfc.spatial_coordinate(mesh)[1]
    dx = dfc.measure_dx(mesh, quadrature_degree)
    mu, lam = (dfc.constant(mesh, value) for value in lame_parameters(nu))
    trial, test = dfc.trial_test(space)
    u, p = dfc.split_mixed(trial, mixed)
    v, q = dfc.split_mixed(test, mixed)
    eu, ev = harmonic_strain(u, r), harmonic_strain(v, r)
    if mixed:
        density = 2 * mu * ufl.inner(eu, ev) + p * ufl.tr(ev) + q * ufl.tr(eu) - p * q / lam
    else:
        density = 2 * mu * ufl.inner(eu, ev) + lam * ufl.tr(eu) * ufl.tr(ev)
    return np.pi * density * r * dx


def _stage(name: str, seconds: float, detail: str = "") -> None:
    """A finished preparation stage on stderr (``mesh: 0.2 s (48 x 16 meridian elements)``)."""
    from .. import console

    shown = f"{seconds:.2f} s" if seconds < 10 else console.format_seconds(seconds)
    console.info(f"{name}: {shown}" + (f" ({detail})" if detail else ""))


@dataclass
class _Blocks:
    k_ff: sp.csr_matrix
    k_fr: sp.csr_matrix
    k_rr: np.ndarray
    free: np.ndarray
    tied: np.ndarray
    t: sp.csr_matrix
    n_all: int


class AxisymModel:
    """Prepared harmonic model of one geometry (mesh, assembly at eta = 1, condensation).

    ``solve(eta, ends)`` is then cheap: the condensed matrix S_1 does not depend on eta or on the
    rod end conditions (they act on rod dofs only), so one preparation serves a whole sweep.

    Parameters
    ----------
    case : BucklingCase
        Geometry and matrix boundary conditions (its ``eta`` and ``ends`` are defaults for
        :meth:`solve`).
    mesh : MeridianMeshSpec
    formulation : {"mixed", "displacement"}
        ``mixed`` (default): Taylor--Hood P2 displacement / P1 pressure, free of volumetric locking;
        ``displacement``: P2 displacement only. At the paper's nu = 0.495 the displacement form is
        ~20x less accurate on the same mesh (1.3e-3 vs 6e-5 on f_cr at 48 x 16 elements, sleeve,
        R = 1 cm) and its error grows like 1/(1 - 2 nu); measured, see tests/test_axisym.py.
    degree : int
        Displacement degree (2 by default).
    method : {"condensed", "full"}
        ``condensed`` factorises K_ff once and builds S_1; ``full`` keeps only the blocks and
        solves the whole FE pencil by SLEPc at each :meth:`solve`.
    """

    def __init__(self, case: BucklingCase, mesh: MeridianMeshSpec | None = None, *,
                 formulation: str = "mixed", degree: int = 2, method: str = "condensed"):
        from ..dolfinx_compat import fem as dfc

        require_choice("solver", method, ("condensed", "full"))
        require_choice("formulation", formulation, FORMULATIONS)
        from ..solve.resolution import check_formulation

        check_formulation(formulation, case.matrix.poisson)
        mixed = formulation == "mixed"
        self.formulation = formulation
        if degree not in (1, 2, 3) or isinstance(degree, bool):
            raise ParameterError("degree", degree, "1, 2 or 3")
        if mixed and degree < 2:
            raise ParameterError("degree", degree, ">= 2 with the mixed formulation")
        self.case = case
        self.mesh_spec = mesh or MeridianMeshSpec()
        self.mixed, self.degree, self.method = mixed, degree, method
        self.timings = {}
        t0 = time.perf_counter()
        a, big_r = case.a_over_l, case.r_over_l
        self.mesh, self.facets, self.mesh_info = build_meridian_mesh(a, big_r, self.mesh_spec, case.rod.length_m)
        self.timings["mesh"] = time.perf_counter() - t0
        _stage("mesh", self.timings["mesh"], f"{self.mesh_info['n_x']} x {self.mesh_info['n_r']} meridian elements")

        t0 = time.perf_counter()
        self.space = dfc.vector_space(self.mesh, degree, mixed)
        form = harmonic_energy_form(self.space, case.matrix.poisson, mixed, 2 * degree + 2)
        k1 = dfc.assemble_csr(form)
        self.n_all = k1.shape[0]
        self.timings["assembly"] = time.perf_counter() - t0
        _stage("assembly", self.timings["assembly"], f"{self.n_all} dofs")

        t0 = time.perf_counter()
        self.beam = HermiteBeam.uniform(self.mesh_info["n_x"])
        self.k_rod = self.beam.stiffness()
        self.k_g = self.beam.geometric_stiffness()
        self._locate_dofs(dfc)
        self.blocks = self._partition(k1)
        self.timings["constraints"] = time.perf_counter() - t0

        self.condensation = None
        if method == "condensed":
            from ..solve.condensation import Condensation

            self.condensation = Condensation(self.blocks.k_ff, self.blocks.k_fr, self.blocks.k_rr,
                                             keep_rows=self._outer_free_rows())
            self.timings.update(self.condensation.timings)
            for name in ("factorisation", "condensation"):
                if name in self.condensation.timings:
                    _stage(name, self.condensation.timings[name])

    # -- constraints -----------------------------------------------------------------------------
    def _locate_dofs(self, dfc):
        facets = {g: dfc.tagged_facets(self.facets, g) for g in Group if g in (
            Group.END_X0, Group.END_XL, Group.OUTER, Group.ROD_SURFACE)}
        self._dofs_on = {}
        for g, f in facets.items():
            for c in (U_, V_, W_):
                self._dofs_on[g, c] = dfc.component_dofs(self.space, self.mixed, c, f)
        # tied dofs on r = a: V = w, W = -w, U = -a w'
        rows, tied = [], []
        a = self.case.a_over_l
        for comp, deriv, scale in ((V_, 0, 1.0), (W_, 0, -1.0), (U_, 1, -a)):
            dofs, xy = self._dofs_on[Group.ROD_SURFACE, comp]
            tied.append(dofs)
            rows.append(scale * self.beam.interpolation_matrix(xy[:, 0], deriv))
        self._tied = np.concatenate(tied)
        self._t = sp.vstack(rows).tocsr()
        # Dirichlet dofs of the matrix ends and outer surface (the tie wins on r = a)
        fixed = []
        for g, kind in constrained_faces(self.case.matrix_ends, self.case.outer):
            for c in _COMPONENTS[kind]:
                fixed.append(self._dofs_on[g, c][0])
        fixed = np.unique(np.concatenate(fixed)) if fixed else np.zeros(0, dtype=np.int64)
        self._dirichlet = np.setdiff1d(fixed, self._tied)

    def _partition(self, k1) -> _Blocks:
        n_all = k1.shape[0]
        mask = np.ones(n_all, dtype=bool)
        mask[self._tied] = False
        mask[self._dirichlet] = False
        free = np.nonzero(mask)[0]
        k1 = k1.tocsr()
        k_f = k1[free]
        k_ff = k_f[:, free].tocsr()
        k_fr = (k_f[:, self._tied] @ self._t).tocsr()
        k_rr = (self._t.T @ (k1[self._tied][:, self._tied] @ self._t)).toarray()
        return _Blocks(k_ff, k_fr, 0.5 * (k_rr + k_rr.T), free, self._tied, self._t, n_all)

    # -- sizes -----------------------------------------------------------------------------------
    @property
    def dofs(self) -> int:
        """FE unknowns of the coupled system: free matrix dofs + rod dofs."""
        return int(self.blocks.free.size + self.beam.ndofs)

    @property
    def s1(self) -> np.ndarray:
        """Condensed matrix stiffness on the rod dofs at eta = 1."""
        if self.condensation is None:
            raise ParameterError("solver", self.method, "condensed (S_1 is only built by the condensed path)")
        return self.condensation.S1

    # -- fields ------------------------------------------------------------------------------------
    def full_field(self, q, u_free) -> np.ndarray:
        """Dof vector of the whole harmonic space from rod dofs q and free matrix dofs."""
        u = np.zeros(self.n_all)
        u[self.blocks.tied] = self.blocks.t @ q
        u[self.blocks.free] = u_free
        return u

    def participation(self, q, u_all) -> float:
        """Least-squares co-motion of the outer surface with the rod (same definition as the 3D model).

        ``alpha = sum_i u_y(R, x_i) w(x_i) / sum_i w(x_i)^2`` over the outer-surface nodes, with the
        circle-averaged lateral displacement ``u_y = (V - W) / 2``: ~1 for whole-column bending,
        ~exp(-q (R - a)) for a local mode. A projection rather than an RMS ratio, so a clamped local
        mode whose small n = 1 sine content reaches the outer surface is not mistaken for a
        column mode. ``u_all``: the whole harmonic dof vector (:meth:`full_field`)."""
        g, d = self._outer_lateral_operators()
        num = float((g.T @ u_all) @ q)
        return abs(num) / max(float(q @ d @ q), np.finfo(float).tiny)

    def _outer_lateral_operators(self):
        """``(G, D)`` with ``sum_i u_y(R, x_i) w(x_i) = (G^T u) . q`` (G: all harmonic dofs x rod
        dofs, from ``u_y = (V - W) / 2`` at the outer-surface dofs) and ``sum_i w(x_i)^2 = q^T D q``."""
        if getattr(self, "_outer_ops", None) is None:
            dv, xv = self._dofs_on[Group.OUTER, V_]
            dw, xw = self._dofs_on[Group.OUTER, W_]
            pv = self.beam.interpolation_matrix(xv[:, 0])
            pw = self.beam.interpolation_matrix(xw[:, 0])
            pick = lambda dofs: sp.csr_matrix((np.ones(dofs.size), (dofs, np.arange(dofs.size))),
                                              shape=(self.n_all, dofs.size))
            g = (0.5 * (pick(dv) @ pv - pick(dw) @ pw)).tocsr()
            self._outer_ops = (g, (pv.T @ pv).toarray())
        return self._outer_ops

    def _outer_free_rows(self) -> np.ndarray:
        """Positions in the free-dof list (the rows of K_ff) of the outer-surface V and W dofs that are
        free (none when the outer surface is held laterally)."""
        outer = np.concatenate([self._dofs_on[Group.OUTER, c][0] for c in (V_, W_)])
        return np.flatnonzero(np.isin(self.blocks.free, outer))

    def participation_condensed(self, q) -> np.ndarray:
        r"""Participations of rod eigenvectors (columns of q) without lifting them:
        ``|q^T C q| / q^T D q`` with ``C`` the rod-dof form of ``G^T u_f(q)``, from the outer-surface
        rows of ``K_ff^{-1} K_fr`` kept by the condensation
        (:meth:`fem_rodmatrix.solve.condensation.Condensation.response_form`; built once per model)."""
        if getattr(self, "_pforms", None) is None:
            g, d = self._outer_lateral_operators()
            rows = self.condensation.keep_rows
            c = self.condensation.response_form(g[self.blocks.free[rows]]) if rows.size else np.zeros_like(d)
            self._pforms = (c, d)
        c, d = self._pforms
        num = np.einsum("ij,ij->j", q, c @ q)
        den = np.einsum("ij,ij->j", q, d @ q)
        return np.abs(num) / np.maximum(den, np.finfo(float).tiny)

    def k_eff(self, eta: float, n_max: int = 12) -> tuple:
        """K_eff(n) for n = 1..n_max from the condensed S_1 (see result.FoundationStiffness)."""
        from ..solve.condensation import sine_foundation_k_over_eta

        if getattr(self, "_k_over_eta", None) is None or self._k_over_eta.size != n_max:
            self._k_over_eta = sine_foundation_k_over_eta(self.s1, self.beam, np.arange(1, n_max + 1))
        nu = self.case.matrix.poisson
        return tuple(FoundationStiffness(int(m), float(eta * k), float(k), float(k * 2 * np.pi**4 * (1 + nu)))
                     for m, k in enumerate(self._k_over_eta, start=1))

    def mode_fields(self, n_modes: int | None = None) -> list:
        """Whole harmonic dof vectors of the lowest ``n_modes`` eigenvectors of the last :meth:`solve`
        (the condensed path lifts them here, on demand: ``u_f = -K_ff^{-1} K_fr q``)."""
        from ..solve.linalg import vec_to_numpy_all

        if getattr(self, "last_rod", None) is None:
            raise ParameterError("vtk", "no solve yet", "a model that has been solved first")
        q = self.last_rod
        m = q.shape[1] if n_modes is None else min(n_modes, q.shape[1])
        for j in range(len(self._fields), m):
            self._fields.append(self.full_field(q[:, j], vec_to_numpy_all(self.condensation.lift(q[:, j]))))
        return self._fields[:m]

    # -- solve -------------------------------------------------------------------------------------
    def _eigenpairs(self, eta, ends, n_modes, method):
        """(EigenPairs, rod dofs (n_r, m), participations (m,), full harmonic dof vectors) by either
        path; the condensed path lifts no field (``[]``: :meth:`mode_fields` does it on demand)."""
        from ..solve.linalg import vec_to_numpy_all

        if method == "condensed":
            from ..solve.condensation import condensed_buckling_modes

            if self.condensation is None:
                raise ParameterError("solver", method, "full (this model was prepared without condensation)")
            pairs = condensed_buckling_modes(self.s1, self.k_rod, self.k_g, eta,
                                             self.beam.free_dofs(ends), n_modes)
            return pairs, pairs.vectors, self.participation_condensed(pairs.vectors), []
        from ..solve.condensation import full_system
        from ..solve.eigen import slepc_buckling_modes

        b = self.blocks
        kk, kg, n_r = full_system(b.k_ff, b.k_fr, b.k_rr, self.k_rod, self.k_g, eta,
                                  self.beam.constrained_dofs(ends))
        pairs = slepc_buckling_modes(kk, kg, n_modes)
        kk.destroy()
        kg.destroy()
        vecs = [vec_to_numpy_all(v) for v in pairs.vectors]
        q = np.column_stack([v[:n_r] for v in vecs])
        fields = [self.full_field(v[:n_r], v[n_r:]) for v in vecs]
        part = np.array([self.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
        return pairs, q, part, fields

    def solve(self, eta: float | None = None, ends: str | None = None, n_modes: int = 6,
              global_threshold: float = 0.5, method: str | None = None) -> BucklingResult:
        """Buckling modes at ``eta`` for rod ``ends`` (defaults: the case's)."""
        from ..config import require_eta

        t_start = time.perf_counter()
        eta = self.case.eta if eta is None else require_eta(eta)
        ends = self.case.ends if ends is None else ends
        method = method or self.method
        require_choice("solver", method, ("condensed", "full"))
        timings = dict(self.timings)
        t0 = time.perf_counter()
        # Global modes do not count towards Delta f/f_cr: ask for more pairs until two local ones
        # are among them (the condensed path makes this cheap).
        n_want = n_modes
        while True:
            pairs, q, part, fields = self._eigenpairs(eta, ends, n_want, method)
            if eta == 0:  # the matrix carries no load: "moving with the rod" means nothing (local)
                part = np.full(q.shape[1], np.nan)
            modes = mode_records(self.beam, ends, pairs.f, q, part, pairs.residuals, planes=1,
                                 threshold=global_threshold)
            n_local = sum(m.kind == "local" for m in modes)
            if n_local >= 2 or n_want >= 4 * n_modes or pairs.values.size < n_want:
                break
            n_want = min(4 * n_modes, 2 * n_want)
        timings["eigen"] = time.perf_counter() - t0
        if pairs.values.size < 2:
            raise RuntimeError(f"only {pairs.values.size} eigenpair(s) converged")
        from ..solve.eigen import check_residuals

        check_residuals(pairs.residuals)
        resolution = self.check_resolution(eta, ends, modes)
        self._fields, self.last_rod = fields, q
        k_eff = self.k_eff(eta) if self.condensation is not None else ()
        setup = sum(v for k, v in self.timings.items())
        info = dict(self.mesh_info, degree=self.degree, formulation=self.formulation,
                    elements_per_half_wave=round(resolution.elements_per_half_wave, 3),
                    resolution_error_estimate=float(f"{resolution.estimated_error:.3g}"))
        result = BucklingResult(
            model=MODEL, coupling=COUPLING, eta=eta, ends=ends, outer=self.case.outer,
            matrix_ends=self.case.matrix_ends, modes=modes, dofs=self.dofs,
            wall_time_s=setup + time.perf_counter() - t_start,
            residual_max=float(np.max(pairs.residuals)), k_eff=k_eff, solver=method,
            rod=self.case.rod, matrix=self.case.matrix, mesh=tuple(sorted(info.items())),
            timings_s=tuple(timings.items()))
        if resolution.warnings:  # keep the global-mode warnings BucklingResult derives
            result = replace(result, warnings=tuple(result.warnings) + resolution.warnings)
        return result

    def check_resolution(self, eta: float, ends: str, modes):
        """Refuse (ParameterError) or warn when the rod elements do not resolve the modes that define
        the critical load (:func:`fem_rodmatrix.solve.resolution.check_modes`), or the radial mesh the
        field around the rod (:func:`~fem_rodmatrix.solve.resolution.check_radial_resolution`)."""
        from ..solve.resolution import check_modes, check_radial_resolution

        res = check_modes(self.beam.nodes, modes, self.case, eta, ends, self.formulation)
        radial_error, radial_warnings = check_radial_resolution(
            self.mesh_info["n_r"], self.case.r_over_l / self.case.a_over_l, half_wave_count=res.half_wave_count,
            a_over_l=self.case.a_over_l)
        self.mesh_info["radial_error_estimate"] = float(f"{radial_error:.3g}")
        return replace(res, warnings=res.warnings + radial_warnings) if radial_warnings else res


def solve_buckling(case: BucklingCase, mesh: MeridianMeshSpec | None = None,
                   solver: SolverSpec | None = None, *, formulation: str = "mixed") -> BucklingResult:
    """One buckling solve of the harmonic model (the ``buckle --model axisym`` entry point)."""
    solver = solver or SolverSpec()
    model = AxisymModel(case, mesh, formulation=formulation, method=solver.method)
    return model.solve(case.eta, case.ends, solver.n_modes, solver.global_threshold)


def mesh_spec_from_args(args) -> MeridianMeshSpec:
    """MeridianMeshSpec from the ``buckle`` options (level, rod element size, axisym overrides)."""
    return MeridianMeshSpec(level=args.level, n_x=getattr(args, "n_x", None), n_r=getattr(args, "n_r", None),
                            rod_element_size_m=getattr(args, "rod_element_size_m", None),
                            refine=getattr(args, "refine", 0), cell=getattr(args, "cell", "triangle"))


def buckle_from_args(args, case: BucklingCase, solver: SolverSpec) -> BucklingResult:
    """Runner of ``fem-rodmatrix buckle --model axisym`` (see commands/buckle.py)."""
    formulation = getattr(args, "formulation", "mixed")
    require_choice("formulation", formulation, FORMULATIONS)
    mesh = mesh_spec_from_args(args)
    model = AxisymModel(case, mesh, formulation=formulation, method=solver.method)
    result = model.solve(case.eta, case.ends, solver.n_modes, solver.global_threshold)
    if getattr(args, "vtk", None):
        from ..post.vtk_axisym import write_axisym_modes

        write_axisym_modes(args.vtk, model, result)
    return result
