"""Winkler spectra for given rod, matrix and eta, and the exact reference of the 3D problem.

With pinned rod ends and axially sliding matrix end faces (u_y = u_z = 0, sigma_xx = 0) the modes
sin(n pi x / L) are exact 3D eigenmodes and the matrix response is diagonal in the sine basis, so

* pinned: ``f_n = n^2 + k_n / n^2`` with k_n from the exact finite-R stiffness is exact (docs/theory.md section 2);
* clamped: the rod Galerkin problem with the sine-diagonal foundation k_n is the exact reference.

Two ways to turn eta into a Winkler foundation (``k_mode``):

* ``per-mode`` (default): every sine component n feels its own k_n. This is physically
  consistent (K depends on the wavenumber) and is what the exact reference requires.
* ``critical``: the paper's Fig 6A axis: one constant k = k_{n_cr} from the foundation model at the
  critical half-wave count n_cr of the per-mode problem, used for every mode.

Rod theories (``rod_theory``, docs/rod_theory.md): ``euler-bernoulli`` (section normal to the axis)
or ``timoshenko``: shear flexibility ``phi = (7 + 6 nu_r) / 12 (a/L)^2`` (Cowper kappa of a solid
circle) and the section term ``g2 = (a/L)^2 / 4`` of K_G, as the harmonic model's Timoshenko rod.
With the exact foundations (``exact-finite``, ``exact-infinite``) the matrix is tied through the
section rotation, ``u_x = -a psi`` on r = a (the harmonic model's tie), so each sine carries the 2x2
form of :func:`~fem_rodmatrix.analytic.foundation_exact.rotation_split`: with sliding matrix ends
``w = sin(n pi x)``, ``psi = B cos(n pi x)`` are still exact 3D modes, the pinned force is the root
of :func:`~fem_rodmatrix.analytic.timoshenko.pinned_force_tied` and the clamped rod is the Galerkin
:func:`~fem_rodmatrix.analytic.winkler.clamped_timoshenko_spectrum` (psi in cosines, its mean
resisted by :func:`~fem_rodmatrix.analytic.foundation_exact.uniform_rotation_stiffness`). The other
foundations (eq7, eq8, a constant k, ``critical``) act on ``w`` only: a Winkler bed.
"""

from __future__ import annotations

import math

import numpy as np

from ..config import ROD_ENDS, MatrixSpec, RodSpec, require_eta
from ..errors import ParameterError, require_choice
from ..models import ROD_THEORIES
from ..rod.timoshenko import phi_total_solid_circle
from . import foundation_exact, timoshenko, winkler
from .foundation import DEFAULT_FOUNDATION, k_from_eta
from .spectrum import Spectrum, sorted_spectrum

#: foundations tied through the section rotation with the Timoshenko rod (the others act on w only)
TIED_FOUNDATIONS = ("exact-finite", "exact-infinite")

K_MODES = ("per-mode", "critical")
#: fewest sine terms of the clamped foundation
CLAMPED_SINE_TERMS_MIN = 400
#: clamped sine terms per half-wave of the pinned extent sqrt(f_m) (the lowest modes have n < sqrt(f_m)):
#: b_n ~ n^-3 beyond the mode, so the truncation error falls like N^-5. Measured (paper rod, sleeve,
#: lowest 8 modes against 5x the terms): 1e-12, 3e-11, 1e-9, 1e-8, 8e-8, 2.5e-8 at eta = 1e2, 1e4, ...,
#: 1e12 (without the 400-term floor 4e-5 at eta = 1e6)
CLAMPED_SINES_PER_HALF_WAVE = 2
#: most pinned terms searched: the lowest MODES_MAX modes around n_cr = N_CR_MAX stay below it
PINNED_TERMS_MAX = 2 * (winkler.N_CR_MAX + winkler.MODES_MAX)


def per_mode_k(eta, rod: RodSpec, matrix: MatrixSpec, n_terms: int, foundation=DEFAULT_FOUNDATION,
               outer="sleeve") -> np.ndarray:
    """k_n for n = 1..n_terms."""
    return k_from_eta(eta, np.arange(1, n_terms + 1), rod, matrix, foundation, outer)


