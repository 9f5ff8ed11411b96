"""Tests of fem_rodmatrix.analytic.foundation_exact (exact K of a bonded rigid rod section).

References used below, each independent of the Papkovich--Neuber solution under test:

* ``_chebyshev_k``: Chebyshev collocation (in t = ln(q r)) of the three coupled Navier ODEs for
  (V, W, U), derived here directly from ``G lap(u) + (lambda + G) grad div u = 0`` in cylindrical
  coordinates, with K computed as a VOLUME integral of the strain energy (Clenshaw--Curtis).
* Euler--Bernoulli bending of the matrix tube (free outer surface, q -> 0):
  ``K = E I q^4``, ``I = pi (R^4 - a^4) / 4``.
* Plane-strain annulus (sleeve, q -> 0): rigid disc in an annulus with clamped outer boundary,
  from the 2D Kelvin, dipole, translation and r^2 Michell-type fields.
* Paper eq 7 (docs/theory.md section 2): ``K/G = 16 pi (1-nu) / (2 (3-4nu) K0(qa) + qa K1(qa))``,
  the small-qa limit.
* Variational bounds: sleeve >= free; free(R) <= free(R') <= infinite for R < R'.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import special

from fem_rodmatrix.analytic.foundation_exact import (
    FREE_QR_MIN,
    Q_MAX,
    QA_MIN,
    stiffness_over_shear_exact_finite,
    stiffness_over_shear_exact_infinite,
)
from fem_rodmatrix.errors import ParameterError


# --------------------------------------------------------------------------------------------
# independent references
# --------------------------------------------------------------------------------------------
def _eq7(qa, nu):
    """Paper eq 7 divided by G (private test helper; the public one lives in foundation.py)."""
    qa = np.asarray(qa, dtype=float)
    return 16.0 * np.pi * (1.0 - nu) / (2.0 * (3.0 - 4.0 * nu) * special.k0(qa) + qa * special.k1(qa))


def _cheb(n):
    """Chebyshev points x_j = cos(j pi / n) and differentiation matrix (Trefethen, Spectral Methods in MATLAB)."""
    j = np.arange(n + 1)
    x = np.cos(np.pi * j / n)
    c = np.ones(n + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** j
    dx = x[:, None] - x[None, :]
    d = np.outer(c, 1.0 / c) / (dx + np.eye(n + 1))
    d -= np.diag(d.sum(axis=1))
    return x, d


def _clenshaw_curtis(n):
    """Clenshaw--Curtis weights on [-1, 1] for the points cos(j pi / n)."""
    theta = np.pi * np.arange(n + 1) / n
    w = np.zeros(n + 1)
    v = np.ones(n - 1)
    if n % 2 == 0:
        w[0] = w[n] = 1.0 / (n**2 - 1)
        for k in range(1, n // 2):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k**2 - 1)
        v -= np.cos(n * theta[1:-1]) / (n**2 - 1)
    else:
        w[0] = w[n] = 1.0 / n**2
        for k in range(1, (n - 1) // 2 + 1):
            v -= 2.0 * np.cos(2 * k * theta[1:-1]) / (4 * k**2 - 1)
    w[1:-1] = 2.0 * v / n
    return w


def _chebyshev_k(qa, qR, nu, outer, n=90):
    """K/G from a Chebyshev collocation of the Navier ODEs on qa <= q r <= qR (q = 1 units).

    Unknowns V, W, U on t = ln(rho) in [ln qa, ln qR]. Navier equations multiplied by rho^2
    (kappa = 1/(1 - 2 nu), rho D = V_t + V + W - rho U the divergence amplitude times rho):

        V_tt - rho^2 V - 2(V+W) + kappa (V_tt + W_t - V - W - rho U_t) = 0
        W_tt - rho^2 W - 2(V+W) - kappa (V_t + V + W - rho U)        = 0
        U_tt - U - rho^2 U + kappa rho (V_t + V + W - rho U)          = 0

    Hole (t = ln qa): V = 1, W = -1, U = -qa. Outer: ``free`` rho*(S_rr, S_rt, S_rx) = 0,
    ``sleeve`` V = W = 0 and rho S_rx = 0, ``zero`` V = W = U = 0 (truncated unbounded medium).
    Returns (K/G from the volume energy integral, K/G from the hole tractions).
    """
    x, d = _cheb(n)
    t0, t1 = np.log(qa), np.log(qR)
    t = t0 + 0.5 * (x + 1.0) * (t1 - t0)
    dt = d * 2.0 / (t1 - t0)
    dtt = dt @ dt
    rho = np.exp(t)
    r = np.diag(rho)
    r2 = np.diag(rho**2)
    eye = np.eye(n + 1)
    kap = 1.0 / (1.0 - 2.0 * nu)
    lam = 2.0 * nu / (1.0 - 2.0 * nu)  # lambda / G
    z = np.zeros_like(eye)
    # rows: r-, theta-, x-equation; column blocks V, W, U
    op = np.block(
        [
            [dtt - r2 - 2 * eye + kap * (dtt - eye), -2 * eye + kap * (dt - eye), -kap * (r @ dt)],
            [-2 * eye - kap * (dt + eye), dtt - r2 - 2 * eye - kap * eye, kap * r],
            [kap * (r @ (dt + eye)), kap * r, dtt - eye - r2 - kap * r2],
        ]
    )
    rhs = np.zeros(3 * (n + 1))
    iV, iW, iU = 0, n + 1, 2 * (n + 1)
    # rho * tractions as row operators on (V, W, U)
    t_rr = np.hstack([lam * (dt + eye) + 2 * dt, lam * eye, -lam * r])
    t_rt = np.hstack([-eye, dt - eye, z])
    t_rx = np.hstack([r, z, dt])
    # hole: last collocation index (x = -1)
    for blk, val in ((iV, 1.0), (iW, -1.0), (iU, -qa)):
        row = blk + n
        op[row] = 0.0
        op[row, row] = 1.0
        rhs[row] = val
    # outer: index 0 (x = +1)
    if outer == "free":
        rows = [(iV, t_rr[0]), (iW, t_rt[0]), (iU, t_rx[0])]
    elif outer == "sleeve":
        rows = [(iV, None), (iW, None), (iU, t_rx[0])]
    else:
        rows = [(iV, None), (iW, None), (iU, None)]
    for blk, trow in rows:
        op[blk] = 0.0
        if trow is None:
            op[blk, blk] = 1.0
        else:
            op[blk] = trow
        rhs[blk] = 0.0
    sol = np.linalg.solve(op, rhs)
    v, w, u = sol[iV:iW], sol[iW:iU], sol[iU:]
    vt, wt, ut = dt @ v, dt @ w, dt @ u
    density = (
        0.5 * lam * (vt + v + w - rho * u) ** 2
        + vt**2
        + (v + w) ** 2
        + rho**2 * u**2
        + 0.5 * ((wt - v - w) ** 2 + (rho * v + ut) ** 2 + (rho * w - u) ** 2)
    )
    weights = _clenshaw_curtis(n) * 0.5 * (t1 - t0)
    k_energy = 2.0 * np.pi * np.dot(weights, density)
    k_traction = -np.pi * (t_rr[n] @ sol - t_rt[n] @ sol - qa * (t_rx[n] @ sol))
    return k_energy, k_traction


def _plane_strain_annulus(r_over_a, nu):
    """K/G of a rigid disc (radius 1) translated in a plane-strain annulus clamped at r = R.

    Fields (amplitudes of u_r ~ cos(theta), u_theta ~ sin(theta)): translation (1, -1); dipole
    (r^-2, r^-2); 2D Kelvin line force (1 - (3-4nu) ln r, (3-4nu) ln r), which carries the force
    8 pi G (1-nu) per unit coefficient; and ((1-4nu) r^2, (5-4nu) r^2). Only Kelvin carries force.
    """
    R = r_over_a
    k34 = 3.0 - 4.0 * nu

    def fields(r):
        lr = np.log(r)
        return np.array(
            [[1.0, r**-2, 1.0 - k34 * lr, (1 - 4 * nu) * r**2], [-1.0, r**-2, k34 * lr, (5 - 4 * nu) * r**2]]
        )

    m = np.vstack([fields(1.0), fields(R)])
    c = np.linalg.solve(m, [1.0, -1.0, 0.0, 0.0])
    return 8.0 * np.pi * (1.0 - nu) * c[2]


# --------------------------------------------------------------------------------------------
# 1. independent numerical solution of the same boundary-value problem
# --------------------------------------------------------------------------------------------
CASES_FINITE = [
    # (qa, qR, nu, outer)
    (0.01, 0.1, 0.3, "free"),
    (0.01, 0.1, 0.3, "sleeve"),
    (0.0033, 0.32, 0.495, "free"),  # paper geometry, n = 1
    (0.0033, 0.32, 0.495, "sleeve"),
    (0.1, 3.0, 0.495, "free"),
    (0.1, 3.0, 0.4999, "sleeve"),
    (1.0, 10.0, -0.5, "free"),
    (1.0, 10.0, 0.0, "sleeve"),
    (3.0, 20.0, 0.25, "free"),
    (0.05, 30.0, 0.45, "sleeve"),
]


@pytest.mark.parametrize("qa,qR,nu,outer", CASES_FINITE)
def test_finite_matches_chebyshev_navier_bvp(qa, qR, nu, outer):
    """Source: independent Chebyshev collocation of the Navier ODEs, energy as volume integral."""
    k_energy, k_traction = _chebyshev_k(qa, qR, nu, outer)
    k = float(stiffness_over_shear_exact_finite(qa, qR, nu, outer))
    # the collocation's dense solve carries rounding that depends on the BLAS: measured up to 5e-9
    # (here) and 1e-8 (Clapeyron, reference BLAS) over the cases, so 1e-6 leaves >= 100x
    assert k == pytest.approx(k_energy, rel=1e-6), (k, k_energy)
    # Clapeyron: volume energy == hole-traction work (a check on the reference itself; the
    # traction form cancels when K << 1, as in the free q R -> 0 cases)
    assert k_traction == pytest.approx(k_energy, rel=1e-6 if k_energy > 0.1 else 1e-3)


@pytest.mark.parametrize("nu", [-0.5, 0.3, 0.495])
def test_free_volume_identity_equals_hole_traction_work(nu):
    """Source: Clapeyron + reciprocity: pi int rho^2 S_xx = hole-traction work (two exact forms)."""
    qa = np.array([1e-5, 1e-3, 0.01, 0.1, 1.0, 5.0])
    for f in (3.0, 30.0, 1000.0):
        qR = np.maximum(f * qa, 0.1)
        k_vol = stiffness_over_shear_exact_finite(qa, qR, nu, "free")
        k_hole = stiffness_over_shear_exact_finite(qa, qR, nu, "free", _force_hole_traction=True)
        assert np.allclose(k_vol, k_hole, rtol=1e-9, atol=0.0)


@pytest.mark.parametrize("qa,nu", [(0.01, 0.3), (0.1, 0.495), (0.5, -0.3), (2.0, 0.4999)])
def test_infinite_matches_chebyshev_navier_bvp(qa, nu):
    """Source: Chebyshev Navier BVP on [qa, qa + 40] with u = 0 there (decay ~ e^{-40})."""
    k_energy, _ = _chebyshev_k(qa, qa + 40.0, nu, "zero", n=120)
    k = float(stiffness_over_shear_exact_infinite(qa, nu))
    assert k == pytest.approx(k_energy, rel=1e-7), (k, k_energy)


# --------------------------------------------------------------------------------------------
# 2. limits: R -> infinity, qa -> 0 (eq 7)
# --------------------------------------------------------------------------------------------
def test_finite_tends_to_infinite_and_no_jump_at_large_qR():
    """Source: the unbounded solution; the K-I coupling underflows smoothly for large q(R-a)."""
    nu = 0.495
    for qa in (0.01, 0.3, 2.0):
        k_inf = stiffness_over_shear_exact_infinite(qa, nu)
        qR = qa * np.array([10.0, 100.0, 1000.0, 1e4, 1e5])
        for outer in ("free", "sleeve"):
            k = stiffness_over_shear_exact_finite(qa, qR, nu, outer)
            err = np.abs(k / k_inf - 1.0)
            far = qR - qa > 25.0  # e^{-2 q (R - a)} < 2e-22
            assert np.all(err[far] < 1e-12)
            # convergence is monotone in R/a for these cases
            near = err[~far]
            assert np.all(np.diff(near) < 0.0)
    # smooth passage through the underflow region of e^{-(qR - qa)} (~ 745)
    qR = np.linspace(700.0, 800.0, 11)
    k = stiffness_over_shear_exact_finite(1.0, qR, 0.3, "free")
    assert np.allclose(k, stiffness_over_shear_exact_infinite(1.0, 0.3), rtol=1e-13, atol=0)


def test_infinite_over_eq7_tends_to_one():
    """Source: paper eq 7 (sinusoidal line of point forces) is the qa -> 0 limit.

    Measured: ratio - 1 = 4.6e-12, 6.3e-8, 8.4e-6, 1.34e-3, 1.63e-2 at qa = 1e-5, 1e-3, 0.01,
    0.1, 0.3 (nu = 0.495): it converges like (qa)^2 (log terms aside), much faster than 1/ln.
    """
    nu = 0.495
    qa = np.array([1e-5, 1e-3, 0.01, 0.1, 0.3])
    ratio = stiffness_over_shear_exact_infinite(qa, nu) / _eq7(qa, nu)
    dev = ratio - 1.0
    assert np.all(dev > 0.0)
    assert np.all(np.diff(dev) > 0.0)
    assert dev[0] < 1e-10
    assert dev[2] < 2e-5
    assert 1e-3 < dev[3] < 2e-3  # docs/theory.md section 2.4: within 0.5 % for qa < 0.1 -- holds (0.13 %)
    assert 1e-2 < dev[4] < 3e-2
    # order (qa)^2 between qa = 1e-3 and 1e-2 (slope of log dev vs log qa ~ 2)
    slope = np.log(dev[2] / dev[1]) / np.log(10.0)
    assert 1.7 < slope < 2.3


# --------------------------------------------------------------------------------------------
# 3. q -> 0: rigid body (free) and plane strain (sleeve); ordering
# --------------------------------------------------------------------------------------------
def test_free_outer_q_to_zero_is_tube_bending():
    """Source: Euler--Bernoulli bending of the matrix tube, K/G = (1+nu) pi/2 ((qR)^4 - (qa)^4)."""
    for nu in (0.3, 0.495):
        for qR in (1e-3, 1e-2):
            qa = qR / 100.0
            k = float(stiffness_over_shear_exact_finite(qa, qR, nu, "free"))
            beam = (1.0 + nu) * np.pi / 2.0 * (qR**4 - qa**4)
            assert k == pytest.approx(beam, rel=20 * qR**2 + 1e-6)
            assert k < 1e-7


def test_sleeve_q_to_zero_is_plane_strain_annulus():
    """Source: plane-strain rigid disc in a clamped annulus (2D Kelvin/Michell fields)."""
    for nu in (0.0, 0.3, 0.495):
        for ratio in (10.0, 100.0):
            qa = 1e-5
            k = float(stiffness_over_shear_exact_finite(qa, qa * ratio, nu, "sleeve"))
            ref = _plane_strain_annulus(ratio, nu)
            assert k == pytest.approx(ref, rel=1e-6)
            # closed form of the 4x4 system: 8 pi (1-nu) / (k ln(R/a) - (R^2-a^2)/(k (R^2+a^2))),
            # k = 3 - 4 nu
            k34 = 3 - 4 * nu
            closed = 8 * np.pi * (1 - nu) / (k34 * np.log(ratio) - (ratio**2 - 1) / (k34 * (ratio**2 + 1)))
            assert ref == pytest.approx(closed, rel=1e-12)


def test_variational_ordering():
    """Source: minimum potential energy: sleeve >= free, free increasing in R and <= infinite."""
    qa = np.geomspace(1e-4, 3.0, 12)
    for nu in (-0.5, 0.3, 0.495):
        k_inf = stiffness_over_shear_exact_infinite(qa, nu)
        prev = np.zeros_like(qa)
        for f in (1.5, 5.0, 30.0, 300.0):
            kf = stiffness_over_shear_exact_finite(qa, f * qa, nu, "free")
            ks = stiffness_over_shear_exact_finite(qa, f * qa, nu, "sleeve")
            assert np.all(ks >= kf * (1 - 1e-12))
            assert np.all(kf >= prev * (1 - 1e-12))
            assert np.all(kf <= k_inf * (1 + 1e-12))
            prev = kf


# --------------------------------------------------------------------------------------------
# 4. nearly incompressible matrix; vectorisation; input errors
# --------------------------------------------------------------------------------------------
def test_nearly_incompressible_is_smooth():
    """Source: regularity in nu (the PN form has lambda div u / G = 4 nu div B, no 1/(1-2nu))."""
    nus = np.array([0.49, 0.499, 0.4999, 0.49999])
    eps = 0.5 - nus
    for qa, qR in ((0.003, 0.3), (0.1, 3.0), (1.0, 5.0)):
        for fn in (
            lambda n: stiffness_over_shear_exact_infinite(qa, n),
            lambda n: stiffness_over_shear_exact_finite(qa, qR, n, "free"),
            lambda n: stiffness_over_shear_exact_finite(qa, qR, n, "sleeve"),
        ):
            k = np.array([float(fn(n)) for n in nus])
            assert np.all(np.isfinite(k)) and np.all(k > 0)
            # linear in eps near 0.5: successive differences shrink like eps
            d = np.abs(np.diff(k))
            assert np.all(d[1:] / d[:-1] < 0.2)
            assert abs(k[-1] - k[-2]) < 1e-3 * k[-1]
    # and against the independent solver at nu = 0.49999
    k_energy, _ = _chebyshev_k(0.1, 3.0, 0.49999, "free")
    assert float(stiffness_over_shear_exact_finite(0.1, 3.0, 0.49999, "free")) == pytest.approx(k_energy, rel=1e-6)


def test_vectorised_shapes_and_scalar_agreement():
    qa = np.array([[1e-5, 1e-3], [0.1, 10.0]])
    k = stiffness_over_shear_exact_infinite(qa, 0.3)
    assert k.shape == (2, 2)
    assert k[1, 0] == float(stiffness_over_shear_exact_infinite(0.1, 0.3))
    kf = stiffness_over_shear_exact_finite(qa, np.array([1.0, 1e3]), 0.3, "sleeve")
    assert kf.shape == (2, 2)
    assert kf[0, 1] == pytest.approx(float(stiffness_over_shear_exact_finite(1e-3, 1e3, 0.3, "sleeve")), rel=1e-14)
    assert np.all(np.isfinite(kf)) and np.all(kf > 0)
    assert float(stiffness_over_shear_exact_finite(0.2, np.inf, 0.3, "free")) == float(
        stiffness_over_shear_exact_infinite(0.2, 0.3)
    )


@pytest.mark.parametrize(
    "call,name",
    [
        (lambda: stiffness_over_shear_exact_infinite(0.0, 0.3), "q_times_a"),
        (lambda: stiffness_over_shear_exact_infinite([0.1, -1.0], 0.3), "q_times_a"),
        (lambda: stiffness_over_shear_exact_infinite(np.nan, 0.3), "q_times_a"),
        (lambda: stiffness_over_shear_exact_infinite(0.1, 0.5), "nu"),
        (lambda: stiffness_over_shear_exact_infinite(0.1, -1.0), "nu"),
        (lambda: stiffness_over_shear_exact_finite(0.1, 0.1, 0.3, "free"), "q_times_R"),
        (lambda: stiffness_over_shear_exact_finite(0.1, 0.05, 0.3, "free"), "q_times_R"),
        (lambda: stiffness_over_shear_exact_finite(0.1, 1.0, 0.3, "fixed"), "outer"),
        # outside the domain the solve returned NaN (inf / inf) without an error
        (lambda: stiffness_over_shear_exact_infinite(1e-120, 0.3), "q_times_a"),
        (lambda: stiffness_over_shear_exact_infinite(1e10, 0.3), "q_times_a"),
        (lambda: stiffness_over_shear_exact_finite(1e-120, 1.0, 0.3, "sleeve"), "q_times_a"),
        (lambda: stiffness_over_shear_exact_finite(0.1, 1e300, 0.3, "sleeve"), "q_times_R"),
        (lambda: stiffness_over_shear_exact_finite(1e-9, 1e-8, 0.3, "free"), "q_times_R"),  # K came out <= 0
        (lambda: stiffness_over_shear_exact_finite(0.1, np.nan, 0.3, "free"), "q_times_R"),
    ],
)
def test_invalid_input_raises_parameter_error(call, name):
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.parameter == name


def test_refusal_names_the_first_bad_value_on_one_line():
    qa = np.concatenate([np.full(400, 0.1), [1e-120, 1e-130]])
    with pytest.raises(ParameterError) as info:
        stiffness_over_shear_exact_infinite(qa, 0.3)
    assert info.value.value == 1e-120 and "\n" not in str(info.value) and len(str(info.value)) < 150


def test_domain_edges_are_finite_and_accurate():
    """Source: at the edges of the accepted domain the result is finite and > 0, and the free-surface
    edge qR = FREE_QR_MIN still matches Euler--Bernoulli tube bending (measured 2e-5 at nu = -0.9)."""
    for nu in (-0.9, 0.3, 0.4999):
        qa = np.array([QA_MIN, 1.0])
        for k in (stiffness_over_shear_exact_infinite(np.array([QA_MIN, Q_MAX]), nu),
                  stiffness_over_shear_exact_finite(qa, np.array([1.0, Q_MAX]), nu, "sleeve"),
                  stiffness_over_shear_exact_finite(qa, np.array([FREE_QR_MIN, Q_MAX]), nu, "free")):
            assert np.all(np.isfinite(k) & (k > 0)), (nu, k)
        qR = FREE_QR_MIN
        beam = (1.0 + nu) * np.pi / 2.0 * (qR**4 - (qR / 100) ** 4)
        assert float(stiffness_over_shear_exact_finite(qR / 100, qR, nu, "free")) == pytest.approx(beam, rel=1e-4)
