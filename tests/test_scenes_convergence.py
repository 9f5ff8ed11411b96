"""Mesh convergence of each scene of issue 16 (docs/scenes.md): f_cr at three refinements of one mesh
family, the observed order and the Richardson-extrapolated error of the finest mesh (the off-axis rod,
the rectangular block, the concentric scene as the check of the procedure; two rods: see
:func:`test_two_rods_agree_across_the_family`).

The family refines the rod elements and the section together by one factor s (h = 1/s): rod elements
(= the matrix's axial layers) L / (18 s), elements around each hole 12 s, radial grading 2^(1/s) (so
~s times the radial layers), far-field size L / (9 s); s = 1, 4/3, 5/3 (18/12, 24/16 and 30/20 rod
elements / elements around: every count an integer; ~4.6x the dofs from the coarsest to the finest).
eta = 1e4 (critical n = 3), R = 1 cm sleeve, sliding ends, pinned.

Expected order (what the asserted band is derived from): the matrix is Q2 (degree-2 displacement,
mixed with its pressure), the rod Hermite cubic, the hole's geometry quadratic, and the buckling mode
smooth (a sine along x, a smooth dipole field in the section: no re-entrant corner; the sliding ends
and the pinned rod are a symmetric extension). A conforming eigenvalue error is the square of the
energy-norm error, O(h^(2 k)) with k = 2 for Q2 and for the cubic beam (linear curvature): p = 4.
Measured on the concentric scene against the harmonic model, each part alone: the axial part (rod
elements and axial layers, section fixed) converges from below at p = 4.1 (f -0.16 % at 9 elements:
the matrix's quadratic trace of the cubic rod), the section part (axial fixed at 36) from above at
p = 3.4-4.5 (+0.13 % at s = 1). Refined in one ratio from 9 rod elements the two nearly cancel and
the sequence is not monotone (two rods: 16.27342, 16.27444, 16.27287); from 18 the section's error
dominates 15 : 1 and the sum converges monotonically. The observed order is pre-asymptotic (the
radial layers round to integers and the grading is capped by the far-field size, so the section's h
does not scale exactly like 1/s): measured 3.1-3.3; [2.5, 5] allowed (p = 4 inside, 2 and 6 not).

The concentric scene is the check of the procedure itself: its extrapolated f must meet the harmonic
model's (an independent, exact-in-theta discretisation converged to 1e-6) within the extrapolation's
own error estimate.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.solve.case import BucklingCase, Geometry

ROD = RodSpec()
RADIUS_M = 0.01
ETA = 1e4
FACTORS = (1.0, 4.0 / 3.0, 5.0 / 3.0)  # refinement s of each level (h = 1/s)
ORDER_BAND = (2.5, 5.0)  # p = 4 expected, 3.1-3.3 measured (module docstring)
SCENES = {
    "concentric": dict(),
    "offset": dict(rod_offset_m=RADIUS_M / 4),
    "rectangle": dict(shape="block", block_half_width_m=1.5 * RADIUS_M, block_half_width_z_m=RADIUS_M),
}
#: the pair 10 a apart, in a 3 mm sleeve: its section (two O-grids, the rest triangulated by BAMG and
#: recombined) has ~3x the cells of a one-rod O-grid and no mirror reduction, so R = 1 cm at s = 5/3
#: (~320k dofs, > 10 GB) does not fit here; R = 3 mm: 55k, 122k, 235k dofs (6.9 GB)
PAIR = dict(radius_m=0.003, rod_positions_m=[[-5 * ROD.radius_m, 0.0], [5 * ROD.radius_m, 0.0]])


def level_spec(matrix: MatrixSpec, s: float):
    """The mesh of refinement s (module docstring)."""
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d

    h_rod, h_far = ROD.length_m / round(18 * s), ROD.length_m / round(9 * s)
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=h_rod, far_field_size_m=h_far, n_max=3,
                        elements_per_half_wavelength=3, grading=2.0 ** (1.0 / s),
                        elements_around_hole=int(round(12 * s)))


def f_cr(scene: dict, s: float) -> tuple[float, int]:
    """(f_cr, dofs) of the scene (MatrixSpec fields; R = 1 cm unless given) at refinement s."""
    import gc

    from fem_rodmatrix.fem.solid3d import Solid3DModel

    matrix = MatrixSpec(**{"radius_m": RADIUS_M, **scene})
    result = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix), level_spec(matrix, s)).solve(ETA, "pinned", n_modes=4)
    gc.collect()  # the model's factorisation before the next, larger one
    assert result.residual_max < 1e-8
    return result.f_cr, result.dofs


def observed_order(h, f) -> float:
    """p with (f_1 - f_2) / (f_2 - f_3) = (h_1^p - h_2^p) / (h_2^p - h_3^p) (f_i = f* + C h_i^p; any
    ratios h_1 > h_2 > h_3); the differences must be monotone (one sign)."""
    ratio = (f[0] - f[1]) / (f[1] - f[2])
    if not ratio > 0:
        raise AssertionError(f"f is not monotone in h: {f}")
    return brentq(lambda p: (h[0] ** p - h[1] ** p) / (h[1] ** p - h[2] ** p) - ratio, 0.2, 12.0)


def richardson(h, f, p: float) -> float:
    """f* from the two finest levels: f_3 + (f_3 - f_2) / ((h_2 / h_3)^p - 1)."""
    return f[2] + (f[2] - f[1]) / ((h[1] / h[2]) ** p - 1.0)


def test_observed_order_and_richardson_are_exact_on_a_model_sequence():
    """f = 2 + 3 h^4 - on the family's h: the order 4 and the limit 2 to round-off."""
    h = [1 / s for s in FACTORS]
    f = [2.0 + 3.0 * x**4 for x in h]
    p = observed_order(h, f)
    assert p == pytest.approx(4.0, abs=1e-8) and richardson(h, f, p) == pytest.approx(2.0, abs=1e-12)


