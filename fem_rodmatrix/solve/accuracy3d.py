r"""The coarsest 3D mesh whose a-priori error estimate meets a requested accuracy (``--accuracy REL`` on a
scene without axisymmetry; issue 16).

The 3D model's structured surface mesh (:class:`~fem_rodmatrix.mesh.MeshSpec`, ``structured``
hexahedra) has four knobs: the rod (axial) element size, the elements around each hole, the radial
grading of the O-grid layers and the far-field size. The estimate of the relative error of f_1, f_2 is
a sum of one term per knob, each a power law fitted on the concentric scene, where the exact-finite
foundation is the reference of the 3D model on the same geometry
(``benchmarks/bench_accuracy.py calibrate3d``, ``benchmarks/results/accuracy3d_calibration.json``,
docs/resolution.md "3D cross-section"):

.. math::

    e \approx \max(C_x x^{-p_x}, e_g) + C_\theta (12 / N)^{p_\theta} + C_r (\ln q)^{p_r}
      \;[+\; C_s\ \text{several rods}] \;[+\; C_T e_{EB} x^{-2}\ \text{Timoshenko}] + e_0 + e_{rod}

(the constants and their measurements beside them below; e_0 = :data:`FLOOR`, the additive model's
residual on the finest meshes; every term is an upper bound of a measured error of either sign)

* ``x = n_axial / n_check`` rod elements per half-wave of the finest mode that matters (``n_check``
  as :func:`fem_rodmatrix.solve.accuracy.choose_harmonic`: n_2 + 1, clamped + 1, from the analytic
  spectrum of the concentric cylinder of the scene's radius); ``e_g`` the harmonic model's thin-gap
  term (:func:`~fem_rodmatrix.solve.resolution.gap_error`, on the thinnest wall beside a rod): the
  limit of the same axial error where the wall is thin against the rod elements (at R = 1 cm, where
  it was calibrated, the fitted power law is the larger);
* ``N`` elements around the hole;
* ``q`` the radial size ratio of the O-grid layers as resolved (``ResolvedSizes.grading``). The far-field
  size acts on the O-grid only through ``q`` (the mesh lowers the ratio of every layer until the
  outermost is no thicker than it), so it has no term of its own there; the chooser sets it to the
  matrix width (never binding: the layers are self-similar, ~(q - 1) r thick at radius r, and resolve
  the field's decay length 1 / q_n wherever it matters as they resolve the near field). With several
  rods the section beyond each rod's annulus is triangulated with sizes ``h_0 + (q - 1) d`` (the same
  grading): the constant ``C_s`` (:data:`SECTION_EXTRA`);
* ``e_rod`` the rod theory's own error against a solid rod, and the rod theory chosen with it (as the
  harmonic model's :func:`fem_rodmatrix.solve.accuracy.choose_harmonic` does, issue 14):

  - Euler--Bernoulli: ``e_EB`` (:func:`fem_rodmatrix.analytic.rod_theory_error.mode_error` of the
    critical mode, docs/rod_theory.md section 7);
  - Timoshenko: its residual ``0.3 (m a / L)^2`` (m = n, clamped n + 1), the harmonic choice's
    (:data:`fem_rodmatrix.solve.accuracy.SOLID_RESIDUAL`, measured 0.28-0.30 on the bare pinned rod;
    on issue 14's clamped rod 7.5e-4 estimated, 6.3e-4 between the exact-finite Timoshenko reference
    and the solid-rod peer, docs/rod_theory.md section 9.1), and its element's shear part, which
    converges at order 2 only: ``+ C_T e_EB x^-2`` in the axial term, ``C_T`` =
    :data:`fem_rodmatrix.solve.accuracy.TIMOSHENKO_ELEMENT` = 1.4 (the rod elements are the harmonic
    model's on the same nodes; in the 3D convergence series of section 9.1, clamped, x = 1.9-7.1, the
    Timoshenko-minus-EB excess on f_1, f_2 is 0.16-0.24 e_EB x^-2, so 1.4 is 5.7-8.6x above it there).

  The mesh gets ``REL - e_rod`` where e_rod <= REL / 2, else REL / 2 and a warning. **The rule** is
  the harmonic choice's: the Euler--Bernoulli rod while its error is within the rod theory's share
  of the request, ``e_EB <= REL / 3`` (:data:`THEORY_SHARE`), else the Timoshenko rod; the other rod
  where the preferred one has no mesh within the budget (the Euler--Bernoulli rod only while its
  estimate meets REL, e_EB <= REL / 2). Above the share the switch is the cheaper way to meet REL:
  there the Euler--Bernoulli mesh gets at most 2 REL / 3 and nothing once e_EB > REL / 2, the
  Timoshenko one ``REL - 0.3 (m a/L)^2`` less its element term, and the two rods have the same dofs on
  a mesh (docs/rod_theory.md section 9.2). Below it the Euler--Bernoulli rod is kept even where the
  Timoshenko mesh would be smaller (63 kept choices of L/a = 100, 200 and the paper's wire, eta =
  1e3..1e5, both ends, requests 3e-4..2e-2: at most 24 % fewer estimated dofs, the wire at eta = 1e5
  and 8e-4; 16 % at 1e-3; L/a = 200 19 %; and no Timoshenko choice where the Euler--Bernoulli mesh
  meeting REL was smaller): it is the rod the 3D calibration and its references were measured with,
  and the paper's wire keeps today's meshes down to requests of ~8e-4 (e_EB = 2.6e-4 at eta = 1e5). Where no Timoshenko mesh
  meets its share (the element term and the axial range, or the budget) the rod of the smaller total
  estimate is taken on the smallest share a mesh reaches, and :func:`accuracy_warnings_3d` says a
  beam theory stops there (the solid-rod reference, ``--coupling solid``, is what would meet it).

The chooser (:func:`choose_3d`) searches N (multiples of 4 from 12) and q for each rod theory, gives the
axial term what is left, and keeps the combination with the fewest estimated dofs (the estimate of
``commands.common.check_3d_mesh_budget``); a request no mesh within :data:`MAX_DOFS` meets is refused
naming ``accuracy`` and the reachable range.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from .case import Geometry

#: rod elements per half-wave: C_x x^-p_x. Fitted on the axial series (13, 17, 21, 25, 29 rod elements
#: against 41; 12 around, q = 1.5): observed order 4.2 at eta = 1e5 pinned (x = 1.86..4.14; 3.3-4.5 in
#: the other four cases), C the largest of the ten |error| x^4.2 (eta = 1e5 pinned, f_2: 0.044;
#: clamped 0.018, eta = 1e4 0.028 / 0.012, eta = 1e3 0.039). The 3D model's rod elements converge
#: at order ~4, not the harmonic model's 6.3; the error is negative (f too low) where it dominates.
AXIAL_MODEL = (0.045, 4.2)
#: elements around the hole: C_theta (12 / N)^p_theta, from N = 12, 16, 20, 24 (17 rod elements,
#: q = 1.5): the differences f(N) - f(12) fall in the ratios 1 : 1.35 : 1.45, order 3.3; the N = 12
#: term, d_16 / (1 - 0.75^3.3), is 4.7e-4 (eta = 1e5 pinned f_1) .. 6.8e-4 (eta = 1e4 pinned f_1,
#: 1e5 pinned f_2), positive (too stiff); C_theta = 8e-4 keeps the estimate >= 1.2x the error where this
#: term is most of it (eta = 1e4 pinned, 41 rod elements: 7.3e-4 measured)
AROUND_MODEL = (8e-4, 3.3)
#: radial layers: C_r (ln q)^p_r, from q = 2, 1.7, 1.5, 1.3, 1.2 (17 rod elements, 12 around): f(q) -
#: f(1.5) = +6.1e-4, +1.5e-4, -5e-5, -3e-5 (eta = 1e4 pinned), 7.0e-4 .. -4.9e-5 (1e5 f_2); order 4.5,
#: C 3.4e-3 .. 4.4e-3 from the points. About 4x below the harmonic model's 0.015 (ln rho)^4
RADIAL_MODEL = (4.5e-3, 4.5)
#: several rods (the section mesh: the O-grid annulus to r_0 = 4 a .. L/20, triangles beyond): one
#: centred rod in the section mesh differs from the O-grid at the same (rod elements, N, q) by at most
#: 5.4e-5 (q = 1.5: -3.7e-5 / -5.4e-5 at eta = 1e5 / 1e4; 1.3: +1e-5; N = 16: -3.4e-5; its far field
#: capped at the rod element size 3.88 mm: -3.3e-5 / -3.8e-5, i.e. the cap itself changes < 1e-5); its
#: q = 2 is 2.3e-4 below the O-grid's (a shorter annulus), covered by the radial term
SECTION_EXTRA = 6e-5
#: the additive model's residual at the finest meshes (E(41 rod elements, 12, 1.5) minus the three
#: terms: 1.6e-5 at eta = 1e5 and 1e4), doubled
FLOOR = 3e-5
#: fitted ranges: x (1.62-7.25 calibrated), N (12-24 calibrated; 28 and 32, which only requests below
#: 3e-4 take, checked there: docs/resolution.md, "Tighter requests"), q (1.2-2.0)
X_RANGE = (1.6, 7.3)
AROUND_CHOICES = (12, 16, 20, 24, 28, 32)
GRADING_CHOICES = tuple(round(1.2 + 0.05 * k, 2) for k in range(17))  # 1.2 .. 2.0
#: calibrated eta range (critical n = 2..6 on the paper's geometry); the error terms showed no trend in eta
ETA_RANGE = (1e3, 1e5)
#: the 3D mesh budget (P2 dofs): commands.common.MAX_3D_DOFS (not imported: commands import solve)
MAX_DOFS = 1_000_000
#: peak memory ~ GB (dofs / 1e5)^p of the full model (no symmetry): the calibration runs (1.04 GB at 45k
#: dofs, 2.02 at 88k, 3.28 at 144k), the pair at 1e-3 (4.08 at 158k), benchmarks/results/memory.json
#: (7.56 at 288k): ru_maxrss of one process; the pair at 6e-4 (326k estimated) was past 10.4 GB when stopped
MEMORY_MODEL = (2.45, 1e5, 1.15)


def axial_error(x: float) -> float:
    """``C_x x^-p_x`` (:data:`AXIAL_MODEL`), x rod elements per half-wave."""
    c, p = AXIAL_MODEL
    return c * max(float(x), 1e-12) ** (-p)


def around_error(n_around: int) -> float:
    """``C_theta (12 / N)^p_theta`` (:data:`AROUND_MODEL`)."""
    c, p = AROUND_MODEL
    return c * (12.0 / int(n_around)) ** p


def radial_error_3d(ratio: float, several_rods: bool = False) -> float:
    """``C_r (ln q)^p_r`` (+ :data:`SECTION_EXTRA` for the several-rod section), q the layers' size ratio."""
    c, p = RADIAL_MODEL
    log_q = math.log(max(float(ratio), 1.0 + 1e-9))
    return c * log_q**p + (SECTION_EXTRA if several_rods else 0.0)


