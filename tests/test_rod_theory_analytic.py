"""The analytic references with the Timoshenko rod (issue 14; docs/rod_theory.md section 8).

References, each independent of the code under test:

* SI closed forms of the bare rod, derived here from the energy of analytic/timoshenko.py
  (``2U = EI int psi'^2 + kGA int (w' - psi)^2 - P int w'^2 - P (I/A) int psi'^2``): pinned,
  ``w = sin(n pi X/L)``, ``psi = B cos(n pi X/L)``, the 2x2 determinant gives
  ``(1 - P / (kappa G A)) (1 - P / (E A)) = P / P_E`` (``P_E = n^2 pi^2 E I / L^2``); without the
  section term (``E A -> inf``) Engesser's ``P = P_E / (1 + P_E / (kappa G A))`` (Engesser 1891;
  Timoshenko & Gere, Theory of Elastic Stability, 1961, sec. 2.17). Clamped symmetric modes are the
  same with ``P_E = 4 m^2 pi^2 E I / L^2`` (docstring of analytic/timoshenko.py); solved by brentq.
* the transcendental clamped antisymmetric root (analytic/timoshenko.py, not the Galerkin);
* the 2x2 eigenproblem per sine solved numerically (not the quadratic of ``pinned_force_tied``);
* the finite-element Timoshenko rod (rod/timoshenko.py, an interdependent-interpolation element)
  with the same sine/cosine-diagonal foundation projected on its own basis;
* anti-plane shear (``U = A r + B / r``) for the rotation-only foundation as q -> 0, Betti's
  reciprocity for the 2x2 hole-work form;
* the harmonic FE model with the Timoshenko rod (fem/axisym.py), converging to the analytic
  exact-finite Timoshenko reference at its mesh order.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import linalg, optimize

from fem_rodmatrix.analytic import foundation_exact as fx
from fem_rodmatrix.analytic import reference as ref
from fem_rodmatrix.analytic import timoshenko as tim
from fem_rodmatrix.analytic import winkler
from fem_rodmatrix.analytic.rod_theory_error import estimate_from_modes
from fem_rodmatrix.analytic.winkler_model import WinklerPrepared
from fem_rodmatrix.cli import main
from fem_rodmatrix.config import MatrixSpec, RodSpec, eta_from_matrix_modulus
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.rod.timoshenko import TimoshenkoBeam, cowper_shear_factor_circle, dense_forces
from fem_rodmatrix.solve.case import Geometry

#: issue 14's fat clamped rod: L = 0.1 m, a = 1 mm (L/a = 100), E_r = 1 GPa, nu_r = 0.3
FAT_ROD = RodSpec(1e9, 1e-3, 0.1, 0.3)
FAT_MATRIX = MatrixSpec(0.01, 0.45)
FAT_ETA = eta_from_matrix_modulus(1e5, FAT_ROD)  # 12732


# ------------------------------------------------------------------------------- SI closed forms
def _si_force(p_euler, rod: RodSpec, section: bool) -> float:
    """Root of ``(1 - P / kGA)(1 - P / EA) = P / P_E`` (EA -> inf without the section term), in N."""
    area = np.pi * rod.radius_m**2
    kga = cowper_shear_factor_circle(rod.poisson) * rod.youngs_modulus_pa / (2 * (1 + rod.poisson)) * area
    ea = rod.youngs_modulus_pa * area if section else np.inf
    return optimize.brentq(lambda p: (1 - p / kga) * (1 - p / ea) - p / p_euler, 0.0, p_euler, xtol=1e-12,
                           rtol=1e-15)


@pytest.mark.parametrize("l_over_a", [10.0, 100.0])
def test_bare_pinned_rod_against_engesser_in_si(l_over_a):
    rod = RodSpec(1e9, 0.1 / l_over_a, 0.1, 0.3)
    ei_over_l2 = rod.youngs_modulus_pa * np.pi * rod.radius_m**4 / 4 / rod.length_m**2
    phi, g2 = ref.rod_shear_terms(rod)
    for n in (1, 2, 3):
        p_e = n**2 * np.pi**2 * ei_over_l2
        engesser = _si_force(p_e, rod, section=False) / (np.pi**2 * ei_over_l2)
        with_section = _si_force(p_e, rod, section=True) / (np.pi**2 * ei_over_l2)
        # P = P_E / (1 + P_E / kGA) written out (the closed form of the issue)
        kga = cowper_shear_factor_circle(0.3) * 1e9 / 2.6 * np.pi * rod.radius_m**2
        assert engesser == pytest.approx(n**2 / (1 + p_e / kga), rel=1e-12)
        assert float(tim.pinned_force_tied(n, phi, 0.0, g2=0.0)) == pytest.approx(engesser, rel=1e-12)
        assert float(tim.pinned_force_tied(n, phi, 0.0, g2=g2)) == pytest.approx(with_section, rel=1e-12)
    spectrum = ref.spectrum_for_k("pinned", 0.0, 3, rod, "timoshenko")  # the reference's own entry
    expected = [_si_force(n**2 * np.pi**2 * ei_over_l2, rod, True) / (np.pi**2 * ei_over_l2) for n in (1, 2, 3)]
    np.testing.assert_allclose(spectrum.forces, expected, rtol=1e-12)
    assert list(spectrum.n) == [1, 2, 3]


@pytest.mark.parametrize("l_over_a", [10.0, 100.0])
def test_bare_clamped_rod_galerkin_against_closed_forms(l_over_a):
    """Symmetric modes: the SI form at P_E = 4 m^2 pi^2 EI / L^2; antisymmetric: the transcendental
    root. Galerkin measured to 1e-14 (L/a 10, 100) and 1e-11 (L/a 956) of them; 1e-9 leaves 100x."""
    rod = RodSpec(1e9, 0.1 / l_over_a, 0.1, 0.3)
    ei_over_l2 = rod.youngs_modulus_pa * np.pi * rod.radius_m**4 / 4 / rod.length_m**2
    phi, g2 = ref.rod_shear_terms(rod)
    spectrum = ref.spectrum_for_k("clamped", 0.0, 4, rod, "timoshenko")
    sym = [_si_force(4 * m**2 * np.pi**2 * ei_over_l2, rod, True) / (np.pi**2 * ei_over_l2) for m in (1, 2)]
    anti = [tim.clamped_antisymmetric_force(m, phi, g2) for m in (1, 2)]
    expected = np.sort(sym + anti)
    np.testing.assert_allclose(spectrum.forces, expected, rtol=1e-9)
    assert spectrum.family == ("symmetric", "antisymmetric", "symmetric", "antisymmetric")
    assert list(spectrum.n) == [1, 2, 3, 4]  # the labels of the bare Euler-Bernoulli clamped rod
    # shear-only (g2 = 0) limit: the clamped Engesser counterpart f = 4 / (1 + 4 pi^2 phi)
    bare = winkler.clamped_timoshenko_spectrum(phi, 0.0, n_modes=1)
    assert bare.f_cr == pytest.approx(4 / (1 + 4 * np.pi**2 * phi), rel=1e-9)


# --------------------------------------------------------------------- the 2x2 form per sine
def test_pinned_force_tied_is_the_root_of_the_2x2_energy():
    """Numerical 2x2 eigenproblem in (1, B) (energy in the pinned_force_tied docstring, 1/phi written
    out): its lowest eigenvalue equals the quadratic's root; (k, 0, 0) is the Winkler bed."""
    phi, g2 = 7.33e-5, 2.5e-5
    for n, k_eb, k_x, k_y in ((4, 254.0, 0.3, 0.8), (7, 1000.0, -2.0, 5.0), (2, 10.0, 0.0, 0.0)):
        q, p4 = n * np.pi, np.pi**4
        a, b, c = p4 * (k_eb - 2 * k_x + k_y), p4 * (k_x - k_y), p4 * k_y
        kk = np.array([[q**2 / phi + a, -q / phi + b / q], [-q / phi + b / q, q**2 + 1 / phi + c / q**2]])
        gg = np.diag([q**2, g2 * q**2])
        lam = linalg.eigh(kk, gg, eigvals_only=True)[0]
        assert float(tim.pinned_force_tied(n, phi, k_eb, k_x, k_y, g2)) == pytest.approx(lam / np.pi**2, rel=1e-10)
    assert tim.pinned_force_tied(3, phi, 500.0, g2=g2) == pytest.approx(tim.pinned_force(3, phi, 500.0, g2), rel=1e-13)


