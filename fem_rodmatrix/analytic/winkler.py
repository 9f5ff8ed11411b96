"""Rod on a Winkler foundation: ``y'''' + pi^2 f y'' + pi^4 k y = 0`` on s in [0, 1] (Su et al. 2014, eq 3).

Pinned ends (y = y'' = 0): closed form ``f_n = n^2 + k_n / n^2`` (eq 4), with k either one constant or
one value per half-wave count n. Clamped ends (y = y' = 0): no closed form; two independent methods

* ``clamped_determinant_forces``: roots of the boundary determinant per symmetry family (supplement
  S13-S27, written on the half span with the mid-span symmetry conditions and the transfer matrix
  ``expm(A/2)`` of the first-order system, which covers the real and complex root cases at once);
* ``clamped_galerkin_spectrum``: Ritz-Galerkin with the basis ``phi_j'' = P_{j+2}(x)`` (Legendre P,
  x = 2 s - 1; Shen's basis: the polynomials of degree <= size + 3 with y = y' = 0 at both ends, as
  ``(1 - x^2)^2 P_j``, but with a diagonal int y''^2 and an int y'^2 whose diagonally scaled condition
  number grows like size^2, 7e4 at 1000 and 6e5 at 3000; with ``(1 - x^2)^2 P_j`` it was 8e13 at 1000
  and indefinite in floating point from ~1700), exact by Gauss quadrature, spectrally convergent,
  upper bounds.

A foundation that is diagonal in the sine basis (``k_sine[n-1]`` for sin(n pi s)) is also accepted by
the Galerkin method; that is the exact matrix response with axially sliding matrix end faces
(docs/theory.md section 2) and reduces to the constant-k Winkler foundation when all k_n are equal. With
``y = sum b_n sin(n pi s)`` its Rayleigh quotient is ``f = sum (n^4 + k_n) b_n^2 / sum n^2 b_n^2``, a
weighted mean of the pinned f_n: clamped f_cr >= pinned f_cr for the same foundation.

The critical half-wave count grows like k^(1/4); the pinned terms, the Galerkin basis and the labels
follow it, within the bounds ``K_MAX``, ``N_CR_MAX`` and ``MODES_MAX``.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import linalg, optimize, special

from ..errors import (ParameterError, require_integer_at_least, require_nonnegative, require_nonnegative_array,
                      require_positive)
from .spectrum import Spectrum, sorted_spectrum

FAMILIES = ("symmetric", "antisymmetric")
#: largest critical half-wave count: ~3x the 359 of the paper's rod at ETA_MAX = 1e12 (config); the
#: clamped Galerkin basis is then ~3000 functions
N_CR_MAX = 1000
#: largest constant k: its critical half-wave count k^(1/4) is N_CR_MAX
K_MAX = float(N_CR_MAX) ** 4
#: most modes in one spectrum: they spread over ~MODES_MAX / 2 half-waves around n_cr, so the clamped
#: basis stays below 3 (N_CR_MAX + MODES_MAX) + 24 functions (the reports use a handful of modes)
MODES_MAX = 200


def _check_k(k):
    return require_nonnegative_array("k", k)


def require_k(k) -> float:
    """A constant k: finite and 0 <= k <= K_MAX (critical half-wave count k^(1/4) <= N_CR_MAX)."""
    x = require_nonnegative("k", k)
    if x > K_MAX:
        raise ParameterError("k", k, f"<= {K_MAX:g} (the critical mode would have k^(1/4) = {x ** 0.25:.3g} "
                             f"half-waves, more than {N_CR_MAX})")
    return x


def require_n_modes(n_modes, parameter: str = "n_modes") -> int:
    """A mode count: an integer in 1..MODES_MAX."""
    n = require_integer_at_least(parameter, n_modes, 1)
    if n > MODES_MAX:
        raise ParameterError(parameter, n_modes, f"an integer in 1..{MODES_MAX}")
    return n


def pinned_terms(k, n_modes: int) -> int:
    """Terms N = 2 m + n_modes, m = floor(k^(1/4)) + 1, that hold the lowest n_modes pinned modes of a
    constant k (eq 4): n = m..m+n_modes-1 have f_n <= (m + n_modes)^2 + m^2 < N^2 (k / n^2 <= m^2),
    and every n > N has f_n > n^2 > N^2."""
    return 2 * (int(require_k(k) ** 0.25) + 1) + require_n_modes(n_modes)


def require_complete(forces, n_modes: int) -> None:
    """f_n = n^2 + k_n / n^2 for n = 1..N (k_n >= 0 for all n): its lowest n_modes are the lowest of all
    n if the n_modes-th is <= (N + 1)^2, below every f_n (> n^2) with n > N; refused otherwise."""
    n_terms = forces.size
    f_last = float(np.sort(forces)[n_modes - 1])
    if not f_last <= (n_terms + 1) ** 2:
        raise ParameterError("k", f"{n_terms} per-mode values",
                             f"enough values for the lowest {n_modes} pinned modes (f_{n_modes} = {f_last:.6g} "
                             f"> (N + 1)^2 = {(n_terms + 1) ** 2}: modes beyond N may be lower)")


# ---------------------------------------------------------------------------------------------- pinned
def pinned_forces(k, n_max: int = 40) -> np.ndarray:
    """f_n = n^2 + k_n / n^2 for n = 1..n_max (Su et al. 2014, eq 4 / S11).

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


