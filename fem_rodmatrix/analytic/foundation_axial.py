r"""Axial foundation modulus: the matrix's resistance to a sinusoidal axial slip of a bonded rod.

The rod's section moves axially by ``u_x = sin(q x)`` at r = a and not radially (a rod much stiffer
than the matrix); the matrix is an elastic cylinder a <= r <= R (or unbounded) at unit Young's
modulus. With ``u_x = U(r) sin(q x)``, ``u_r = V(r) cos(q x)`` the axisymmetric Navier equations
``(lam + 2 mu) grad div u - mu curl curl u = 0`` become, in ``s = ln(r / a)`` (smooth where the
field is logarithmic near the rod) and with ``rho = q r``,

.. math::

    (\lambda + 2\mu)(V_{ss} - V) + (\lambda + \mu)\,\rho\,U_s - \mu\rho^2 V = 0,\qquad
    -\mu U_{ss} + (\lambda + 2\mu)\rho^2 U + (\lambda + \mu)\,\rho\,(V_s + V) = 0,

with ``U = 1, V = 0`` at s = 0 and at r = R: ``sleeve`` (V = 0, sigma_rx = mu (U' - q V) = 0),
``fixed`` (U = V = 0), ``free`` (sigma_rx = 0, sigma_rr = (lam + 2 mu) V' + lam (V / r + q U) = 0);
``infinite``: U = V = 0 where q r = 40 (the field decays like exp(-q r)). Solved by Chebyshev
collocation in s (spectrally accurate). The modulus is the force per unit length per unit slip,
``k_a(q) = -2 pi a sigma_rx(a) = -2 pi mu U_s(0)``; the energy of the slip ``d(x) = c sin(q x)`` is
``k_a c^2 / 4`` per unit length of a half-wave train on [0, L] with q = n pi / L.

Checks (tests/test_postbuckle_axial.py): Cox's shear lag for q -> 0 with the outer surface held,
``k_a = 2 pi mu / ln(R / a)``; the axisymmetric FE model's condensation
(:mod:`fem_rodmatrix.fem.axisym_axial`) on ``sin(n pi x)``.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError, require_choice

AXIAL_OUTER = ("sleeve", "fixed", "free", "infinite")
#: q r at which the unbounded matrix is cut (exp(-40) ~ 4e-18 of the slip)
_INFINITE_QR = 40.0


def chebyshev(n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss--Lobatto points ``t_j = cos(pi j / n)`` on [-1, 1] and the differentiation matrix
    (Trefethen, Spectral Methods in MATLAB, cheb.m)."""
    t = np.cos(np.pi * np.arange(n + 1) / n)
    c = np.r_[2.0, np.ones(n - 1), 2.0] * (-1.0) ** np.arange(n + 1)
    dt = t[:, None] - t[None, :]
    d = np.outer(c, 1.0 / c) / (dt + np.eye(n + 1))
    return t, d - np.diag(d.sum(axis=1))


def axial_modulus_over_youngs(q: float, a: float, outer_radius: float | None, nu: float, outer: str = "sleeve",
                              points: int = 64) -> float:
    """``k_a / E_m`` for wavenumber ``q`` (1/length), rod radius ``a``, matrix radius ``outer_radius``
    (None for ``infinite``), Poisson ratio ``nu``, in the units of the lengths (module docstring)."""
    require_choice("outer", outer, AXIAL_OUTER)
    if not -1.0 < nu < 0.5:
        raise ParameterError("matrix_poisson", nu, "-1 < nu < 0.5")
    mu, lam = 1.0 / (2.0 * (1.0 + nu)), nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    r_out = _INFINITE_QR / q if outer == "infinite" else float(outer_radius)
    if not r_out > a > 0.0:
        raise ParameterError("matrix_radius_m", outer_radius, f"> rod radius {a:g}")
    t, d_t = chebyshev(points)
    span = np.log(r_out / a)
    s = 0.5 * span * (1.0 - t)  # point 0 (t = 1) at the rod, s = 0; the last (t = -1) at r = R
    d1 = -(2.0 / span) * d_t
    d2 = d1 @ d1
    rho = q * a * np.exp(s)
    eye = np.eye(points + 1)
    # unknowns [U, V]; rows: U equation, V equation
    m = np.block([[-mu * d2 + (lam + 2 * mu) * np.diag(rho ** 2), (lam + mu) * np.diag(rho) @ (d1 + eye)],
                  [(lam + mu) * np.diag(rho) @ d1, (lam + 2 * mu) * (d2 - eye) - mu * np.diag(rho ** 2)]])
    rhs = np.zeros(2 * (points + 1))
    n1 = points + 1
    inner, far = 0, points  # s = 0 is point 0, s = span the last
    _set_row(m, rhs, inner, np.eye(1, 2 * n1, inner)[0], 1.0)              # U(a) = 1
    _set_row(m, rhs, n1 + inner, np.eye(1, 2 * n1, n1 + inner)[0], 0.0)    # V(a) = 0
    u_row, v_row = _outer_rows(outer, far, n1, d1, rho[far], lam, mu)
    _set_row(m, rhs, far, u_row, 0.0)
    _set_row(m, rhs, n1 + far, v_row, 0.0)
    sol = np.linalg.solve(m, rhs)
    return float(-2.0 * np.pi * mu * (d1[inner, :] @ sol[:n1]))


def _set_row(m: np.ndarray, rhs: np.ndarray, row: int, coefficients: np.ndarray, value: float) -> None:
    m[row] = coefficients
    rhs[row] = value


def _outer_rows(outer: str, far: int, n1: int, d1: np.ndarray, rho: float, lam: float, mu: float):
    """The two boundary rows at r = R (over [U, V]); in s: ``r U' = U_s``, ``r V' = V_s``."""
    e_u = np.zeros(2 * n1)
    e_u[far] = 1.0
    e_v = np.zeros(2 * n1)
    e_v[n1 + far] = 1.0
    du = np.r_[d1[far], np.zeros(n1)]
    dv = np.r_[np.zeros(n1), d1[far]]
    if outer in ("fixed", "infinite"):
        return e_u, e_v
    shear = du - rho * e_v  # r sigma_rx / mu = U_s - q r V
    if outer == "sleeve":
        return shear, e_v
    normal = (lam + 2 * mu) * dv + lam * (e_v + rho * e_u)  # r sigma_rr
    return shear, normal


def axial_k_per_eta(n, length_m: float, rod_radius_m: float, matrix_radius_m: float | None, nu: float,
                    outer: str = "sleeve") -> np.ndarray:
    """``K_a L^2 / E_m`` for half-wave counts ``n`` (q = n pi / L): multiplied by eta it is the axial
    modulus in the rod's units E_r I_r / L^4 (lengths / L), the counterpart of the lateral k_n."""
    a = rod_radius_m / length_m
    r_out = None if matrix_radius_m is None else matrix_radius_m / length_m
    return np.array([axial_modulus_over_youngs(float(k) * np.pi, a, r_out, nu, outer) for k in np.atleast_1d(n)])
