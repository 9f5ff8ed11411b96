"""Issue 11 section 3: the error estimate covers the matrix gap R - a (and says where it was not
fitted); derived SI quantities never overflow into the output.

The gap term of :mod:`fem_rodmatrix.solve.resolution` was fitted on the harmonic model against the
exact sliding-end reference (``benchmarks/bench_resolution_gap.py``, docs/resolution.md "Matrix gap").
FE values here are deterministic to far below the asserted margins (direct solves of small systems).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from fem_rodmatrix.analytic.reference import winkler_spectrum
from fem_rodmatrix.config import MatrixSpec, RodSpec, eta_from_matrix_modulus, matrix_youngs_modulus_pa
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve import resolution
from fem_rodmatrix.solve.case import BucklingCase

A = 101.5e-6  # the paper's rod radius, m

#: measured harmonic-model errors |f_cr / exact - 1| (x = rod elements per half-wave, t = (R - a) n / L,
#: the gap in half-wavelengths), from the benchmark table: a/L, gap (R-a)/a, eta, n_x -> x, t, error
MEASURED = [
    (1.046e-3, 0.02, 1e3, 48, 3.20, 3.2e-4, 1.553e-3),   # the issue's example (estimate was 1.8e-4)
    (1.046e-3, 0.01, 1e5, 96, 1.63, 6.1e-4, 2.698e-2),
    (1.046e-3, 0.1, 1e5, 96, 2.91, 3.4e-3, 1.93e-3),
    (1.046e-3, 0.3, 1e5, 96, 4.17, 7.2e-3, 4.31e-4),
    (1.046e-3, 1.0, 1e5, 48, 3.43, 1.46e-2, 8.60e-4),
    (1.046e-3, 1.0, 1e7, 96, 2.18, 4.6e-2, 6.02e-3),
    (1.046e-3, 10.0, 1e7, 48, 2.09, 0.241, 2.81e-3),
    (1e-2, 1.0, 1e7, 48, 1.66, 0.29, 6.60e-3),
    (1e-2, 10.0, 1e7, 48, 2.18, 2.2, 1.13e-3),
]


@pytest.mark.parametrize("a_l,gap,eta,n_x,x,t,measured", MEASURED)
def test_gap_estimate_bounds_the_measured_errors(a_l, gap, eta, n_x, x, t, measured):
    """Honest (>= measured) and not absurd (<= 6x measured; 1.2x-5.3x over the 52 fitted solves with
    errors > 1e-4)."""
    est = resolution.estimated_error(x, gap_half_waves=t)
    assert measured < est < 6 * measured, (x, t, est, measured)


def test_gap_term_vanishes_for_a_thick_matrix():
    """The paper's matrix (R - a = 5 elements at 48 along the rod): the fitted x^-6.3 rule is kept."""
    x, t = 2.53, (0.01 - A) / 0.097 * 18
    assert resolution.gap_error(x, t) < 0.1 * resolution.estimated_error(x)


def _solve(gap_over_a, eta, **mesh):
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

    matrix = MatrixSpec(A * (1 + gap_over_a))
    case = BucklingCase(eta, matrix=matrix)
    res = AxisymModel(case, MeridianMeshSpec(**mesh)).solve(eta, "pinned", 4)
    exact = winkler_spectrum(eta, "pinned", case.rod, matrix, "exact-finite", "sleeve", "per-mode", 4)[0].f_cr
    return res, res.f_cr / exact - 1


def test_thin_gap_of_the_issue_now_warns_and_the_estimate_bounds_the_error():
    """R/a = 1.02, eta = 1e3, default mesh: -0.155 % against the exact 471.103 while the estimate
    said 0.018 % and nothing warned; now the estimate (0.26 %) is above the error and it warns."""
    res, err = _solve(0.02, 1e3)
    est = dict(res.mesh)["resolution_error_estimate"]
    assert -2e-3 < err < -1e-3  # measured -1.553e-3 (a property of the discretisation, not of rounding)
    assert abs(err) < est < 4 * abs(err)
    assert any(w.startswith("under-resolved") and "thin matrix gap" in w for w in res.warnings), res.warnings


def test_thin_gap_resolved_on_the_suggested_mesh():
    """The size the warning suggests brings the error below the 0.1 % target without a warning."""
    res, _ = _solve(0.02, 1e3)
    size = float(res.warnings[0].split("rod_element_size_m <= ")[1].split(" m")[0])
    fine, err = _solve(0.02, 1e3, rod_element_size_m=size)
    assert not [w for w in fine.warnings if w.startswith("under-resolved")], fine.warnings
    assert abs(err) < resolution.WARN_ERROR, err


