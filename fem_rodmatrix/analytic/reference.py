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
"""

from __future__ import annotations

import math

import numpy as np

from ..config import ROD_ENDS, MatrixSpec, RodSpec, require_eta
from ..errors import ParameterError, require_choice
from . import winkler
from .foundation import DEFAULT_FOUNDATION, k_from_eta
from .spectrum import Spectrum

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
                     outer="sleeve", k_mode="per-mode", n_modes: int = 8) -> tuple[Spectrum, float]:
    """Spectrum of the rod on the foundation implied by eta; returns (spectrum, k at critical mode).

    With ``foundation='exact-finite'``, ``k_mode='per-mode'`` this is the exact reference of the 3D
    problem with sliding matrix ends. Pinned: the terms of :func:`pinned_terms_per_mode` (exact);
    clamped: ``CLAMPED_SINES_PER_HALF_WAVE`` sqrt(f_m) sine terms, at least ``CLAMPED_SINE_TERMS_MIN``.
    eta <= ETA_MAX (config) and n_cr <= ``winkler.N_CR_MAX``, else ParameterError.
    """
    require_choice("ends", ends, ("pinned", "clamped"))
    require_choice("k_mode", k_mode, K_MODES)
    eta = require_eta(eta)
    n_modes = winkler.require_n_modes(n_modes)
    n_terms, f_m, k_n = pinned_terms_per_mode(eta, rod, matrix, foundation, outer, n_modes)
    if ends == "clamped":  # the clamped modes need more sine terms than the pinned count
        n_terms = max(CLAMPED_SINE_TERMS_MIN, CLAMPED_SINES_PER_HALF_WAVE * math.ceil(math.sqrt(f_m)))
        k_n = per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
    n_cr = winkler.pinned_spectrum(k_n, 1).critical_n
    if n_cr > winkler.N_CR_MAX:
        raise ParameterError("eta", eta, f"a value with critical half-wave count <= {winkler.N_CR_MAX} "
                             f"(foundation {foundation} gives {n_cr})")
    spectrum = spectrum_for_k(ends, k_n, n_modes)
    k_cr = float(k_n[spectrum.critical_n - 1])
    if k_mode == "critical":
        spectrum = spectrum_for_k(ends, k_cr, n_modes)
    return spectrum, k_cr


def spectrum_for_k(ends: str, k, n_modes: int = 8) -> Spectrum:
    """Spectrum for a constant k (scalar) or a per-mode / sine-diagonal k_n (array, n = 1..N)."""
    require_choice("ends", ends, ROD_ENDS)
    k = np.asarray(k, dtype=float)
    if ends == "pinned":
        return winkler.pinned_spectrum(k, n_modes)
    if k.ndim:
        return winkler.clamped_spectrum(k_sine=k, n_modes=n_modes)
    return winkler.clamped_spectrum(k=float(k), n_modes=n_modes)
