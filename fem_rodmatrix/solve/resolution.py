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

The half-wave count to check is the largest of (a) the labels n of the modes that define f_cr and
Delta f/f_cr and (b) where the modes are not pure sines (clamped rod ends, or matrix ends other than
``sliding``), the Winkler balance count :func:`winkler_balance_n`: the wavenumber at which rod
bending ``(n pi)^4`` overtakes the foundation ``pi^4 k_n``, i.e. the width of the end boundary layer.
For a fat rod in a matrix stiffer than itself (a/L = 0.1, E_r/E_m < 1) ``k_n`` grows as fast as
``n^4`` and there is no such count: the clamped end then has a corner singularity that converges
slowly (measured: 0.1-0.5 % on f_1..f_3 at 48-192 axial elements); this is refused.

The harmonic model's radial mesh is graded geometrically, ``r_j = a (R/a)^(j/n_r)``; its error
depends on the ratio per layer ``rho = (R/a)^(1/n_r)`` (:func:`check_radial_resolution`):

.. math:: e_r(\rho) \approx 0.015\, (\ln \rho)^4

measured at n_x = 96-192 (axial error <= 1.5e-6 except at eta = 1e8) against the exact reference,
pinned and clamped, eta = 1e2..1e8, a/L = 1e-6..1e-3, R/L = 0.1..1e4, n_r = 4..48: rho = 1.33:
4.5e-5..1.5e-4 measured / 1.2e-4 estimated; 1.77: 6e-4..1.5e-3 / 1.6e-3; 2.36: 2.5e-3..6.3e-3 /
8.1e-3; 3.14: 7e-3..1.6e-2 / 2.6e-2 (an upper bound above rho ~ 4, where the error saturates).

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
#: harmonic model, geometric radial mesh: e_r = C (ln rho)^4, rho the size ratio per radial layer
RADIAL_ERROR_COEFFICIENT = 0.015
#: the displacement formulation is refused above this Poisson ratio (locking)
DISPLACEMENT_MAX_POISSON = 0.499
#: largest half-wave count searched for the Winkler balance
BALANCE_N_MAX = 400


def estimated_error(elements_per_half_wave, formulation: str = "mixed", poisson: float | None = None) -> float:
    """A-priori relative eigenvalue error of a mode spanned by ``x`` rod elements per half-wave."""
    x = max(float(elements_per_half_wave), 1e-12)
    c, p = MIXED_ERROR_MODEL
    err = c * x ** (-p)
    if formulation == "displacement":
        nu = 0.3 if poisson is None else float(poisson)
        chi = 1.0 / max(1.0 - 2.0 * nu, 1e-12)
        err += 0.03 * chi**0.8 * x ** (-3.5) + 2.5e-6 * chi**0.9
    return float(err)


def elements_needed(tolerance: float, formulation: str = "mixed", poisson: float | None = None) -> float:
    """Rod elements per half-wavelength for an estimated error <= ``tolerance`` (inf if unreachable,
    e.g. the radial locking floor of the displacement form exceeds it)."""
    lo, hi = 1.0, 1e4
    if estimated_error(hi, formulation, poisson) > tolerance:
        return math.inf
    if estimated_error(lo, formulation, poisson) <= tolerance:
        return lo
    for _ in range(80):
        mid = math.sqrt(lo * hi)
        if estimated_error(mid, formulation, poisson) > tolerance:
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
    bonded-section stiffness in an unbounded matrix (paper 001 units, per mode).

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