def memory_gb(dofs: float) -> float:
    """Estimated peak memory of a 3D preparation (:data:`MEMORY_MODEL`)."""
    gb, ref, p = MEMORY_MODEL
    return gb * (float(dofs) / ref) ** p


@dataclass(frozen=True)
class Accuracy3DChoice:
    """What :func:`choose_3d` picked and why (estimates are relative errors of f_1, f_2)."""

    n_axial: int
    elements_around_hole: int
    grading: float  # the layers' size ratio (as resolved: the far field does not bind)
    radial_layers: int
    far_field_size_m: float
    rod_length_m: float
    critical_n: int
    n_check: int
    estimate_axial: float
    estimate_around: float
    estimate_radial: float
    estimate_rod_theory: float
    dofs_estimate: int
    rods: int = 1
    notes: tuple = ()  # where the scene lies outside the calibration (:func:`calibration_notes`)
    model: str = "3d"
    rod_theory: str = "euler-bernoulli"
    #: the Timoshenko element's shear part, ``C_T e_EB x^-2`` (0 for the Euler--Bernoulli rod)
    estimate_rod_element: float = 0.0
    #: m of the rod-theory estimates: the critical n, clamped n + 1
    theory_half_waves: int = 0
    #: the Euler--Bernoulli rod's own error (the estimate it would have had; the switch's reason)
    estimate_euler_bernoulli: float = 0.0

    @property
    def estimate_mesh(self) -> float:
        return self.estimate_axial + self.estimate_rod_element + self.estimate_around + self.estimate_radial + FLOOR

    @property
    def estimate(self) -> float:
        return self.estimate_mesh + self.estimate_rod_theory

    @property
    def memory_gb_estimate(self) -> float:
        return memory_gb(self.dofs_estimate)

    @property
    def mesh_spec(self):
        """The :class:`~fem_rodmatrix.mesh.MeshSpec` (structured hexahedra, uniform rod elements); the rod
        theory goes beside it (:meth:`model_options`: a MeshSpec has no rod theory)."""
        return mesh_spec_for(self.n_axial, self.elements_around_hole, self.grading, self.far_field_size_m,
                             self.rod_length_m)

    def model_options(self, options=None):
        """``options`` (default ``ModelOptions()``) with this choice's ``mesh_spec`` and ``rod_theory``: what
        ``models.prepare("3d", geometry, ...)`` needs to solve the chosen model."""
        from dataclasses import replace

        from ..models import ModelOptions

        return replace(options or ModelOptions(), mesh_spec=self.mesh_spec, rod_theory=self.rod_theory)

    def as_dict(self) -> dict:
        def g(v):
            return float(f"{v:.3g}")

        return {"model": self.model, "rod_theory": self.rod_theory, "n_axial": self.n_axial,
                "elements_around_hole": self.elements_around_hole, "grading": g(self.grading),
                "radial_layers": self.radial_layers, "far_field_size_m": g(self.far_field_size_m),
                "critical_n": self.critical_n, "n_check": self.n_check, "estimate": g(self.estimate),
                "estimate_mesh": g(self.estimate_mesh), "estimate_axial": g(self.estimate_axial),
                "estimate_around": g(self.estimate_around), "estimate_radial": g(self.estimate_radial),
                "estimate_rod_theory": g(self.estimate_rod_theory), "estimate_rod_element": g(self.estimate_rod_element),
                "estimate_euler_bernoulli": g(self.estimate_euler_bernoulli),
                "theory_half_waves": self.theory_half_waves, "dofs_estimate": self.dofs_estimate,
                "memory_gb_estimate": g(self.memory_gb_estimate)}


