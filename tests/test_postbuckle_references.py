"""The post-buckling solver against continuum references that share none of its code
(fem_rodmatrix.analytic.elastica / greenhill / postbuckling_expansion, postbuckle.shape): the
pinned elastica, the initial post-buckling slope on springs, Greenhill's twisted rod, Calugareanu."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic.elastica import pinned_elastica
from fem_rodmatrix.analytic.greenhill import clamped_critical_force
from fem_rodmatrix.analytic.postbuckling_expansion import pinned_winkler_postbuckling, rod_end_force_slope
from fem_rodmatrix.postbuckle import foundation as fd
from fem_rodmatrix.postbuckle import linear, path
from fem_rodmatrix.postbuckle.equilibrium import Problem
from fem_rodmatrix.postbuckle.kirchhoff import RodEnergy, RodProperties
from fem_rodmatrix.postbuckle.shape import writhe_gauss


def _planar_load(n: int, amplitude: float, half_waves: int = 1) -> np.ndarray:
    load = np.zeros((n + 1, 2))
    load[:, 0] = amplitude * np.sin(half_waves * np.pi * np.linspace(0.0, 1.0, n + 1))
    return load


def test_bare_pinned_rod_follows_the_elastica_to_5_percent():
    """End force and mid-span deflection against the exact elastica (elliptic integrals) at 1, 3 and
    5 % end shortening, to 1e-4 (issue 13). The rod's axial strain P / EA (2.5e-6 at L/a = 1e3) takes
    that much of the shortening, so the inextensible reference is taken at Delta - P / EA (without it
    the deflection at 1 % would be off by 1.2e-4); what is left: discretisation ~pi^2 h^2 / 12 = 2e-5
    at N = 200 (measured 3.7e-5 at N = 100), the non-uniform axial strain ~(P / EA) Delta, the
    imperfection load (1e-9 of the Euler load)."""
    n = 200
    props = RodProperties(n, stretch=4e6)
    problem = Problem(RodEnergy(props), fd.bare(n), _planar_load(n, 1e-8))
    strains = (0.01, 0.03, 0.05)
    followed = path.follow(problem, 0.05, np.pi ** 2 / props.stretch, strains)
    for strain in strains:
        state = followed.at(strain)
        bent = strain - pinned_elastica(strain)[0] / props.stretch
        force, deflection = pinned_elastica(bent)
        assert state.force == pytest.approx(force, rel=1e-4)
        radius = np.hypot(state.x[:, 1], state.x[:, 2])  # the plane may turn about the axis (neutral)
        assert np.max(radius) == pytest.approx(deflection, rel=1e-4)
        lateral = np.linalg.svd(state.x[:, 1:], compute_uv=False)
        assert lateral[1] < 1e-6 * lateral[0]  # stays planar


def _slope_after_bifurcation(n: int, k: float, k_axial: float = 0.0) -> tuple[float, float]:
    """dP/dDelta just past the bifurcation of the perfect rod on springs: quadratic fit through
    (Delta_c, P_c), (Delta_c + d, P_1), (Delta_c + 2 d, P_2), d = 2e-3: its O(d^2) term drops out, the
    O(d^3) one is ~1e-5 of the slope (elastica series 1 + D/2 + 9 D^2/32 + 21 D^3/128), and Newton's
    residual (<= 3e-6 in force) is 3e-4 of the force change."""
    props = RodProperties(n, stretch=4e6)
    springs = fd.radial_springs(n, k)
    if k_axial:
        springs = springs.with_axial(fd.axial_springs(n, k_axial), "axial springs")
    problem = Problem(RodEnergy(props), springs, np.zeros((n + 1, 2)))
    p_c, _ = linear.critical_force(n, False, props.stretch, springs.matrix)
    eps_c = p_c[0] / props.stretch
    d = 2e-3
    followed = path.follow(problem, eps_c + 2 * d, eps_c, (eps_c + d,), max_step=0.25 * d)
    f1, f2 = followed.at(eps_c + d).force, followed.at(eps_c + 2 * d).force
    return (-3 * p_c[0] + 4 * f1 - f2) / (2 * d), p_c[0]


@pytest.mark.parametrize("k,half_waves", [(0.0, 1), (100.0, 3)])
def test_initial_post_buckling_slope_on_springs(k, half_waves):
    """Koiter's slope of the single planar mode, dP/dDelta = a^2/2 - 3K/(2 a^2), a = n pi, K = pi^4 k
    (postbuckling_expansion, derived with sympy): pi^2/2 for the bare rod; -120 (a falling load:
    the springs make the planar branch unstable-symmetric) at k = 100, n = 3. Within 1 %: the
    discrete slope differs by O((n pi / N)^2) ~ 1e-3 at N = 100, the axial compliance by slope / EA."""
    slope, _ = _slope_after_bifurcation(100, k)
    expected = pinned_winkler_postbuckling(half_waves, np.pi ** 4 * k)[3]
    assert slope == pytest.approx(expected, rel=1e-2)


@pytest.mark.parametrize("k,k_axial,half_waves", [(0.0, 10.0, 1), (100.0, 1000.0, 3)])
def test_post_buckling_slope_on_axial_springs(k, k_axial, half_waves):
    """dF/dDelta of the rod's end force just past the bifurcation, springs k and axial springs k_a
    (both pi^4 k per unit length): Koiter's slope a^2/2 - 3K/(2 a^2) - K_a/(8 a^2) (the axial term
    re-derived with sympy in tests/test_postbuckling_expansion.py): -7.41 and -257.2, where the
    laterally-only slopes are +4.93 and -120.1. Within 1 %, the margin of the lateral test above;
    measured 0.3 % and 0.6 %."""
    slope, _ = _slope_after_bifurcation(100, k, k_axial)
    assert slope == pytest.approx(rod_end_force_slope(half_waves, np.pi ** 4 * k, np.pi ** 4 * k_axial), rel=1e-2)


@pytest.mark.parametrize("torque,rel", [(0.0, 2e-3), (5.0, 1e-3), (8.0, 1e-2)])
def test_greenhill_clamped_rod_under_torque(torque, rel):
    """Straight clamped rod (end tangents along the axis, ends free to turn under the axial torque M):
    the compression at which it loses stability against Greenhill's condition (transfer-matrix
    determinant, analytic.greenhill; M = 0 gives 4 pi^2). The error is the discretisation's, O(h^2):
    measured at N = 50 / 100 / 200 for M = 5: 2.9e-4 / 8.2e-5 / 2.6e-5, for M = 8 (near the
    pure-torsion limit 8.987): 1.6e-2 / 4.0e-3 / 1.0e-3; tolerances ~2.5x the N = 100 values."""
    n = 100
    props = RodProperties(n, stretch=4e6, clamped=True, end_torque=torque)
    problem = Problem(RodEnergy(props), fd.bare(n), np.zeros((n + 1, 2)))
    eps = clamped_critical_force(torque) / props.stretch
    followed = path.follow(problem, 1.2 * eps, eps, max_step=0.02 * eps)
    assert followed.switches
    force = props.stretch * followed.switches[0].stable_strain
    assert force == pytest.approx(clamped_critical_force(torque), rel=rel)


def test_link_is_conserved_along_a_clamped_run_that_coils():
    """Clamped rod on stiff springs (k = 8100, paper Table S2's coiled range) to 5 %: Lk = Tw + Wr = 0,
    with Tw from the solver's twist and Wr by the Gauss double integral of the centreline extended
    along the axis (postbuckle.shape, an independent computation), to 1e-3 (issue 13) while
    |Wr| grows to O(0.1)."""
    from fem_rodmatrix.config import RodSpec
    from fem_rodmatrix.postbuckle.case import PostbuckleSpec
    from fem_rodmatrix.postbuckle.run import run_case

    rod = RodSpec(64.24e9, 50e-6, 0.097, 0.5)
    result = run_case(PostbuckleSpec(ends="clamped", k=8100.0, rod=rod, n_elements=120,
                                     report_strains=(0.01, 0.03, 0.05)))
    writhes = []
    for state in result["states"]:
        wr = writhe_gauss(np.array(state["nodes_m"]))
        assert abs(state["twist_turns"] + wr) < 1e-3
        writhes.append(abs(wr))
    assert max(writhes) > 0.05, writhes  # the run really coiled and writhed