@pytest.mark.slow
@pytest.mark.parametrize("scene", list(SCENES))
def test_scene_converges_at_the_expected_order(scene):
    """Observed order in ORDER_BAND; the finest mesh's Richardson-estimated error printed (and
    recorded in docs/scenes.md); the concentric scene's extrapolation meets the harmonic model within
    3x the difference between the extrapolation and the finest level (plus 1e-5 for the harmonic
    model's own error)."""
    h = [1 / s for s in FACTORS]
    runs = [f_cr(SCENES[scene], s) for s in FACTORS]
    f = [r[0] for r in runs]
    p = observed_order(h, f)
    limit = richardson(h, f, p)
    print(f"\n{scene}: dofs {[r[1] for r in runs]}, f_cr {[f'{x:.7f}' for x in f]}, observed order {p:.2f}, "
          f"Richardson f* = {limit:.7f}, finest error {f[2] / limit - 1:+.2e}, coarsest {f[0] / limit - 1:+.2e}")
    assert ORDER_BAND[0] <= p <= ORDER_BAND[1], (scene, p, f)
    if scene == "concentric":
        from fem_rodmatrix import models

        harmonic = models.prepare("axisym", Geometry(matrix=MatrixSpec(radius_m=RADIUS_M)),
                                  models.ModelOptions(level="fine")).solve(ETA, "pinned").f_cr
        print(f"concentric: harmonic (fine) {harmonic:.7f}, extrapolated {limit / harmonic - 1:+.2e} off, "
              f"finest {f[2] / harmonic - 1:+.2e}")
        assert abs(limit / harmonic - 1) < 3 * abs(f[2] / limit - 1) + 1e-5


@pytest.mark.slow
def test_two_rods_agree_across_the_family():
    """The pair 10 a apart (PAIR): no order is observable on this family: f_cr 23.76944, 23.76375,
    23.75823 (differences 5.7e-3 and 5.5e-3: (f_1 - f_2) / (f_2 - f_3) = 1.03, below even the p -> 0
    limit ln(4/3) / ln(5/4) = 1.29 of these h; the recombined BAMG quadrilaterals between the rods
    change irregularly from level to level). What holds: f falls monotonically (the section's error
    from above dominates, as for one rod) and the levels agree within 1e-3 (measured 4.7e-4 from the
    coarsest to the finest, ~2x the one-rod scenes' estimated error at the finest level)."""
    runs = [f_cr(PAIR, s) for s in FACTORS]
    f = [r[0] for r in runs]
    print(f"\ntwo rods (R = 3 mm): dofs {[r[1] for r in runs]}, f_cr {[f'{x:.7f}' for x in f]}, spread "
          f"{f[0] / f[2] - 1:.2e}")
    assert f[0] > f[1] > f[2], f
    assert f[0] / f[2] - 1 < 1e-3, f