def test_rotation_split_identities():
    """Sum = the Euler-Bernoulli K (t = s, measured 8e-16); Betti symmetry of the hole-work form
    (measured 1.7e-11 and below); X from the split against the form's entries (6.4e-9 where X is
    1e-3 of the entries, round-off of the cancelling sum); rotation alone -> anti-plane shear
    pi (R^2 - a^2) / (R^2 + a^2) (qa)^2 (relative error ~ 0.16 (qR)^2: measured 1.6e-5 at qR = 1e-2, 1.6e-7 at 1e-3; asserted below 0.5 (qR)^2)."""
    for qa, qr, nu, outer in ((0.01, 0.1, 0.3, "sleeve"), (0.05, 30.0, 0.45, "sleeve"), (1.0, 10.0, 0.0, "free"),
                              (0.03, np.inf, 0.45, "sleeve")):
        m = fx.hole_work_matrix(qa, qr, nu, outer)
        k_eb, x, y = fx.rotation_split(qa, qr, nu, outer)
        assert m[0, 1] == pytest.approx(m[1, 0], rel=1e-8, abs=1e-12 * abs(m[0, 0]))
        assert m.sum() == pytest.approx(float(k_eb), rel=1e-10)
        assert float(k_eb) == pytest.approx(float(fx.stiffness_over_shear_exact_finite(qa, qr, nu, outer)), rel=1e-14)
        assert float(x) == pytest.approx(m[0, 1] + m[1, 1], rel=1e-6)
        assert float(y) == pytest.approx(m[1, 1], rel=1e-12)
    for qa in (1e-3, 1e-4):
        y = float(fx.rotation_split(qa, 10 * qa, 0.45, "sleeve")[2])
        assert y / qa**2 == pytest.approx(fx.uniform_rotation_stiffness(0.1), rel=0.5 * (10 * qa) ** 2)
    assert fx.uniform_rotation_stiffness(0.0) == pytest.approx(np.pi)


