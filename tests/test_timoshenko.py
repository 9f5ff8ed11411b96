"""Timoshenko rod (issue 14, first part): the interdependent interpolation element against closed forms.

References: Przemieniecki (1968) Timoshenko element stiffness; Engesser pinned/clamped forms and the
clamped antisymmetric root (analytic/timoshenko.py docstring); the Hermite Euler-Bernoulli beam as
the phi -> 0 limit. Measured errors are quoted next to each tolerance (docs/rod_theory.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic import timoshenko as tim
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.rod.beam import HermiteBeam
from fem_rodmatrix.rod.timoshenko import (TimoshenkoBeam, cowper_shear_factor_circle, dense_forces,
                                          iie_basis, phi_total_solid_circle)
from fem_rodmatrix.solve.eigen import dense_buckling_modes

NU = 0.3


def _phi(l_over_a):
    return phi_total_solid_circle(1.0, 1.0 / l_over_a, NU)


def _fe(beam, ends, n=4, k=0.0, section=False):
    free = beam.free_dofs(ends)
    kk = (beam.stiffness() + beam.foundation(k)).toarray()[np.ix_(free, free)]
    kg = beam.geometric_stiffness(section) if section else beam.geometric_stiffness()
    return dense_forces(kk, kg.toarray()[np.ix_(free, free)], n)


def _hermite(n_el, ends, n=4, k=0.0):
    b = HermiteBeam.uniform(n_el)
    free = b.free_dofs(ends)
    kk = (b.stiffness() + b.foundation(k)).toarray()[np.ix_(free, free)]
    return dense_buckling_modes(kk, b.geometric_stiffness().toarray()[np.ix_(free, free)], n).f


def _exact(ends, phi, g2=0.0, n=4, k=0.0):
    if ends == "pinned":
        return np.sort(tim.pinned_force(np.arange(1, 40), phi, k, g2))[:n]
    return tim.clamped_forces(phi, g2, n)


def test_element_stiffness_is_the_exact_timoshenko_stiffness():
    """One element of length 1: Przemieniecki's matrix with Phi = 12 phi / h^2 (round-off only)."""
    for phi in (0.0, 0.01, 0.3):
        k = TimoshenkoBeam([0.0, 1.0], phi).stiffness().toarray()
        p = 12 * phi
        ref = np.array([[12, 6, -12, 6], [6, 4 + p, -6, 2 - p],
                        [-12, -6, 12, -6], [6, 2 - p, -6, 4 + p]]) / (1 + p)
        assert np.abs(k - ref).max() < 1e-13 * np.abs(ref).max()


def test_phi_zero_is_the_hermite_beam_exactly():
    nodes = np.sort(np.r_[0.0, np.random.default_rng(3).uniform(0, 1, 12), 1.0])
    t, h = TimoshenkoBeam(nodes, 0.0), HermiteBeam(nodes)
    x = np.linspace(0, 1, 37)
    for a, b in [(t.stiffness(), h.stiffness()), (t.geometric_stiffness(), h.geometric_stiffness()),
                 (t.mass(), h.mass()), (t.interpolation_matrix(x, 2), h.interpolation_matrix(x, 2)),
                 (t.section_rotation_matrix(x), h.interpolation_matrix(x, 1))]:
        assert abs(a - b).max() <= 1e-12 * abs(b).max()


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_slender_limit_equals_euler_bernoulli_to_1e_8(ends):
    """phi = 1e-12 (L/a ~ 1e6): the shift is pi^2 n^2 phi ~ 2e-10, the element adds nothing."""
    f = _fe(TimoshenkoBeam.uniform(40, 1e-12), ends, 6)[0]
    assert np.abs(f / _hermite(40, ends, 6) - 1).max() < 1e-8


def _locking_linear_element(n_el, phi):
    """Equal-order linear w, psi, full (2-point) integration of the shear: the element that locks."""
    h = 1.0 / n_el
    k = np.zeros((2 * n_el + 2,) * 2)
    g = np.zeros_like(k)
    for e in range(n_el):
        d = np.arange(2 * e, 2 * e + 4)
        k[np.ix_(d, d)] += np.outer([0, -1, 0, 1], [0, -1, 0, 1]) / h
        g[np.ix_(d, d)] += np.outer([-1, 0, 1, 0], [-1, 0, 1, 0]) / h
        for xi in (0.5 - 0.5 / np.sqrt(3), 0.5 + 0.5 / np.sqrt(3)):
            b = np.array([-1 / h, -(1 - xi), 1 / h, -xi])  # gamma = w' - psi
            k[np.ix_(d, d)] += 0.5 * h * np.outer(b, b) / phi
    free = np.setdiff1d(np.arange(k.shape[0]), [0, 2 * n_el])
    return dense_forces(k[np.ix_(free, free)], g[np.ix_(free, free)], 1)[0][0]


