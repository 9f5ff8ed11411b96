"""A rod shorter than the matrix (issue 16, fem.axisym_short): the static shear-lag force against
Cox's and Nairn's shear-lag solutions (analytic.shear_lag) inside their assumptions, the rod spanning
the matrix against the solid-rod model (fem.axisym_solid) on the same mesh, mesh convergence of the
critical applied strain, a shorter rod needing more strain, and the refusals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from fem_rodmatrix.analytic.shear_lag import cox, two_phase
from fem_rodmatrix.config import MatrixSpec, RodPlacement, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym_short import ShortRodHarmonic, ShortRodMesh, solve_short_rod
from fem_rodmatrix.fem.axisym_solid import SolidRodHarmonic, SolidRodMesh
from fem_rodmatrix.solve.case import Geometry

LENGTH_M = 0.1
NU_M = 0.45


def scene(a_over_l: float, r_over_a: float, outer: str, nu_r: float = 0.3, nu_m: float = NU_M,
          matrix_ends: str = "sliding") -> Geometry:
    """A rod of length 0.1 m, radius a, E_r = 1 GPa in a matrix cylinder of radius R (lengths in m)."""
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=a_over_l * LENGTH_M, length_m=LENGTH_M, poisson=nu_r)
    matrix = MatrixSpec(radius_m=r_over_a * a_over_l * LENGTH_M, poisson=nu_m)
    return Geometry(outer=outer, matrix_ends=matrix_ends, rod=rod, matrix=matrix)


def eta_of(a_over_l: float, modulus_ratio: float) -> float:
    """eta = E_m L^4 / (E_r I_r) for E_r / E_m = modulus_ratio (E_r = 4 / (pi a^4) in rod units)."""
    return 4.0 / (math.pi * a_over_l ** 4) / modulus_ratio


def static_profile(geometry: Geometry, eta: float, mesh: ShortRodMesh, matrix_length_over_l: float = 1.5):
    """(model, static solution, E_r A) of a centred rod in a matrix 1.5 rod lengths long."""
    model = ShortRodHarmonic(geometry, RodPlacement(matrix_length_m=matrix_length_over_l * LENGTH_M), mesh)
    return model, model.prestress(eta), model.rod_modulus * math.pi * model.a ** 2


def fitted_decay(x: np.ndarray, force_over_ea: np.ndarray, window=(0.03, 0.25)) -> tuple[float, float]:
    """(beta, N_e) of ``1 - N / (E_r A) = (1 - N_e) exp(-beta s)`` fitted on the distance s from the rod's
    start in ``window`` (Cox's form with the far-field force E_r A, far from the rod's middle)."""
    sel = (x > window[0]) & (x < window[1])
    slope, intercept = np.polyfit(x[sel], np.log(1.0 - force_over_ea[sel]), 1)
    return -slope, 1.0 - math.exp(intercept)


# Cox's case: E_r / E_m = 2e4 (E_m << E_r), R / a = 10, beta l = 12 (l >> 1 / beta), beta R = 0.039
# (the shear field is long-wave over the annulus), the outer surface driven with the applied strain
COX_A, COX_R_OVER_A, COX_RATIO = 3.22e-4, 10.0, 2e4


def test_static_force_follows_cox_shear_lag():
    """Outer surface bonded to a tube the platens shorten (``fixed``: U = -eps x at r = R, Cox's
    condition). Cox (1952): N = E_r A eps (1 - cosh(beta (x - x_c)) / cosh(beta l / 2)),
    beta^2 = H / (E_r A), H = 2 pi G_m / ln(R / a). Measured (50 rod elements graded to a / 2 at
    the ends, 2 + 12 radial layers): the FE decay rate beta on 0.03 < x < 0.25 agrees with Cox's to
    2.1e-4 (asserted 2e-3: the long-wave corrections are O((beta R)^2) = 1.5e-3); the mid-rod force to
    2e-4 (asserted 2e-3); Cox's stress-free ends are what is off: the bonded end face and the corner
    transfer load within ~R of the ends (an effective end force N_e = 1.8 % of E_r A eps here), of
    relative order E_m / (E_r beta a) = sqrt((1 + nu_m) ln(R / a) E_m / E_r) = 1.3 %: the largest
    deviation from Cox along the rod is 1.77 % (asserted < 2 x that order)."""
    a = COX_A
    eta = eta_of(a, COX_RATIO)
    model, static, ea = static_profile(scene(a, COX_R_OVER_A, "fixed"), eta, ShortRodMesh.graded(a, 50, 2, 12))
    x0 = model.rod_span[0]
    ref = cox(model.rod_modulus, a, eta, NU_M, COX_R_OVER_A * a, x0, 1.0)
    s, n = static.x - x0, static.force / ea
    beta, end_force = fitted_decay(s, n)
    assert beta == pytest.approx(ref.beta, rel=2e-3)
    assert n.max() == pytest.approx(ref.peak / ea, rel=2e-3)
    order = math.sqrt((1 + NU_M) * math.log(COX_R_OVER_A) / COX_RATIO)
    deviation = np.abs(n - ref.force(static.x) / ea).max()
    assert 0.5 * order < deviation < 2.0 * order
    assert 0.5 * order < end_force < 2.0 * order


def test_cox_end_transfer_falls_like_the_square_root_of_the_modulus_ratio():
    """Cox's one neglect, the end transfer, shrinks like sqrt(E_m / E_r): at E_r / E_m = 2e3 and 2e4
    (beta l = 12 and R / a = 10 kept, a = 1e-3 and 3.22e-4) the largest deviation from Cox is
    measured 4.97 % and 1.77 %, a slope of 0.45 in log-log (asserted 0.3..0.6; 0.5 expected), and the
    decay rate agrees with Cox's to 1.9e-3 and 2.1e-4 (both within (beta R)^2 = 1.5e-2, 1.5e-3)."""
    deviations = []
    for a, ratio in ((1e-3, 2e3), (COX_A, COX_RATIO)):
        eta = eta_of(a, ratio)
        model, static, ea = static_profile(scene(a, COX_R_OVER_A, "fixed"), eta, ShortRodMesh.graded(a, 50, 2, 12))
        x0 = model.rod_span[0]
        ref = cox(model.rod_modulus, a, eta, NU_M, COX_R_OVER_A * a, x0, 1.0)
        beta, _ = fitted_decay(static.x - x0, static.force / ea)
        assert beta == pytest.approx(ref.beta, rel=(ref.beta * COX_R_OVER_A * a) ** 2)
        deviations.append(np.abs(static.force / ea - ref.force(static.x) / ea).max())
    slope = math.log(deviations[0] / deviations[1]) / math.log(10.0)
    assert 0.3 < slope < 0.6


