"""Winkler spectra for given rod, matrix and eta, and the exact reference of the 3D problem.

With pinned rod ends and axially sliding matrix end faces (u_y = u_z = 0, sigma_xx = 0) the modes
sin(n pi x / L) are exact 3D eigenmodes and the matrix response is diagonal in the sine basis, so

* pinned: ``f_n = n^2 + k_n / n^2`` with k_n from the exact finite-R stiffness is exact (DESIGN 2);
* clamped: the rod Galerkin problem with the sine-diagonal foundation k_n is the exact reference.

Two ways to turn eta into a Winkler foundation (``k_mode``):

* ``per-mode`` (default): every sine component n feels its own k_n. This is physically
  consistent (K depends on the wavenumber) and is what the exact reference requires.
* ``critical``: the paper's Fig 6A axis: one constant k = k_{n_cr} from the foundation model at the
  critical half-wave count n_cr of the per-mode problem, used for every mode.
"""

from __future__ import annotations

import numpy as np

from ..config import MatrixSpec, RodSpec
from ..errors import require_choice
from . import winkler
from .foundation import DEFAULT_FOUNDATION, k_from_eta
from .spectrum import Spectrum

K_MODES = ("per-mode", "critical")
SINE_TERMS = 400  # sine terms of the clamped foundation: b_n ~ n^-3, so the tail is < 1e-12


def per_mode_k(eta, rod: RodSpec, matrix: MatrixSpec, n_terms: int, foundation=DEFAULT_FOUNDATION,
               outer="sleeve") -> np.ndarray:
    """k_n for n = 1..n_terms."""
    return k_from_eta(eta, np.arange(1, n_terms + 1), rod, matrix, foundation, outer)


def winkler_spectrum(eta, ends: str, rod: RodSpec, matrix: MatrixSpec, foundation=DEFAULT_FOUNDATION,
                     outer="sleeve", k_mode="per-mode", n_modes: int = 8) -> tuple[Spectrum, float]:
    """Spectrum of the rod on the foundation implied by eta; returns (spectrum, k at critical mode).

    With ``foundation='exact-finite'``, ``k_mode='per-mode'`` this is the exact reference of the 3D
    problem with sliding matrix ends.
    """
    require_choice("ends", ends, ("pinned", "clamped"))
    require_choice("k_mode", k_mode, K_MODES)
    n_terms = SINE_TERMS if ends == "clamped" else max(60, 2 * n_modes)
    k_n = per_mode_k(eta, rod, matrix, n_terms, foundation, outer)
    spectrum = spectrum_for_k(ends, k_n, n_modes)
    k_cr = float(k_n[spectrum.critical_n - 1])
    if k_mode == "critical":
        spectrum = spectrum_for_k(ends, k_cr, n_modes)
    return spectrum, k_cr


def spectrum_for_k(ends: str, k, n_modes: int = 8) -> Spectrum:
    """Spectrum for a constant k (scalar) or a per-mode / sine-diagonal k_n (array, n = 1..N)."""
    k = np.asarray(k, dtype=float)
    if ends == "pinned":
        n_max = k.size if k.ndim else max(60, 2 * n_modes)
        full = winkler.pinned_spectrum(k, n_max)
        return Spectrum(full.forces[:n_modes], full.n[:n_modes], full.family[:n_modes])
    if k.ndim:
        return winkler.clamped_spectrum(k_sine=k, n_modes=n_modes)
    return winkler.clamped_spectrum(k=float(k), n_modes=n_modes)
