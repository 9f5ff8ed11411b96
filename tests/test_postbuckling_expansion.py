"""Initial post-buckling of the pinned rod on a Winkler foundation (analytic/postbuckling_expansion.py):
the closed forms re-derived with sympy from the energy, the K = 0 limit against the elastica
(analytic/elastica.py), P_c against Su et al. 2014 eq 4 (analytic/winkler.py), and the coefficients
against equilibria of the exact (geometrically nonlinear) rod equations found by shooting, which
holds every mode: the test that the single-mode coefficients are exact."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import integrate, optimize

from fem_rodmatrix.analytic import elastica, winkler
from fem_rodmatrix.analytic.postbuckling_expansion import pinned_winkler_postbuckling
from fem_rodmatrix.errors import ParameterError


def test_closed_forms_rederived_with_sympy():
    # Pi = int w''^2 / (2 (1 - w'^2)) + K w^2 / 2 - P (1 - sqrt(1 - w'^2)) with w = A sin(n pi s),
    # expanded to A^4 (u = w'^2 = O(A^2): 1/(1 - u) to O(u), sqrt(1 - u) to O(u^2)), integrated over
    # s for symbolic integer n; dPi/dA = 0 solved for P(A) and expanded to A^2
    sp = pytest.importorskip("sympy")
    amp, s, force, u = sp.symbols("A s P u", real=True)
    k = sp.symbols("K", nonnegative=True)
    n = sp.symbols("n", integer=True, positive=True)
    w = amp * sp.sin(n * sp.pi * s)
    w1, w2 = sp.diff(w, s), sp.diff(w, s, 2)
    inverse = sp.series(1 / (1 - u), u, 0, 2).removeO().subs(u, w1**2)
    root = sp.series(sp.sqrt(1 - u), u, 0, 3).removeO().subs(u, w1**2)

    def integral(expr):  # A^0..A^4 terms, integrated over s in [0, 1]
        expr = sp.expand(expr)
        return sp.expand(sp.integrate(sum(expr.coeff(amp, j) * amp**j for j in range(5)), (s, 0, 1)))

    shortening = integral(1 - root)
    energy = integral(w2**2 / 2 * inverse) + integral(k * w**2 / 2) - force * shortening
    p_of_a = sp.solve(sp.expand(sp.diff(energy, amp) / amp), force)[0]
    series = sp.series(p_of_a, amp, 0, 4).removeO()
    p_c, p_2, delta_2 = series.coeff(amp, 0), series.coeff(amp, 2), shortening.coeff(amp, 2)
    a = n * sp.pi
    assert sp.simplify(p_c - (a**2 + k / a**2)) == 0
    assert sp.simplify(p_2 - (a**4 - 3 * k) / 8) == 0
    assert sp.simplify(delta_2 - a**2 / 4) == 0
    for n_value, k_value in [(1, 0.0), (1, 30.0), (2, 500.0), (5, 1e4)]:
        expected = [float(e.subs({n: n_value, k: k_value})) for e in (p_c, p_2, delta_2, p_2 / delta_2)]
        np.testing.assert_allclose(pinned_winkler_postbuckling(n_value, k_value), expected, rtol=1e-14)


def test_bare_rod_matches_the_elastica():
    # K = 0: the slope a^2 / 2 and P_2 = a^4 / 8 of the expansion against the exact elastica
    # (elliptic integrals): (P - P_E) / Delta = slope + O(Delta), Richardson on Delta = h, 2h
    p_c, p_2, _, slope = pinned_winkler_postbuckling(1, 0.0)
    assert (p_c, slope) == (pytest.approx(np.pi**2, rel=1e-15), pytest.approx(np.pi**2 / 2, rel=1e-15))
    # h = 1e-5: measured residuals 9e-11 (slope), 4e-10 (P_2), 1e-10 (n = 3); the Richardson
    # remainder O(h^2) and the rounding eps P / h (~2e-10) both stay below the asserted 1e-8
    h = 1e-5
    (f1, f2), (d1, d2) = elastica.pinned_elastica([h, 2 * h])
    q1, q2 = (f1 - np.pi**2) / h, (f2 - np.pi**2) / (2 * h)
    assert 2 * q1 - q2 == pytest.approx(slope, rel=1e-8)
    # P in terms of the crest deflection delta = A (1 + O(A^2)): (P - P_E) / delta^2 -> P_2 = pi^4 / 8
    r1, r2 = (f1 - np.pi**2) / d1**2, (f2 - np.pi**2) / d2**2
    assert (r1 * d2**2 - r2 * d1**2) / (d2**2 - d1**2) == pytest.approx(p_2, rel=1e-8)
    # n half-waves: the elastica branch n^2 P_1(Delta) has the slope n^2 pi^2 / 2 = a^2 / 2
    for n in (2, 3):
        fa, fb = elastica.pinned_elastica_mode(n, [h, 2 * h])[0]
        rich = 2 * (fa - (n * np.pi) ** 2) / h - (fb - (n * np.pi) ** 2) / (2 * h)
        assert rich == pytest.approx(pinned_winkler_postbuckling(n, 0.0)[3], rel=1e-8)


@pytest.mark.parametrize("n", [1, 2, 3, 7])
@pytest.mark.parametrize("k", [0.0, 50.0, 1234.5])
def test_critical_force_is_su_eq4(n, k):
    # P_c = (n pi)^2 + K / (n pi)^2 is f_n = n^2 + k / n^2 (Su et al. 2014 eq 4) with f = P / pi^2,
    # k = K / pi^4 (winkler.py, an independent implementation)
    f_n = winkler.pinned_forces(k / np.pi**4, 8)[n - 1]
    assert pinned_winkler_postbuckling(n, k)[0] == pytest.approx(f_n * np.pi**2, rel=1e-14)


def _rod_equilibrium(alpha, n, k):
    """Exact planar inextensible rod on the foundation (force -K y per arc length), pinned, by
    shooting from s = 0 with the end slope alpha: x' = cos t, y' = sin t, t' = kappa,
    kappa' = -P sin t - n_y cos t (moment balance, n_x = -P), n_y' = K y (lateral force balance);
    unknowns P, n_y(0) for y(1) = kappa(1) = 0. Returns (P, Delta = 1 - x(1), A = 2 int y sin(n pi s))."""
    a = n * np.pi

    def rhs(s, z, force):
        x, y, t, kappa, n_y, proj = z
        return [np.cos(t), np.sin(t), kappa, -force * np.sin(t) - n_y * np.cos(t), k * y,
                2 * y * np.sin(a * s)]

    def end(unknowns):
        sol = integrate.solve_ivp(rhs, (0.0, 1.0), [0, 0, alpha, 0, unknowns[1], 0], args=(unknowns[0],),
                                  method="DOP853", rtol=1e-13, atol=1e-15)
        return sol.y[:, -1]

    amplitude = alpha / a  # linear mode w = A sin(a s): theta(0) = A a, n_y(0) = -A K / a
    with warnings.catch_warnings():  # minpack's "no further improvement" at the 1e-14 step limit
        warnings.simplefilter("ignore", RuntimeWarning)
        unknowns = optimize.fsolve(lambda v: end(v)[[1, 3]], [a * a + k / (a * a), -amplitude * k / a],
                                   xtol=1e-14)
    z = end(unknowns)
    assert abs(z[1]) < 1e-13 and abs(z[3]) < 1e-11  # the pinned conditions at s = 1 are met
    return unknowns[0], 1.0 - z[0], z[5]


@pytest.mark.parametrize("n, k", [(1, 0.0), (1, 30.0), (1, 97.4), (2, 500.0), (2, 1500.0), (3, 0.0)])
def test_coefficients_against_exact_rod_equilibria(n, k):
    # independent and with every mode: equilibria of the exact rod equations at end slopes 0.01, 0.02
    # (Delta ~ 2.5e-5, 1e-4); linear extrapolation of (P - P_c) / Delta to Delta = 0 (remainder
    # O(Delta^2) ~ 1e-8 of P_c) and of (P - P_c) / A^2 to A = 0. Measured agreement <= 2e-8 P_c, so
    # 1e-6 P_c keeps a margin of 50; (1, 97.4), (2, 1500) have K > a^4 / 3: negative slope (unstable)
    p_c, p_2, delta_2, slope = pinned_winkler_postbuckling(n, k)
    (f1, d1, a1), (f2, d2, a2) = (_rod_equilibrium(alpha, n, k) for alpha in (0.01, 0.02))
    q1, q2 = (f1 - p_c) / d1, (f2 - p_c) / d2
    assert (q1 * d2 - q2 * d1) / (d2 - d1) == pytest.approx(slope, abs=1e-6 * p_c)
    r1, r2 = (f1 - p_c) / a1**2, (f2 - p_c) / a2**2
    assert (r1 * a2**2 - r2 * a1**2) / (a2**2 - a1**2) == pytest.approx(p_2, abs=1e-6 * p_c)
    e1, e2 = d1 / a1**2, d2 / a2**2
    assert (e1 * a2**2 - e2 * a1**2) / (a2**2 - a1**2) == pytest.approx(delta_2, rel=1e-7)
    if k > (n * np.pi) ** 4 / 3:
        assert slope < 0 and f2 < f1  # the force falls along the branch


def test_vectorised_and_refusals():
    k = np.array([[0.0, 10.0], [100.0, 1e3]])
    out = pinned_winkler_postbuckling(2, k)
    assert all(v.shape == (2, 2) for v in out)
    assert [float(v[1, 0]) for v in out] == list(pinned_winkler_postbuckling(2, 100.0))
    for n in (0, -1, 1.5, "1"):
        with pytest.raises(ParameterError):
            pinned_winkler_postbuckling(n, 1.0)
    for bad in (-1.0, np.nan, np.inf, "a"):
        with pytest.raises(ParameterError):
            pinned_winkler_postbuckling(1, bad)


def test_axial_springs_rederived_with_sympy():
    # Axial springs K_a on the slip d(s) = x(s) - (1 - Delta) s of the material point against the
    # matrix that moves with the loading: with x(s) = s - int_0^s (1 - sqrt(1 - w'^2)) and w = A sin(n pi s),
    # d = Delta s - int_0^s w'^2 / 2 + O(A^4), Pi gains K_a int d^2 / 2 (O(A^4)); P from dPi/dA = 0 as
    # above, and the rod's end force F = P - dPi/dDelta_m = P - K_a int d s ds
    sp = pytest.importorskip("sympy")
    from fem_rodmatrix.analytic.postbuckling_expansion import rod_end_force_slope

    amp, s, t, force = sp.symbols("A s t P", real=True)
    k, k_a = sp.symbols("K K_a", nonnegative=True)
    n = sp.symbols("n", integer=True, positive=True)
    a = n * sp.pi
    w = amp * sp.sin(a * s)
    w1, w2 = sp.diff(w, s), sp.diff(w, s, 2)
    shortening = amp**2 * a**2 / 4 + 3 * amp**4 * a**4 / 64  # int (1 - sqrt(1 - w'^2)) to A^4 (test above)
    bent = sp.integrate((w1**2 / 2).subs(s, t), (t, 0, s))
    slip = sp.expand(amp**2 * a**2 / 4 * s - bent)
    axial = sp.simplify(sp.integrate(sp.expand(k_a * slip**2 / 2), (s, 0, 1)))
    bending = amp**2 * (a**4 + k) / 4 + amp**4 * a**6 / 16  # int w''^2 / (2 (1 - w'^2)) + K w^2 / 2 to A^4
    energy = bending + axial - force * shortening
    p_of_a = sp.solve(sp.expand(sp.diff(energy, amp) / amp), force)[0]
    platen = sp.simplify(sp.integrate(sp.expand(k_a * slip * s), (s, 0, 1)))
    p_2 = sp.series(p_of_a, amp, 0, 4).removeO().coeff(amp, 2)
    f_2 = sp.simplify(p_2 - platen.coeff(amp, 2))
    for n_value, k_value, ka_value in [(1, 0.0, 10.0), (3, 100.0, 1e3), (5, 1e4, 3e4)]:
        subs = {n: n_value, k: k_value, k_a: ka_value}
        delta_2 = (n_value * np.pi) ** 2 / 4
        total = pinned_winkler_postbuckling(n_value, k_value, ka_value)
        assert total[1] == pytest.approx(float(p_2.subs(subs)), rel=1e-12)
        assert rod_end_force_slope(n_value, k_value, ka_value) == pytest.approx(float(f_2.subs(subs)) / delta_2,
                                                                                  rel=1e-12)