def mesh_spec_for(n_axial: int, around: int, grading: float, far_field_size_m: float, length_m: float):
    """MeshSpec of the structured surface mesh with ``n_axial`` uniform rod elements (no n_max cap),
    ``around`` elements around each hole and radial ratio ``grading``."""
    from ..mesh import mesh_spec_for_level

    h = length_m / int(n_axial)
    return mesh_spec_for_level("default", "surface").with_changes(
        rod_element_size_m=h, far_field_size_m=max(h, far_field_size_m), n_max=1, elements_per_half_wavelength=1,
        grading=float(grading), elements_around_hole=int(around))


def estimated_dofs(sizes, around: int, n_axial: int | None = None) -> int:
    """P2 dofs of a structured mesh, as ``commands.common.check_3d_mesh_budget`` estimates them
    (25.5 per axial layer, radial layer and element around; several rods: 2 x that per rod)."""
    n_ax = sizes.axial_layers if n_axial is None else int(n_axial)
    rods = 2 * len(sizes.rod_centres) if sizes.rod_centres else 1
    return int(rods * 25.5 * n_ax * sizes.radial_layers * int(around))


def rod_element_error(x: float, shear: float) -> float:
    """The Timoshenko element's shear part ``C_T e_EB x^-2`` (module docstring; ``shear`` = e_EB, 0 for
    the Euler--Bernoulli rod)."""
    from .accuracy import TIMOSHENKO_ELEMENT

    return TIMOSHENKO_ELEMENT * float(shear) * max(float(x), 1e-12) ** -2


