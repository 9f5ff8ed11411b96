"""``buckle --coupling solid --matrix-length-m``: the short rod of issue 16 through the command line.

The wiring is checked against two independent routes: a rod spanning the matrix, loaded by the
platens, must be the solid-rod reference loaded by a uniform pre-stress (same mesh; the short-rod
model's own test finds them equal to 2e-11), and an embedded rod must give the API's result for the
mesh the options describe. Refusals are in tests/test_bad_input.py."""

from __future__ import annotations

import pytest

from fem_rodmatrix.config import RodPlacement
from fem_rodmatrix.solve.case import BucklingCase
from helpers import cli_json

COMMON = ["buckle", "--coupling", "solid", "--eta", "1e4", "--level", "coarse", "--modes", "3", "--json"]


def test_a_spanning_rod_is_the_solid_rod_reference(capsys):
    uniform = cli_json(capsys, COMMON)
    spanning = cli_json(capsys, [*COMMON, "--matrix-length-m", "0.097"])  # the rod's default length
    f_uniform = [m["f"] for m in uniform["modes"]]
    f_spanning = [m["f"] for m in spanning["modes"]]
    # same mesh, same physics: only the route to the pre-stress differs (2e-11 in tests/test_short_rod.py,
    # same eigensolve). Here two separate shift-and-invert solves stop at relative residuals ~1e-6
    # (residual_max of both results) and differ by up to 1.2e-8; 1e-6 is the eigensolves' own bound.
    # A wiring error (another mesh, eta, placement) moves f by > 1e-3.
    assert f_spanning == pytest.approx(f_uniform, rel=1e-6)
    # a spanning rod is strained like the platens: N = E_r A eps, up to the sleeved matrix's hold on the
    # rod's Poisson expansion (measured 1.9e-7 here); an embedded rod is far below 1 (test below)
    assert spanning["short_rod"]["transfer_efficiency"] == pytest.approx(1.0, abs=1e-5)


def test_an_embedded_rod_is_the_apis_result(capsys):
    from fem_rodmatrix.config import DEFAULT_END_SIZE_OVER_A
    from fem_rodmatrix.fem.axisym_short import ShortRodMesh, solve_short_rod
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

    out = cli_json(capsys, [*COMMON, "--matrix-length-m", "0.12", "--rod-start-m", "0.01"])
    case = BucklingCase(eta=1e4)
    n_x, n_r = MeridianMeshSpec(level="coarse").counts(case.rod.length_m)
    mesh = ShortRodMesh.graded(case.geometry.a_over_l, n_x=n_x, n_rod=max(2, round(4 * n_x * case.rod.radius_m
                                                                                      / case.rod.length_m)),
                               n_r=n_r, end_size_over_a=DEFAULT_END_SIZE_OVER_A)
    api = solve_short_rod(case.geometry, RodPlacement(0.12, 0.01), 1e4, "pinned", mesh, 3)
    assert out["short_rod"]["rod_start_m"] == pytest.approx(0.01, rel=1e-12)
    # two shift-and-invert eigensolves, each to a relative residual ~1e-6 (measured 5e-9 apart)
    assert out["short_rod"]["critical_strain"] == pytest.approx(api.critical_strain, rel=1e-6)
    # an embedded rod carries less than a rod strained like the platens (shear lag)
    assert 0.0 < out["short_rod"]["transfer_efficiency"] < 1.0
