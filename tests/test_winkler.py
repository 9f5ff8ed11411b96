"""Winkler theory (verification ladder step 1, DESIGN section 6). Sources in each test."""

import numpy as np
import pytest
from scipy import optimize, special

from fem_rodmatrix.analytic import foundation, wavelength, winkler
from fem_rodmatrix.analytic.reference import spectrum_for_k
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError


def test_pinned_closed_form():
    # paper 001 eq 4: f_n = n^2 + k/n^2; at k = 100: 101, 29, 20.111.., 22.25, 29
    f = winkler.pinned_forces(100.0, 5)
    np.testing.assert_allclose(f, [101.0, 29.0, 9 + 100 / 9, 16 + 100 / 16, 29.0], rtol=1e-15)
    s = winkler.pinned_spectrum(100.0)
    assert s.critical_n == 3 and s.f_cr == pytest.approx(9 + 100 / 9)
    assert s.delta_f_over_f_cr == pytest.approx((22.25 - (9 + 100 / 9)) / (9 + 100 / 9))


@pytest.mark.parametrize("m", [1, 2, 3, 6, 10])
def test_pinned_degeneracies(m):
    # paper 001 eq 6: Delta f = 0 at k = m^2 (m+1)^2, where f_m = f_{m+1} = 2 m (m + 1) + 1
    k = winkler.pinned_degeneracy_k(m)
    s = winkler.pinned_spectrum(float(k), n_max=60)
    assert s.delta_f_over_f_cr == pytest.approx(0.0, abs=1e-14)
    assert sorted(s.n[:2]) == [m, m + 1]
    assert s.f_cr == pytest.approx(m**2 + (m + 1) ** 2)
    # and the vectorised form agrees
    assert winkler.pinned_delta_f_over_f_cr(np.array([k, k]))[0] == pytest.approx(0.0, abs=1e-14)


def test_clamped_bare_rod_euler_loads():
    # clamped-clamped Euler loads: f = 4 (symmetric) and 4 x^2 / pi^2 with tan(x) = x, x = 4.4934..
    x = optimize.brentq(lambda t: np.tan(t) - t, 4.4, 4.6)
    second = 4 * x**2 / np.pi**2
    assert second == pytest.approx(8.182994, abs=1e-6)
    s = winkler.clamped_spectrum(0.0)
    np.testing.assert_allclose(s.forces[:2], [4.0, second], atol=1e-6)
    assert s.family[:2] == ("symmetric", "antisymmetric") and tuple(s.n[:2]) == (1, 2)
    np.testing.assert_allclose(winkler.clamped_determinant_forces(0.0, "symmetric", 1), [4.0], atol=1e-10)
    np.testing.assert_allclose(winkler.clamped_determinant_forces(0.0, "antisymmetric", 1), [second], atol=1e-10)


@pytest.mark.parametrize("k", [0.0, 37.0, 576.0, 2450.0, 1.0e4, 30.0**4, 40.0**4])
@pytest.mark.parametrize("family", winkler.FAMILIES)
def test_clamped_determinant_matches_galerkin(k, family):
    # two independent methods (supplement S13-S27 determinant vs Ritz-Galerkin with its default,
    # mode-dependent basis size) agree to 1e-8, also at n_cr = 30 and 40 half-waves, where a fixed
    # 40-function basis was 4-5 % (n_cr = 30) and 17-19 % (n_cr = 40) too high
    det = winkler.clamped_determinant_forces(k, family, n_roots=3)
    gal = winkler.clamped_galerkin_spectrum(k, family=family, n_modes=3).forces
    np.testing.assert_allclose(gal, det, rtol=1e-8)


def test_clamped_degeneracies_are_m2_minus_1_squared():
    # y = cos((m-1) pi s) - cos((m+1) pi s) solves the clamped problem iff k = (m^2-1)^2,
    # f = 2 m^2 + 2, and there the two families cross (DESIGN section 6, item 6)
    k = winkler.clamped_degeneracy_k(4)
    np.testing.assert_allclose(k, [9.0, 64.0, 225.0, 576.0], rtol=1e-9)
    s = winkler.clamped_spectrum(576.0, n_modes=2)
    assert s.delta_f_over_f_cr == pytest.approx(0.0, abs=1e-9)
    assert s.f_cr == pytest.approx(2 * 25 + 2, rel=1e-10)
    assert set(s.family) == {"symmetric", "antisymmetric"}


def test_clamped_sine_diagonal_foundation_equals_constant_k():
    # a sine-diagonal foundation with all k_n = k is the constant Winkler foundation
    const = winkler.clamped_spectrum(k=800.0, n_modes=4).forces
    diag = winkler.clamped_spectrum(k_sine=np.full(400, 800.0), n_modes=4).forces
    np.testing.assert_allclose(diag, const, rtol=1e-9)