def pinned_terms_per_mode(eta, rod: RodSpec, matrix: MatrixSpec, foundation=DEFAULT_FOUNDATION,
                          outer="sleeve", n_modes: int = 8) -> tuple[int, float, np.ndarray]:
    """Terms N holding the lowest ``n_modes`` of f_n = n^2 + k_n / n^2 for per-mode k_n (eq 4), the
    n_modes-th lowest f, f_m, and those k_n (n = 1..N).

    N doubles from 2 (n_modes + 16) until f_m over n = 1..N is <= (N + 1)^2, below every f_n > n^2
    with n > N (:func:`winkler.require_complete`); refused (naming eta) where that needs more than
    ``PINNED_TERMS_MAX`` terms.
    """
    n_terms = 2 * (n_modes + 16)
    while True:
        n = np.arange(1, n_terms + 1)
        k_n = per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
        f_m = float(np.sort(n**2 + k_n / n**2)[n_modes - 1])
        if f_m <= (n_terms + 1) ** 2:
            return n_terms, f_m, k_n
        if n_terms >= PINNED_TERMS_MAX:
            raise ParameterError("eta", eta, f"a value whose lowest {n_modes} modes have n <= {PINNED_TERMS_MAX} "
                                 f"(foundation {foundation}: f_{n_modes} = {f_m:.4g} at n <= {n_terms})")
        n_terms = min(2 * n_terms, PINNED_TERMS_MAX)


def winkler_spectrum(eta, ends: str, rod: RodSpec, matrix: MatrixSpec, foundation=DEFAULT_FOUNDATION,
                     outer="sleeve", k_mode="per-mode", n_modes: int = 8,
                     rod_theory: str = "euler-bernoulli") -> tuple[Spectrum, float]:
    """Spectrum of the rod on the foundation implied by eta; returns (spectrum, k at critical mode).

    With ``foundation='exact-finite'``, ``k_mode='per-mode'`` this is the exact reference of the 3D
    problem with sliding matrix ends. Pinned: the terms of :func:`pinned_terms_per_mode` (exact);
    clamped: ``CLAMPED_SINES_PER_HALF_WAVE`` sqrt(f_m) sine terms, at least ``CLAMPED_SINE_TERMS_MIN``.
    eta <= ETA_MAX (config) and n_cr <= ``winkler.N_CR_MAX``, else ParameterError. ``rod_theory``
    ``timoshenko``: :func:`timoshenko_spectrum` (module docstring); the returned k is ``k_n`` of the
    critical n either way.
    """
    require_choice("ends", ends, ("pinned", "clamped"))
    require_choice("k_mode", k_mode, K_MODES)
    require_choice("rod_theory", rod_theory, ROD_THEORIES)
    eta = require_eta(eta)
    n_modes = winkler.require_n_modes(n_modes)
    if rod_theory == "timoshenko":
        spectrum, k_n = timoshenko_spectrum(eta, ends, rod, matrix, foundation, outer, n_modes)
    else:
        n_terms, f_m, k_n = pinned_terms_per_mode(eta, rod, matrix, foundation, outer, n_modes)
        if ends == "clamped":  # the clamped modes need more sine terms than the pinned count
            n_terms = max(CLAMPED_SINE_TERMS_MIN, CLAMPED_SINES_PER_HALF_WAVE * math.ceil(math.sqrt(f_m)))
            k_n = per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
        spectrum = spectrum_for_k(ends, k_n, n_modes)
    n_cr = winkler.pinned_spectrum(k_n, 1).critical_n
    if n_cr > winkler.N_CR_MAX:
        raise ParameterError("eta", eta, f"a value with critical half-wave count <= {winkler.N_CR_MAX} "
                             f"(foundation {foundation} gives {n_cr})")
    k_cr = float(k_n[min(spectrum.critical_n, k_n.size) - 1])
    if k_mode == "critical":
        spectrum = spectrum_for_k(ends, k_cr, n_modes, rod, rod_theory)
    return spectrum, k_cr


def rod_shear_terms(rod: RodSpec) -> tuple[float, float]:
    """``(phi, g2)`` of the Timoshenko rod: ``phi = (1 + nu_r) (a/L)^2 / (2 kappa)`` (Cowper kappa,
    :func:`~fem_rodmatrix.rod.timoshenko.phi_total_solid_circle`) and ``g2 = (a/L)^2 / 4``."""
    return (phi_total_solid_circle(rod.length_m, rod.radius_m, rod.poisson),
            0.25 * (rod.radius_m / rod.length_m) ** 2)


