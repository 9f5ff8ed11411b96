r"""Is the rod deflection resolved by the mesh? An a-priori error estimate, a refusal, a warning.

Shared by the FE models (no dolfinx, no PETSc). A buckling mode with ``n`` half-waves varies on the
half-wavelength ``L / n``; the error of its eigenvalue depends on how many rod (axial) elements span
it, ``x = n_elements / n``. The estimate below was measured with the harmonic model
(``benchmarks/bench_axisym.py``, ``tests/test_stress.py``; paper geometry a/L = 1.05e-3,
R/L = 0.103, sleeve, sliding ends, eta = 1e3..1e8, n_x from 48 to 192, n_r = 24 and 48, against
the exact sliding-end reference):

* mixed P2/P1 (default), any nu < 1/2 (no locking):

  .. math:: e(x) \approx 0.18\, x^{-6.3}

  (x = 1.45: 1.7e-2 measured, 1.7e-2 estimated; x = 1.94: 3.0e-3 / 2.7e-3; x = 2.67: 4.0e-4 /
  3.6e-4; x = 3.56: 2.5e-5 / 5.9e-5). The rule holds over a/L = 1e-4..1e-1 and R/L = 0.02..10
  (a/L = 0.01, R/L = 0.02, eta = 1e7, x = 1.71: 6.6e-3 measured, 6.6e-3 estimated).
* P2 displacement form: the same plus volumetric locking, which grows like
  ``chi = 1 / (1 - 2 nu)``:

  .. math:: e(x) \approx 0.18\, x^{-6.3} + 0.03\,\chi^{0.8} x^{-3.5} + 2.5\times10^{-6}\chi^{0.9}

  (nu = 0.495, x = 8: 7.5e-4 measured; x = 2.67: 3.8e-2; nu = 0.499, x = 24: 5.8e-4); the last
  term is the radial part of the locking on the default meridian mesh (24 radial elements).
  Above nu = 0.499 (:data:`DISPLACEMENT_MAX_POISSON`) the displacement form is refused outright:
  at nu = 0.4999 it is 0.2 % off even at n = 2 and 37 % at eta = 1e7.

* thin matrix gap (issue 11): the rod is tied to the P2 matrix at its nodes, so the matrix sees the P2
  interpolant of the rod's deflection. Where the gap R - a is thin against the axial element length
  ``h`` the matrix acts as a local (Winkler) foundation, this interpolation error is not compensated
  by the stiffer short-wave response of a thick matrix, and f is too low by up to

  .. math:: e_g(x, g) \approx 0.3\, x^{-4.4} / (1 + 2 g^3),\qquad g = (R - a) / h,

  added to the estimate (:func:`gap_error`). Fitted on 127 harmonic solves against the exact
  reference (``benchmarks/bench_resolution_gap.py``; docs/resolution.md, "Matrix gap"): pinned,
  sleeve, nu = 0.495, a/L = 1e-4..1e-2, (R - a)/a = 0.01..100, eta = 1e3..1e7, 48 and 96 rod
  elements. Thin gaps: R/a = 1.02, eta = 1e3, 48 elements (x = 3): -0.155 % measured (was estimated
  0.018 %), 0.26 % now; every error > 1e-4 is 1.2x-5.3x below its estimate (errors of 1e-5..1e-4,
  far below the 0.1 % warning, down to 0.66x of it). The radial layers do not matter there (n_r =
  6..48 agree to 1 %): the error is axial, converging like h^4.
* fitted range (:func:`outside_fitted_range`): 0.3 <= nu < 1/2, L/a >= 50 (any eta <= 1e12). Outside it
  (measured: nu = -0.5 / -0.9 up to 4x above the estimate, L/a = 10 up to 2x) the estimate is
  multiplied by :data:`OUTSIDE_FIT_FACTOR` and a warning says so.

The half-wave count to check is the largest of (a) the labels n of the modes that define f_cr and
Delta f/f_cr and (b) where the modes are not pure sines (clamped rod ends, or matrix ends other than
``sliding``), the Winkler balance count :func:`winkler_balance_n`: the wavenumber at which rod
bending ``(n pi)^4`` overtakes the foundation ``pi^4 k_n``, i.e. the width of the end boundary layer.
For a fat rod in a matrix stiffer than itself (a/L = 0.1, E_r/E_m < 1) ``k_n`` grows as fast as
``n^4`` and there is no such count: the clamped end then has a corner singularity that converges
slowly (measured: 0.1-0.5 % on f_1..f_3 at 48-192 axial elements); this is refused.

The harmonic model's radial mesh is graded geometrically, ``r_j = a (R/a)^(j/n_r)``; its error
depends on the ratio per layer ``rho = (R/a)^(1/n_r)`` (:func:`check_radial_resolution`):

.. math:: e_r(\rho) \approx 0.015\, (\ln \rho)^4 + 0.04\, (q a)^{1.25} (\ln \rho)^3

measured at n_x = 96-192 (axial error <= 1.5e-6 except at eta = 1e8) against the exact reference,
pinned and clamped, eta = 1e2..1e8, a/L = 1e-6..1e-3, R/L = 0.1..1e4, n_r = 4..48: rho = 1.33:
4.5e-5..1.5e-4 measured / 1.2e-4 estimated; 1.77: 6e-4..1.5e-3 / 1.6e-3; 2.36: 2.5e-3..6.3e-3 /
8.1e-3; 3.14: 7e-3..1.6e-2 / 2.6e-2 (an upper bound above rho ~ 4, where the error saturates).
A thick rod (``q a = n pi a / L`` not small: the field decays within a few rod radii, where the
layers are coarsest relative to it) adds ``0.04 (q a)^1.25 (ln rho)^3`` (a/L = 0.1, n = 5, R/a = 31,
n_r = 12 / 24 / 48: 1.05e-3 / 1.1e-4 / 2.3e-5 measured, 1.7e-3 / 2.1e-4 / 2.6e-5 estimated; a/L =
0.02, n = 7: 1.7e-4 / 2.4e-5 / 4.3e-6 measured, 4.3e-4 / 4.8e-5 / 5.6e-6 estimated).

Rod theory (issue 14): the Euler--Bernoulli rod's own error, shear and the tilting section,
``e ~ pi^2 m^2 (phi m^2 / f + (a/L)^2 / 4)`` of the critical mode (``m = n`` pinned, ``n + 1``
clamped; :mod:`fem_rodmatrix.analytic.rod_theory_error`; 0.92-1.28x the Timoshenko-rod
difference measured on default meshes where it is below 10 %), is not a mesh error:
:func:`rod_theory_warnings` warns above :data:`WARN_ERROR` naming ``--rod-theory timoshenko``
(never refuses; nothing when the rod is already Timoshenko).

Decisions (module constants): an estimate above :data:`REFUSE_ERROR` (1 %) raises
:class:`~fem_rodmatrix.errors.ParameterError` naming the rod element size and the size that would
give :data:`WARN_ERROR` (0.1 %); between the two a warning (same content) goes into the result.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError

#: estimated relative f error above which a solve is refused
REFUSE_ERROR = 1e-2
#: estimated relative f error above which the result carries a warning; also the target of the
#: element size suggested in both messages
WARN_ERROR = 1e-3
#: mixed P2/P1: e = C x^-p (x = rod elements per half-wavelength)
MIXED_ERROR_MODEL = (0.18, 6.3)
#: thin matrix gap: e_g = C x^-p / (1 + k g^m), g = (R - a) / h the gap in axial elements
#: (docs/resolution.md, "Matrix gap"; fitted on 127 harmonic solves, benchmarks/bench_resolution_gap.py)
GAP_ERROR_MODEL = (0.3, 4.4, 2.0, 3.0)
#: harmonic model, geometric radial mesh: e_r = C (ln rho)^4, rho the size ratio per radial layer
RADIAL_ERROR_COEFFICIENT = 0.015
#: thick rod (q a not small, q = n pi / L): e_r += C (q a)^m (ln rho)^3
RADIAL_THICK_ROD_MODEL = (0.04, 1.25)
#: the error model's fitted range (:func:`outside_fitted_range`); outside it the estimate is multiplied
#: by OUTSIDE_FIT_FACTOR (the largest under-estimate measured there) and a warning says so
FITTED_POISSON_MIN = 0.3
FITTED_SLENDERNESS_MIN = 50.0
OUTSIDE_FIT_FACTOR = 4.0
#: the displacement formulation is refused above this Poisson ratio (locking)
DISPLACEMENT_MAX_POISSON = 0.499
#: largest half-wave count searched for the Winkler balance
BALANCE_N_MAX = 400


def gap_error(elements_per_half_wave, gap_half_waves: float) -> float:
    """The thin-gap term ``0.3 x^-4.4 / (1 + 2 g^3)`` with ``g = t x`` the gap R - a in axial elements
    (``t = (R - a) n / L``, the gap in half-wavelengths); module docstring."""
    x = max(float(elements_per_half_wave), 1e-12)
    c, p, k, m = GAP_ERROR_MODEL
    g = float(gap_half_waves) * x
    return c * x ** (-p) / (1.0 + k * g**m)


def estimated_error(elements_per_half_wave, formulation: str = "mixed", poisson: float | None = None,
                    gap_half_waves: float | None = None) -> float:
    """A-priori relative eigenvalue error of a mode spanned by ``x`` rod elements per half-wave;
    ``gap_half_waves`` = (R - a) n / L adds the thin-gap term (:func:`gap_error`)."""
    x = max(float(elements_per_half_wave), 1e-12)
    c, p = MIXED_ERROR_MODEL
    err = c * x ** (-p)
    if gap_half_waves is not None:
        err += gap_error(x, gap_half_waves)
    if formulation == "displacement":
        nu = 0.3 if poisson is None else float(poisson)
        chi = 1.0 / max(1.0 - 2.0 * nu, 1e-12)
        err += 0.03 * chi**0.8 * x ** (-3.5) + 2.5e-6 * chi**0.9
    return float(err)


def elements_needed(tolerance: float, formulation: str = "mixed", poisson: float | None = None,
                    gap_half_waves: float | None = None) -> float:
    """Rod elements per half-wavelength for an estimated error <= ``tolerance`` (inf if unreachable,
    e.g. the radial locking floor of the displacement form exceeds it)."""
    lo, hi = 1.0, 1e4
    if estimated_error(hi, formulation, poisson, gap_half_waves) > tolerance:
        return math.inf
    if estimated_error(lo, formulation, poisson, gap_half_waves) <= tolerance:
        return lo
    for _ in range(80):
        mid = math.sqrt(lo * hi)
        if estimated_error(mid, formulation, poisson, gap_half_waves) > tolerance:
            lo = mid
        else:
            hi = mid
    return hi


def check_formulation(formulation: str, poisson: float) -> None:
    """Refuse the P2 displacement formulation above :data:`DISPLACEMENT_MAX_POISSON` (it locks), and
    the mixed one at nu = 0, where its pressure ``p = lambda div u`` has ``lambda = 0`` (the form
    divides by lambda)."""
    if formulation == "mixed" and poisson == 0.0:
        raise ParameterError("formulation", formulation, "displacement for matrix_poisson = 0 (the mixed form "
                             "carries p = lambda div u and divides by lambda = 0; the displacement form does "
                             "not lock far from nu = 1/2)")
    if formulation == "displacement" and poisson > DISPLACEMENT_MAX_POISSON:
        raise ParameterError(
            "formulation", formulation,
            f"mixed for matrix_poisson = {poisson:g} > {DISPLACEMENT_MAX_POISSON} (the P2 displacement form "
            "locks as nu -> 1/2: +0.2 % on f already at n = 2 and +37 % at eta = 1e7 for nu = 0.4999 on the "
            "default mesh; the mixed form, the default, does not)")


@functools.lru_cache(maxsize=64)
def _k_per_eta_unbounded(rod, matrix, n_max: int) -> np.ndarray:
    """dk_n / d eta, n = 1..n_max, of the bonded section in an unbounded matrix (k is linear in eta;
    cached per geometry, so a sweep pays the Bessel functions once)."""
    from ..analytic.foundation import k_per_eta

    k = np.asarray(k_per_eta(np.arange(1, int(n_max) + 1), rod, matrix, "exact-infinite"), dtype=float)
    k.setflags(write=False)
    return k


def winkler_balance_n(eta: float, rod, matrix, n_max: int = BALANCE_N_MAX) -> tuple[int, bool]:
    """Smallest n with ``n^4 >= k_n`` (rod bending overtakes the foundation), ``k_n`` from the exact
    bonded-section stiffness in an unbounded matrix (Su et al. (2014) units, per mode).

    Returns ``(n, found)``; ``found`` is False when ``k_n > n^4`` up to ``n_max`` (the foundation
    stiffens as fast as the rod: no boundary-layer scale), and then ``n = n_max``.
    """
    if eta <= 0:
        return 1, True
    n = np.arange(1, int(n_max) + 1)
    k = eta * _k_per_eta_unbounded(rod, matrix, int(n_max))
    hit = np.flatnonzero(n.astype(float) ** 4 >= k)
    if hit.size == 0:
        return int(n_max), False
    return int(n[hit[0]]), True


def _percent(err: float) -> str:
    return "> 100 %" if err > 1 else f"{err:.2%}"


def slenderness_warnings(rod) -> tuple:
    """A warning when L/a < 10: the Euler--Bernoulli rod with rigid sections is then a poor model of
    the physical rod (shear and section deformation, paper 003: their effect scales like (a/L)^2)."""
    ratio = rod.length_m / rod.radius_m
    if ratio < 10:
        return (f"rod slenderness L/a = {ratio:.3g} < 10: results are those of an Euler-Bernoulli rod with rigid "
                "sections, which a rod this thick is not (shear deformation matters)",)
    return ()


def critical_n_estimate(eta: float, rod, matrix, n_max: int = BALANCE_N_MAX) -> int:
    """A-priori critical half-wave count: argmin of ``n^2 + k_n / n^2`` (pinned rod, sliding ends) with
    ``k_n`` of the bonded section in an unbounded matrix. A finite matrix held at r = R is stiffer
    (higher n), a free one softer only at low n, where its modes become global: so this is a lower
    bound of the local critical count in practice (paper rod, eta = 1e8: 33, FE 33; a/L = 0.01,
    R/L = 0.02, sleeve, eta = 1e7: 22, FE 28)."""
    if eta <= 0:
        return 1
    n = np.arange(1, int(n_max) + 1)
    k = eta * _k_per_eta_unbounded(rod, matrix, int(n_max))
    return int(n[np.argmin(n**2 + k / n**2)])


@dataclass(frozen=True)
class Resolution:
    """Outcome of :func:`check_resolution` (lengths in units of L unless ``_m``)."""

    half_wave_count: int
    element_size: float
    elements_per_half_wave: float
    estimated_error: float
    required_element_size: float
    required_elements: int
    warnings: tuple = ()


def _half_wave_to_check(critical_n, prior_n, boundary_n) -> tuple[int, int, bool, str]:
    """``(n_check, n_modes, found, source)``: the largest of the mode labels (``n_modes``), ``prior_n`` and
    the boundary-layer count; ``source`` is ``"boundary"`` when the latter wins (``found`` its flag)."""
    counts = [int(n) for n in np.atleast_1d(critical_n) if int(n) > 0] or [1]
    n_modes = max(counts)
    n_check, source = n_modes, "mode"
    if prior_n is not None and int(prior_n) > n_check:
        n_check = int(prior_n)
    found = True
    if boundary_n is not None and int(boundary_n[0]) > n_check:
        n_check, found, source = int(boundary_n[0]), bool(boundary_n[1]), "boundary"
    return n_check, n_modes, found, source


def _gap_half_waves(gap_over_l, n):
    """The gap (R - a) / L in half-wavelengths of ``n`` half-waves (None without a gap)."""
    return None if gap_over_l is None else float(gap_over_l) * n


def _size_text(v: float, length_m) -> str:
    """A length ``v`` (units of L) in metres when ``length_m`` is given, else in L."""
    return f"{v * length_m:.3g} m" if length_m else f"{v:.3g} L"


def _scale_text(n_check: int, n_modes: int, found: bool, source: str, x: float, length_m) -> str:
    """What spans ``x`` rod elements: the critical mode's half-wave or the end boundary layer."""
    size = functools.partial(_size_text, length_m=length_m)
    if source == "mode":
        return (f"the critical mode (n {'=' if n_check == n_modes else '>='} {n_check}, half-wavelength "
                f"L/{n_check} = {size(1.0 / n_check)}) spans {x:.2f} rod elements")
    what = (f"the end boundary layer (Winkler balance n^4 = k_n at n {'=' if found else '>'} {n_check}, "
            f"length L/{n_check} = {size(1.0 / n_check)}; the modes are not pure sines with these "
            f"end conditions) spans {x:.2f} rod elements")
    if not found:
        what += (" (the foundation stiffens as fast as the rod bends: a rod softer than the matrix at "
                 "its own scale, whose clamped-end corner singularity converges slowly)")
    return what


