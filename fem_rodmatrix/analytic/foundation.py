"""Foundation modulus K(q) felt by the rod, q = n pi / L, and the eta <-> k mapping.

All models return K / G_m (dimensionless; G_m = E_m / (2 (1 + nu))):

* ``eq7``: paper 001 eq 7 / S28, ``16 pi (1 - nu) / (2 (3 - 4 nu) K0(qa) + qa K1(qa))``: the inverse
  circumference-averaged compliance of a sinusoidal line of point forces in an infinite medium.
* ``eq8``: the printed slender limit S34, K0(qa) replaced by ln(2 L / (n a)) (off by ln(pi) + gamma
  = 1.722, supplement S33; 15-27 % too soft for the paper's rod). For comparison only. At nu = 1/2
  it coincides with the main-text eq 8, ``8 pi G (1 - nu) / ln(2 L / (n a))``.
* ``exact-infinite``: bonded rigid rod section (translation + rotation w') in an unbounded matrix.
* ``exact-finite``: the same in a matrix cylinder of radius R, outer surface ``free`` or ``sleeve``.

k = K L^4 / (pi^4 E_r I_r) (paper 001, eq 3) = eta (K / G) / (2 pi^4 (1 + nu)).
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
    """K/G = 16 pi (1 - nu) / (2 (3 - 4 nu) K0(qa) + qa K1(qa)) (paper 001, eq 7)."""
    qa = np.asarray(q_times_a, dtype=float)
    return 16 * np.pi * (1 - nu) / (2 * (3 - 4 * nu) * special.k0(qa) + qa * special.k1(qa))


def stiffness_over_shear_eq8(n, a_over_l, nu):
    """K/G = 16 pi (1 - nu) / (2 (3 - 4 nu) ln(2 L / (n a))) (paper 001, S34; eq 8 at nu = 1/2)."""
    n = np.asarray(n, dtype=float)
    return 16 * np.pi * (1 - nu) / (2 * (3 - 4 * nu) * np.log(2.0 / (n * a_over_l)))


def stiffness_over_shear(n, rod: RodSpec, matrix: MatrixSpec, foundation: str = DEFAULT_FOUNDATION,
                         outer: str = "sleeve"):
    """K_n / G_m for half-wave counts ``n`` (array), q = n pi / L, by the chosen foundation model."""
    require_choice("foundation", foundation, FOUNDATIONS)
    n = np.asarray(n, dtype=float)
    if np.any(n <= 0):
        raise ParameterError("n", n.tolist(), "half-wave counts >= 1")
    matrix.check_contains(rod)
    q = n * np.pi / rod.length_m
    qa = q * rod.radius_m
    if foundation == "eq7":
        return stiffness_over_shear_eq7(qa, matrix.poisson)
    if foundation == "eq8":
        return stiffness_over_shear_eq8(n, rod.radius_m / rod.length_m, matrix.poisson)
    from . import foundation_exact

    if foundation == "exact-infinite":
        return foundation_exact.stiffness_over_shear_exact_infinite(qa, matrix.poisson)
    require_choice("outer", outer, OUTER_FOR_FOUNDATION)
    return foundation_exact.stiffness_over_shear_exact_finite(qa, q * matrix.radius_m, matrix.poisson, outer)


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
