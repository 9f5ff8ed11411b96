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


@pytest.mark.parametrize("outer, nu_m", [("free", 0.3), ("sleeve", NU_M), ("fixed", NU_M)])
def test_rod_spanning_the_matrix_is_the_solid_rod_model(outer, nu_m):
    """A rod spanning the matrix (matrix_length = the rod's) is strained uniformly by the platens:
    the field is x-independent but for U = -eps x (with a free outer surface and nu_r = nu_m,
    U = -eps x, V = nu eps r exactly, in the Q2 space), so N(x) is uniform and the critical strains
    times N are the solid-rod model's critical forces on the same mesh (its uniform pre-stress
    P / (pi a^2)). Measured: N uniform to 2e-12 (N / (E_r A) = 1 with the free outer surface,
    1.0002 confined: the matrix's radial pressure), f within 2.3e-11 (free), 1.5e-12 (sleeve),
    8.6e-13 (fixed): ARPACK's convergence; asserted 1e-9."""
    geometry = scene(0.01, 10.0, outer, nu_r=0.3, nu_m=nu_m)
    eta = 1e5 * LENGTH_M ** 4 / geometry.rod.bending_stiffness_nm2
    mesh = SolidRodMesh(n_x=20, n_rod=2, n_r=6)
    short = ShortRodHarmonic(geometry, RodPlacement(), mesh)
    result = short.result(eta, "clamped", 3)
    force = result.static.force
    np.testing.assert_allclose(force, force.mean(), rtol=1e-10)
    if outer == "free":
        assert result.transfer_efficiency == pytest.approx(1.0, rel=1e-10)  # round-off ~1e-12 (audit: 0.1 of 1e-11)
    solid = SolidRodHarmonic(geometry, mesh).solve(eta, "clamped", 3)
    np.testing.assert_allclose(result.buckling.f, solid, rtol=1e-9)
    assert result.f_peak == pytest.approx(result.f_applied * result.transfer_efficiency, rel=1e-12)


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
    for eta in (-1.0, 0.0):
        with pytest.raises(ParameterError, match="eta"):
            solve_short_rod(geometry, RodPlacement(matrix_length_m=0.15), eta)


def _critical_strain(rod_length_m: float, matrix_length_m: float, matrix_modulus_pa: float) -> float:
    """eps_cr of a centred rod (a = 1 mm, E_r = 1 GPa) in a sleeved matrix (R = 1 cm) of the given
    length, sliding platens, pinned rod ends where they meet a platen (coarse graded mesh)."""
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=rod_length_m, poisson=0.3)
    geometry = Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec(radius_m=0.01, poisson=NU_M))
    eta = matrix_modulus_pa * rod_length_m ** 4 / rod.bending_stiffness_nm2
    a_over_l = 1e-3 / rod_length_m
    result = solve_short_rod(geometry, RodPlacement(matrix_length_m=matrix_length_m), eta, "pinned",
                             ShortRodMesh.graded(a_over_l, 25, 2, 6), n_modes=2)
    return result


def test_a_shorter_rod_buckles_at_a_higher_applied_strain():
    """In one matrix (0.15 m long, R = 1 cm, E_m = 1 MPa = E_r / 1000, sleeve, sliding platens) a rod
    spanning it (0.15 m, its ends on the platens) and a centred 0.1 m rod (coarse graded mesh, 25 rod
    elements): the short rod takes its force by shear lag (1 / beta ~ L here), transfer efficiency
    N_max / (E_r A eps) measured 0.288 (the spanning rod: 1.002, the sleeve's confining pressure), and
    needs 3.8 times the applied strain, eps_cr 9.7e-2 against 2.55e-2 (asserted > 2x); its peak force
    at buckling, 87.6 N, is close to the spanning rod's critical force, 80.2 N (the local mode's force
    hardly depends on the rod's length; the short rod's force is peaked, so its mode sits where the
    force is: asserted within 15 %)."""
    full = _critical_strain(0.15, 0.15, 1e6)
    short = _critical_strain(0.10, 0.15, 1e6)
    assert full.transfer_efficiency == pytest.approx(1.0, abs=1e-2)
    assert short.transfer_efficiency < 0.5
    assert short.critical_strain > 2.0 * full.critical_strain
    rod = full.buckling.rod
    force = lambda r: r.f_peak * r.buckling.rod.euler_load_n  # noqa: E731
    assert force(short) == pytest.approx(force(full), rel=0.15)
    assert rod.length_m == 0.15 and short.buckling.ends == "embedded" and full.buckling.ends == "pinned"