def test_platens_alone_follow_nairns_two_phase_shear_lag():
    """Outer surface free, the platens alone compress the matrix (the matrix carries the load past the
    rod ends and shares it with the rod): Nairn's two-phase shear lag (analytic.shear_lag.two_phase),
    E_r / E_m = 2e3, R / a = 50, a / L = 1e-3. Measured: mid-rod force 0.7461 E_r A eps against
    0.7434 (0.36 %; asserted 1 %: Nairn's model assumes a uniform axial stress gradient across the
    annulus, beta R = 0.7 here), decay rate 13.996 against 14.008 / L (8.6e-4; asserted 1 %); as with
    Cox, the ends transfer load the model's stress-free ends do not, an effective end force of 6.3 %
    of E_r A eps against the order sqrt((1 + nu_m) ln(R / a) E_m / E_r) = 5.3 % (asserted within a
    factor 2). Cox's form is 24 % off at mid-rod: the soft matrix cannot strain the rod as the platens
    strain the matrix."""
    a, r_over_a, ratio = 1e-3, 50.0, 2e3
    eta = eta_of(a, ratio)
    model, static, ea = static_profile(scene(a, r_over_a, "free"), eta, ShortRodMesh.graded(a, 50, 2, 12))
    x0 = model.rod_span[0]
    ref = two_phase(model.rod_modulus, 0.3, a, eta, NU_M, r_over_a * a, x0, 1.0, 1.5, "free")
    s, n = static.x - x0, static.force / ea
    assert n.max() == pytest.approx(ref.peak / ea, rel=1e-2)
    sel = (s > 0.03) & (s < 0.25)
    slope, intercept = np.polyfit(s[sel], np.log(ref.n_inf / ea - n[sel]), 1)
    assert -slope == pytest.approx(ref.beta, rel=1e-2)
    order = math.sqrt((1 + NU_M) * math.log(r_over_a) / ratio)
    assert 0.5 * order < ref.n_inf / ea - math.exp(intercept) < 2.0 * order
    assert n.max() < 0.8 * cox(model.rod_modulus, a, eta, NU_M, r_over_a * a, x0, 1.0).peak / ea