def test_pinned_per_mode_spectrum_uses_each_modes_k():
    k_n = np.linspace(100.0, 300.0, 30)
    s = spectrum_for_k("pinned", k_n, n_modes=3)
    n = s.n[0]
    assert s.f_cr == pytest.approx(n**2 + k_n[n - 1] / n**2)


def test_eq8_is_eq7_with_the_log_limit():
    # supplement S33: ln(2L/(n a)) - K0(n pi a / L) -> 1.72195 (= ln(pi) + gamma - ln(2) + ln(2)) as a/L -> 0
    a_over_l = 1e-7
    assert np.log(2 / a_over_l) - special.k0(np.pi * a_over_l) == pytest.approx(np.log(np.pi) + np.euler_gamma, abs=1e-6)
    assert np.log(np.pi) + np.euler_gamma == pytest.approx(1.72195, abs=1e-5)
    # for the paper's rod eq 8 is 15-27 % softer than eq 7 for n = 1..8 (DESIGN section 2)
    rod, matrix = RodSpec(), MatrixSpec()
    n = np.arange(1, 9)
    ratio = foundation.stiffness_over_shear(n, rod, matrix, "eq8") / foundation.stiffness_over_shear(n, rod, matrix, "eq7")
    assert np.all((ratio > 0.72) & (ratio < 0.86))


def test_eq7_value():
    # eq 7 at nu = 0.5, qa = 0.01 by hand: 8 pi / (2 K0(0.01) + 0.01 K1(0.01))
    expected = 8 * np.pi / (2 * special.k0(0.01) + 0.01 * special.k1(0.01))
    assert foundation.stiffness_over_shear_eq7(0.01, 0.5) == pytest.approx(expected, rel=1e-14)


def test_eta_k_round_trip_and_linearity():
    rod, matrix = RodSpec(), MatrixSpec()
    k = foundation.k_from_eta(1e5, 5, rod, matrix, "eq7")
    assert foundation.eta_from_k(k, 5, rod, matrix, "eq7") == pytest.approx(1e5, rel=1e-14)
    # k = eta (K/G) / (2 pi^4 (1 + nu)), from k = K L^4/(pi^4 E_r I_r) and G = E_m / (2 (1 + nu))
    kg = foundation.stiffness_over_shear_eq7(5 * np.pi * rod.radius_m / rod.length_m, matrix.poisson)
    assert k == pytest.approx(1e5 * kg / (2 * np.pi**4 * 1.495), rel=1e-14)


def test_alpha_at_lambda_over_a_240():
    # paper 001 section 3: lambda/r_r = 240 gives alpha = 6.88; 134.4..432.8 gives 6.71..7.04
    assert wavelength.alpha_eq10(240.0) == pytest.approx(6.88, abs=0.005)
    assert wavelength.alpha_eq10(134.4) == pytest.approx(6.71, abs=0.01)
    assert wavelength.alpha_eq10(432.8) == pytest.approx(7.04, abs=0.01)


def test_eq9_root_is_consistent_with_eq10_and_with_direct_minimisation():
    a_over_l = RodSpec().radius_m / RodSpec().length_m
    eta = 1e5
    lam = wavelength.wavelength_eq9(eta, a_over_l)
    assert lam * eta**0.25 == pytest.approx(wavelength.alpha_eq10(lam / a_over_l), rel=1e-12)
    # eq 9 is d f_n / d n = 0 with eq 8 at nu = 1/2 (K = 4 pi G / ln(2L/(n a)), G = E_m/3):
    # k(n) = 4 eta / (3 pi^3 ln(2 / (n a/L)))
    lam_direct = wavelength.wavelength_minimising(lambda n: 4 * eta / (3 * np.pi**3 * np.log(2 / (n * a_over_l))))
    assert lam_direct == pytest.approx(lam, rel=1e-6)


@pytest.mark.parametrize(
    "call, parameter",
    [
        (lambda: winkler.pinned_forces(-1.0), "k"),
        (lambda: winkler.clamped_spectrum(k=float("nan")), "k"),
        (lambda: foundation.k_from_eta(-5.0, 1, RodSpec(), MatrixSpec(), "eq7"), "eta"),
        (lambda: foundation.stiffness_over_shear(1, RodSpec(), MatrixSpec(), "winkler"), "foundation"),
        (lambda: MatrixSpec(poisson=0.5), "matrix_poisson"),
        (lambda: MatrixSpec(poisson=-1.0), "matrix_poisson"),
        (lambda: MatrixSpec(radius_m=1e-5).check_contains(RodSpec()), "rod_radius_m"),
        (lambda: RodSpec(radius_m=0.2), "rod_radius_m"),
        (lambda: RodSpec(youngs_modulus_pa=0.0), "rod_youngs_modulus_pa"),
        (lambda: RodSpec(length_m=-1.0), "length_m"),
    ],
)
def test_bad_input_names_the_parameter(call, parameter):
    with pytest.raises(ParameterError) as info:
        call()
    assert info.value.parameter == parameter
