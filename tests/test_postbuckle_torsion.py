"""The matrix's torsional resistance in the post-buckling rod (postbuckle.kirchhoff.twist_form): the
eliminated edge angles against the continuum twist of a rod on torsional springs, the limits, and the
derivatives."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.postbuckle import foundation as fd
from fem_rodmatrix.postbuckle.case import PostbuckleSpec
from fem_rodmatrix.postbuckle.equilibrium import Problem
from fem_rodmatrix.postbuckle.kirchhoff import RodEnergy, RodProperties

GJ = 0.8


def _continuum_energy(m0: float, k_t: float) -> float:
    """min over theta of int GJ (theta' + m)^2 / 2 + k_t theta^2 / 2 for m = m0 sin(pi s) with free
    ends (tau = 0 there) or m = m0 cos(pi s) with theta(0) = theta(1) = 0: theta = C cos / C sin,
    tau = m0 beta / (1 + beta) (sin / cos), beta = k_t / (GJ pi^2), E = (GJ m0^2 / 4) beta / (1 + beta)."""
    beta = k_t / (GJ * np.pi ** 2)
    return GJ * m0 ** 2 / 4 * beta / (1 + beta)


def _discrete_energy(n: int, k_t: float, clamped: bool) -> float:
    rod = RodEnergy(RodProperties(n, 1e4, twist=GJ, clamped=clamped, matrix_twist=k_t))
    s = np.where(rod.pairs[:, 0] >= 0, rod.pairs[:, 0] + 1, 0) / n  # each stencil's node
    m = 0.3 * (np.cos(np.pi * s) if clamped else np.sin(np.pi * s)) * rod.l_b
    return 0.5 * float(m @ rod.q_twist @ m)


@pytest.mark.parametrize("clamped", [False, True])
@pytest.mark.parametrize("k_t", [5.0, 50.0])
def test_twist_form_converges_to_the_continuum(clamped, k_t):
    """Second order in the edge length: measured (pinned) 2.0e-4 / 5.0e-5 at N = 50 / 100 for
    k_t = 5, 4.5e-5 / 1.1e-5 for k_t = 50; asserted 1e-3 at N = 50 and an error ratio 3-5."""
    exact = _continuum_energy(0.3, k_t)
    e50, e100 = (_discrete_energy(n, k_t, clamped) / exact - 1 for n in (50, 100))
    assert abs(e50) < 1e-3
    assert 3.0 < e50 / e100 < 5.0


def test_twist_form_limits():
    """k_t -> 0 with held end frames: Q = GJ 1 1^T (uniform twist, energy GJ T^2 / 2; measured 2.5e-13
    at k_t = 1e-12); k_t -> inf: Q = diag(GJ / l_b) (no edge turns; 4e-9 relative at 1e12)."""
    soft = RodEnergy(RodProperties(50, 1e4, twist=GJ, clamped=True, matrix_twist=1e-12))
    np.testing.assert_allclose(soft.q_twist, GJ, atol=1e-9)
    stiff = RodEnergy(RodProperties(50, 1e4, twist=GJ, clamped=True, matrix_twist=1e12))
    np.testing.assert_allclose(stiff.q_twist, np.diag(GJ / stiff.l_b), atol=1e-6 * GJ / stiff.l_b.min())


@pytest.mark.parametrize("clamped", [False, True])
def test_gradient_and_hessian_with_torsion(clamped):
    """Problem.gradient_hessian against central differences of the energy on a bent, twisted rod
    (k_t = 20, GJ = 0.8): h = 1e-6 differences are good to ~1e-6 relative; asserted 1e-5."""
    n = 16
    rod = RodEnergy(RodProperties(n, 1e3, twist=GJ, clamped=clamped, matrix_twist=20.0))
    problem = Problem(rod, fd.bare(n), np.zeros((n + 1, 2)))
    s = np.linspace(0.0, 1.0, n + 1)
    x = problem.straight(0.02)
    x[:, 1], x[:, 2] = 0.05 * np.sin(2 * np.pi * s), 0.05 * np.sin(np.pi * s) * np.cos(3 * s)
    x[[0, -1], 1:] = 0.0
    g, h = problem.gradient_hessian(x)
    dense, step = h.dense(), 1e-6
    for dof in (3 * 5 + 1, 3 * 8 + 2, 3 * 11):
        e = np.zeros(x.size)
        e[dof] = step
        up, down = (x.ravel() + e).reshape(x.shape), (x.ravel() - e).reshape(x.shape)
        assert g[dof] == pytest.approx((problem.energy(up) - problem.energy(down)) / (2 * step), rel=1e-5,
                                       abs=1e-6 * np.abs(g).max())
        column = (problem.gradient_hessian(up)[0] - problem.gradient_hessian(down)[0]) / (2 * step)
        np.testing.assert_allclose(dense[:, dof], column, rtol=1e-5, atol=1e-5 * np.abs(column).max())


def test_matrix_twist_modulus_and_refusal():
    """k_t L^2 / EI = 4 pi G_m (a / L)^2 R^2 / (R^2 - a^2) for the held cylinder (sleeve, finite
    foundations; the rigid circle turning in a cylinder held at R), 4 pi G_m (a / L)^2 unbounded;
    springs resist no twist."""
    spec = PostbuckleSpec(eta=1e5, foundation="exact-finite")
    a, r_out = spec.rod.radius_m / spec.rod.length_m, spec.matrix.radius_m / spec.rod.length_m
    shear = 1e5 / (2 * (1 + spec.matrix.poisson))
    assert spec.matrix_twist == pytest.approx(4 * np.pi * shear * a ** 2 * r_out ** 2 / (r_out ** 2 - a ** 2), rel=1e-12)
    assert PostbuckleSpec(eta=1e5, foundation="eq7").matrix_twist == pytest.approx(4 * np.pi * shear * a ** 2, rel=1e-12)
    assert PostbuckleSpec(eta=1e5, foundation="exact-finite", torsion="free").matrix_twist == 0.0
    assert PostbuckleSpec(k=100.0).matrix_twist == 0.0
    with pytest.raises(ParameterError) as err:
        PostbuckleSpec(k=100.0, torsion="matrix")
    assert err.value.parameter == "torsion"
