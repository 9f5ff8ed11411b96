r"""A rod shorter than the matrix (issue 16): fully embedded, loaded by the compression of the matrix.

The scene is axisymmetric (a concentric rod), so the solid-rod harmonic model
(:mod:`fem_rodmatrix.fem.axisym_solid`) is exact and the cheapest: the meridian ``0 <= r <= R``,
``0 <= x <= L_m`` (lengths / L, L the rod's length, so E_r I_r = 1 and eta = E_m L^4 / (E_r I_r) as
everywhere), the rod ``r < a``, ``x0 <= x <= x0 + 1`` meshed as an elastic solid, the matrix
everywhere else (also ``r < a`` beyond the rod's ends). Two steps (docs/short_rods.md):

1. Static (n = 0, :mod:`fem_rodmatrix.fem.axisym_short_static`): the platens compress the matrix by
   a unit applied strain; the rod takes its load by shear through its surface (shear lag), so its
   axial stress ``sigma_xx(r, x)`` and force ``N(x) = 2 pi int_0^a sigma_xx r dr`` vary along it.
2. Buckling (n = 1): ``(E_r A_rod + eta A_matrix) u = eps K_G u`` with the pre-stress of step 1 in the
   rod only (as the solid-rod model), ``K_G = pi int_rod (-sigma_xx) (U_x U'_x + V_x V'_x + W_x W'_x)
   r dr dx``: the eigenvalue is the critical applied strain ``eps_cr``. Reported: eps_cr, the rod's
   peak force ``N_max(eps_cr)``, ``f = N_max L^2 / (pi^2 E_r I_r)`` (the project's unit), the same in
   terms of the applied strain, ``f_eps = E_r A eps_cr L^2 / (pi^2 E_r I_r)`` (the force a rod strained
   like the far matrix would carry), and the force profile.

Boundary conditions: platens ``sliding`` or ``glued`` (n = 0: U prescribed, V free / held; n = 1: as
the solid-rod model, V = W = 0, U free / all held), the outer surface ``sleeve``, ``free`` or ``fixed``
(n = 0: bonded to a rigid tube shortened with the platens, U = -eps x, V = 0, Cox's condition; n = 1:
all held, as everywhere); the rod
ends are held by the matrix alone, unless a rod end lies on a platen (rod_start 0 or at the far end):
then that face takes the ``ends`` condition of the solid-rod model. A rod spanning the matrix is the
solid-rod model's scene, loaded by the platens instead of a uniform pre-stress.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..config import DEFAULT_END_SIZE_OVER_A, RodPlacement
from ..errors import ParameterError, require_integer_at_least
from ..solve.case import Geometry
from .axisym_solid import _AXIS, _OUTER, ROD_CELLS, V_, W_, SolidRodHarmonic, SolidRodMesh, backward_error
from .axisym_short_static import STATIC_MATRIX_ENDS, STATIC_OUTER, StaticPrestress, StaticProblem, rod_stress_xx

MODEL = "axisym"
COUPLING = "solid"
#: matrix shear strain at the rod's surface at eps_cr above which the result warns (small strains)
SHEAR_STRAIN_WARNING = 0.1


def require_matrix_eta(eta) -> float:
    """eta as :func:`fem_rodmatrix.config.require_eta`, and > 0: the matrix carries the platens' load
    to a short rod (at eta = 0 nothing loads it)."""
    from ..config import require_eta

    x = require_eta(eta)
    if x <= 0.0:
        raise ParameterError("eta", eta, "> 0 for a rod loaded through the matrix (eta = 0 loads nothing)")
    return x


@dataclass(frozen=True)
class ShortRodMesh(SolidRodMesh):
    """:class:`~fem_rodmatrix.fem.axisym_solid.SolidRodMesh` (``n_x`` elements on the rod) plus
    ``n_end``: the (left, right) graded elements of the matrix beyond the rod's ends (None: the
    automatic count of :func:`fem_rodmatrix.mesh.meridian.auto_end_elements`, growth 1.15), and
    ``rod_end_grading = (m, n_g)``: the rod's m end elements on each side replaced by n_g graded ones
    (:func:`fem_rodmatrix.mesh.meridian.rod_nodes`; (0, 0): uniform; :meth:`graded` picks them)."""

    n_end: tuple | None = None
    rod_end_grading: tuple = (0, 0)

    def __post_init__(self):
        super().__post_init__()
        for name in ("n_end", "rod_end_grading"):
            value = getattr(self, name)
            if value is None and name == "n_end":
                continue
            if len(value) != 2:
                raise ParameterError(name, value, "a pair of element counts")
            for n in value:
                require_integer_at_least(name, n, 0)

    @classmethod
    def graded(cls, a_over_l: float, n_x: int = 100, n_rod: int = 4, n_r: int = 24, degree: int = 2,
               end_size_over_a: float = 0.5, **kw) -> "ShortRodMesh":
        """A mesh whose rod elements shrink towards the rod's ends to ``end_size_over_a`` times its
        radius (:func:`fem_rodmatrix.mesh.meridian.rod_end_grading`, growth 1.2): the shear-lag zone
        and the end faces' stress concentration are resolved."""
        from ..errors import require_nonnegative
        from ..mesh.meridian import rod_end_grading

        size = require_nonnegative("end_size_over_a", end_size_over_a) * a_over_l
        grading = rod_end_grading(n_x, size) if size > 0 else (0, 0)
        return cls(n_x=n_x, n_rod=n_rod, n_r=n_r, degree=degree, rod_end_grading=grading, **kw)

    @classmethod
    def for_placement(cls, geometry, placement, n_x: int, n_rod: int, n_r: int,
                      end_size_over_a: float | None = None) -> "ShortRodMesh":
        """The mesh ``buckle --coupling solid --matrix-length-m`` and a short-rod study case use:
        :meth:`graded` with rod end elements ``end_size_over_a`` a (None: :data:`DEFAULT_END_SIZE_OVER_A`),
        uniform rod elements for a rod spanning the matrix (the solid-rod model's mesh). Refuses a
        placement that does not fit the rod (``placement.resolve``) before meshing."""
        from ..errors import require_nonnegative

        end_size = DEFAULT_END_SIZE_OVER_A if end_size_over_a is None else end_size_over_a
        require_nonnegative("rod_end_size_over_a", end_size)
        length_m, start_m = placement.resolve(geometry.rod)
        if start_m == 0.0 and abs(start_m + geometry.rod.length_m - length_m) <= 1e-12 * length_m:
            end_size = 0.0
        return cls.graded(geometry.a_over_l, n_x=n_x, n_rod=n_rod, n_r=n_r, end_size_over_a=end_size)

    def rod_end_element(self) -> float:
        """The size of the rod's end elements (lengths / L)."""
        from ..mesh.meridian import rod_nodes

        x = rod_nodes(self.n_x, tuple(self.rod_end_grading))
        return float(x[1] - x[0])

    def end_elements(self, left: float, right: float) -> tuple[int, int]:
        """(left, right) element counts for matrix segments of these lengths (lengths / L)."""
        from ..mesh.meridian import auto_end_elements

        if self.n_end is not None:
            for n, d in zip(self.n_end, (left, right)):
                if d > 0 and n < 1:
                    raise ParameterError("n_end", self.n_end, ">= 1 element on each side where the matrix "
                                         "extends beyond the rod")
            return tuple(int(n) if d > 0 else 0 for n, d in zip(self.n_end, (left, right)))
        h = self.rod_end_element()
        return auto_end_elements(left, h), auto_end_elements(right, h)

    def refined(self, k: int, left: float, right: float) -> "ShortRodMesh":
        """Every count times k (the graded segments keep their maps: nested meshes)."""
        n_end = tuple(k * n for n in self.end_elements(left, right))
        return ShortRodMesh(n_x=k * self.n_x, n_rod=k * self.n_rod, n_r=k * self.n_r, degree=self.degree,
                            n_end=n_end, rod_end_grading=tuple(k * n for n in self.rod_end_grading))