def _gap_text(gap_over_l: float, h: float, length_m) -> str:
    """Note appended when the thin-gap term is most of the estimate."""
    return (f" (a thin matrix gap: R - a = {_size_text(float(gap_over_l), length_m)} = "
            f"{float(gap_over_l) / h:.2g} rod element lengths, where the error falls only like x^-4.4)")


def _fix_text(need: float, h_req: float, n_req: int, warn: float, length_m) -> str:
    """The element size (and count) that brings the estimate to ``warn``, or the mixed formulation."""
    if math.isfinite(need):
        return f"<= {_size_text(h_req, length_m)} (>= {n_req} rod elements along the rod) for ~{warn:.1%}"
    return f"the mixed formulation (the displacement form cannot reach {warn:.1%} here)"


def _higher_modes_warnings(other_n, n_check: int, h: float, formulation: str, poisson, gap_over_l,
                           safety: float, warn: float) -> list[str]:
    """A warning when the highest further reported mode above ``n_check`` is estimated above ``warn``."""
    extra = [int(n) for n in np.atleast_1d(other_n) if int(n) > n_check]
    if not extra:
        return []
    n_hi = max(extra)
    e_hi = safety * estimated_error(1.0 / (n_hi * h), formulation, poisson, _gap_half_waves(gap_over_l, n_hi))
    if e_hi <= warn:
        return []
    return [f"higher reported modes are under-resolved: n = {n_hi} spans {1.0 / (n_hi * h):.2f} "
            f"rod elements per half-wave, estimated f error {_percent(e_hi)} (these modes do not "
            "define the critical load checked above)"]


