"""Rod on a Winkler foundation: ``y'''' + pi^2 f y'' + pi^4 k y = 0`` on s in [0, 1] (paper 001, eq 3).

Pinned ends (y = y'' = 0): closed form ``f_n = n^2 + k_n / n^2`` (eq 4), with k either one constant or
one value per half-wave count n. Clamped ends (y = y' = 0): no closed form; two independent methods

* ``clamped_determinant_forces``: roots of the boundary determinant per symmetry family (supplement
  S13-S27, written on the half span with the mid-span symmetry conditions and the transfer matrix
  ``expm(A/2)`` of the first-order system, which covers the real and complex root cases at once);
* ``clamped_galerkin_spectrum``: Ritz-Galerkin with the basis ``(1 - x^2)^2 P_j(x)`` (Legendre P_j,
  x = 2 s - 1), exact by Gauss quadrature, spectrally convergent, upper bounds.

A foundation that is diagonal in the sine basis (``k_sine[n-1]`` for sin(n pi s)) is also accepted by
the Galerkin method; that is the exact matrix response with axially sliding matrix end faces
(DESIGN section 2) and reduces to the constant-k Winkler foundation when all k_n are equal.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import linalg, optimize

from ..errors import ParameterError, require_integer_at_least, require_nonnegative, require_nonnegative_array
from .spectrum import Spectrum, sorted_spectrum

FAMILIES = ("symmetric", "antisymmetric")
LABEL_SINES = 80  # sine terms used to label clamped modes by their dominant half-wave count


def _check_k(k):
    return require_nonnegative_array("k", k)


# ---------------------------------------------------------------------------------------------- pinned
def pinned_forces(k, n_max: int = 40) -> np.ndarray:
    """f_n = n^2 + k_n / n^2 for n = 1..n_max (paper 001, eq 4 / S11).

    ``k`` is a scalar (constant foundation), an array of shape (n_max,) (one k per mode), or an
    array of shape (..., 1) / (...,) broadcast against n: the result has shape ``k.shape[:-1] +
    (n_max,)`` for per-mode input and ``np.shape(k) + (n_max,)`` for scalar-per-case input.
    """
    n_max = require_integer_at_least("n_max", n_max, 2)
    n = np.arange(1, n_max + 1, dtype=float)
    k = _check_k(k)
    if k.ndim == 0 or k.shape[-1] != n_max:
        k = k[..., None]
    return n**2 + k / n**2


def pinned_spectrum(k, n_max: int = 40) -> Spectrum:
    """Sorted pinned spectrum for one case (scalar k or per-mode k of shape (n_max,))."""
    forces = pinned_forces(k, n_max)
    if forces.ndim != 1:
        raise ParameterError("k", np.shape(k), "a scalar or one value per mode (shape (n_max,))")
    return sorted_spectrum(forces, np.arange(1, n_max + 1))


def pinned_delta_f_over_f_cr(k, n_max: int = 200) -> np.ndarray:
    """Vectorised Delta f / f_cr for constant k (any shape): the two lowest of f_n = n^2 + k/n^2."""
    forces = np.sort(pinned_forces(k, n_max), axis=-1)
    return (forces[..., 1] - forces[..., 0]) / forces[..., 0]


def pinned_degeneracy_k(m):
    """k = m^2 (m + 1)^2, where f_m = f_{m+1} is critical and Delta f = 0 (paper 001, eq 6)."""
    m = np.asarray(m)
    return m**2 * (m + 1) ** 2


# ------------------------------------------------------------------------------- clamped: determinant
def _half_span_determinant(f: float, k: float, family: str) -> float:
    """2x2 determinant of the clamped problem on s in [0, 1/2] with mid-span symmetry conditions.

    State Z = (y, y', y'', y'''), Z' = A Z with y'''' = -pi^2 f y'' - pi^4 k y. Clamped at s = 0:
    Z(0) = (0, 0, c1, c2). Symmetric modes need y'(1/2) = y'''(1/2) = 0, antisymmetric ones
    y(1/2) = y''(1/2) = 0. The determinant is scaled by its Frobenius norm (a positive factor, so
    its roots are unchanged) to stay O(1) for stiff foundations.
    """
    a = np.array(
        [[0.0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1], [-(np.pi**4) * k, 0, -(np.pi**2) * f, 0]]
    )
    phi = linalg.expm(0.5 * a)
    rows = (1, 3) if family == "symmetric" else (0, 2)
    block = phi[np.ix_(rows, (2, 3))]
    return float(np.linalg.det(block) / np.sum(block**2))


def clamped_determinant_forces(k: float, family: str, n_roots: int = 4, f_max: float | None = None):
    """The lowest ``n_roots`` clamped eigenvalues of one family, as roots of the S18/S27 determinant.

    Roots are bracketed by a sign scan in f from just above 0 and refined with Brent's method to
    machine precision. Constant ``k`` only (the determinant needs constant coefficients).
    """
    k = float(_check_k(k))
    if family not in FAMILIES:
        raise ParameterError("family", family, "one of " + ", ".join(FAMILIES))
    n_roots = require_integer_at_least("n_roots", n_roots, 1)
    # Upper bound for the search: the pinned-free f of half-wave count 2 n_roots + 2 exceeds the
    # clamped one of the same count, and f_n grows like n^2.
    if f_max is None:
        f_max = 2 * np.sqrt(k) + (2 * n_roots + 3) ** 2 + 10.0
    grid = np.linspace(1e-6, f_max, 400 * n_roots + 400)
    values = np.array([_half_span_determinant(f, k, family) for f in grid])
    roots = []
    for lo, hi, vlo, vhi in zip(grid[:-1], grid[1:], values[:-1], values[1:]):
        if vlo == 0.0:
            roots.append(lo)
        elif vlo * vhi < 0:
            roots.append(
                optimize.brentq(_half_span_determinant, lo, hi, args=(k, family), xtol=1e-14, rtol=1e-15)
            )
        if len(roots) == n_roots:
            return np.array(roots)
    raise RuntimeError(f"found only {len(roots)} of {n_roots} clamped {family} roots below f = {f_max}")


# ---------------------------------------------------------------------------------- clamped: Galerkin
class _ClampedBasis:
    """phi_j(x) = (1 - x^2)^2 P_j(x) on x = 2 s - 1 in [-1, 1], j = 0..size-1, at Gauss points."""

    def __init__(self, size: int, quad_points: int):
        leg = np.polynomial.legendre
        x, w = leg.leggauss(quad_points)
        self.x, self.w, self.s = x, w, 0.5 * (x + 1.0)
        bubble = leg.poly2leg([1.0, 0.0, -2.0, 0.0, 1.0])  # (1 - x^2)^2 as a Legendre series
        self.values, self.d1, self.d2 = (np.empty((size, x.size)) for _ in range(3))
        for j in range(size):
            c = leg.legmul(bubble, np.eye(size)[j])  # stays in the well-conditioned Legendre basis
            self.values[j], self.d1[j], self.d2[j] = (leg.legval(x, leg.legder(c, d)) for d in range(3))
        self.parity = np.array(["symmetric" if j % 2 == 0 else "antisymmetric" for j in range(size)])

    def gram(self, a, b):
        return (a * self.w) @ b.T


@functools.lru_cache(maxsize=16)
def _basis(size: int, quad_points: int) -> _ClampedBasis:
    return _ClampedBasis(size, quad_points)


@functools.lru_cache(maxsize=16)
def _label_projections(size: int, n_sine: int = LABEL_SINES) -> np.ndarray:
    """Sine coefficients of every basis function, for labelling (exact Gauss quadrature)."""
    return _sine_projections(_basis(size, max(size + 12, 2 * n_sine + 20)), n_sine)


def _sine_projections(basis: _ClampedBasis, n_sine: int) -> np.ndarray:
    """b[n-1, j] = 2 int_0^1 phi_j(s) sin(n pi s) ds: sine coefficients of each basis function."""
    n = np.arange(1, n_sine + 1)[:, None]
    sines = np.sin(n * np.pi * basis.s[None, :])
    # ds = dx / 2, so 2 int ... ds = int ... dx
    return (sines * basis.w) @ basis.values.T


def galerkin_basis_size(k=0.0, k_sine=None, n_modes: int = 8) -> int:
    """Basis size that resolves the lowest ``n_modes`` clamped modes to ~1e-12.

    A mode of n half-waves needs about 3 n + 24 functions (1 + 2 n/3 of them per half-wave
    beyond a fixed 24), measured against a 260-function solution at constant k = n_cr^4: with 40
    functions the error is 1e-12 at n_cr = 10, 5e-4 at n_cr = 20, 8e-2 at 30; with 3 n + 24 it is
    < 1e-11 up to n_cr = 40. n is taken from the pinned spectrum of the same foundation (the
    clamped modes sit within a half-wave of the pinned ones)."""
    if k_sine is None:
        k = float(_check_k(k))
        pinned = pinned_spectrum(k, max(60, 2 * n_modes, int(2 * k**0.25) + n_modes))
    else:
        pinned = pinned_spectrum(np.asarray(k_sine, dtype=float), np.asarray(k_sine).size)
    n_top = int(np.max(pinned.n[:max(n_modes, 1)])) + 1
    return max(40, 3 * n_top + 24)


def clamped_galerkin_spectrum(
    k=0.0, k_sine=None, basis_size: int | None = None, n_modes: int = 8, family: str | None = None
) -> Spectrum:
    """Clamped spectrum by Ritz-Galerkin: ``int y''^2 + pi^4 (foundation) = pi^2 f int y'^2``.

    The foundation is the constant ``k`` (energy pi^4 k int y^2) or, when ``k_sine`` (shape (N,))
    is given, diagonal in the sine basis: energy pi^4 sum_n k_n b_n^2 / 2 with b_n the sine
    coefficients of y (truncated at N terms; b_n decays like n^-3 for clamped shapes).
    ``family`` restricts to one symmetry family. Half-wave counts: the dominant sine in int y'^2.
    In x = 2 s - 1: int y_ss^2 ds = 8 int y_xx^2 dx, int y_s^2 ds = 2 int y_x^2 dx,
    int y^2 ds = int y^2 dx / 2. ``basis_size`` None: :func:`galerkin_basis_size`.
    """
    if basis_size is None:
        basis_size = galerkin_basis_size(k, k_sine, n_modes)
    basis_size = require_integer_at_least("basis_size", basis_size, 4)
    basis = _basis(basis_size, basis_size + 12)
    stiffness = 8.0 * basis.gram(basis.d2, basis.d2)
    geometric = 2.0 * basis.gram(basis.d1, basis.d1)
    if k_sine is None:
        k = float(_check_k(k))
        stiffness = stiffness + np.pi**4 * k * 0.5 * basis.gram(basis.values, basis.values)
    else:
        k_sine = _check_k(k_sine)
        basis_fine = _basis(basis_size, max(basis_size + 12, 2 * k_sine.size + 20))
        b = _sine_projections(basis_fine, k_sine.size)
        stiffness = stiffness + np.pi**4 * 0.5 * (b.T * k_sine) @ b
    families = FAMILIES if family is None else (family,)
    forces, mode_shapes, labels = [], [], []
    for fam in families:
        idx = np.flatnonzero(basis.parity == fam)
        lam, vec = linalg.eigh(stiffness[np.ix_(idx, idx)], geometric[np.ix_(idx, idx)])
        forces.append(lam / np.pi**2)
        mode_shapes.append((idx, vec))
        labels += [fam] * lam.size
    forces = np.concatenate(forces)
    order = np.argsort(forces)[:n_modes]
    all_vectors = [(idx, vec[:, j]) for idx, vec in mode_shapes for j in range(vec.shape[1])]
    half_waves = [_dominant_sine(basis_size, *all_vectors[i]) for i in order]
    return Spectrum(forces[order], np.array(half_waves), tuple(labels[i] for i in order))


def _dominant_sine(size: int, idx, coef) -> int:
    """Half-wave count n: the sine sin(n pi s) carrying the largest share of int y'^2.

    With y = sum b_n sin(n pi s), int y'^2 ds = sum (n pi b_n)^2 / 2, so the shares are n^2 b_n^2.
    This is the same label as the FE models' (``fem_rodmatrix.post.modes``): it gives the bare
    clamped modes (f = 4, 8.18, 16, 24.2) the labels 1, 2, 3, 4.
    """
    full = np.zeros(size)
    full[idx] = coef
    b = _label_projections(size) @ full
    n = np.arange(1, b.size + 1)
    return int(np.argmax((n * b) ** 2) + 1)


def clamped_spectrum(k=0.0, k_sine=None, n_modes: int = 8, basis_size: int | None = None) -> Spectrum:
    """Clamped spectrum (Galerkin), the default entry point for constant or sine-diagonal k."""
    require_nonnegative("n_modes", n_modes)
    return clamped_galerkin_spectrum(k=k, k_sine=k_sine, basis_size=basis_size, n_modes=n_modes)


def clamped_delta_f_over_f_cr(k) -> np.ndarray:
    """Delta f / f_cr of the clamped rod for each constant k in an array (any shape)."""
    k = _check_k(k)
    flat = [clamped_spectrum(float(x), n_modes=2).delta_f_over_f_cr for x in k.ravel()]
    return np.array(flat).reshape(k.shape)


def clamped_degeneracy_k(count: int = 4) -> np.ndarray:
    """Constant k where the lowest symmetric and antisymmetric clamped eigenvalues cross.

    A crossing between the two families is the clamped analogue of eq 6 (Delta f = 0). Found by
    bracketing sign changes of f_sym - f_anti over k and refining with Brent's method.
    """
    count = require_integer_at_least("count", count, 1)

    def gap(k):
        sym = clamped_galerkin_spectrum(k, family="symmetric", n_modes=1).f_cr
        anti = clamped_galerkin_spectrum(k, family="antisymmetric", n_modes=1).f_cr
        return sym - anti

    roots, lo = [], 0.0
    step = 1.0
    g_lo = gap(lo)
    while len(roots) < count:
        hi = lo + step
        g_hi = gap(hi)
        if g_lo * g_hi < 0:
            roots.append(optimize.brentq(gap, lo, hi, xtol=1e-12, rtol=1e-14))
        lo, g_lo = hi, g_hi
        step = max(1.0, 0.02 * hi)
    return np.array(roots)