def check_resolution(rod_element_lengths, critical_n, *, formulation: str = "mixed",
                     poisson: float | None = None, length_m: float | None = None,
                     boundary_n: tuple[int, bool] | None = None, prior_n: int | None = None, other_n=(),
                     parameter: str = "rod_element_size_m", refuse: float = REFUSE_ERROR,
                     warn: float = WARN_ERROR) -> Resolution:
    """Check that the rod elements resolve the modes that define f_cr and Delta f/f_cr.

    Parameters
    ----------
    rod_element_lengths : array_like
        Rod (axial) element lengths in units of L (the largest one counts).
    critical_n : int or sequence of int
        Half-wave counts of the modes that define f_cr and Delta f/f_cr.
    formulation, poisson
        Matrix formulation (``mixed`` / ``displacement``) and Poisson ratio (error model above).
    length_m : float, optional
        Rod length, to state element sizes in metres in the messages.
    boundary_n : (int, bool), optional
        :func:`winkler_balance_n` where the modes are not pure sines (clamped ends or non-sliding
        matrix ends); it is checked like a half-wave count.
    prior_n : int, optional
        An a-priori estimate of the critical half-wave count (:func:`critical_n_estimate`): the labels
        of badly under-resolved modes saturate near the number of rod elements, so they alone would
        understate the scale to resolve.
    other_n : sequence of int
        Half-wave counts of further reported modes: a warning only, never a refusal.
    refuse, warn : float
        Estimated-error thresholds (defaults :data:`REFUSE_ERROR`, :data:`WARN_ERROR`).

    Returns
    -------
    Resolution
        With ``warnings`` (strings) when the estimate exceeds ``warn``.

    Raises
    ------
    ParameterError
        Naming ``parameter`` (the rod element size) when the estimate exceeds ``refuse``; the message
        gives the element size (and count) that brings the estimate to ``warn``.
    """
    h = float(np.max(np.asarray(rod_element_lengths, dtype=float)))
    if not h > 0:
        raise ParameterError(parameter, h, "> 0")
    counts = [int(n) for n in np.atleast_1d(critical_n) if int(n) > 0] or [1]
    n_modes = max(counts)
    n_check, source = n_modes, "mode"
    if prior_n is not None and int(prior_n) > n_check:
        n_check = int(prior_n)
    found = True
    if boundary_n is not None and int(boundary_n[0]) > n_check:
        n_check, found, source = int(boundary_n[0]), bool(boundary_n[1]), "boundary"
    x = 1.0 / (n_check * h)
    err = estimated_error(x, formulation, poisson)
    need = elements_needed(warn, formulation, poisson)
    h_req = 1.0 / (need * n_check) if math.isfinite(need) else 0.0
    n_req = math.ceil(need * n_check) if math.isfinite(need) else 0
    res = Resolution(n_check, h, x, err, h_req, n_req)

    def size(v):
        return f"{v * length_m:.3g} m" if length_m else f"{v:.3g} L"

    if source == "mode":
        what = (f"the critical mode (n {'=' if n_check == n_modes else '>='} {n_check}, half-wavelength L/{n_check} = {size(1.0 / n_check)}) "
                f"spans {x:.2f} rod elements")
    else:
        what = (f"the end boundary layer (Winkler balance n^4 = k_n at n {'=' if found else '>'} {n_check}, "
                f"length L/{n_check} = {size(1.0 / n_check)}; the modes are not pure sines with these "
                f"end conditions) spans {x:.2f} rod elements")
        if not found:
            what += (" (the foundation stiffens as fast as the rod bends: a rod softer than the matrix at "
                     "its own scale, whose clamped-end corner singularity converges slowly)")
    shown = _percent(err)
    if math.isfinite(need):
        fix = f"<= {size(h_req)} (>= {n_req} rod elements along the rod) for ~{warn:.1%}"
    else:
        fix = f"the mixed formulation (the displacement form cannot reach {warn:.1%} here)"
    if err > refuse:
        raise ParameterError(parameter, float(f"{h * length_m:.4g}") if length_m else float(f"{h:.4g}"),
                             f"{fix}: {what}, estimated f error {shown} > {refuse:.0%}")
    warnings = []
    if err > warn:
        warnings.append(f"under-resolved: {what}, estimated f error {shown}; use {parameter} {fix}")
    extra = [int(n) for n in np.atleast_1d(other_n) if int(n) > n_check]
    if extra:
        n_hi = max(extra)
        e_hi = estimated_error(1.0 / (n_hi * h), formulation, poisson)
        if e_hi > warn:
            warnings.append(f"higher reported modes are under-resolved: n = {n_hi} spans {1.0 / (n_hi * h):.2f} "
                            f"rod elements per half-wave, estimated f error {_percent(e_hi)} (these modes do not "
                            "define the critical load checked above)")
    return Resolution(n_check, h, x, err, h_req, n_req, tuple(warnings))


