"""Winkler theory (verification ladder step 1, docs/theory.md section 6). Sources in each test."""

import warnings

import numpy as np
import pytest
from scipy import optimize, special

from fem_rodmatrix.analytic import foundation, reference, wavelength, winkler
from fem_rodmatrix.analytic.reference import spectrum_for_k, winkler_spectrum
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError


def test_pinned_closed_form():
    # Su et al. 2014 eq 4: f_n = n^2 + k/n^2; at k = 100: 101, 29, 20.111.., 22.25, 29
    f = winkler.pinned_forces(100.0, 5)
    np.testing.assert_allclose(f, [101.0, 29.0, 9 + 100 / 9, 16 + 100 / 16, 29.0], rtol=1e-15)
    s = winkler.pinned_spectrum(100.0)
    assert s.critical_n == 3 and s.f_cr == pytest.approx(9 + 100 / 9)
    assert s.delta_f_over_f_cr == pytest.approx((22.25 - (9 + 100 / 9)) / (9 + 100 / 9))


@pytest.mark.parametrize("m", [1, 2, 3, 6, 10])
def test_pinned_degeneracies(m):
    # Su et al. 2014 eq 6: Delta f = 0 at k = m^2 (m+1)^2, where f_m = f_{m+1} = 2 m (m + 1) + 1
    k = winkler.pinned_degeneracy_k(m)
    s = winkler.pinned_spectrum(float(k), n_modes=2)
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
    x2 = optimize.brentq(lambda t: np.tan(t) - t, 7.6, 7.8)
    s = winkler.clamped_spectrum(0.0)
    # symmetric loads (2 m)^2 = 4, 16; antisymmetric 4 x^2 / pi^2 = 8.183, 24.187; labels = dominant sine
    np.testing.assert_allclose(s.forces[:4], [4.0, second, 16.0, 4 * x2**2 / np.pi**2], atol=1e-6)
    assert s.family[:2] == ("symmetric", "antisymmetric") and tuple(s.n[:4]) == (1, 2, 3, 4)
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
    # f = 2 m^2 + 2, and there the two families cross (docs/theory.md section 6, item 6)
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
    # for the paper's rod eq 8 is 15-27 % softer than eq 7 for n = 1..8 (docs/theory.md section 2)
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
    # Su et al. 2014 section 3: lambda/r_r = 240 gives alpha = 6.88; 134.4..432.8 gives 6.71..7.04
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


def _brute_force_pinned(eta, rod, matrix, n_max=4000):
    """f_n = n^2 + k_n / n^2 (eq 4) over n = 1..n_max, sorted: no truncation logic involved."""
    n = np.arange(1, n_max + 1)
    f = n**2 + foundation.k_from_eta(eta, n, rod, matrix) / n**2
    order = np.argsort(f)
    return n[order], f[order]


@pytest.mark.parametrize("eta", [1e9, 1e10, 1e11, 1e12])
def test_pinned_spectrum_is_the_brute_force_minimum(eta):
    # a fixed 60-term spectrum gave n_cr = 60 at every eta >= 1e9 (f_cr 8943.9 at 1e9, true 8924.9;
    # 57039 at 1e10, true 33999.7 at n = 117); reference: eq 4 minimised over n <= 4000 (n_cr ~ 360 at 1e12)
    rod, matrix = RodSpec(), MatrixSpec()
    n, f = _brute_force_pinned(eta, rod, matrix)
    s, k_cr = winkler_spectrum(eta, "pinned", rod, matrix)
    assert s.critical_n == n[0] and s.f_cr == pytest.approx(f[0], rel=1e-14)
    np.testing.assert_array_equal(s.n, n[:8])
    np.testing.assert_allclose(s.forces, f[:8], rtol=1e-14)
    assert k_cr == pytest.approx(float(foundation.k_from_eta(eta, n[0], rod, matrix)), rel=1e-14)
    # regression pins of the brute-force reference itself (eq 4 with eq 7's K_n, minimised over
    # n <= 4000 by _brute_force_pinned when this test was written): they catch a change that moves
    # both the spectrum and the brute force, which the comparisons above cannot
    expected = {1e9: (62, 8924.894745977588), 1e10: (117, 33999.70703463651)}
    if eta in expected:
        assert (s.critical_n, s.f_cr) == (expected[eta][0], pytest.approx(expected[eta][1], rel=1e-12))


