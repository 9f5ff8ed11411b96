"""The axial foundation of the post-buckling rod (issue 13): the exact axisymmetric slip response
(analytic.foundation_axial) against Cox's shear lag, the n = 0 harmonic FE condensation
(fem.axisym_axial) against it, derivatives and refusals (the rod on axial springs against Koiter's
slope is in tests/test_postbuckle_references.py)."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic.foundation_axial import axial_k_per_eta, axial_modulus_over_youngs
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.postbuckle import foundation as fd
from fem_rodmatrix.postbuckle import linear, path
from fem_rodmatrix.postbuckle.case import PostbuckleSpec, build_foundation
from fem_rodmatrix.postbuckle.equilibrium import Problem
from fem_rodmatrix.postbuckle.kirchhoff import RodEnergy, RodProperties


def test_long_wave_limit_is_cox_shear_lag():
    """q -> 0 with the outer surface held: U = ln(R / r) / ln(R / a), k_a = 2 pi mu / ln(R / a)
    (Cox 1952; the slip's own axial variation adds O((q R)^2): measured 3e-9 at q R = 1e-4)."""
    nu, a, r_out = 0.45, 5e-4, 0.1
    mu = 1.0 / (2.0 * (1.0 + nu))
    assert axial_modulus_over_youngs(1e-3, a, r_out, nu, "fixed") == pytest.approx(
        2 * np.pi * mu / np.log(r_out / a), rel=1e-6)


@pytest.mark.parametrize("outer", ["sleeve", "free", "infinite"])
def test_collocation_is_converged(outer):
    """Chebyshev collocation in ln r: 64 points (the default) against 96 agree to 1e-9 (measured
    <= 3e-12 at n = 1, 10, 100 half-waves)."""
    for q in (np.pi, 10 * np.pi, 100 * np.pi):
        coarse = axial_modulus_over_youngs(q, 5e-3, 0.1, 0.45, outer)
        fine = axial_modulus_over_youngs(q, 5e-3, 0.1, 0.45, outer, points=96)
        assert coarse == pytest.approx(fine, rel=1e-9)


def test_fe_axial_condensation_matches_the_exact_response():
    """The n = 0 harmonic FE condensation (coarse meridian mesh, 50 rod elements, the paper's
    geometry, sleeve, sliding ends: sin(n pi x) slips are exact modes) on d = sin(pi x): its energy
    k_a / 4 against the collocation's; measured 5.4e-4 (coarse), 1.6e-4 (default), 4e-5 (fine):
    second order in the mesh size."""
    from fem_rodmatrix import models
    from fem_rodmatrix.fem.axisym_axial import axial_s1
    from fem_rodmatrix.solve.case import Geometry

    g = Geometry(outer="sleeve")
    length = g.rod.length_m
    prepared = models.prepare("axisym", g, models.ModelOptions(level="coarse", rod_element_size_m=length / 50))
    s_a = axial_s1(prepared)
    d = np.sin(np.pi * prepared.beam.nodes)
    exact = axial_k_per_eta([1], length, g.rod.radius_m, g.matrix.radius_m, g.matrix.poisson, "sleeve")[0]
    assert 2.0 * d @ s_a @ d == pytest.approx(exact, rel=2e-3)


def test_gradient_and_hessian_with_a_dense_axial_foundation():
    """Problem.gradient_hessian against central differences of Problem.energy on a bent rod with the
    exact-finite lateral and axial foundations (dense). Differences with h = 1e-6 on O(1) energies
    of O(1e4) curvature are good to ~1e-6 relative; asserted 1e-5."""
    spec = PostbuckleSpec(eta=1e5, foundation="exact-finite", n_elements=20)
    found, _ = build_foundation(spec)
    assert found.axial is not None and found.axial_diagonal is None
    problem = Problem(RodEnergy(RodProperties(20, stretch=1e3)), found, np.zeros((21, 2)))
    rng = np.random.default_rng(1)
    x = problem.straight(0.02) + np.c_[1e-3 * rng.standard_normal(21), 1e-2 * rng.standard_normal((21, 2))]
    g, h = problem.gradient_hessian(x)
    dense = h.dense()
    h_step = 1e-6
    for dof in (3 * 7, 3 * 7 + 1, 3 * 12):
        e = np.zeros(x.size)
        e[dof] = h_step
        up, down = (x.ravel() + e).reshape(x.shape), (x.ravel() - e).reshape(x.shape)
        numeric = (problem.energy(up) - problem.energy(down)) / (2 * h_step)
        assert g[dof] == pytest.approx(numeric, rel=1e-5, abs=1e-6 * np.abs(g).max())
        g_up, _ = problem.gradient_hessian(up)
        g_down, _ = problem.gradient_hessian(down)
        np.testing.assert_allclose(dense[:, dof], (g_up - g_down) / (2 * h_step), rtol=1e-5,
                                   atol=1e-5 * np.abs(dense[:, dof]).max())


def test_axial_foundation_leaves_the_bifurcation_alone():
    """The straight compressed rod has no slip and no lateral-axial coupling, so the perfect rod
    loses stability at the same strain with and without the axial foundation (exact-finite, pinned;
    bisected to 1e-9 in strain, asserted 1e-7 relative of eps_c ~ 3e-3)."""
    strains = []
    for axial in ("matrix", "free"):
        spec = PostbuckleSpec(eta=1e5, foundation="exact-finite", n_elements=40, axial=axial)
        found, _ = build_foundation(spec)
        problem = Problem(RodEnergy(RodProperties(40, stretch=spec.stretch)), found, np.zeros((41, 2)))
        p_c, _ = linear.critical_force(40, False, spec.stretch, found.matrix)
        eps_c = p_c[0] / spec.stretch
        followed = path.follow(problem, 1.1 * eps_c, 0.9 * eps_c, max_step=0.05 * eps_c)
        strains.append(followed.switches[0].stable_strain)
    assert strains[0] == pytest.approx(strains[1], rel=1e-7)


@pytest.mark.parametrize("kwargs,parameter", [
    ({"k": 100.0, "axial": "matrix"}, "axial"),
    ({"eta": 1e4, "foundation": "exact-finite", "axial_k": 5.0}, "axial_k"),
    ({"k": 100.0, "axial_k": -1.0}, "axial_k"),
    ({"k": 100.0, "axial": "glued"}, "axial"),
])
def test_axial_options_refused(kwargs, parameter):
    with pytest.raises(ParameterError) as err:
        PostbuckleSpec(**kwargs)
    assert err.value.parameter == parameter


def test_study_settings_reach_the_spec():
    """[postbuckle] axial / axial_k of a study file become the cases' settings (and are validated)."""
    from fem_rodmatrix.postbuckle.study import study_from_dict

    study = study_from_dict({"study": {"name": "ax"}, "postbuckle": {"axial_k": 25.0}, "points": {"k": [100, 200]}})
    assert study.base.axial_k == 25.0
    found, _ = build_foundation(study.base)
    np.testing.assert_allclose(np.diag(found.axial), np.pi ** 4 * 25.0 * fd.trapezoid_weights(200))
    with pytest.raises(ParameterError) as err:
        study_from_dict({"study": {"name": "ax"}, "postbuckle": {"axial": "matrix"}, "points": {"k": [100]}})
    assert err.value.parameter == "axial"


def test_scenes_without_axisymmetry_are_refused():
    """The post-buckling foundations are axisymmetric: an off-axis rod or a block is refused, naming it."""
    from fem_rodmatrix.config import MatrixSpec

    with pytest.raises(ParameterError) as err:
        PostbuckleSpec(eta=1e5, foundation="exact-finite", matrix=MatrixSpec(rod_offset_m=0.002))
    assert err.value.parameter == "matrix"