def test_no_shear_locking_with_few_elements():
    """phi = 1e-8 (L/a ~ 1e4) on 4 elements: f_1 equals the 4-element Hermite beam (measured 9e-8
    apart; the continuum shift is pi^2 phi = 1e-7), while an equal-order element is off by 5e5x."""
    f = _fe(TimoshenkoBeam.uniform(4, 1e-8), "pinned", 1)[0][0]
    assert abs(f / _hermite(4, "pinned", 1)[0] - 1) < 3e-7
    assert abs(f - 1.0) < 1e-3  # 4 Hermite elements: f_1 error 5.1e-4 measured
    assert _locking_linear_element(4, 1e-8) > 1000.0


# (L/a, elements, tolerance): measured max error over 4 modes (pinned, clamped, +section term):
# L/a 10, N 80: 5.1e-4, 6.8e-4; L/a 100, N 80: 2.4e-5, 5.4e-5; L/a 950, N 40: 1.5e-5, 3.3e-5.
# Thick rods converge as h^2 (constant shear strain per element), slender ones as h^4.
CONVERGENCE = [(10, 80, 1e-3), (100, 80, 1e-4), (950, 40, 6e-5)]


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
@pytest.mark.parametrize("section", [False, True])
@pytest.mark.parametrize("l_over_a,n_el,tol", CONVERGENCE)
def test_bare_rod_converges_to_the_closed_forms(ends, section, l_over_a, n_el, tol):
    phi, g2 = _phi(l_over_a), 0.25 / l_over_a**2 if section else 0.0
    beam = TimoshenkoBeam.uniform(n_el, phi, 1.0 / l_over_a)
    f = _fe(beam, ends, 4, section=section)[0]
    exact = _exact(ends, phi, g2)
    assert np.abs(f / exact - 1).max() < tol
    coarse = _fe(TimoshenkoBeam.uniform(n_el // 2, phi, 1.0 / l_over_a), ends, 4, section=section)[0]
    assert np.abs(coarse / exact - 1).max() > 3.5 * np.abs(f / exact - 1).max()  # order >= 1.8
    # the shift the test resolves is real: the Euler-Bernoulli answer lies outside the tolerance
    assert np.abs(_exact(ends, 0.0) / exact - 1).max() > 2 * tol


@pytest.mark.parametrize("l_over_a,k,n_el,tol", [(100, 988.9, 80, 6e-4), (30, 100.0, 80, 8e-4)])
def test_pinned_winkler_with_shear(l_over_a, k, n_el, tol):
    """f_n = n^2 / (1 + pi^2 n^2 phi) + k / n^2, lowest 4 modes (k = 988.9: the paper's k_6 at
    eta = 1e5, sleeve). Measured max error 2.8e-4 (L/a 100, N 80; 6.9e-5 at N 160), 3.6e-4 (L/a 30, N 80):
    the h^2 regime; the Euler-Bernoulli answers are 2.5 % and 17 % off."""
    phi = _phi(l_over_a)
    for section in (False, True):
        g2 = 0.25 / l_over_a**2 if section else 0.0
        f = _fe(TimoshenkoBeam.uniform(n_el, phi, 1.0 / l_over_a), "pinned", 4, k, section)[0]
        exact = _exact("pinned", phi, g2, 4, k)
        assert np.abs(f / exact - 1).max() < tol
        assert np.abs(_exact("pinned", 0.0, 0.0, 4, k) / exact - 1).max() > 3 * tol


def test_closed_forms_limits_and_identities():
    assert np.allclose(tim.clamped_forces(0.0, 0.0, 4), [4.0, 8.182994, 16.0, 24.187197], rtol=1e-6)
    phi = _phi(20)
    # symmetric clamped = Engesser with 4 P_E; antisymmetric root satisfies its equation
    assert tim.clamped_symmetric_force(1, phi) == pytest.approx(4 / (1 + 4 * np.pi**2 * phi), rel=1e-14)
    lam = np.pi**2 * tim.clamped_antisymmetric_force(1, phi)
    al = np.sqrt(lam / (1 - lam * phi))
    assert np.tan(al / 2) == pytest.approx((1 - lam * phi) * al / 2, rel=1e-10)
    # Winkler term untouched by shear; Haringx above Engesser at second order, (pi^2 n^2 phi)^2
    assert tim.pinned_force(3, phi, 50.0) - tim.pinned_force(3, phi) == pytest.approx(50.0 / 9, rel=1e-12)
    small = 1e-4
    rel = tim.haringx_pinned_force(2, small) / tim.pinned_force(2, small) - 1
    assert rel == pytest.approx((4 * np.pi**2 * small) ** 2, rel=0.05)
    fh = tim.haringx_pinned_force(2, phi)
    assert fh * (1 + np.pi**2 * phi * fh) == pytest.approx(4.0, rel=1e-13)


def test_section_rotation_of_the_pinned_mode():
    """psi of the FE mode 1 ~ cos(pi x) / (1 + pi^2 phi) (times pi), and w' - psi = -phi w'''."""
    phi = _phi(10)
    beam = TimoshenkoBeam.uniform(40, phi)
    f, v = _fe(beam, "pinned", 1)
    q = np.zeros(beam.ndofs)
    q[beam.free_dofs("pinned")] = v[:, 0]
    x = np.linspace(0.013, 0.987, 29)
    q /= beam.evaluate(q, [0.5])[0]
    psi = beam.section_rotation_matrix(x) @ q
    assert np.abs(psi - np.pi * np.cos(np.pi * x) / (1 + np.pi**2 * phi)).max() < 1e-4  # measured 1.3e-5
    gamma = beam.evaluate(q, x, 1) - psi
    assert np.allclose(gamma, -phi * beam.evaluate(q, x, 3), rtol=1e-9, atol=1e-13)
    s = beam.sine_dofs(1)
    kk, kg = beam.stiffness(), beam.geometric_stiffness()
    rq = (s @ kk @ s) / (s @ kg @ s) / np.pi**2
    assert f[0] <= rq < f[0] * (1 + 1e-9)  # interpolant of the exact mode: upper bound, 7.6e-11 above


def test_shear_factor_and_phi_in_si():
    assert cowper_shear_factor_circle(0.3) == pytest.approx(7.8 / 8.8, rel=1e-14)
    e_pa, nu, a_m, l_m = 1e9, 0.3, 1e-3, 0.1
    ei = e_pa * np.pi * a_m**4 / 4
    kga = cowper_shear_factor_circle(nu) * e_pa / (2 * (1 + nu)) * np.pi * a_m**2
    assert phi_total_solid_circle(l_m, a_m, nu) == pytest.approx(ei / (kga * l_m**2), rel=1e-13)
    assert phi_total_solid_circle(l_m, a_m, nu) == pytest.approx((7 + 6 * nu) / 12 * 1e-4, rel=1e-13)


@pytest.mark.parametrize("call", [
    lambda: TimoshenkoBeam.uniform(4, -1e-3),
    lambda: TimoshenkoBeam.uniform(4, 1e-3).geometric_stiffness(section_term=True),
    lambda: phi_total_solid_circle(0.1, 1e-3, 0.6),
    lambda: iie_basis([0.5], 0.1, 0.0, "psi", 3),
    lambda: tim.pinned_force(0, 1e-3),
])
def test_bad_input_is_a_parameter_error(call):
    with pytest.raises(ParameterError):
        call()


def _sine_diagonal_forces(beam, k_n, ends, section, n_modes=4):
    """Rod on a foundation diagonal in the sine basis: pi^4 sum_n 2 k_n (int w sin)(int v sin)."""
    x, w = beam.quadrature(8)
    sines = np.sin(np.pi * np.outer(x, np.arange(1, k_n.size + 1)))
    s = beam.interpolation_matrix(x, 0).T @ (w[:, None] * sines)
    free = beam.free_dofs(ends)
    kk = (beam.stiffness().toarray() + np.pi**4 * (s * (2 * k_n)) @ s.T)[np.ix_(free, free)]
    kg = beam.geometric_stiffness(section) if section else beam.geometric_stiffness()
    return dense_forces(kk, kg.toarray()[np.ix_(free, free)], n_modes)[0]


def test_issue_14_case_against_the_solid_rod_peer():
    """Issue 14's clamped rod (L = 0.1 m, a = 1 mm, R = 1 cm, nu_r 0.3, nu_m 0.45, sleeve, sliding
    ends, eta = 12732) on its exact sine-diagonal foundation (docs/theory.md section 2.7).

    Euler-Bernoulli reproduces the tool's row (35.787 ... 51.345, Delta f/f_cr 0.02084); shear +
    section term land within the issue's 0.2 % of the solid-rod peer (-1.46, -1.31, -2.25, -3.22 %):
    measured -0.06, -0.03, -0.11, -0.17 %. Deterministic (converged to 1e-5 in N and the sine count),
    so the margin to 0.2 % is the model's, not round-off's. Delta f/f_cr: +8.8 % against the peer's
    +7.2 % (the issue's 1 % goal is NOT met by this foundation-level model; docs/rod_theory.md)."""
    from fem_rodmatrix.analytic.foundation import k_from_eta
    from fem_rodmatrix.config import MatrixSpec, RodSpec

    rod, matrix = RodSpec(1e9, 1e-3, 0.1), MatrixSpec(0.01, 0.45)
    k_n = k_from_eta(1e5 * 0.1**4 / (1e9 * np.pi * 1e-12 / 4), np.arange(1, 401), rod, matrix,
                     "exact-finite", "sleeve")
    eb = _sine_diagonal_forces(TimoshenkoBeam.uniform(160, 0.0), k_n, "clamped", False)
    assert np.allclose(eb, [35.787, 36.532, 46.356, 51.345], atol=6e-4)
    beam = TimoshenkoBeam.solid_circle(np.linspace(0, 1, 161), 0.1, 1e-3, 0.3)
    f = _sine_diagonal_forces(beam, k_n, "clamped", True)
    peer = eb * (1 + np.array([-1.46, -1.31, -2.25, -3.22]) / 100)
    assert np.abs(f / peer - 1).max() < 2e-3
    shear_only = _sine_diagonal_forces(beam, k_n, "clamped", False)
    assert np.all(np.abs(shear_only / peer - 1) > 3e-3)  # the section term is needed for 0.2 %