def test_pinned_constant_k_beyond_60_half_waves():
    # k = 100^4: f_100 = 2 * 100^2 = 20000 is critical (eq 4); a 60-term spectrum gave 31377.8 at n = 60
    s = spectrum_for_k("pinned", 1e8, n_modes=3)
    assert s.critical_n == 100 and s.f_cr == pytest.approx(20000.0, rel=1e-15)
    assert sorted(s.n) == [99, 100, 101]


def test_pinned_delta_f_matches_brute_force():
    # eq 4 over n = 1..2000 for k from 0 (f = 1, 4: Delta f / f = 3) to 1e12 (n_cr = 1000)
    k = np.concatenate([[0.0, 0.5, 144.0], np.geomspace(1.0, 1e12, 300)])
    n = np.arange(1, 2001)
    f = np.sort(n**2 + k[:, None] / n**2, axis=1)
    np.testing.assert_allclose(winkler.pinned_delta_f_over_f_cr(k), (f[:, 1] - f[:, 0]) / f[:, 0],
                               rtol=1e-12, atol=1e-15)
    assert winkler.pinned_delta_f_over_f_cr(0.0) == 3.0


def test_clamped_is_never_below_pinned():
    # f = sum (n^4 + k_n) b_n^2 / sum n^2 b_n^2 is a weighted mean of the pinned f_n (Rayleigh quotient in
    # the sine basis, winkler module docstring), so clamped f_cr >= pinned f_cr for the same foundation.
    # With 400 sine terms the clamped f_cr was 161026 < 852293 at eta = 1e12 and -4.96e11 at 1e20.
    rod, matrix = RodSpec(), MatrixSpec()
    for eta in 10.0 ** np.arange(2, 13):
        pinned, k_cr = winkler_spectrum(eta, "pinned", rod, matrix)
        clamped, _ = winkler_spectrum(eta, "clamped", rod, matrix)
        assert clamped.f_cr >= pinned.f_cr, (eta, clamped.f_cr, pinned.f_cr)
        # the clamped modes sit within a half-wave of the pinned ones (labels saturated at 80 before)
        assert abs(clamped.critical_n - pinned.critical_n) <= 1, (eta, clamped.critical_n, pinned.critical_n)
        # constant k = k_{n_cr} (the paper's Fig 6A axis), the same k for both
        const_pinned, const_clamped = spectrum_for_k("pinned", k_cr, 2), spectrum_for_k("clamped", k_cr, 2)
        assert const_clamped.f_cr >= const_pinned.f_cr, (eta, k_cr, const_clamped.f_cr, const_pinned.f_cr)
        assert abs(const_clamped.critical_n - const_pinned.critical_n) <= 1, (eta, k_cr)


def test_large_clamped_basis_stays_positive_definite():
    # the basis (1 - x^2)^2 P_j made int y'^2 indefinite in floating point from ~1700 functions
    # (LinAlgError at 1716, and 1707: `winkler --ends clamped --eta 1e12 --k-mode critical` crashed);
    # reference: spectral convergence, so neighbouring sizes agree, and clamped >= pinned (k = 9.28e10)
    k = 9.28e10
    forces = [winkler.clamped_galerkin_spectrum(k, basis_size=size, n_modes=2).forces for size in (1700, 1716)]
    # the two 1700-function eigenproblems differ by rounding only: measured <= 8.7e-11 on four BLAS
    # variants, so 1e-8 leaves > 100x (an unconverged or broken basis is off by far more)
    np.testing.assert_allclose(forces[1], forces[0], rtol=1e-8)
    assert forces[0][0] >= winkler.pinned_spectrum(k, 1).f_cr