def _fe_tied_forces(phi, g2, k_tied, k_0, n_el=160, n_modes=4):
    """The FE Timoshenko rod (clamped) on the same sine/cosine-diagonal foundation, projected with its
    own w and psi bases (b_n = 2 int w sin, c_n = 2 int psi cos, c_0 = int psi)."""
    beam = TimoshenkoBeam(np.linspace(0, 1, n_el + 1), phi, radius=np.sqrt(4 * g2))
    x, wq = beam.quadrature(12)
    n = np.arange(1, k_tied[0].size + 1)
    pb = 2 * (beam.interpolation_matrix(x, 0).T @ (wq[:, None] * np.sin(np.pi * np.outer(x, n))))
    pc = 2 * (beam.section_rotation_matrix(x).T @ (wq[:, None] * np.cos(np.pi * np.outer(x, n)))) / (np.pi * n)
    z = beam.section_rotation_matrix(x).T @ wq
    k_eb, k_x, k_y = k_tied
    form = (pb * (k_eb - 2 * k_x + k_y)) @ pb.T + (pb * (k_x - k_y)) @ pc.T + (pc * (k_x - k_y)) @ pb.T
    form = 0.5 * np.pi**4 * (form + (pc * k_y) @ pc.T) + k_0 * np.outer(z, z)
    free = beam.free_dofs("clamped")
    kk = (beam.stiffness().toarray() + form)[np.ix_(free, free)]
    kg = beam.geometric_stiffness(section_term=g2 > 0).toarray()[np.ix_(free, free)]
    return dense_forces(kk, kg, n_modes)[0]


def test_clamped_tied_galerkin_against_the_fe_rod():
    """Issue 14's case on its exact-finite tied foundation: the Legendre Galerkin and the 160-element
    FE rod (order 2 in shear: measured 7.1e-6 .. 3.4e-5 above it, 4.1x that at 80 elements) agree;
    1e-4 is 3x the largest."""
    phi, g2 = ref.rod_shear_terms(FAT_ROD)
    k_tied, k_0 = ref.tied_per_mode_k(FAT_ETA, FAT_ROD, FAT_MATRIX, 400, "exact-finite", "sleeve")
    galerkin = winkler.clamped_timoshenko_spectrum(phi, g2, k_tied=k_tied, k_rotation=k_0, n_modes=4)
    fe = _fe_tied_forces(phi, g2, k_tied, k_0)
    np.testing.assert_allclose(galerkin.forces, fe, rtol=1e-4)
    # more Galerkin functions change nothing (basis converged: measured 9e-14)
    bigger = winkler.clamped_timoshenko_spectrum(phi, g2, k_tied=k_tied, k_rotation=k_0, n_modes=4, basis_size=120)
    np.testing.assert_allclose(galerkin.forces, bigger.forces, rtol=1e-9)