def _axial_elements(share: float, n_check: int, gap_half_waves: float, shear: float = 0.0) -> int | None:
    """Fewest rod elements whose axial + thin-gap (+ Timoshenko element) estimate is <= share (None
    beyond X_RANGE)."""
    from .resolution import gap_error

    def err(x):
        return max(axial_error(x), gap_error(x, gap_half_waves)) + rod_element_error(x, shear)

    lo, hi = X_RANGE
    if err(hi) > share:
        return None
    if err(lo) <= share:
        return math.ceil(lo * n_check)
    for _ in range(60):
        mid = math.sqrt(lo * hi)
        lo, hi = (mid, hi) if err(mid) > share else (lo, mid)
    return math.ceil(hi * n_check)


@dataclass(frozen=True)
class _Cross:
    """One cross-section candidate: N around, resolved ratio and layers, its error terms."""

    around: int
    grading: float
    radial_layers: int
    e_around: float
    e_radial: float
    dofs_per_axial_element: float


def _cross_sections(geometry: Geometry, far_m: float) -> list[_Cross]:
    """Every (N, q) of :data:`AROUND_CHOICES` x :data:`GRADING_CHOICES` resolved for the scene."""
    from ..mesh import resolve_sizes

    several = geometry.matrix.rod_positions_m is not None
    out = []
    for around in AROUND_CHOICES:
        for grading in GRADING_CHOICES:
            spec = mesh_spec_for(1, around, grading, far_m, geometry.rod.length_m)
            sizes = resolve_sizes(geometry.rod, geometry.matrix, spec, warn=False)
            out.append(_Cross(around, grading, sizes.radial_layers, around_error(around),
                              radial_error_3d(sizes.grading, several), estimated_dofs(sizes, around, 1)))
    return out


