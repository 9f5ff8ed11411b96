"""Hermite beam (docs/theory.md section 6, steps 2-3): bare rod and rod on springs = Winkler.

References: pinned Euler loads f = n^2, clamped f = 4 and 8.183 (tan(q/2) = q/2); Winkler pinned
f_n = n^2 + k/n^2 (Su et al. 2014, eq 4); clamped Winkler from the 4x4 determinant of the general
solution (supplement S13-S18), implemented independently below.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy import optimize

from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.rod import HermiteBeam, two_plane_dofs, two_planes
from fem_rodmatrix.solve.eigen import dense_buckling_modes


def _forces(beam, ends, extra=None, n=6):
    k = beam.stiffness().toarray()
    if extra is not None:
        k = k + extra.toarray()
    kg = beam.geometric_stiffness().toarray()
    free = beam.free_dofs(ends)
    pairs = dense_buckling_modes(k[np.ix_(free, free)], kg[np.ix_(free, free)], n)
    # the pair's normwise backward error (LAPACK: ~ m eps), a criterion that scales with the
    # conditioning; the eigenvalues themselves are checked against closed forms by each test
    assert np.all(pairs.residuals < 1e-12), pairs.residuals
    return pairs.f


def _clamped_determinant(f, k):
    """det of the clamped conditions for y = A cos(al s) + B sin(al s) + C cos(be s) + D sin(be s)."""
    disc = np.sqrt(max(f**2 - 4 * k, 0.0))
    al = np.pi * np.sqrt((f + disc) / 2)
    be = np.pi * np.sqrt((f - disc) / 2)
    m = np.array([
        [1, 0, 1, 0],
        [0, al, 0, be],
        [np.cos(al), np.sin(al), np.cos(be), np.sin(be)],
        [-al * np.sin(al), al * np.cos(al), -be * np.sin(be), be * np.cos(be)],
    ])
    return np.linalg.det(m) / (al * be + 1.0)


def _clamped_winkler_roots(k, n_roots, f_max):
    """Lowest clamped Winkler forces (f > 2 sqrt(k): both characteristic roots real)."""
    grid = np.linspace(2 * np.sqrt(k) + 1e-9, f_max, 20000)
    vals = np.array([_clamped_determinant(f, k) for f in grid])
    roots = [optimize.brentq(_clamped_determinant, lo, hi, args=(k,), xtol=1e-14)
             for lo, hi, a, b in zip(grid[:-1], grid[1:], vals[:-1], vals[1:]) if a * b < 0]
    return np.array(roots[:n_roots])


def test_bare_pinned_euler_loads():
    f = _forces(HermiteBeam.uniform(40), "pinned")
    np.testing.assert_allclose(f[:3], [1.0, 4.0, 9.0], rtol=5e-6)


def test_bare_clamped_euler_loads():
    f = _forces(HermiteBeam.uniform(100), "clamped")
    q = 2 * optimize.brentq(lambda t: np.tan(t) - t, 4.0, 4.6)  # tan(q/2) = q/2
    np.testing.assert_allclose(f[:2], [4.0, (q / np.pi) ** 2], rtol=1e-6)
    assert abs(f[1] - 8.182995) < 1e-5  # (2 x 4.4934094579 / pi)^2


def test_hermite_eigenvalue_convergence_order():
    """Hermite cubic buckling loads converge like h^4 (pinned, n = 3)."""
    errs, hs = [], []
    for ne in (4, 8, 16):
        f = _forces(HermiteBeam.uniform(ne), "pinned")
        errs.append(abs(f[2] - 9.0) / 9.0)
        hs.append(1.0 / ne)
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 3.7 < order < 4.3, f"observed order {order:.2f}, expected 4"


@pytest.mark.parametrize("k", [0.0, 36.0, 400.0, 2450.0])
def test_winkler_pinned_foundation_matrix(k):
    beam = HermiteBeam.uniform(300)
    f = _forces(beam, "pinned", beam.foundation(k), n=8)
    n = np.arange(1, 40)
    exact = np.sort(n**2 + k / n**2)[:8]
    np.testing.assert_allclose(f, exact, rtol=1e-6)


def test_winkler_pinned_discrete_springs_gauss_layout():
    """Discrete springs at the Gauss points reproduce the Winkler foundation to round-off."""
    k = 1764.0  # paper's degenerate case m = 6: f_6 = f_7
    beam = HermiteBeam.uniform(300)
    x, c = beam.gauss_spring_layout(k)
    springs = beam.point_springs(x, c)
    np.testing.assert_allclose(springs.toarray(), beam.foundation(k).toarray(), atol=1e-9)
    f = _forces(beam, "pinned", springs, n=4)
    np.testing.assert_allclose(f[:2], [36 + k / 36, 49 + k / 49], rtol=1e-6)


def test_winkler_pinned_nodal_springs():
    """Equal springs at the nodes (trapezoidal lumping of the foundation) also converge to Winkler."""
    k = 400.0  # = 4^2 5^2: f_4 = f_5 = 16 + 25
    beam = HermiteBeam.uniform(80)
    c = np.full(beam.nodes.size, np.pi**4 * k / 80)
    c[[0, -1]] *= 0.5
    f = _forces(beam, "pinned", beam.point_springs(beam.nodes, c), n=2)
    np.testing.assert_allclose(f, [41.0, 41.0], rtol=1e-5)


@pytest.mark.parametrize("k", [10.0, 100.0, 1000.0])
def test_winkler_clamped_vs_determinant(k):
    beam = HermiteBeam.uniform(300)
    f = _forces(beam, "clamped", beam.foundation(k), n=4)
    ref = _clamped_winkler_roots(k, 4, f[-1] * 1.2 + 10)
    np.testing.assert_allclose(f, ref, rtol=1e-6)


def test_winkler_on_nonuniform_nodes():
    """Random but well-conditioned nodes: a uniform grid of 151 elements, each interior node moved by
    up to 30 % of h (element lengths 0.4 h .. 1.6 h, so the stiffness conditioning is that of a
    uniform mesh within a factor 4^3)."""
    rng = np.random.default_rng(1)
    h = 1.0 / 151
    x = np.linspace(0.0, 1.0, 152)
    x[1:-1] += rng.uniform(-0.3 * h, 0.3 * h, 150)
    beam = HermiteBeam(x)
    f = _forces(beam, "pinned", beam.foundation(100.0), n=3)
    np.testing.assert_allclose(f, [100 / 9 + 9, 16 + 100 / 16, 25 + 4], rtol=1e-5)


def test_interpolation_and_sine_dofs():
    beam = HermiteBeam.uniform(50)
    q = beam.sine_dofs(3)
    x = np.linspace(0, 1, 101)
    np.testing.assert_allclose(beam.evaluate(q, x), np.sin(3 * np.pi * x), atol=1e-5)
    np.testing.assert_allclose(beam.evaluate(q, x, 1), 3 * np.pi * np.cos(3 * np.pi * x), atol=1e-3)
    # quadratic forms of the interpolant = continuum integrals
    assert abs(q @ beam.geometric_stiffness() @ q / ((3 * np.pi) ** 2 / 2) - 1) < 1e-5
    assert abs(q @ beam.mass() @ q - 0.5) < 1e-5


def test_two_planes_block_structure():
    beam = HermiteBeam.uniform(4)
    k2 = two_planes(beam.stiffness())
    assert k2.shape == (2 * beam.ndofs, 2 * beam.ndofs)
    assert abs(k2[: beam.ndofs, beam.ndofs:]).sum() == 0
    np.testing.assert_array_equal(two_plane_dofs([0, 8], beam.ndofs), [0, 8, 10, 18])


def test_invalid_input():
    with pytest.raises(ParameterError):
        HermiteBeam([0.0, 0.5, 0.4, 1.0])
    with pytest.raises(ParameterError):
        HermiteBeam([0.0, 0.5])
    with pytest.raises(ParameterError):
        HermiteBeam.uniform(0)
    with pytest.raises(ParameterError):
        HermiteBeam.uniform(4).constrained_dofs("hinged")
    with pytest.raises(ParameterError):
        HermiteBeam.uniform(4).evaluate(np.zeros(10), [1.5])