def test_outside_the_fitted_range_is_said_and_the_estimate_scaled():
    rod = RodSpec()
    inside = BucklingCase(1e5, rod=rod, matrix=MatrixSpec(0.01, 0.495))
    assert resolution.outside_fitted_range(inside, 1e5) == ()
    auxetic = BucklingCase(1e5, rod=rod, matrix=MatrixSpec(0.01, -0.5))
    notes = resolution.outside_fitted_range(auxetic, 1e5)
    assert len(notes) == 1 and "matrix_poisson" in notes[0] and "fitted" in notes[0]
    assert resolution.outside_fitted_range(inside, 1e12) == ()  # measured honest up to eta = 1e12
    fat = BucklingCase(1e5, rod=RodSpec(radius_m=0.097 / 10), matrix=MatrixSpec(0.0194))
    assert "slenderness" in resolution.outside_fitted_range(fat, 1e5)[0]
    plain = resolution.check_resolution([1 / 48], [12])
    scaled = resolution.check_resolution([1 / 48], [12], safety=resolution.OUTSIDE_FIT_FACTOR)
    assert scaled.estimated_error == pytest.approx(4 * plain.estimated_error)
    assert scaled.required_elements > plain.required_elements


def test_thick_rod_radial_term():
    """a/L = 0.1, n = 5, R/a = 31, n_r = 24: 1.1e-4 measured (the (ln rho)^4 rule alone: 6.3e-6)."""
    err, _ = resolution.check_radial_resolution(24, 31.0, half_wave_count=5, a_over_l=0.1)
    assert 1.1e-4 < err < 4 * 1.1e-4
    thin, _ = resolution.check_radial_resolution(24, 31.0)
    assert thin == pytest.approx(0.015 * (math.log(31.0) / 24) ** 4)
    with pytest.raises(ParameterError, match="n_r") as info:
        resolution.check_radial_resolution(6, 31.0, half_wave_count=5, a_over_l=0.1)
    need = int(str(info.value).split(">= ")[1].split(" ")[0])
    assert resolution.radial_error(need, 31.0, 5 * math.pi * 0.1) <= resolution.WARN_ERROR
    assert resolution.radial_error(need - 1, 31.0, 5 * math.pi * 0.1) > resolution.WARN_ERROR


# ---------------------------------------------------------------------- derived SI quantities
@pytest.mark.parametrize("kwargs,parameter", [
    (dict(youngs_modulus_pa=1e308, radius_m=0.009), "rod_youngs_modulus_pa"),
    (dict(youngs_modulus_pa=1e-310), "rod_youngs_modulus_pa"),
    (dict(youngs_modulus_pa=1e-200), "rod_youngs_modulus_pa"),
    (dict(length_m=1e40, radius_m=1e36), "rod_radius_m"),
])
def test_rod_scales_that_overflow_or_underflow_are_refused(kwargs, parameter):
    with pytest.raises(ParameterError) as info:
        RodSpec(**kwargs)
    assert info.value.parameter == parameter


def test_modulus_conversions_refuse_unrepresentable_results():
    rod = RodSpec()
    assert eta_from_matrix_modulus(0.0, rod) == 0.0
    assert eta_from_matrix_modulus(matrix_youngs_modulus_pa(1e5, rod), rod) == pytest.approx(1e5)
    for e_m in (1e-310, 1e300):
        with pytest.raises(ParameterError) as info:
            eta_from_matrix_modulus(e_m, rod)
        assert info.value.parameter == "matrix_youngs_modulus_pa"
    with pytest.raises(ParameterError) as info:
        matrix_youngs_modulus_pa(1e-320, rod)
    assert info.value.parameter == "eta"


def test_json_of_a_result_never_holds_infinity():
    from dataclasses import replace

    from fem_rodmatrix.result import BucklingResult, FoundationStiffness, ModeRecord

    res = BucklingResult(model="axisym", coupling="surface", eta=1e5, ends="pinned", outer="sleeve",
                         matrix_ends="sliding", modes=(ModeRecord(60.0, 6, "yz", "local"),
                                                       ModeRecord(61.0, 7, "yz", "local")),
                         dofs=10, wall_time_s=0.1, residual_max=1e-15)
    res = replace(res, k_eff=(FoundationStiffness(1, math.inf, 1.0, 2.0),))
    text = res.dumps()  # allow_nan=False: raises if anything non-finite were left
    data = json.loads(text)
    assert data["k_eff"][0]["k"] is None and data["k_eff"][0]["K_n_per_m2"] is None
    assert any("non-finite" in w and "k_eff[0].k" in w for w in data["warnings"]), data["warnings"]
    assert np.isfinite(data["f_cr"])