def _scene_far_field_m(geometry: Geometry) -> float:
    """The far-field size the chooser gives the mesh: the matrix's widest half-width (never binding)."""
    return max(geometry.matrix.half_widths_m)


def reference_half_waves(geometry: Geometry, eta: float, ends: str) -> tuple[int, int, float]:
    """(critical n, n_check, f_cr) from the analytic exact-finite spectrum of the concentric cylinder of
    the scene's radius (a block: its inscribed half-width); ``n_check`` = max(n_1, n_2) + 1 (+1 clamped),
    as :func:`fem_rodmatrix.solve.accuracy.choose_harmonic`."""
    from ..analytic.reference import winkler_spectrum
    from ..config import MatrixSpec

    matrix = MatrixSpec(radius_m=geometry.matrix.radius_m, poisson=geometry.matrix.poisson)
    outer = "free" if geometry.outer == "free" else "sleeve"
    spectrum, _ = winkler_spectrum(eta, ends, geometry.rod, matrix, "exact-finite", outer, n_modes=2)
    n1, n2 = (int(n) for n in spectrum.n[:2])
    return n1, max(n1, n2) + 1 + (1 if ends == "clamped" else 0), float(spectrum.f_cr)


#: the rod theories the 3D choice picks between (module docstring, "the rule")
ROD_THEORIES_3D = ("euler-bernoulli", "timoshenko")
#: the Euler--Bernoulli rod is kept while its own error is within this share of the request: the
#: harmonic choice's rod-theory share (solve/accuracy.py, each term a third)
THEORY_SHARE = 1.0 / 3.0


def theory_half_waves(critical_n: int, ends: str) -> int:
    """m of the rod-theory estimates: the critical n, clamped n + 1 (analytic/rod_theory_error.py)."""
    return int(critical_n) + (1 if ends == "clamped" else 0)