def check_resolution(rod_element_lengths, critical_n, *, formulation: str = "mixed",
                     poisson: float | None = None, length_m: float | None = None,
                     boundary_n: tuple[int, bool] | None = None, prior_n: int | None = None, other_n=(),
                     parameter: str = "rod_element_size_m", gap_over_l: float | None = None,
                     safety: float = 1.0, refuse: float = REFUSE_ERROR, warn: float = WARN_ERROR) -> Resolution:
    """Check that the rod elements resolve the modes that define f_cr and Delta f/f_cr.

    The scale checked is the largest of the ``critical_n`` labels, ``prior_n`` (a-priori critical
    count, :func:`critical_n_estimate`: labels of badly under-resolved modes saturate near the element
    count) and ``boundary_n`` (:func:`winkler_balance_n`, where the modes are not pure sines). With
    ``x = 1 / (n h)`` elements per half-wave (``h`` the largest of ``rod_element_lengths``, units of
    L) the estimate is ``e = safety * estimated_error(x, formulation, poisson, (R - a) n / L)``.

    Parameters
    ----------
    rod_element_lengths : array_like
        Rod (axial) element lengths in units of L.
    critical_n : int or sequence of int
        Half-wave counts of the modes that define f_cr and Delta f/f_cr.
    length_m : float, optional
        Rod length, to state element sizes in metres in the messages.
    other_n : sequence of int
        Half-wave counts of further reported modes: a warning only, never a refusal.
    gap_over_l : float, optional
        Matrix gap (R - a) / L: adds the thin-gap term (:func:`gap_error`).
    safety, refuse, warn : float
        Factor on the estimate (:data:`OUTSIDE_FIT_FACTOR` outside the fitted range); thresholds.

    Returns
    -------
    Resolution
        With ``warnings`` (strings) when the estimate exceeds ``warn``.

    Raises
    ------
    ParameterError
        Naming ``parameter`` above ``refuse``, with the element size (and count) that gives ``warn``.
    """
    h = float(np.max(np.asarray(rod_element_lengths, dtype=float)))
    if not h > 0:
        raise ParameterError(parameter, h, "> 0")
    n_check, n_modes, found, source = _half_wave_to_check(critical_n, prior_n, boundary_n)
    x = 1.0 / (n_check * h)
    gap_t = _gap_half_waves(gap_over_l, n_check)
    err = safety * estimated_error(x, formulation, poisson, gap_t)
    need = elements_needed(warn / safety, formulation, poisson, gap_t)
    h_req = 1.0 / (need * n_check) if math.isfinite(need) else 0.0
    n_req = math.ceil(need * n_check) if math.isfinite(need) else 0
    what = _scale_text(n_check, n_modes, found, source, x, length_m)
    fix = _fix_text(need, h_req, n_req, warn, length_m)
    if gap_over_l is not None and safety * gap_error(x, gap_t) > 0.5 * err:
        what += _gap_text(gap_over_l, h, length_m)
    if err > refuse:
        raise ParameterError(parameter, float(f"{h * length_m:.4g}") if length_m else float(f"{h:.4g}"),
                             f"{fix}: {what}, estimated f error {_percent(err)} > {refuse:.0%}")
    warnings = []
    if err > warn:
        warnings.append(f"under-resolved: {what}, estimated f error {_percent(err)}; use {parameter} {fix}")
    warnings += _higher_modes_warnings(other_n, n_check, h, formulation, poisson, gap_over_l, safety, warn)
    return Resolution(n_check, h, x, err, h_req, n_req, tuple(warnings))