def check_radial_resolution(n_r: int, r_over_a: float, *, refuse: float = REFUSE_ERROR,
                            warn: float = WARN_ERROR) -> tuple[float, tuple]:
    """``(estimated error, warnings)`` of the harmonic model's geometric radial mesh of ``n_r``
    layers from r = a to R (module docstring: ``e_r = 0.015 (ln rho)^4``, ``rho = (R/a)^(1/n_r)``).

    Raises ParameterError naming ``n_r`` above ``refuse``, with the layer count that gives ``warn``."""
    log_span = math.log(float(r_over_a))
    log_rho = log_span / int(n_r)
    err = RADIAL_ERROR_COEFFICIENT * log_rho**4
    need = math.ceil(log_span / (warn / RADIAL_ERROR_COEFFICIENT) ** 0.25)
    what = (f"the radial mesh ({n_r} layers from r = a to R = {r_over_a:.4g} a, size ratio "
            f"{math.exp(log_rho):.3g} per layer)")
    if err > refuse:
        raise ParameterError("n_r", int(n_r), f">= {need} radial layers for ~{warn:.1%}: {what}, estimated f "
                             f"error {_percent(err)} > {refuse:.0%}")
    if err > warn:
        return err, (f"under-resolved: {what}, estimated f error {_percent(err)}; use n_r >= {need} for "
                     f"~{warn:.1%}",)
    return err, ()


def check_modes(rod_nodes, modes, case, eta: float, ends: str, formulation: str = "mixed") -> Resolution:
    """The check every FE model makes after its eigensolve (one call, shared by the models).

    Strict (refusal above :data:`REFUSE_ERROR`) for the two lowest local modes (f_cr, Delta f/f_cr),
    or, when a global column mode is critical, for the two lowest modes overall; in that case the
    local pair, reported as secondary, is checked with a warning only (on a thin free matrix the first
    local modes can have many more half-waves than the critical column mode). The a-priori critical
    count :func:`critical_n_estimate` backs up the labels of local modes; where the modes are not pure
    sines (clamped rod, or matrix ends other than ``sliding``) the end boundary layer
    :func:`winkler_balance_n` is checked too, also for a critical column mode (measured: a/L = 0.01,
    R/L = 0.02, free outer surface, clamped, eta = 1e7, 48 rod elements: the column mode is 0.23 %
    off, estimate 0.66 %). Adds :func:`slenderness_warnings`.

    Parameters
    ----------
    rod_nodes : array_like
        Beam nodes in units of L (``HermiteBeam.nodes``).
    modes : sequence of ModeRecord
        The distinct modes of the result, sorted by f (``kind``, ``n``).
    case : BucklingCase
    eta, ends, formulation
        As solved.
    """
    from dataclasses import replace

    local = [m for m in modes if m.kind == "local"][:2]
    global_critical = bool(modes) and modes[0].kind == "global"
    strict = list(modes[:2]) if global_critical or not local else local
    boundary, prior = None, None
    if eta > 0:
        prior = critical_n_estimate(eta, case.rod, case.matrix)
        if not (ends == "pinned" and case.matrix_ends == "sliding"):
            boundary = winkler_balance_n(eta, case.rod, case.matrix)
    options = dict(formulation=formulation, poisson=case.matrix.poisson, length_m=case.rod.length_m,
                   parameter="rod_element_size_m")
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
    thick = slenderness_warnings(case.rod)
    return replace(res, warnings=res.warnings + thick) if thick else res