def rod_theory_error_3d(geometry: Geometry, eta: float, ends: str, rod_theory: str = "euler-bernoulli") -> float:
    """A rod theory's own f_cr error against a solid rod (module docstring): Euler--Bernoulli
    ``mode_error`` of the critical mode (docs/rod_theory.md section 7); Timoshenko the harmonic choice's
    residual ``SOLID_RESIDUAL (m a/L)^2``."""
    from ..analytic.rod_theory_error import mode_error
    from ..errors import require_choice
    from .accuracy import SOLID_RESIDUAL

    rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES_3D)
    n1, _, f_cr = reference_half_waves(geometry, eta, ends)
    if rod_theory == "timoshenko":
        return SOLID_RESIDUAL * (theory_half_waves(n1, ends) * geometry.a_over_l) ** 2
    return float(mode_error(n1, f_cr, geometry.a_over_l, geometry.rod.poisson, ends))


def mesh_share(rel: float, e_theory: float) -> float:
    """What the mesh may add: ``rel - e_rod`` where e_rod <= rel / 2, else rel / 2 (module docstring)."""
    return rel - e_theory if e_theory <= 0.5 * rel else 0.5 * rel


def _best(crosses, share: float, n_check: int, gap_t: float, max_dofs: float, shear: float = 0.0):
    """(dofs, cross, n_axial) with the fewest estimated dofs meeting ``share`` within ``max_dofs``, or None
    (``shear``: e_EB for the Timoshenko element's term, 0 for the Euler--Bernoulli rod)."""
    best = None
    for c in crosses:
        left = share - c.e_around - c.e_radial - FLOOR
        if left <= 0:
            continue
        n_axial = _axial_elements(left, n_check, gap_t, shear)
        if n_axial is None:
            continue
        dofs = c.dofs_per_axial_element * n_axial
        if dofs <= max_dofs and (best is None or dofs < best[0]):
            best = (dofs, c, n_axial)
    return best


@dataclass(frozen=True)
class _Scene:
    """What the choice needs of (geometry, eta, ends), computed once."""

    critical_n: int
    n_check: int
    gap_half_waves: float
    e_euler_bernoulli: float
    e_timoshenko: float
    crosses: list
    far_field_size_m: float


def _scene(geometry: Geometry, eta: float, ends: str) -> _Scene:
    n1, n_check, _ = reference_half_waves(geometry, eta, ends)
    gap_t = geometry.matrix.wall_gap_m(geometry.rod) / geometry.rod.length_m * n_check
    far_m = _scene_far_field_m(geometry)
    return _Scene(n1, n_check, gap_t, rod_theory_error_3d(geometry, eta, ends),
                  rod_theory_error_3d(geometry, eta, ends, "timoshenko"), _cross_sections(geometry, far_m), far_m)


def _pick(scene: _Scene, rel: float, max_dofs: float, rod_theory: str | None = None):
    """(rod theory, its error, shear, best) by the module docstring's rule, or None when no rod theory
    has a mesh within ``max_dofs``: the Euler--Bernoulli rod where e_EB <= :data:`THEORY_SHARE` rel,
    else the Timoshenko rod; the other where the preferred one has no mesh meeting its share (the
    Euler--Bernoulli rod only where its whole estimate meets rel: e_EB <= rel / 2); else the rod of
    the smaller total estimate, each on the finest mesh it gets (:func:`_best_effort`), warned.
    ``rod_theory`` given: that rod only."""
    e_eb, e_t = scene.e_euler_bernoulli, scene.e_timoshenko
    eb = None if rod_theory == "timoshenko" else _best(scene.crosses, mesh_share(rel, e_eb), scene.n_check,
                                                         scene.gap_half_waves, max_dofs)
    if rod_theory == "euler-bernoulli":
        return None if eb is None else ("euler-bernoulli", e_eb, 0.0, eb)
    t = _best(scene.crosses, mesh_share(rel, e_t), scene.n_check, scene.gap_half_waves, max_dofs, shear=e_eb)
    eb_meets = eb is not None and e_eb <= 0.5 * rel
    if eb_meets and (e_eb <= THEORY_SHARE * rel or t is None):
        return "euler-bernoulli", e_eb, 0.0, eb
    if t is not None:
        return "timoshenko", e_t, e_eb, t
    t_share, t = _best_effort(scene, mesh_share(rel, e_t), rel, max_dofs, e_eb)
    if t is not None and (eb is None or e_t + t_share < e_eb + mesh_share(rel, e_eb)):
        return "timoshenko", e_t, e_eb, t
    return None if eb is None else ("euler-bernoulli", e_eb, 0.0, eb)