def test_clamped_galerkin_on_a_constant_bed_against_the_fe_rod():
    """Constant Winkler k = 988.9 (the paper's k_6 at eta = 1e5) at L/a = 100: FE rod to 2e-4
    (measured 1.7e-5 .. 5.5e-5 at 160 elements, the element's order-2 shear error)."""
    phi, _ = ref.rod_shear_terms(FAT_ROD)
    spectrum = ref.spectrum_for_k("clamped", 988.9, 4, FAT_ROD, "timoshenko")
    beam = TimoshenkoBeam(np.linspace(0, 1, 161), phi, radius=0.01)
    free = beam.free_dofs("clamped")
    kk = (beam.stiffness() + beam.foundation(988.9)).toarray()[np.ix_(free, free)]
    fe = dense_forces(kk, beam.geometric_stiffness(True).toarray()[np.ix_(free, free)], 4)[0]
    np.testing.assert_allclose(spectrum.forces, fe, rtol=2e-4)


# ------------------------------------------------------------------ the harmonic FE model against it
@pytest.mark.parametrize("ends, outer", [("pinned", "sleeve"), ("clamped", "sleeve"), ("pinned", "free")])
def test_harmonic_timoshenko_converges_to_the_analytic_reference(ends, outer):
    """Issue 14's fat rod (L/a = 100, eta = 12732, sliding ends): the harmonic FE model's Timoshenko
    rod against the exact-finite Timoshenko reference (the same continuum problem: tie u_x = -a psi,
    Cowper kappa, section term). Measured f_1..f_4 errors: sleeve pinned coarse 1.5e-4 .. 1.3e-3,
    default 3.3e-5 .. 2.8e-4; sleeve clamped coarse 3.9e-4 .. 1.9e-3, default 8.3e-5 .. 4.0e-4: order 2
    (4.5-4.9x per halving), the Timoshenko element's shear order (docs/rod_theory.md section 3). Free
    outer surface (global modes n = 1..4, where the split form's cancelling sum is exercised): coarse
    5.9e-6 .. 2.8e-4, default 5.7e-7 .. 5.5e-5 (5-10x)."""
    from fem_rodmatrix import models

    geometry = Geometry(rod=FAT_ROD, matrix=FAT_MATRIX, outer=outer, matrix_ends="sliding")
    exact, _ = ref.winkler_spectrum(FAT_ETA, ends, FAT_ROD, FAT_MATRIX, "exact-finite", outer, "per-mode", 4,
                                    rod_theory="timoshenko")
    errors = []
    for level in ("coarse", "default"):
        model = models.prepare("axisym", geometry, models.ModelOptions(level=level, rod_theory="timoshenko"))
        modes = model.solve(FAT_ETA, ends, 4).modes[:4]
        assert [m.n for m in modes] == list(exact.n)
        errors.append(np.array([m.f for m in modes]) / exact.forces - 1)
    assert np.all(errors[0] > 0) and np.all(errors[1] > 0)  # FE upper bounds
    assert np.max(errors[0]) < 2.5e-3 and np.max(errors[1]) < 6e-4
    assert np.all(errors[0] / errors[1] > 3.5)  # order 2 would be 4


# --------------------------------------------------------------- Timoshenko / EB against the estimate
@pytest.mark.parametrize("l_over_a", [100.0, 200.0, 956.0])
@pytest.mark.parametrize("eta", [1e3, 1e5])
def test_euler_bernoulli_error_against_the_estimate(l_over_a, eta):
    """f_EB / f_T - 1 from the two analytic exact-finite references against the (a/L)^2 estimate of
    analytic/rod_theory_error.py (paper's matrix, R/a = 98.5, nu_m = 0.495, sleeve): measured
    est / meas 0.998-1.001 pinned, 0.92-1.17 clamped (docs/rod_theory.md section 8; the clamped m = n + 1
    rule is approximate, 0.92-1.28 against the FE rods of section 7)."""
    rod = RodSpec(59e9, 0.097 / l_over_a, 0.097, 0.3)
    matrix = MatrixSpec(98.5 * rod.radius_m, 0.495)
    for ends, (low, high) in (("pinned", (0.98, 1.02)), ("clamped", (0.85, 1.3))):
        eb, _ = ref.winkler_spectrum(eta, ends, rod, matrix, n_modes=4)
        t, _ = ref.winkler_spectrum(eta, ends, rod, matrix, n_modes=4, rod_theory="timoshenko")
        measured = eb.f_cr / t.f_cr - 1
        est = estimate_from_modes(list(zip(eb.n, eb.forces)), 1 / l_over_a, 0.3, ends).f_cr
        assert measured > 0
        assert low < est / measured < high, (ends, est, measured)