class ShortRodHarmonic(SolidRodHarmonic):
    """The assembled short-rod scene (module docstring): ``prestress(eta)``, ``eigenpairs(eta, ends)``,
    ``result(eta, ends)``."""

    def __init__(self, geometry: Geometry, placement: RodPlacement | None = None,
                 mesh: ShortRodMesh | None = None):
        from ..errors import require_choice

        require_choice("matrix_ends", geometry.matrix_ends, STATIC_MATRIX_ENDS)
        require_choice("outer", geometry.outer, STATIC_OUTER)
        self.placement = placement or RodPlacement()
        length_m, start_m = self.placement.resolve(geometry.rod)
        scale = geometry.rod.length_m
        self.matrix_length_m, self.rod_start_m = length_m, start_m
        self.matrix_length = length_m / scale
        x0 = start_m / scale
        if abs(x0) < 1e-12:
            x0 = 0.0
        if abs(x0 + 1.0 - self.matrix_length) < 1e-12 * self.matrix_length:
            self.matrix_length = x0 + 1.0
        self.rod_span = (x0, x0 + 1.0)
        if mesh is None:  # graded towards embedded ends; a spanning rod gets the solid-rod model's mesh
            embedded = x0 > 0.0 or self.rod_span[1] < self.matrix_length
            mesh = ShortRodMesh.graded(geometry.a_over_l) if embedded else ShortRodMesh()
        elif not isinstance(mesh, ShortRodMesh):
            mesh = ShortRodMesh(mesh.n_x, mesh.n_rod, mesh.n_r, mesh.degree)
        super().__init__(geometry, mesh)

    # -- the scene's hooks -------------------------------------------------------------------------
    def _axial_nodes(self) -> np.ndarray:
        from ..mesh.meridian import short_rod_axial_nodes

        x0, x1 = self.rod_span
        n_end = self.mesh_spec.end_elements(x0, self.matrix_length - x1)
        return short_rod_axial_nodes(self.matrix_length, x0, self.mesh_spec.n_x, n_end,
                                     tuple(self.mesh_spec.rod_end_grading))

    def _is_rod(self, p: np.ndarray) -> np.ndarray:
        x0, x1 = self.rod_span
        return (p[1] < self.a) & (p[0] > x0) & (p[0] < x1)

    def _end_markers(self, tol: float) -> tuple:
        """Rod end faces: the part r <= a of a platen the rod reaches; matrix end faces: the rest."""
        a, length = self.a, self.matrix_length
        x0, x1 = self.rod_span
        at0 = lambda p: np.abs(p[0]) < tol  # noqa: E731
        at1 = lambda p: np.abs(p[0] - length) < tol * max(1.0, length)  # noqa: E731
        touches = (x0 == 0.0, x1 == length)
        inside = lambda p: p[1] <= a * (1 + tol)  # noqa: E731
        outside = lambda p: p[1] >= a * (1 - tol)  # noqa: E731

        def rod_end(p):
            return (touches[0] & at0(p) & inside(p)) | (touches[1] & at1(p) & inside(p))

        def matrix_end(p):
            return (at0(p) & (outside(p) | (not touches[0]))) | (at1(p) & (outside(p) | (not touches[1])))

        return rod_end, matrix_end

    def _assemble_geometric(self, fem_compat, dx) -> None:
        """The n = 0 problem, assembled once; K_G follows from its solution at each eta."""
        self._dx = dx
        self.static = StaticProblem(self, self.geometry.matrix_ends, self.geometry.outer)
        return None

    # -- per eta ---------------------------------------------------------------------------------
    def prestress(self, eta: float) -> StaticPrestress:
        """The static solution per unit applied strain at ``eta``."""
        return self.static.solve(require_matrix_eta(eta))

    def geometric_stiffness(self, static: StaticPrestress, eta: float | None = None) -> sp.csr_matrix:
        """``K_G = pi int_rod (-sigma_xx) u_{k,x} v_{k,x} r dr dx`` per unit applied strain; with
        ``eta`` the matrix's axial pre-stress too (``int_matrix``, its sigma_xx at modulus eta: a
        measure of what the rod-only pre-stress leaves out, docs/short_rods.md)."""
        import ufl

        from ..dolfinx_compat import fem as fem_compat
        from ..dolfinx_compat.fem3d import displacement_function
        from .axisym_solid import MATRIX_CELLS

        w = displacement_function(self.static.space, False, static.u, name="static")
        r = fem_compat.spatial_coordinate(self.mesh)[1]
        u, v = fem_compat.trial_test(self.space)
        grad = ufl.inner(u.dx(0), v.dx(0)) * r
        s = -rod_stress_xx(w, r, self.rod_modulus, self.geometry.rod.poisson)
        form = np.pi * s * grad * self._dx(ROD_CELLS)
        if eta is not None:
            s_m = -rod_stress_xx(w, r, float(eta), self.geometry.matrix.poisson)
            form = form + np.pi * s_m * grad * self._dx(MATRIX_CELLS)
        return fem_compat.assemble_csr(form)

    def eigenpairs(self, eta: float, ends: str, n_modes: int, static: StaticPrestress | None = None,
                   matrix_prestress: bool = False):
        """(eps ascending: the critical applied strains, eigenvectors on every dof, largest backward
        error). ``K`` is SPD after the constraints, ``K_G`` singular and semi-definite only while the
        rod's axial stress is compressive everywhere: the largest ``mu = 1 / eps`` of
        ``K_G u = mu K u`` (ARPACK, K factorised), which needs no definiteness of K_G.
        ``matrix_prestress``: K_G with the matrix's axial pre-stress too (not the default: the
        solid-rod model's rod-only pre-stress)."""
        from scipy.sparse.linalg import LinearOperator, eigsh, splu

        static = static if static is not None else self.prestress(eta)
        t = self.reduction(ends)
        k = (t.T @ (self.rod_modulus * self.a_rod + float(eta) * self.a_matrix) @ t).tocsc()
        g = (t.T @ self.geometric_stiffness(static, float(eta) if matrix_prestress else None) @ t).tocsc()
        lu = splu(k)
        k_inv = LinearOperator(k.shape, matvec=lu.solve, dtype=float)
        mu, vectors = eigsh(g, k=n_modes, M=k, Minv=k_inv, which="LA", tol=1e-13)
        if not np.all(mu > 0):
            raise RuntimeError(f"short rod: fewer than {n_modes} compressive buckling modes (mu = {mu})")
        values = 1.0 / mu
        order = np.argsort(values)
        values, vectors = values[order], vectors[:, order]
        return values, t @ vectors, backward_error(k, g, values, vectors)

    def solve_strains(self, eta: float, ends: str = "pinned", n_modes: int = 4) -> np.ndarray:
        """The lowest ``n_modes`` critical applied strains (each a degenerate lateral pair)."""
        return self.eigenpairs(eta, ends, n_modes)[0]

    def result(self, eta: float, ends: str = "pinned", n_modes: int = 4) -> "ShortRodResult":
        """The :class:`ShortRodResult` of one solve."""
        t0 = time.perf_counter()
        static = self.prestress(eta)
        strains, vectors, backward = self.eigenpairs(eta, ends, n_modes, static)
        return self._result(eta, ends, static, strains, vectors, backward, time.perf_counter() - t0)

    def _result(self, eta, ends, static, strains, vectors, backward, wall) -> "ShortRodResult":
        from ..result import BucklingResult

        peak = float(np.max(static.force))
        modes = self._mode_records(strains * peak / np.pi ** 2, vectors, backward)
        g, m = self.geometry, self.mesh_spec
        n_end = m.end_elements(self.rod_span[0], self.matrix_length - self.rod_span[1])
        mesh = (("n_x", m.n_x), ("n_rod", m.n_rod), ("n_r", m.n_r), ("degree", m.degree), ("n_end", list(n_end)),
                ("rod_end_grading", list(m.rod_end_grading)),
                ("rod_theory", "solid"), ("matrix_length_m", self.matrix_length_m), ("rod_start_m", self.rod_start_m))
        buckling = BucklingResult(model=MODEL, coupling=COUPLING, eta=float(eta), ends=self.ends_label(ends),
                                  outer=g.outer, matrix_ends=g.matrix_ends, modes=modes, dofs=int(self.n_all),
                                  wall_time_s=wall, residual_max=backward, solver="full", rod=g.rod, matrix=g.matrix,
                                  mesh=mesh, timings_s=(("static_and_eigen", wall),),
                                  prepare_time_s=self.prepare_time_s)
        out = ShortRodResult(buckling=buckling, strains=tuple(float(e) for e in strains),
                             placement=(self.matrix_length_m, self.rod_start_m), static=static,
                             axial_stiffness=self.rod_modulus * np.pi * self.a ** 2, rod_start=self.rod_span[0])
        return out.with_strain_warning()

    def ends_label(self, ends: str) -> str:
        """``ends`` where a rod end lies on a platen, ``embedded`` where none does."""
        x0, x1 = self.rod_span
        return ends if (x0 == 0.0 or x1 == self.matrix_length) else "embedded"

    def _mode_records(self, f: np.ndarray, vectors: np.ndarray, backward: float) -> tuple:
        """Modes labelled by the rod axis's deflection (the axis V dofs on the rod, fitted by the Hermite
        rod), their participation from the outer surface's lateral motion along the rod."""
        from ..post.modes import classify_kind, label_modes
        from ..result import ModeRecord
        from ..rod.beam import HermiteBeam

        x0, x1 = self.rod_span
        beam = HermiteBeam.uniform(self.mesh_spec.n_x)
        axis, x_axis = self.dofs[_AXIS, V_]
        on = (x_axis[:, 0] >= x0 - 1e-12) & (x_axis[:, 0] <= x1 + 1e-12)
        fit = beam.interpolation_matrix(np.clip(x_axis[on, 0] - x0, 0.0, 1.0)).toarray()
        q = np.linalg.lstsq(fit, vectors[axis[on]], rcond=None)[0]
        labels = label_modes(beam, q, "pinned")
        dv, xv = self.dofs[_OUTER, V_]
        dw, xw = self.dofs[_OUTER, W_]
        if not np.allclose(xv, xw):
            raise RuntimeError("outer V and W dofs do not pair up")
        sel = (xv[:, 0] >= x0 - 1e-12) & (xv[:, 0] <= x1 + 1e-12)
        w = beam.interpolation_matrix(np.clip(xv[sel, 0] - x0, 0.0, 1.0)) @ q
        u_y = 0.5 * (vectors[dv[sel]] - vectors[dw[sel]])
        part = np.abs(np.sum(u_y * w, axis=0)) / np.maximum(np.sum(w * w, axis=0), np.finfo(float).tiny)
        return tuple(ModeRecord(f=float(fk), n=lab.n, plane="yz", kind=kind, symmetry=lab.symmetry,
                                purity=lab.purity, participation=float(p), residual=backward)
                     for fk, lab, kind, p in zip(f, labels, classify_kind(part), part))