def _best_effort(scene: _Scene, share: float, rel: float, max_dofs: float, shear: float):
    """(share, best) of the Timoshenko rod on the smallest mesh share above ``share`` (steps of 1.1x, up
    to ``rel``) that a mesh within ``max_dofs`` meets; (share, None) when none up to ``rel`` does."""
    while share <= rel:
        best = _best(scene.crosses, share, scene.n_check, scene.gap_half_waves, max_dofs, shear=shear)
        if best is not None:
            return share, best
        share *= 1.1
    return share, None


def reachable_accuracy(geometry: Geometry, eta: float, ends: str, max_dofs: float = MAX_DOFS,
                       rod_theory: str | None = None) -> float:
    """The smallest request :func:`choose_3d` meets within ``max_dofs`` (log bisection to 2 %)."""
    from .accuracy import ACCURACY_RANGE

    scene = _scene(geometry, eta, ends)
    lo, hi = ACCURACY_RANGE
    if _pick(scene, lo, max_dofs, rod_theory) is not None:
        return lo
    if _pick(scene, hi, max_dofs, rod_theory) is None:
        return math.inf
    while hi / lo > 1.02:
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if _pick(scene, mid, max_dofs, rod_theory) is not None else (mid, hi)
    return hi


def choose_3d(geometry: Geometry, eta: float, ends: str, rel: float, max_dofs: float = MAX_DOFS,
              rod_theory: str | None = None) -> Accuracy3DChoice:
    """The 3D mesh and rod theory with the fewest estimated dofs whose estimate on f_1, f_2 is within
    ``rel`` (module docstring: the Timoshenko rod where the Euler--Bernoulli error exceeds rel / 2 or
    where it is cheaper); ``rod_theory`` given: that rod only (``euler-bernoulli``: the rule before the
    switch, the mesh on rel / 2 and a warning where e_EB > rel / 2). ParameterError naming ``accuracy``
    and the reachable range when no mesh is within ``max_dofs``."""
    from ..errors import require_choice
    from .accuracy import ACCURACY_RANGE, check_accuracy
    from .resolution import gap_error

    rel = check_accuracy(rel)
    if rod_theory is not None:
        require_choice("rod_theory", rod_theory, ROD_THEORIES_3D)
    scene = _scene(geometry, eta, ends)
    picked = _pick(scene, rel, max_dofs, rod_theory)
    if picked is None:
        reach = reachable_accuracy(geometry, eta, ends, max_dofs, rod_theory)
        where = f"[{reach:.2g}, {ACCURACY_RANGE[1]:g}]" if math.isfinite(reach) else "none"
        raise ParameterError("accuracy", rel, f"a relative error in {where} for this scene with the 3D model (a finer "
                             f"mesh would exceed its budget of {max_dofs:.2g} dofs, ~{memory_gb(max_dofs):.0f} GB)")
    theory, e_theory, shear, (dofs, c, n_axial) = picked
    x = n_axial / scene.n_check
    return Accuracy3DChoice(n_axial, c.around, c.grading, c.radial_layers, scene.far_field_size_m,
                            geometry.rod.length_m, scene.critical_n, scene.n_check,
                            max(axial_error(x), gap_error(x, scene.gap_half_waves)), c.e_around, c.e_radial, e_theory,
                            int(dofs), len(geometry.matrix.rod_centres_m), calibration_notes(geometry, eta),
                            rod_theory=theory, estimate_rod_element=rod_element_error(x, shear),
                            theory_half_waves=theory_half_waves(scene.critical_n, ends),
                            estimate_euler_bernoulli=scene.e_euler_bernoulli)