def test_critical_k_mode_is_the_winkler_closed_form():
    """k_mode critical: one constant k (k_n of the critical n) on w, so the pinned spectrum is
    min_n of the closed form f_n = pinned_force(n, phi, k, g2) (analytic/timoshenko.py)."""
    spectrum, k_cr = ref.winkler_spectrum(FAT_ETA, "pinned", FAT_ROD, FAT_MATRIX, k_mode="critical", n_modes=3,
                                          rod_theory="timoshenko")
    phi, g2 = ref.rod_shear_terms(FAT_ROD)
    closed = np.sort(tim.pinned_force(np.arange(1, 60), phi, k_cr, g2))[:3]
    np.testing.assert_allclose(spectrum.forces, closed, rtol=1e-13)


def test_winkler_model_and_cli_carry_the_rod_theory(capsys):
    geometry = Geometry(rod=FAT_ROD, matrix=FAT_MATRIX, outer="sleeve")
    eb = WinklerPrepared(geometry, "exact-finite").solve(FAT_ETA, "clamped", 4)
    t = WinklerPrepared(geometry, "exact-finite", "timoshenko").solve(FAT_ETA, "clamped", 4)
    assert dict(t.mesh)["rod_theory"] == "timoshenko" and not t.warnings
    assert any("Euler-Bernoulli rod" in w for w in eb.warnings)
    # the shift of issue 14's table case: -1.52 .. -3.39 % (the harmonic fine mesh's, section 5)
    shift = np.array([m.f for m in t.modes]) / np.array([m.f for m in eb.modes]) - 1
    np.testing.assert_allclose(shift, [-0.0152, -0.0134, -0.0236, -0.0339], atol=5e-4)
    args = ["winkler", "--ends", "clamped", "--eta", str(FAT_ETA), "--rod-radius-m", "1e-3", "--length-m", "0.1",
            "--rod-youngs-modulus-pa", "1e9", "--matrix-radius-m", "0.01", "--matrix-poisson", "0.45",
            "--rod-theory", "timoshenko", "--modes", "4", "--json"]
    assert main(args) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rod_theory"] == "timoshenko"
    assert out["f_cr"] == pytest.approx(t.modes[0].f, rel=1e-12)


@pytest.mark.parametrize("call, parameter", [
    (lambda: ref.spectrum_for_k("pinned", 10.0, 4, None, "timoshenko"), "rod"),
    (lambda: ref.spectrum_for_k("pinned", 10.0, 4, FAT_ROD, "shear"), "rod_theory"),
    (lambda: ref.winkler_spectrum(1e5, "pinned", FAT_ROD, FAT_MATRIX, rod_theory="reddy"), "rod_theory"),
    (lambda: ref.winkler_spectrum(1e6, "pinned", RodSpec(59e9, 0.097 / 50, 0.097, 0.3),
                                  MatrixSpec(98.5 * 0.097 / 50, 0.495), rod_theory="timoshenko"), "eta"),
    (lambda: ref.spectrum_for_k("clamped", 1e12, 4, RodSpec(), "timoshenko"), "k"),  # at the shear limit
    (lambda: WinklerPrepared(Geometry(), "exact-finite", "timoshenko-ish"), "rod_theory"),
    (lambda: winkler.clamped_timoshenko_spectrum(0.0), "phi_total"),
    (lambda: fx.uniform_rotation_stiffness(1.0), "a_over_R"),
    (lambda: fx.rotation_split([0.1, 0.2], [1.0, np.inf], 0.3, "sleeve"), "q_times_R"),
])
def test_bad_input_names_the_parameter(call, parameter):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.parameter == parameter


def test_cli_refuses_a_bad_rod_theory(capsys):
    assert main(["winkler", "--ends", "pinned", "--k", "10", "--rod-theory", "shear"]) == 2
    assert "rod_theory" in capsys.readouterr().err