def tied_per_mode_k(eta, rod: RodSpec, matrix: MatrixSpec, n_terms: int, foundation=DEFAULT_FOUNDATION,
                    outer="sleeve") -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray], float]:
    """``((k_EB, k_X, k_Y), k_0)`` for n = 1..n_terms: the 2x2 form of each sine in k units,
    ``k_* = eta (K_* / G) / (2 pi^4 (1 + nu))`` (``K_*`` of
    :func:`~fem_rodmatrix.analytic.foundation_exact.rotation_split`), and the rod-unit stiffness of
    the uniform section rotation, ``2 U = k_0 (int psi dx)^2``, ``k_0 = eta (a/L)^2 Phi / (2 (1 + nu))``
    with ``Phi = pi (1 - (a/R)^2) / (1 + (a/R)^2)`` of
    :func:`~fem_rodmatrix.analytic.foundation_exact.uniform_rotation_stiffness` (``a/R = 0``
    unbounded): dimensional ``2 U = L Phi G a^2 psi^2`` over the rod unit ``E_r I_r / L`` with
    ``G L^2 / (E_r I_r) = eta / (2 (1 + nu) L^2)``. Foundations other than the exact ones:
    ``k_X = k_Y = k_0 = 0``."""
    k_eb = per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
    if foundation not in TIED_FOUNDATIONS:
        zero = np.zeros_like(k_eb)
        return (k_eb, zero, zero), 0.0
    infinite = foundation == "exact-infinite"
    q = np.arange(1, n_terms + 1) * np.pi / rod.length_m
    q_r = np.inf if infinite else q * matrix.radius_m
    _, x, y = foundation_exact.rotation_split(q * rod.radius_m, q_r, matrix.poisson, "sleeve" if infinite else outer)
    scale = eta / (2.0 * np.pi**4 * (1.0 + matrix.poisson))
    a_over_r = 0.0 if infinite else rod.radius_m / matrix.radius_m
    k_0 = eta * (rod.radius_m / rod.length_m) ** 2 * foundation_exact.uniform_rotation_stiffness(a_over_r) / (
        2.0 * (1.0 + matrix.poisson))
    return (k_eb, scale * x, scale * y), k_0


def timoshenko_spectrum(eta, ends: str, rod: RodSpec, matrix: MatrixSpec, foundation=DEFAULT_FOUNDATION,
                        outer="sleeve", n_modes: int = 8) -> tuple[Spectrum, np.ndarray]:
    """The Timoshenko rod's spectrum on the per-mode foundation of eta (module docstring) and the
    Euler--Bernoulli ``k_n`` used. Pinned: per-sine roots over the terms of
    :func:`timoshenko_pinned_terms`; clamped: the Galerkin on as many sines as the Euler--Bernoulli
    clamped reference would take for the Timoshenko ``f_m``."""
    phi, g2 = rod_shear_terms(rod)
    n_terms, f_m, forces, k_n = timoshenko_pinned_terms(eta, rod, matrix, foundation, outer, n_modes)
    if ends == "pinned":
        return _lowest(sorted_spectrum(forces, np.arange(1, forces.size + 1)), n_modes), k_n[0]
    n_terms = max(CLAMPED_SINE_TERMS_MIN, CLAMPED_SINES_PER_HALF_WAVE * math.ceil(math.sqrt(f_m)))
    k_tied, k_0 = tied_per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
    spectrum = winkler.clamped_timoshenko_spectrum(phi, g2, k_tied=k_tied, k_rotation=k_0, n_modes=n_modes)
    return spectrum, k_tied[0]


def timoshenko_pinned_terms(eta, rod: RodSpec, matrix: MatrixSpec, foundation=DEFAULT_FOUNDATION,
                            outer="sleeve", n_modes: int = 8):
    """``(N, f_m, f_n (n = 1..N), (k_EB, k_X, k_Y))``: N doubles from 2 (n_modes + 16) until the
    n_modes-th lowest pinned Timoshenko force f_m is below the bare force of N + 1 half-waves (below
    every f_n, n > N: the bare force grows with n and the foundation only adds). Refused (naming
    eta) where N would exceed ``PINNED_TERMS_MAX`` or f_m reaches half the shear-buckling limit
    (:func:`require_below_shear_limit`)."""
    phi, g2 = rod_shear_terms(rod)
    n_terms = 2 * (n_modes + 16)
    while True:
        k_tied, _ = tied_per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
        forces = timoshenko.pinned_force_tied(np.arange(1, n_terms + 1), phi, *k_tied, g2=g2)
        f_m = float(np.sort(forces)[n_modes - 1])
        if f_m <= float(timoshenko.pinned_force(n_terms + 1, phi, 0.0, g2)):
            require_below_shear_limit("eta", eta, f_m, n_modes, rod)
            return n_terms, f_m, forces, k_tied
        if n_terms >= PINNED_TERMS_MAX:  # the true f_m >= min(f_m, bare(N + 1)): near the limit?
            bound = min(f_m, float(timoshenko.pinned_force(n_terms + 1, phi, 0.0, g2)))
            require_below_shear_limit("eta", eta, bound, n_modes, rod)
            raise ParameterError("eta", eta, f"a value whose lowest {n_modes} Timoshenko modes have n <= "
                                 f"{PINNED_TERMS_MAX} (f_{n_modes} = {f_m:.4g} at n <= {n_terms})")
        n_terms = min(2 * n_terms, PINNED_TERMS_MAX)