def pinned_spectrum(k, n_modes: int = 8) -> Spectrum:
    """The lowest ``n_modes`` of f_n = n^2 + k_n / n^2 (eq 4): constant k (scalar, terms from
    :func:`pinned_terms`) or per-mode k_n for n = 1..N (1-D, refused by :func:`require_complete` if N
    is too short); at most N modes."""
    n_modes = require_n_modes(n_modes)
    k = _check_k(k)
    if k.ndim > 1 or k.size == 0:
        raise ParameterError("k", f"an array of shape {k.shape}", "a scalar or one value per mode (1-D)")
    if k.ndim == 0:
        forces = pinned_forces(k, pinned_terms(float(k), n_modes))
    else:
        n = np.arange(1, k.size + 1)
        forces = n**2 + k / n**2
        require_complete(forces, min(n_modes, k.size))
    full = sorted_spectrum(forces, np.arange(1, forces.size + 1))
    return Spectrum(full.forces[:n_modes], full.n[:n_modes], full.family[:n_modes])


def pinned_delta_f_over_f_cr(k) -> np.ndarray:
    """Vectorised Delta f / f_cr for constant k (any shape): the two lowest of f_n = n^2 + k / n^2 (eq 4).

    f_n is unimodal in n with its minimum at n = k^(1/4), so the two lowest are among the four counts
    max(floor(k^(1/4)) - 1, 1) + (0, 1, 2, 3): no truncation, any finite k >= 0.
    """
    k = _check_k(k)
    n = np.maximum(np.floor(k**0.25) - 1.0, 1.0)[..., None] + np.arange(4.0)
    forces = np.sort(n**2 + k[..., None] / n**2, axis=-1)
    return (forces[..., 1] - forces[..., 0]) / forces[..., 0]


def pinned_degeneracy_k(m):
    """k = m^2 (m + 1)^2, where f_m = f_{m+1} is critical and Delta f = 0 (Su et al. 2014, eq 6)."""
    m = np.asarray(m)
    return m**2 * (m + 1) ** 2


