"""Foundation modulus K(q) felt by the rod, q = n pi / L, and the eta <-> k mapping.

All models return K / G_m (dimensionless; G_m = E_m / (2 (1 + nu))):

* ``eq7``: Su et al. 2014 eq 7 / S28, ``16 pi (1 - nu) / (2 (3 - 4 nu) K0(qa) + qa K1(qa))``: the inverse
  circumference-averaged compliance of a sinusoidal line of point forces in an infinite medium.
* ``eq8``: the printed slender limit S34, K0(qa) replaced by ln(2 L / (n a)) (off by ln(pi) + gamma
  = 1.722, supplement S33; 15-27 % too soft for the paper's rod). For comparison only. At nu = 1/2
  it coincides with the main-text eq 8, ``8 pi G (1 - nu) / ln(2 L / (n a))``.
* ``exact-infinite``: bonded rigid rod section (translation + rotation w') in an unbounded matrix.
* ``exact-finite``: the same in a matrix cylinder of radius R, outer surface ``free`` or ``sleeve``.

k = K L^4 / (pi^4 E_r I_r) (Su et al. 2014, eq 3) = eta (K / G) / (2 pi^4 (1 + nu)).
"""

from __future__ import annotations

import numpy as np
from scipy import special

from ..config import MatrixSpec, RodSpec
from ..errors import ParameterError, require_choice, require_nonnegative_array

FOUNDATIONS = ("eq7", "eq8", "exact-infinite", "exact-finite")
OUTER_FOR_FOUNDATION = ("free", "sleeve")
DEFAULT_FOUNDATION = "exact-finite"


def stiffness_over_shear_eq7(q_times_a, nu):
    """K/G = 16 pi (1 - nu) / (2 (3 - 4 nu) K0(qa) + qa K1(qa)) (Su et al. 2014, eq 7)."""
    qa = np.asarray(q_times_a, dtype=float)
    with np.errstate(divide="ignore", over="ignore"):  # inf where K0, K1 underflow (qa >~ 700): the caller refuses
        return 16 * np.pi * (1 - nu) / (2 * (3 - 4 * nu) * special.k0(qa) + qa * special.k1(qa))


def stiffness_over_shear_eq8(n, a_over_l, nu):
    """K/G = 16 pi (1 - nu) / (2 (3 - 4 nu) ln(2 L / (n a))) (Su et al. 2014, S34; eq 8 at nu = 1/2)."""
    n = np.asarray(n, dtype=float)
    return 16 * np.pi * (1 - nu) / (2 * (3 - 4 * nu) * np.log(2.0 / (n * a_over_l)))


def stiffness_over_shear(n, rod: RodSpec, matrix: MatrixSpec, foundation: str = DEFAULT_FOUNDATION,
                         outer: str = "sleeve"):
    """K_n / G_m for half-wave counts ``n`` (array), q = n pi / L, by the chosen foundation model.

    Refuses, naming rod_radius_m or matrix_radius_m with the allowed range, a geometry where the model
    is undefined at some n (eq 8: ln(2 L / (n a)) <= 0; exact-finite: q R outside the domain of
    ``foundation_exact``) or where K_n comes out non-finite or <= 0 (eq 7: K0(qa) underflows for
    qa >~ 700).
    """
    require_choice("foundation", foundation, FOUNDATIONS)
    n = np.asarray(n, dtype=float)
    if n.size == 0 or not np.all(n >= 1):
        raise ParameterError("n", float(n[~(n >= 1)].flat[0]) if n.size else "none", "half-wave counts >= 1")
    matrix.check_contains(rod)
    a, length = rod.radius_m, rod.length_m
    n_lo, n_hi = float(n.min()), float(n.max())
    q = n * np.pi / length
    qa = q * a
    if foundation == "eq7":
        kg = stiffness_over_shear_eq7(qa, matrix.poisson)
    elif foundation == "eq8":
        if n_hi * a >= 2 * length:
            raise ParameterError("rod_radius_m", a, f"< 2 L / n = {2 * length / n_hi:.4g} m for foundation eq8 "
                                 f"(ln(2 L / (n a)) > 0 up to the highest mode used, n = {n_hi:g})")
        kg = stiffness_over_shear_eq8(n, a / length, matrix.poisson)
    elif foundation == "exact-infinite":
        from . import foundation_exact as fx

        kg = fx.stiffness_over_shear_exact_infinite(qa, matrix.poisson)
    else:
        from . import foundation_exact as fx

        require_choice("outer", outer, OUTER_FOR_FOUNDATION)
        _check_matrix_radius(n_lo, n_hi, rod, matrix, foundation, outer, fx)
        kg = fx.stiffness_over_shear_exact_finite(qa, q * matrix.radius_m, matrix.poisson, outer)
    bad = ~(np.isfinite(kg) & (kg > 0))
    if np.any(bad):
        n_bad = float(n[bad].flat[0])
        raise ParameterError("rod_radius_m", a, f"a radius for which foundation {foundation} gives a finite K > 0 "
                             f"at every mode used (not at n = {n_bad:g}, q a = {n_bad * np.pi * a / length:.4g})")
    return kg


def _check_matrix_radius(n_lo, n_hi, rod, matrix, foundation, outer, fx) -> None:
    """q R <= Q_MAX at the highest n, and q R >= FREE_QR_MIN at the lowest for a free outer surface
    (``foundation_exact``), as matrix radii (RodSpec keeps q a = n pi a / L inside its domain)."""
    per_m = np.pi / rod.length_m  # q / n
    if n_hi * per_m * matrix.radius_m > fx.Q_MAX:
        raise ParameterError("matrix_radius_m", matrix.radius_m, f"<= {fx.Q_MAX / (n_hi * per_m):.4g} m for "
                             f"foundation {foundation} (q R <= {fx.Q_MAX:g} at n = {n_hi:g})")
    if outer == "free" and n_lo * per_m * matrix.radius_m < fx.FREE_QR_MIN:
        raise ParameterError("matrix_radius_m", matrix.radius_m, f">= {fx.FREE_QR_MIN / (n_lo * per_m):.4g} m for "
                             f"foundation {foundation} with a free outer surface (q R >= {fx.FREE_QR_MIN:g} at "
                             f"n = {n_lo:g})")


def k_per_eta(n, rod: RodSpec, matrix: MatrixSpec, foundation: str = DEFAULT_FOUNDATION, outer="sleeve"):
    """dk/d eta for mode n: k_n = eta (K_n / G) / (2 pi^4 (1 + nu)) is linear in eta."""
    return stiffness_over_shear(n, rod, matrix, foundation, outer) / (2 * np.pi**4 * (1 + matrix.poisson))


def k_from_eta(eta, n, rod: RodSpec, matrix: MatrixSpec, foundation: str = DEFAULT_FOUNDATION,
               outer="sleeve"):
    """k_n = K_n L^4 / (pi^4 E_r I_r) for matrix stiffness eta (broadcasts eta against n)."""
    eta = require_nonnegative_array("eta", eta)
    return eta * k_per_eta(n, rod, matrix, foundation, outer)


def eta_from_k(k, n, rod: RodSpec, matrix: MatrixSpec, foundation: str = DEFAULT_FOUNDATION, outer="sleeve"):
    """Inverse of ``k_from_eta`` at a given mode n."""
    return require_nonnegative_array("k", k) / k_per_eta(n, rod, matrix, foundation, outer)
