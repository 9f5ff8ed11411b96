"""Buckling wavelength of the pinned rod: Su et al. 2014 eq 9 (solved iteratively) and its fit eq 10."""

from __future__ import annotations

import numpy as np
from scipy import optimize

from ..errors import require_positive


def _eq9_residual(log_lambda_over_l: float, eta: float, a_over_l: float) -> float:
    lam = np.exp(log_lambda_over_l)
    ln_ratio = np.log(lam / a_over_l)
    lhs = lam**4 * (2 * ln_ratio - 1) / ln_ratio**2
    return np.log(lhs) - np.log(24 * np.pi**3 / eta)


def wavelength_eq9(eta: float, a_over_l: float) -> float:
    """lambda / L solving (lambda/L)^4 (2 ln(lambda/a) - 1) / ln(lambda/a)^2 = 24 pi^3 / eta (eq 9).

    The left side increases monotonically in lambda for lambda/a > e, so the root is bracketed
    between lambda = e a (times a margin) and lambda = 100 L and found by Brent's method in log lambda.
    """
    eta = require_positive("eta", eta)
    a_over_l = require_positive("a_over_l", a_over_l)
    lo, hi = np.log(3.0 * a_over_l), np.log(100.0)
    return float(np.exp(optimize.brentq(_eq9_residual, lo, hi, args=(eta, a_over_l), xtol=1e-14)))


def alpha_eq10(lambda_over_a: float) -> float:
    """alpha of eq 10, lambda/L = alpha eta^(-1/4), at a given lambda/a.

    From eq 9: eta (lambda/L)^4 = 24 pi^3 ln(lambda/a)^2 / (2 ln(lambda/a) - 1), so
    alpha = [24 pi^3 ln^2(lambda/a) / (2 ln(lambda/a) - 1)]^(1/4). The paper's value at
    lambda/a = 240 is 6.88.
    """
    ln_ratio = np.log(require_positive("lambda_over_a", lambda_over_a))
    return float((24 * np.pi**3 * ln_ratio**2 / (2 * ln_ratio - 1)) ** 0.25)


def wavelength_minimising(k_of_n, n_bounds=(0.5, 400.0)) -> float:
    """lambda / L = 2 / n* where n* minimises the continuous f(n) = n^2 + k(n) / n^2.

    ``k_of_n`` maps a (real) half-wave count to k; this is the wavelength for any foundation model
    (with eq 8 at nu = 1/2 it reproduces eq 9; the paper's footnote does this for eq 7).
    """
    res = optimize.minimize_scalar(
        lambda log_n: np.exp(2 * log_n) + k_of_n(np.exp(log_n)) / np.exp(2 * log_n),
        bounds=np.log(n_bounds),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return float(2.0 / np.exp(res.x))