def radial_error(n_r: int, r_over_a: float, qa: float = 0.0) -> float:
    """``0.015 (ln rho)^4 + 0.04 (q a)^1.25 (ln rho)^3``, ``rho = (R/a)^(1/n_r)``, ``q a = n pi a / L``
    (module docstring; the second term is the thick-rod part, where the field decays within a few
    rod radii)."""
    log_rho = math.log(float(r_over_a)) / int(n_r)
    c, m = RADIAL_THICK_ROD_MODEL
    return RADIAL_ERROR_COEFFICIENT * log_rho**4 + c * max(float(qa), 0.0) ** m * log_rho**3


def check_radial_resolution(n_r: int, r_over_a: float, *, half_wave_count: int = 0, a_over_l: float = 0.0,
                            refuse: float = REFUSE_ERROR, warn: float = WARN_ERROR) -> tuple[float, tuple]:
    """``(estimated error, warnings)`` of the harmonic model's geometric radial mesh of ``n_r``
    layers from r = a to R (:func:`radial_error`; ``q a = half_wave_count pi a_over_l``).

    Raises ParameterError naming ``n_r`` above ``refuse``, with the layer count that gives ``warn``."""
    qa = math.pi * int(half_wave_count) * float(a_over_l)
    err = radial_error(n_r, r_over_a, qa)
    lo, need = 0, 1  # the fewest layers with an estimate <= warn (the estimate falls with n_r)
    while radial_error(need, r_over_a, qa) > warn:
        lo, need = need, 2 * need
    while need - lo > 1:
        mid = (lo + need) // 2
        lo, need = (mid, need) if radial_error(mid, r_over_a, qa) > warn else (lo, mid)
    log_rho = math.log(float(r_over_a)) / int(n_r)
    what = (f"the radial mesh ({n_r} layers from r = a to R = {r_over_a:.4g} a, size ratio "
            f"{math.exp(log_rho):.3g} per layer)")
    if err > refuse:
        raise ParameterError("n_r", int(n_r), f">= {need} radial layers for ~{warn:.1%}: {what}, estimated f "
                             f"error {_percent(err)} > {refuse:.0%}")
    if err > warn:
        return err, (f"under-resolved: {what}, estimated f error {_percent(err)}; use n_r >= {need} for "
                     f"~{warn:.1%}",)
    return err, ()