def test_clamped_sine_terms_follow_the_critical_count():
    # at eta = 1e11 the critical count is 215 (pinned, brute force): the clamped reference needs well over
    # 2 x 215 sine terms (it had 400); twice its terms change f_cr by < 1e-8 (measured 2.3e-9)
    rod, matrix = RodSpec(), MatrixSpec()
    s, _ = winkler_spectrum(1e11, "clamped", rod, matrix, n_modes=2)
    f_2 = _brute_force_pinned(1e11, rod, matrix)[1][1]
    n_terms = reference.CLAMPED_SINES_PER_HALF_WAVE * int(np.ceil(np.sqrt(f_2)))
    assert n_terms > 3 * 215
    finer = winkler.clamped_spectrum(k_sine=reference.per_mode_k(1e11, rod, matrix, 2 * n_terms), n_modes=2)
    assert s.f_cr == pytest.approx(finer.f_cr, rel=1e-8) and s.critical_n == 215


def test_truncated_per_mode_input_is_refused():
    # 10 values of k = 1e6: the critical mode is n = 31 (f = 2000), beyond the 10 given: f_10 = 10100 > 11^2
    with pytest.raises(ParameterError) as info:
        winkler.pinned_spectrum(np.full(10, 1e6), n_modes=2)
    assert info.value.parameter == "k"
    # clamped: sines beyond N feel no foundation, so every f above (N + 1)^2 = 441 is an artefact
    with pytest.raises(ParameterError) as info:
        winkler.clamped_galerkin_spectrum(k_sine=np.full(20, 1e6), basis_size=120, n_modes=2)
    assert info.value.parameter == "k_sine"


def test_galerkin_basis_size_rule():
    # 3 n + 24 for the highest half-wave count n among the requested modes (pinned count + 1), >= 40
    assert winkler.galerkin_basis_size(0.0, n_modes=4) == 40
    assert winkler.galerkin_basis_size(0.0, n_modes=8) == 3 * 9 + 24  # pinned modes n = 1..8
    assert winkler.galerkin_basis_size(1e8, n_modes=3) == 3 * 102 + 24  # pinned modes n = 99, 100, 101
    with pytest.raises(ParameterError) as info:
        winkler.galerkin_basis_size(1e14)  # asked for 9525 functions (0.7 GB) before
    assert info.value.parameter == "k"


def test_foundation_refusals_are_one_line_without_warnings():
    fat_rod, tube = RodSpec(radius_m=0.05), MatrixSpec(radius_m=0.1)
    n = np.arange(1, 401)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for call, parameter in (
            # eq 8: ln(2 L / (n a)) <= 0 from n = 2 L / a = 3.9
            (lambda: foundation.stiffness_over_shear(n, fat_rod, tube, "eq8"), "rod_radius_m"),
            # eq 7: K0(q a), K1(q a) underflow from q a ~ 700 (n ~ 430): K = inf
            (lambda: foundation.stiffness_over_shear(n + 400, fat_rod, tube, "eq7"), "rod_radius_m"),
            # exact-finite: q R = n pi R / L > 1e8 (the solve overflowed to NaN)
            (lambda: foundation.stiffness_over_shear(n, RodSpec(), MatrixSpec(radius_m=1e300)), "matrix_radius_m"),
            # free outer surface: q R < 1e-5 (K ~ (q R)^4 loses its digits)
            (lambda: foundation.stiffness_over_shear(n, RodSpec(radius_m=1e-7), MatrixSpec(radius_m=2e-7),
                                                     "exact-finite", "free"), "matrix_radius_m"),
        ):
            with pytest.raises(ParameterError) as info:
                call()
            assert info.value.parameter == parameter
            assert "\n" not in str(info.value) and len(str(info.value)) < 250, str(info.value)


@pytest.mark.parametrize(
    "call, parameter",
    [
        (lambda: winkler.pinned_forces(-1.0), "k"),
        (lambda: winkler.clamped_spectrum(k=float("nan")), "k"),
        (lambda: winkler.pinned_terms(float("nan"), 8), "k"),
        (lambda: winkler.clamped_spectrum(k=1e300), "k"),
        (lambda: winkler.clamped_spectrum(k=2e12), "k"),
        (lambda: winkler.pinned_spectrum(1.0, n_modes=10**20), "n_modes"),
        (lambda: winkler.clamped_spectrum(1.0, n_modes=201), "n_modes"),
        (lambda: winkler_spectrum(1e20, "clamped", RodSpec(), MatrixSpec()), "eta"),
        (lambda: winkler_spectrum(1e5, "pinned", RodSpec(), MatrixSpec(), n_modes=0), "n_modes"),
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