def test_result_fields_are_consistent_and_json_safe():
    """The short-rod result: f_peak = eps_cr N_max L^2 / (pi^2 E_r I_r), f_applied = eps_cr E_r A L^2 /
    (pi^2 E_r I_r), their ratio the transfer efficiency; the force profile is symmetric for a centred
    rod, peaks at the middle, and ``to_json`` is strict JSON with the ``short_rod`` section."""
    import json

    result = _critical_strain(0.10, 0.15, 1e6)
    rod = result.buckling.rod
    fields = result.short_rod_fields()
    assert fields["f_peak"] / fields["f_applied_strain"] == pytest.approx(result.transfer_efficiency, rel=1e-12)
    assert fields["peak_force_n"] == pytest.approx(result.f_peak * rod.euler_load_n, rel=1e-12)
    x, n = result.force_profile()
    np.testing.assert_allclose(n, n[::-1], rtol=1e-6, atol=1e-9 * n.max())
    assert x[0] == pytest.approx(0.0, abs=1e-15) and x[-1] == pytest.approx(0.1, rel=1e-12)
    assert abs(x[np.argmax(n)] - 0.05) < 0.01
    text = json.dumps(result.to_json(), allow_nan=False)
    assert '"short_rod"' in text and result.to_json()["short_rod"]["rod_start_m"] == pytest.approx(0.025)


def test_galerkin_beam_under_the_fe_force_cross_checks_the_buckling_step():
    """The buckling step by an independent method: a free-ended Euler-Bernoulli rod (200 Hermite
    elements) on the exact-finite sleeve foundation taken at the wavenumber q* that minimises
    q^2 + K(q) / q^2, under the FE's static N(x) (analytic.shear_lag.galerkin_buckling_strain),
    against the FE's eps_cr (the 0.1 m rod of the 0.15 m matrix, E_m = E_r / 1000, coarse mesh):
    measured 1.7 % high (asserted 5 %: the Winkler modulus of one wavenumber for a wave packet, the
    matrix beyond the rod's ends and the beam theory are what the 1D model leaves out)."""
    from fem_rodmatrix.analytic.shear_lag import galerkin_buckling_strain, winkler_modulus

    result = _critical_strain(0.10, 0.15, 1e6)
    a, big_r, eta = 0.01, 0.1, result.buckling.eta
    qs = np.linspace(2.0, 200.0, 400)
    q = qs[np.argmin([v * v + winkler_modulus(v, a, big_r, eta, NU_M) / (v * v) for v in qs])]
    static = result.static
    force = lambda x: np.interp(x, static.x - result.rod_start, static.force)  # noqa: E731
    eps = galerkin_buckling_strain(force, 1.0, winkler_modulus(q, a, big_r, eta, NU_M))[0]
    assert eps == pytest.approx(result.critical_strain, rel=5e-2)


def test_shear_lag_forms():
    """analytic.shear_lag: Cox's N(x) solves N'' = beta^2 (N - N_inf) with N = 0 at the rod's ends
    (central differences, h = 1e-3, beta = 1.7: truncation 3e-7 N_inf beta^2, asserted 1e-5), its peak
    N_inf (1 - 1 / cosh(beta l / 2)); Nairn's two-phase beta in the dilute, stiff-matrix limit
    (R / a = 1e3, E_x A_m / (E_r A) = 1e3) is ``H / (E_r A)`` with ``H = 2 pi G_m / (ln(R / a) - 3 / 4)``
    to O(1e-3) (the matrix's own compliance and the fibre's shear term add 1e-3 and 4e-5; asserted
    3e-3)."""
    ref = cox(10.0, 0.1, 1.0, 0.45, 1.0, 0.5, 20.0)
    h = 1e-3
    x = np.linspace(0.5 + 2 * h, 20.5 - 2 * h, 401)
    second = (ref.force(x + h) - 2 * ref.force(x) + ref.force(x - h)) / h ** 2
    assert np.abs(second - ref.beta ** 2 * (ref.force(x) - ref.n_inf)).max() < 1e-5 * ref.n_inf * ref.beta ** 2
    assert ref.force(np.array([0.5, 20.5])) == pytest.approx([0.0, 0.0], abs=1e-12 * ref.n_inf)
    assert ref.peak == pytest.approx(ref.n_inf * (1 - 1 / math.cosh(10 * ref.beta)), rel=1e-12)
    e_r, e_m, nu_m, big_r = 1e3, 1.0, 0.45, 1e3
    nairn = two_phase(e_r, 0.3, 1.0, e_m, nu_m, big_r, 0.0, 100.0, 100.0, "free")
    h_dilute = 2 * math.pi * e_m / (2 * (1 + nu_m)) / (math.log(big_r) - 0.75)
    assert nairn.beta ** 2 == pytest.approx(h_dilute / (e_r * math.pi), rel=3e-3)