def check_modes(rod_nodes, modes, case, eta: float, ends: str, formulation: str = "mixed",
                rod_theory: str | None = None) -> Resolution:
    """The check every FE model makes after its eigensolve (one call, shared by the models).

    Strict (refusal above :data:`REFUSE_ERROR`) for the two lowest local modes (f_cr, Delta f/f_cr),
    or, when a global column mode is critical, for the two lowest modes overall; in that case the
    local pair, reported as secondary, is checked with a warning only (on a thin free matrix the first
    local modes can have many more half-waves than the critical column mode). The a-priori critical
    count :func:`critical_n_estimate` backs up the labels of local modes; where the modes are not pure
    sines (clamped rod, or matrix ends other than ``sliding``) the end boundary layer
    :func:`winkler_balance_n` is checked too, also for a critical column mode (measured: a/L = 0.01,
    R/L = 0.02, free outer surface, clamped, eta = 1e7, 48 rod elements: the column mode is 0.23 %
    off, estimate 0.66 %). Adds :func:`slenderness_warnings`, and with ``rod_theory`` given (the
    model's rod theory; None: not checked) :func:`rod_theory_warnings`.

    Parameters
    ----------
    rod_nodes : array_like
        Beam nodes in units of L (``HermiteBeam.nodes``).
    modes : sequence of ModeRecord
        The distinct modes of the result, sorted by f (``kind``, ``n``).
    case : BucklingCase
    eta, ends, formulation
        As solved.
    rod_theory : str, optional
        The rod theory solved with, for :func:`rod_theory_warnings`.
    """
    from dataclasses import replace

    outside = outside_fitted_range(case, eta)
    local = [m for m in modes if m.kind == "local"][:2]
    global_critical = bool(modes) and modes[0].kind == "global"
    strict = list(modes[:2]) if global_critical or not local else local
    boundary, prior = None, None
    if eta > 0:
        prior = critical_n_estimate(eta, case.rod, case.matrix)
        if not (ends == "pinned" and case.matrix_ends == "sliding"):
            boundary = winkler_balance_n(eta, case.rod, case.matrix)
    options = dict(formulation=formulation, poisson=case.matrix.poisson, length_m=case.rod.length_m,
                   parameter="rod_element_size_m", gap_over_l=case.r_over_l - case.a_over_l,
                   safety=OUTSIDE_FIT_FACTOR if outside else 1.0)
    h = np.diff(np.asarray(rod_nodes, dtype=float))
    if global_critical:  # the local-mode estimate does not apply; end boundary layers still do
        res = check_resolution(h, [m.n for m in strict], boundary_n=boundary, other_n=[m.n for m in modes],
                               **options)
    else:
        res = check_resolution(h, [m.n for m in strict], boundary_n=boundary, prior_n=prior,
                               other_n=[m.n for m in modes], **options)
    if global_critical and local:
        extra = check_resolution(h, [m.n for m in local], boundary_n=boundary, prior_n=prior, refuse=math.inf,
                                 **options)
        if extra.warnings:
            res = replace(res, warnings=res.warnings + tuple(f"local modes (a global mode is critical): {w}"
                                                              for w in extra.warnings))
    thick = slenderness_warnings(case.rod) + tuple(f"{note}: the resolution estimates above are multiplied by "
                                                   f"{OUTSIDE_FIT_FACTOR:g}" for note in outside)
    if rod_theory is not None:
        thick += rod_theory_warnings(modes, case.rod, ends, rod_theory)
    return replace(res, warnings=res.warnings + thick) if thick else res