def calibration_notes(geometry: Geometry, eta: float) -> tuple:
    """What of the scene lies outside the calibration (concentric cylinder, sleeve, sliding ends, eta in
    :data:`ETA_RANGE`): one note each, for the result's warnings."""
    notes = []
    if not ETA_RANGE[0] <= eta <= ETA_RANGE[1]:
        notes.append(f"eta = {eta:g} is outside the 3D estimate's calibration ({ETA_RANGE[0]:g}..{ETA_RANGE[1]:g}, "
                     "critical n <= 6): the choice applies the fitted terms as they are")
    if geometry.outer != "sleeve" or geometry.matrix_ends != "sliding":
        notes.append(f"outer {geometry.outer}, matrix ends {geometry.matrix_ends}: the 3D estimate was calibrated on "
                     "the sleeve with sliding ends")
    return tuple(notes)


def accuracy_warnings_3d(choice: Accuracy3DChoice, rel: float) -> tuple:
    """The choice's calibration notes, and a warning when its rod theory's own error takes more than half
    the request (the mesh got only rel / 2): the Timoshenko rod's residual (a beam theory stops there:
    only the solid-rod reference would meet it), or the Euler--Bernoulli error where the Timoshenko
    rod's mesh would exceed the budget."""
    notes = tuple(f"--accuracy {rel:g}: {note}" for note in choice.notes)
    if choice.estimate <= rel:
        return notes
    tail = (f"the mesh chosen meets half the request (mesh estimate {choice.estimate_mesh:.1e}, total "
            f"{choice.estimate:.1e})")
    if choice.rod_theory == "timoshenko":
        return notes + (f"--accuracy {rel:g} is out of a beam theory's reach here: the Timoshenko rod's own error "
                        f"against a solid rod is ~{choice.estimate_rod_theory:.1e} (0.3 (m a/L)^2, m = "
                        f"{choice.theory_half_waves}; --coupling solid is the solid-rod reference); {tail}",)
    return notes + (f"--accuracy {rel:g} is out of the 3D model's reach here: its Euler-Bernoulli rod's own error against a "
            f"solid rod is ~{choice.estimate_rod_theory:.1e} (shear and section tilt of the critical mode) and the "
            f"Timoshenko rod's mesh would exceed the budget; {tail}",)


def mesh_estimate(geometry: Geometry, spec, eta: float, ends: str, rod_theory: str = "euler-bernoulli") -> dict | None:
    """The estimate of the module docstring for a given 3D ``spec`` (any structured-hexahedron surface
    mesh, e.g. a named level), term by term, without the rod theory's own error (with the Timoshenko
    element's term ``rod_element`` for ``rod_theory="timoshenko"``, 0 otherwise); None for the mesh kinds it was not
    fitted on (line coupling, tetrahedra, split prisms). For the models' post-solve checks
    (fem/solid3d.py ``check_resolution`` uses the harmonic model's axial term today, which is 1.3-4x
    below the 3D model's measured axial error at x = 2.4-4)."""
    from ..mesh import resolve_sizes
    from .resolution import gap_error

    if spec.variant != "surface-hex":
        return None
    sizes = resolve_sizes(geometry.rod, geometry.matrix, spec, warn=False)
    _, n_check, _ = reference_half_waves(geometry, eta, ends)
    x = sizes.axial_layers / n_check
    gap_t = geometry.matrix.wall_gap_m(geometry.rod) / geometry.rod.length_m * n_check
    terms = {"axial": max(axial_error(x), gap_error(x, gap_t)), "around": around_error(spec.elements_around_hole),
             "radial": radial_error_3d(sizes.grading, sizes.rod_centres is not None), "floor": FLOOR,
             "rod_element": rod_element_error(x, rod_theory_error_3d(geometry, eta, ends))
             if rod_theory == "timoshenko" else 0.0}
    return terms | {"estimate": sum(terms.values()), "n_check": n_check, "elements_per_half_wave": x}