# ------------------------------------------------------------------------------- clamped: determinant
def _half_span_determinant(f: float, k: float, family: str) -> float:
    """2x2 determinant of the clamped problem on s in [0, 1/2] with mid-span symmetry conditions.

    State Z = (y, y', y'', y'''), Z' = A Z with y'''' = -pi^2 f y'' - pi^4 k y. Clamped at s = 0:
    Z(0) = (0, 0, c1, c2). Symmetric modes need y'(1/2) = y'''(1/2) = 0, antisymmetric ones
    y(1/2) = y''(1/2) = 0. The determinant is divided by the squared Frobenius norm of the block
    (a positive factor, so its roots are unchanged) to stay O(1) for stiff foundations.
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
def _basis_functions(size: int, x: np.ndarray, derivatives: bool = True):
    """phi_j(x), j = 0..size-1, at the points x: (values, d/dx, d^2/dx^2), or the values alone.

    phi_j'' = P_{j+2}, phi_j' = (P_{j+3} - P_{j+1}) / (2j + 5) and
    phi_j = [(P_{j+4} - P_{j+2}) / (2j + 7) - (P_{j+2} - P_j) / (2j + 3)] / (2j + 5), from
    int_{-1}^x P_n = (P_{n+1} - P_{n-1}) / (2n + 1); Legendre P_n by (n+1) P_{n+1} = (2n+1) x P_n - n P_{n-1}.
    """
    p = np.empty((size + 4, x.size))
    p[0], p[1] = 1.0, x
    for n in range(1, size + 3):
        p[n + 1] = ((2 * n + 1) * x * p[n] - n * p[n - 1]) / (n + 1)
    j = np.arange(size)[:, None]
    values = ((p[4:] - p[2:-2]) / (2 * j + 7) - (p[2:-2] - p[:-4]) / (2 * j + 3)) / (2 * j + 5)
    if not derivatives:
        return values
    return values, (p[3:-1] - p[1:-3]) / (2 * j + 5), p[2:-2]


@functools.lru_cache(maxsize=4)
def _galerkin_matrices(size: int):
    """int y_ss^2 ds, int y_s^2 ds, int y^2 ds on the basis (x = 2 s - 1: 8 int y_xx^2 dx,
    2 int y_x^2 dx, int y^2 dx / 2), exact by (size + 12)-point Gauss quadrature.

    By Legendre orthogonality the first is diagonal, the second has the offsets 0, +-2 and the third
    0, +-2, +-4; only those diagonals are summed.
    """
    x, w = special.roots_legendre(size + 12)
    grams = []
    for c, a, band in zip((8.0, 2.0, 0.5), _basis_functions(size, x)[::-1], (0, 2, 4)):
        g = np.zeros((size, size))
        for d in range(0, min(band, size - 1) + 1, 2):
            i = np.arange(size - d)
            g[i, i + d] = g[i + d, i] = c * np.einsum("ij,ij->i", a[: size - d] * w, a[d:])
        grams.append(g)
    return tuple(grams)


@functools.lru_cache(maxsize=4)
def _sine_projections(size: int, n_sine: int) -> np.ndarray:
    """b[n-1, j] = 2 int_0^1 phi_j(s) sin(n pi s) ds = int phi_j(x) sin(n pi (x + 1) / 2) dx, n = 1..n_sine,
    by Gauss quadrature with max(size + 12, 2 n_sine + 20) points (rounded up to even).

    sin(n pi (x + 1) / 2) is +-cos(n pi x / 2) for odd n and +-sin(n pi x / 2) for even n, and phi_j has
    the parity of j, so b vanishes unless n + j is odd and the rest is twice the sum over x > 0."""
    x, w = special.roots_legendre(2 * ((max(size + 12, 2 * n_sine + 20) + 1) // 2))
    x, w = x[x > 0], 2.0 * w[x > 0]
    values = _basis_functions(size, x, derivatives=False)
    b = np.zeros((n_sine, size))
    for first in (0, 1):  # n - 1 = first, first + 2, ... with j of the same parity
        n = np.arange(first + 1, n_sine + 1, 2)[:, None]
        b[first::2, first::2] = (np.sin(n * np.pi * 0.5 * (x + 1.0)) * w) @ values[first::2].T
    return b


def galerkin_basis_size(k=0.0, k_sine=None, n_modes: int = 8) -> int:
    """Basis size that resolves the lowest ``n_modes`` clamped modes to ~1e-12: 3 n + 24 functions for
    the highest half-wave count n among the requested modes (at least 40).

    n is the highest count of the lowest ``n_modes`` pinned modes of the same foundation, plus one
    (the clamped modes sit within a half-wave of the pinned ones). Measured against a 260-function
    solution at constant k = n_cr^4: with 40 functions the error is 1e-12 at n_cr = 10, 5e-4 at
    n_cr = 20, 8e-2 at 30; with 3 n + 24 it is < 1e-11 up to n_cr = 40 (4e-10 at n_cr = 1000, k = 1e12,
    against 300 more functions)."""
    pinned = pinned_spectrum(k if k_sine is None else k_sine, n_modes)
    return max(40, 3 * (int(np.max(pinned.n)) + 1) + 24)


def clamped_galerkin_spectrum(
    k=0.0, k_sine=None, basis_size: int | None = None, n_modes: int = 8, family: str | None = None
) -> Spectrum:
    """Clamped spectrum by Ritz-Galerkin: ``int y''^2 + pi^4 (foundation) = pi^2 f int y'^2``.

    The foundation is the constant ``k`` (energy pi^4 k int y^2) or, when ``k_sine`` (shape (N,))
    is given, diagonal in the sine basis: energy pi^4 sum_n k_n b_n^2 / 2 with b_n the sine
    coefficients of y (truncated at N terms; b_n decays like n^-3 for clamped shapes). Sines beyond N
    feel no foundation, so an f above (N + 1)^2 is refused (the truncation is too short).
    ``family`` restricts to one symmetry family. Half-wave counts: the dominant sine in int y'^2.
    ``basis_size`` None: :func:`galerkin_basis_size`.
    """
    n_modes = require_n_modes(n_modes)
    if k_sine is None:
        k = require_k(k)
    else:
        k_sine = _check_k(k_sine)
    if basis_size is None:
        basis_size = galerkin_basis_size(k, k_sine, n_modes)
    basis_size = require_integer_at_least("basis_size", basis_size, 4)
    stiffness, geometric, mass = _galerkin_matrices(basis_size)
    if k_sine is None:
        stiffness = stiffness + np.pi**4 * k * mass
    else:
        b = _sine_projections(basis_size, k_sine.size)
        stiffness = stiffness + np.pi**4 * 0.5 * (b.T * k_sine) @ b
    parity = np.arange(basis_size) % 2  # phi_j has the parity of j: 0 symmetric, 1 antisymmetric
    forces, vectors, labels = [], [], []
    for fam in FAMILIES if family is None else (family,):
        idx = np.flatnonzero(parity == FAMILIES.index(fam))
        lam, vec = linalg.eigh(stiffness[np.ix_(idx, idx)], geometric[np.ix_(idx, idx)],
                               subset_by_index=[0, min(n_modes, idx.size) - 1])
        forces.append(lam / np.pi**2)
        full = np.zeros((basis_size, lam.size))
        full[idx] = vec
        vectors.append(full)
        labels += [fam] * lam.size
    forces = np.concatenate(forces)
    order = np.argsort(forces)[:n_modes]
    lowest = forces[order]
    if not np.all(lowest > 0):  # the Rayleigh quotient of k >= 0 is > 0: anything else is round-off
        raise ParameterError("k", "this foundation",
                             f"one the Galerkin solve resolves (it gave f = {lowest.min():.6g})")
    if k_sine is not None and lowest[-1] > (k_sine.size + 1) ** 2:
        raise ParameterError("k_sine", f"{k_sine.size} terms", f"more terms (f = {lowest[-1]:.6g} is above "
                             f"(N + 1)^2 = {(k_sine.size + 1) ** 2}, where the sines without foundation begin)")
    half_waves = _dominant_sines(np.concatenate(vectors, axis=1)[:, order])
    return Spectrum(lowest, half_waves, tuple(labels[i] for i in order))


def _dominant_sines(coef: np.ndarray) -> np.ndarray:
    """Half-wave counts n of the modes y = sum_j coef[j, m] phi_j: the sine sin(n pi s) carrying the
    largest share of int y'^2.

    With y = sum b_n sin(n pi s), int y'^2 ds = sum (n pi b_n)^2 / 2, so the shares are n^2 b_n^2,
    taken over n = 1..size (a basis of ``size`` polynomials resolves fewer half-waves), b_n by
    (2 size + 20)-point Gauss quadrature. This is the same label as the FE models'
    (``fem_rodmatrix.post.modes``): it gives the bare clamped modes (f = 4, 8.18, 16, 24.2) the
    labels 1, 2, 3, 4.
    """
    size = coef.shape[0]
    x, w = special.roots_legendre(2 * size + 20)
    y = coef.T @ _basis_functions(size, x, derivatives=False)
    n = np.arange(1, size + 1)
    b = (y * w) @ np.sin(n[:, None] * np.pi * 0.5 * (x + 1.0)).T
    return np.argmax((n * b) ** 2, axis=1) + 1


def clamped_spectrum(k=0.0, k_sine=None, n_modes: int = 8, basis_size: int | None = None) -> Spectrum:
    """Clamped spectrum (Galerkin), the default entry point for constant or sine-diagonal k."""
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


# ------------------------------------------------------------------------- clamped: Timoshenko rod
def _dirichlet_basis(size: int, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``d_j = P_{j+2} - P_j`` (zero at x = +-1, parity of j) and ``d_j' = (2j + 3) P_{j+1}``, j < size."""
    p = np.empty((size + 2, x.size))
    p[0], p[1] = 1.0, x
    for n in range(1, size + 1):
        p[n + 1] = ((2 * n + 1) * x * p[n] - n * p[n - 1]) / (n + 1)
    j = np.arange(size)[:, None]
    return p[2:] - p[:-2], (2 * j + 3) * p[1:-1]