def outside_fitted_range(case, eta: float) -> tuple:
    """Why the error estimate does not apply as fitted (empty when it does): the axial, gap and radial
    terms were fitted on 0.3 <= nu_m < 1/2 and L/a >= 50 (measured outside: up to 4x above the
    estimate at nu_m = -0.5..-0.9, 2x at L/a = 10). Every eta the models accept is covered: at
    eta = 1e10 and 1e12 (paper geometry, x = 2.2 / 4.4 / 2.9) 1.24e-3 / 5.7e-5 / 6.0e-4 measured,
    1.4e-3 / 1.2e-4 / 1.3e-3 estimated (axial + radial)."""
    out = []
    nu, ratio = case.matrix.poisson, case.rod.length_m / case.rod.radius_m
    if nu < FITTED_POISSON_MIN:
        out.append(f"matrix_poisson = {nu:g} is outside the range the error estimate was fitted on "
                   f"({FITTED_POISSON_MIN:g} <= nu < 0.5; measured up to 4x above it at nu = -0.5 and -0.9)")
    if ratio < FITTED_SLENDERNESS_MIN:
        out.append(f"rod slenderness L/a = {ratio:.3g} is outside the range the error estimate was fitted on "
                   f"(L/a >= {FITTED_SLENDERNESS_MIN:g}; measured up to 2x above it at L/a = 10)")
    return tuple(out)