@dataclass(frozen=True)
class ShortRodResult:
    """One short-rod solve. ``buckling``: a :class:`~fem_rodmatrix.result.BucklingResult` whose mode
    f are the rod's peak force at each mode's critical strain in ``pi^2 E_r I_r / L^2``; ``strains``:
    the critical applied (platen) strains of the same modes; ``static``: the pre-stress per unit
    strain (dimensionless: N in E_r I_r / L^2, x in L); ``axial_stiffness``: E_r A (E_r I_r / L^2)."""

    buckling: object
    strains: tuple
    placement: tuple  # (matrix_length_m, rod_start_m)
    static: StaticPrestress = field(repr=False)
    axial_stiffness: float
    rod_start: float

    @property
    def critical_f(self) -> float:
        """f of the critical mode: the lowest local one (the BucklingResult's f_cr), else the lowest."""
        f_cr = self.buckling.f_cr
        return float(f_cr) if np.isfinite(f_cr) else float(self.buckling.f[0])

    @property
    def critical_strain(self) -> float:
        """eps_cr: the applied strain of the critical mode (:attr:`critical_f`)."""
        return self.critical_f * np.pi ** 2 / self.peak_force_per_strain

    @property
    def peak_force_per_strain(self) -> float:
        """N_max per unit applied strain (units E_r I_r / L^2)."""
        return float(np.max(self.static.force))

    @property
    def transfer_efficiency(self) -> float:
        """N_max / (E_r A eps): 1 for a rod strained like the platens (a spanning rod, free outer)."""
        return self.peak_force_per_strain / self.axial_stiffness

    @property
    def f_peak(self) -> float:
        """f = N_max(eps_cr) L^2 / (pi^2 E_r I_r) (the BucklingResult's f_cr when a local mode is
        critical)."""
        return self.critical_f

    @property
    def f_applied(self) -> float:
        """f_eps = E_r A eps_cr L^2 / (pi^2 E_r I_r): the critical applied strain as a force."""
        return self.critical_strain * self.axial_stiffness / np.pi ** 2

    @property
    def surface_shear_strain(self) -> float:
        """Cox's estimate of the matrix shear strain at the rod's surface at eps_cr (the linear
        buckling model needs it << 1)."""
        g = self.buckling
        a, r_out = g.rod.radius_m / g.rod.length_m, g.matrix.radius_m / g.rod.length_m
        return self.static.surface_shear_strain(a, r_out, self.critical_strain)

    def with_strain_warning(self) -> "ShortRodResult":
        """This result, its BucklingResult warning when the matrix shear strain at the rod's surface
        at eps_cr exceeds :data:`SHEAR_STRAIN_WARNING` (the linear buckling strain is then not physical)."""
        from dataclasses import replace

        gamma = self.surface_shear_strain
        if not gamma > SHEAR_STRAIN_WARNING:
            return self
        message = (f"at the critical applied strain {self.critical_strain:.3g} the matrix shears by ~{gamma:.2g} at "
                   f"the rod's surface near its ends (Cox's estimate slip / (a ln(R/a))): beyond small strains "
                   f"there, the linear load transfer and so eps_cr are approximate (docs/short_rods.md; the "
                   f"peak-force f holds while the rod's buckling zone stays at small strain)")
        return replace(self, buckling=replace(self.buckling, warnings=self.buckling.warnings + (message,)))

    def force_profile(self) -> tuple[np.ndarray, np.ndarray]:
        """(x from the rod's start in m, N(x) at eps_cr in N)."""
        rod = self.buckling.rod
        scale_n = rod.bending_stiffness_nm2 / rod.length_m ** 2
        return (self.static.x - self.rod_start) * rod.length_m, self.static.force * self.critical_strain * scale_n

    def short_rod_fields(self) -> dict:
        """The extra JSON fields (SI where a unit is named)."""
        rod = self.buckling.rod
        scale_n = rod.bending_stiffness_nm2 / rod.length_m ** 2
        x, n = self.force_profile()
        return {"matrix_length_m": self.placement[0], "rod_start_m": self.placement[1],
                "critical_strain": self.critical_strain, "strains": list(self.strains),
                "peak_force_n": self.peak_force_per_strain * self.critical_strain * scale_n,
                "f_peak": self.f_peak, "f_applied_strain": self.f_applied,
                "lambda_peak": self.f_peak * np.pi ** 2, "transfer_efficiency": self.transfer_efficiency,
                "platen_force_n": self.static.platen_force * self.critical_strain * scale_n,
                "static_residual": self.static.residual, "surface_shear_strain": self.surface_shear_strain,
                "force_profile": {"x_m": x.tolist(), "force_n": n.tolist()}}

    def to_json(self) -> dict:
        """``buckle --json``'s object with a ``short_rod`` section."""
        from ..result import with_null_warning

        return with_null_warning({**self.buckling.to_json(), "short_rod": self.short_rod_fields()})


def solve_short_rod(geometry: Geometry, placement: RodPlacement, eta: float, ends: str = "pinned",
                    mesh: ShortRodMesh | None = None, n_modes: int = 4) -> ShortRodResult:
    """A rod shorter than the matrix (module docstring): the static shear-lag pre-stress, then the
    buckling strains; ``eta = E_m L^4 / (E_r I_r)`` with L the rod's length."""
    require_matrix_eta(eta)
    require_integer_at_least("modes", n_modes, 1)
    return ShortRodHarmonic(geometry, placement, mesh).result(eta, ends, n_modes)