def _dirichlet_grams(size: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact ``int_-1^1`` products of ``d_j = P_{j+2} - P_j`` (j < size), from ``int P_n^2 = 2/(2n+1)``:
    ``(int d_i d_j, int d_i' d_j', int d_i' d_j)``. The first is pentadiagonal (``2/(2j+1) +
    2/(2j+5)``, offsets +-2: ``-2/(2j+5)``), the second diagonal (``2 (2j + 3)``), the third has
    ``+2`` at ``j = i - 1`` and ``-2`` at ``j = i + 1`` (``d_i' = (2i + 3) P_{i+1}``)."""
    j = np.arange(size, dtype=float)
    mass = np.diag(2.0 / (2 * j + 1) + 2.0 / (2 * j + 5))
    off = -2.0 / (2 * j[:-2] + 5)
    mass[np.arange(size - 2), np.arange(2, size)] = off
    mass[np.arange(2, size), np.arange(size - 2)] = off
    cross = np.zeros((size, size))
    cross[np.arange(1, size), np.arange(size - 1)] = 2.0
    cross[np.arange(size - 1), np.arange(1, size)] = -2.0
    return mass, np.diag(2.0 * (2 * j + 3)), cross


def _timoshenko_matrices(size: int, phi: float, g2: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Galerkin matrices of the clamped Timoshenko rod on ``w = sum u_j d_j`` (j < size), ``psi =
    sum v_j d_j`` (j < size - 1), ``x = 2 s - 1``: ``(K_rod, K_G, int_0^1 w^2 on u)`` on ``[u; v]``,
    ``K_rod = int psi_s^2 + (1/phi) int (w_s - psi)^2``, ``K_G = int w_s^2 + g2 int psi_s^2``
    (``d/ds = 2 d/dx``, ``ds = dx / 2``), exact (:func:`_dirichlet_grams`)."""
    mass, stiff, cross = _dirichlet_grams(size)
    nw = size
    k = np.zeros((2 * nw - 1, 2 * nw - 1))
    k[:nw, :nw] = 2.0 / phi * stiff
    k[:nw, nw:] = -1.0 / phi * cross[:, :-1]
    k[nw:, :nw] = k[:nw, nw:].T
    k[nw:, nw:] = 2.0 * stiff[:-1, :-1] + 0.5 / phi * mass[:-1, :-1]
    g = np.zeros_like(k)
    g[:nw, :nw] = 2.0 * stiff
    g[nw:, nw:] = 2.0 * g2 * stiff[:-1, :-1]
    return k, g, 0.5 * mass


def _sine_cosine_projections(size: int, n_sine: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``b_n = 2 int_0^1 w sin(n pi s) ds`` on u, ``c_n = 2 int_0^1 psi cos(n pi s) ds`` on v
    (n = 1..n_sine, Gauss quadrature with n_sine + size + 20 points) and ``c_0 = int_0^1 psi ds``
    on v (``int d_j dx = -2`` for j = 0, else 0)."""
    x, wq = special.roots_legendre(2 * ((n_sine + size + 21) // 2))
    w = _dirichlet_basis(size, x)[0]
    arg = np.arange(1, n_sine + 1)[:, None] * np.pi * 0.5 * (x + 1.0)
    z = np.zeros(size - 1)
    z[0] = -1.0
    return (np.sin(arg) * wq) @ w.T, (np.cos(arg) * wq) @ w[:-1].T, z


def _tied_foundation(blocks, k_tied, k_rotation: float, mass) -> np.ndarray:
    r"""``pi^4 / 2 sum_n [k_EB b^2 + 2 k_X b (s - b) + k_Y (s - b)^2]_n + k_0 c_0^2`` on ``[u; v]``,
    ``s_n = c_n / (n pi)`` (:func:`fem_rodmatrix.analytic.timoshenko.pinned_force_tied`)."""
    pb, pc, z = blocks
    k_eb, k_x, k_y = (np.asarray(v, dtype=float) for v in k_tied)
    ps = pc / (np.pi * np.arange(1, pc.shape[0] + 1))[:, None]
    top = 0.5 * np.pi**4
    nw = pb.shape[1]
    f = np.zeros((nw + ps.shape[1],) * 2)
    f[:nw, :nw] = top * (pb.T * (k_eb - 2.0 * k_x + k_y)) @ pb + mass
    f[:nw, nw:] = top * (pb.T * (k_x - k_y)) @ ps
    f[nw:, :nw] = f[:nw, nw:].T
    f[nw:, nw:] = top * (ps.T * k_y) @ ps + k_rotation * np.outer(z, z)
    return f


def clamped_timoshenko_spectrum(phi: float, g2: float = 0.0, k: float = 0.0, k_tied=None,
                                k_rotation: float = 0.0, n_modes: int = 8, basis_size: int | None = None) -> Spectrum:
    r"""Clamped Timoshenko rod (``w = psi = 0`` at both ends) by Ritz--Galerkin, both families:

    .. math:: \int \psi'^2 + \frac{1}{\varphi}\int (w' - \psi)^2 + F(w, \psi)
              = \lambda \Big(\int w'^2 + g_2 \int \psi'^2\Big),

    ``F`` the constant bed ``pi^4 k int w^2`` or, with ``k_tied = (k_EB, k_X, k_Y)`` (arrays, n =
    1..N), the sine-diagonal foundation of :func:`_tied_foundation` plus ``k_rotation (int psi)^2``
    (the uniform section rotation, :func:`fem_rodmatrix.analytic.foundation_exact.uniform_rotation_stiffness`).
    ``w`` and ``psi`` in the Dirichlet Legendre basis (degrees 2..size + 1 and 2..size): ``psi = w'``
    is representable, so no shear locking. ``K_G`` is singular on ``psi`` when ``g2 = 0``: the
    inverted pencil ``K_G q = (1 / lambda) K q`` is solved (largest ``1 / lambda``). Labels: the
    dominant sine of ``w`` in ``int w'^2``, as :func:`_dominant_sines`. ``phi > 0`` (0 is
    :func:`clamped_galerkin_spectrum`); ``basis_size`` None: 3 n + 24 for the highest pinned count
    n of the same bed (at least 40).
    """
    from .timoshenko import pinned_force, pinned_force_tied

    phi = require_positive("phi_total", phi)
    g2 = require_nonnegative("section term g2", g2)
    n_modes = require_n_modes(n_modes)
    n_sine = 0 if k_tied is None else np.asarray(k_tied[0]).size
    if basis_size is None:
        n = np.arange(1, (n_sine or 2 * (int(require_k(k) ** 0.25) + n_modes + 2)) + 1)
        f_p = (pinned_force(n, phi, require_k(k), g2) if k_tied is None
               else pinned_force_tied(n, phi, *k_tied, g2=g2))
        basis_size = max(40, 3 * (int(np.max(n[np.argsort(f_p)[:n_modes]])) + 1) + 24)
    basis_size = require_integer_at_least("basis_size", basis_size, 4)
    k_mat, g_mat, mass = _timoshenko_matrices(basis_size, phi, g2)
    mass = np.pi**4 * require_k(k) * mass
    if k_tied is None:
        k_mat[:basis_size, :basis_size] += mass
    else:
        k_mat += _tied_foundation(_sine_cosine_projections(basis_size, n_sine), k_tied,
                                  require_nonnegative("k_rotation", k_rotation), mass)
    return _timoshenko_families(k_mat, g_mat, basis_size, n_modes, n_sine, phi, g2)


def _timoshenko_families(k_mat, g_mat, size, n_modes, n_sine, phi, g2) -> Spectrum:
    """Lowest ``n_modes`` of both families (symmetric: w of even index, psi of odd), labelled by the
    dominant sine of w in ``int w'^2`` (``n^2 b_n^2``, n = 1..size + 2, by (2 size + 24)-point Gauss)."""
    forces, vectors, labels = [], [], []
    index = np.concatenate([np.arange(size), np.arange(size - 1)])
    is_w = np.arange(index.size) < size
    for fam, w_parity in zip(FAMILIES, (0, 1)):
        sel = np.flatnonzero(np.where(is_w, index % 2 == w_parity, index % 2 != w_parity))
        m = min(n_modes, sel.size)
        mu, vec = linalg.eigh(g_mat[np.ix_(sel, sel)], k_mat[np.ix_(sel, sel)],
                              subset_by_index=[sel.size - m, sel.size - 1])
        full = np.zeros((index.size, m))
        full[sel] = vec
        forces.append(1.0 / (np.pi**2 * mu))
        vectors.append(full[:size])
        labels += [fam] * m
    forces = np.concatenate(forces)
    order = np.argsort(forces)[:n_modes]
    lowest = forces[order]
    if not np.all(lowest > 0):
        raise ParameterError("k", "this foundation",
                             f"one the Galerkin solve resolves (it gave f = {lowest.min():.6g})")
    if n_sine and lowest[-1] > _bare_pinned_bound(n_sine + 1, phi, g2):
        raise ParameterError("k_tied", f"{n_sine} terms", f"more terms (f = {lowest[-1]:.6g} is above the bare "
                             f"force of n = {n_sine + 1}, where the sines without foundation begin)")
    x, wq = special.roots_legendre(2 * size + 24)
    w = (np.concatenate(vectors, axis=1)[:, order]).T @ _dirichlet_basis(size, x)[0]  # (mode, point)
    n = np.arange(1, size + 3)
    b = (w * wq) @ np.sin(n[:, None] * np.pi * 0.5 * (x + 1.0)).T
    return Spectrum(lowest, np.argmax((n * b) ** 2, axis=1) + 1, tuple(labels[i] for i in order))


def _bare_pinned_bound(n: int, phi: float, g2: float) -> float:
    """The bare pinned Timoshenko force of n half-waves: below every f_m, m >= n, on any bed >= 0."""
    from .timoshenko import pinned_force

    return float(pinned_force(n, phi, 0.0, g2))