def rod_theory_warnings(modes, rod, ends: str, rod_theory: str = "euler-bernoulli",
                        warn: float = WARN_ERROR) -> tuple:
    """One warning when the Euler--Bernoulli rod's estimated f_cr error exceeds ``warn``.

    ``e = pi^2 m^2 (phi min(m^2 / f, 1) + (a/L)^2 / 4)`` of the lowest local mode (all modes when
    none is local; ``m = n`` pinned, ``n + 1`` clamped;
    :func:`fem_rodmatrix.analytic.rod_theory_error.estimate_from_modes`, which also gives the change
    of Delta f/f_cr quoted). Empty for ``rod_theory`` other than euler-bernoulli, for modes without a
    half-wave label and below ``warn``. ``modes``: ModeRecords; ``rod``: RodSpec (every model offers
    ``--rod-theory timoshenko``)."""
    from ..analytic.rod_theory_error import estimate_from_modes

    if rod_theory != "euler-bernoulli":
        return ()
    pairs = [(m.n, m.f) for m in modes if m.kind == "local"] or [(m.n, m.f) for m in modes]
    pairs = [(n, f) for n, f in pairs if n >= 1 and f > 0]
    if not pairs:
        return ()
    est = estimate_from_modes(pairs, rod.radius_m / rod.length_m, rod.poisson, ends)
    if not est.f_cr > warn:
        return ()
    d = sorted(f for _, f in pairs)
    delta = ""
    if len(d) > 1:
        d_eb = d[1] / d[0] - 1.0
        delta = (f"; Delta f/f_cr = {d_eb:.3g} off by up to {est.delta_f_over_f_cr:.1e}" if est.delta_is_bound
                 else f"; Delta f/f_cr = {d_eb:.3g} off by {est.delta_f_over_f_cr:+.1e}")
    return (f"Euler-Bernoulli rod: f_cr estimated {_percent(est.f_cr)} too high (rod shear and section tilt at "
            f"L/a = {rod.length_m / rod.radius_m:.3g}: pi^2 m^2 (a/L)^2 terms of the critical n = {est.n} mode, "
            f"m = {est.m}{delta}); use --rod-theory timoshenko",)


def result_rod_theory_warnings(result, warn: float = WARN_ERROR) -> tuple:
    """:func:`rod_theory_warnings` of a BucklingResult (its model, ends, rod and modes; the rod theory
    from its mesh description, Euler--Bernoulli where it names none)."""
    theory = dict(result.mesh).get("rod_theory", "euler-bernoulli")
    return rod_theory_warnings(result.modes, result.rod, result.ends, theory, warn)