def test_rod_on_one_platen_takes_the_end_condition_there():
    """A rod starting on the platen x = 0 (rod_start_m = 0) in a longer matrix: the platen pushes that
    end (N there is the largest, the far end embedded carries little), the rod-end condition applies on
    the platen only (clamped needs more strain than pinned: measured 6.56e-2 against 6.10e-2 on the
    coarse mesh), and the result's ends name it."""
    geometry = scene(0.01, 10.0, "sleeve")
    eta = eta_of(0.01, 1000.0)
    model = ShortRodHarmonic(geometry, RodPlacement(matrix_length_m=0.15, rod_start_m=0.0),
                             ShortRodMesh.graded(0.01, 25, 2, 6))
    pinned, clamped = model.result(eta, "pinned", 2), model.result(eta, "clamped", 2)
    assert pinned.buckling.ends == "pinned" and clamped.buckling.ends == "clamped"
    assert clamped.critical_strain > 1.03 * pinned.critical_strain
    force = pinned.static.force
    assert np.argmax(force) == 0 and force[-1] < 0.1 * force[0]


@pytest.mark.slow
def test_critical_strain_converges_with_the_mesh():
    """The 0.1 m rod of the 0.15 m matrix (E_m = E_r / 1000, sleeve): meshes (25, 2, 6) x k with the
    rod's end grading and the matrix segments refined with them (nested), k = 1, 2, 4: eps_cr
    9.6847e-2, 9.5860e-2, 9.5807e-2 (7k, 27k, 108k dofs), successive changes 9.9e-4 and 5.3e-5: an
    observed order of 4.2 (asserted > 2; Q2 on the smooth part would give 4 for an eigenvalue), and
    the k = 4 value within 1e-3 of k = 2. Not asserted: k = 8 (428k dofs, 4.5 min) gives 9.5815e-2,
    8e-5 above k = 4: the pre-stress is singular at the rod's end corners, so at the 1e-4 level the
    convergence is no longer monotonic (docs/short_rods.md)."""
    eps = [_critical_strain_refined(k) for k in (1, 2, 4)]
    order = math.log2((eps[0] - eps[1]) / (eps[1] - eps[2]))
    assert order > 2.0
    assert abs(eps[2] / eps[1] - 1.0) < 1e-3


def _critical_strain_refined(k: int) -> float:
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1, poisson=0.3)
    geometry = Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec(radius_m=0.01, poisson=NU_M))
    eta = 1e6 * 0.1 ** 4 / rod.bending_stiffness_nm2
    mesh = ShortRodMesh.graded(0.01, 25, 2, 6).refined(k, 0.25, 0.25)
    return solve_short_rod(geometry, RodPlacement(matrix_length_m=0.15), eta, "pinned", mesh, 2).critical_strain


def test_platens_far_from_the_rod_do_not_matter():
    """The 0.1 m rod 0.025 m (25 a) from each platen: glued platens (V = 0, all held in the buckling
    step) against sliding ones change eps_cr by 3e-9 (measured; asserted 1e-6): the platens' radial
    condition decays within ~R of them, the rod's load comes from the matrix around it."""
    geometry = scene(0.01, 10.0, "sleeve")
    glued = scene(0.01, 10.0, "sleeve", matrix_ends="glued")
    eta, mesh, placement = eta_of(0.01, 1000.0), ShortRodMesh.graded(0.01, 25, 2, 6), RodPlacement(matrix_length_m=0.15)
    sliding = solve_short_rod(geometry, placement, eta, "pinned", mesh, 2).critical_strain
    assert solve_short_rod(glued, placement, eta, "pinned", mesh, 2).critical_strain == pytest.approx(sliding, rel=1e-6)