def require_below_shear_limit(parameter: str, value, f_m: float, n_modes: int, rod: RodSpec) -> None:
    """Refuse (naming ``parameter``) a spectrum whose n_modes-th force is at least ``f_m`` (the force,
    or a lower bound of it) and that is at or above half the Timoshenko rod's shear-buckling limit
    :func:`~fem_rodmatrix.analytic.timoshenko.shear_limit_force`: the critical half-wavelength is then
    a few rod radii and no beam theory holds."""
    limit = timoshenko.shear_limit_force(*rod_shear_terms(rod))
    if f_m >= 0.5 * limit:
        raise ParameterError(parameter, value, f"a value whose lowest {n_modes} Timoshenko modes lie below half the "
                             f"shear-buckling limit f = {limit:.4g} of L/a = {rod.length_m / rod.radius_m:.4g} "
                             f"(f_{n_modes} >= {f_m:.4g}: the rod is too thick for a beam theory here)")


def _lowest(spectrum: Spectrum, n_modes: int) -> Spectrum:
    return Spectrum(spectrum.forces[:n_modes], spectrum.n[:n_modes], spectrum.family[:n_modes])


def spectrum_for_k(ends: str, k, n_modes: int = 8, rod: RodSpec | None = None,
                   rod_theory: str = "euler-bernoulli") -> Spectrum:
    """Spectrum for a constant k (scalar) or a per-mode / sine-diagonal k_n (array, n = 1..N), a bed
    on w. ``rod_theory`` ``timoshenko`` needs ``rod`` (its ``phi``, ``g2``: :func:`rod_shear_terms`)."""
    require_choice("ends", ends, ROD_ENDS)
    require_choice("rod_theory", rod_theory, ROD_THEORIES)
    k = np.asarray(k, dtype=float)
    if rod_theory == "timoshenko":
        return _timoshenko_spectrum_for_k(ends, k, n_modes, rod)
    if ends == "pinned":
        return winkler.pinned_spectrum(k, n_modes)
    if k.ndim:
        return winkler.clamped_spectrum(k_sine=k, n_modes=n_modes)
    return winkler.clamped_spectrum(k=float(k), n_modes=n_modes)


def _timoshenko_spectrum_for_k(ends: str, k: np.ndarray, n_modes: int, rod: RodSpec | None) -> Spectrum:
    """Timoshenko rod on the bed ``k`` (acting on w): pinned ``f_n`` of
    :func:`~fem_rodmatrix.analytic.timoshenko.pinned_force` (constant k: over n = 1..N, N doubling
    until the n_modes-th is below the bare force of N + 1, as :func:`timoshenko_pinned_terms`);
    clamped the Galerkin (constant k: its basis from that pinned spectrum's highest count)."""
    if not isinstance(rod, RodSpec):
        raise ParameterError("rod", rod, "a RodSpec (the Timoshenko rod needs a / L and nu_r)")
    phi, g2 = rod_shear_terms(rod)
    n_modes = winkler.require_n_modes(n_modes)
    if ends == "clamped" and k.ndim:
        zero = np.zeros_like(k)
        return winkler.clamped_timoshenko_spectrum(phi, g2, k_tied=(k, zero, zero), n_modes=n_modes)
    n_terms = k.size if k.ndim else winkler.pinned_terms(float(k), n_modes)
    shown = "this per-mode bed" if k.ndim else float(k)
    while True:
        forces = timoshenko.pinned_force(np.arange(1, n_terms + 1), phi, k, g2)
        f_m = float(np.sort(forces)[min(n_modes, n_terms) - 1])
        if f_m <= float(timoshenko.pinned_force(n_terms + 1, phi, 0.0, g2)):
            break
        if k.ndim or n_terms >= PINNED_TERMS_MAX:  # the true f_m >= min(f_m, bare(N + 1)): near the limit?
            bound = min(f_m, float(timoshenko.pinned_force(n_terms + 1, phi, 0.0, g2)))
            require_below_shear_limit("k", shown, bound, n_modes, rod)
            raise ParameterError("k", shown, f"one whose lowest {n_modes} Timoshenko modes are resolved by "
                                 f"{n_terms} terms (f_{n_modes} = {f_m:.4g})")
        n_terms = min(2 * n_terms, PINNED_TERMS_MAX)
    require_below_shear_limit("k", shown, f_m, n_modes, rod)
    pinned = _lowest(sorted_spectrum(forces, np.arange(1, n_terms + 1)), n_modes)
    if ends == "pinned":
        return pinned
    basis = max(40, 3 * (int(np.max(pinned.n)) + 1) + 24)
    return winkler.clamped_timoshenko_spectrum(phi, g2, k=winkler.require_k(float(k)), n_modes=n_modes,
                                               basis_size=basis)