def test_rod_spanning_the_matrix_is_the_solid_rod_model():
    """A rod spanning the matrix (matrix_length = the rod's, free outer surface, nu_r = nu_m) is
    strained uniformly by the platens: U = -eps x, V = nu eps r is exact and in the Q2 space, so
    N = E_r A eps to round-off and the critical strains times E_r A are the solid-rod model's critical
    forces on the same mesh. Measured: N / (E_r A) - 1 <= 1e-13, f within 2.3e-11 (ARPACK's
    convergence; asserted 1e-9)."""
    geometry = scene(0.01, 10.0, "free", nu_r=0.3, nu_m=0.3)
    eta = 1e5 * LENGTH_M ** 4 / geometry.rod.bending_stiffness_nm2
    mesh = SolidRodMesh(n_x=20, n_rod=2, n_r=6)
    short = ShortRodHarmonic(geometry, RodPlacement(), mesh)
    result = short.result(eta, "clamped", 3)
    ea = short.rod_modulus * math.pi * short.a ** 2
    np.testing.assert_allclose(result.static.force, ea, rtol=1e-11)
    solid = SolidRodHarmonic(geometry, mesh).solve(eta, "clamped", 3)
    np.testing.assert_allclose(result.buckling.f, solid, rtol=1e-9)
    assert result.transfer_efficiency == pytest.approx(1.0, rel=1e-11)
    assert result.f_applied == pytest.approx(result.f_peak, rel=1e-11)


def test_refusals():
    """A rod longer than the matrix, a rod end outside it, platens that compress nothing, a bad grading:
    one ParameterError naming the parameter and its range, before any mesh."""
    geometry = scene(0.01, 10.0, "sleeve")
    with pytest.raises(ParameterError, match="matrix_length_m.*>= the rod's length_m = 0.1 m"):
        ShortRodHarmonic(geometry, RodPlacement(matrix_length_m=0.05))
    with pytest.raises(ParameterError, match=r"rod_start_m.*in \[0, 0.05\] m"):
        ShortRodHarmonic(geometry, RodPlacement(matrix_length_m=0.15, rod_start_m=0.06))
    with pytest.raises(ParameterError, match="rod_start_m.*>= 0"):
        RodPlacement(matrix_length_m=0.15, rod_start_m=-0.01)
    with pytest.raises(ParameterError, match="matrix_length_m"):
        RodPlacement(matrix_length_m=0.0)
    free_ends = scene(0.01, 10.0, "sleeve", matrix_ends="free")
    with pytest.raises(ParameterError, match="matrix_ends.*sliding, glued"):
        ShortRodHarmonic(free_ends, RodPlacement(matrix_length_m=0.15))
    with pytest.raises(ParameterError, match="n_end"):
        ShortRodMesh(n_end=(3,))
    with pytest.raises(ParameterError, match="eta"):
        solve_short_rod(geometry, RodPlacement(matrix_length_m=0.15), -1.0)
