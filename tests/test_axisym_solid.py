"""The solid-rod reference of the harmonic model (fem.axisym_solid, issue 14): the bare rod against
the Timoshenko closed form (analytic.timoshenko) with its residual 3D error scaling as (n a / L)^2,
and the bonded rod against the independent solid-rod peer quoted in issue 14 (20-node hexahedra in
another FE code, mesh-converged to 2e-5)."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic.timoshenko import pinned_force
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.fem.axisym_solid import SolidRodHarmonic, SolidRodMesh
from fem_rodmatrix.rod.timoshenko import phi_total_solid_circle
from fem_rodmatrix.solve.case import Geometry

LENGTH_M = 0.1
#: issue 14: this tool's Euler-Bernoulli f_1..f_4 (harmonic, fine) and the peer's relative differences
ISSUE_EB = np.array([35.787, 36.532, 46.356, 51.345])
ISSUE_PEER = ISSUE_EB * (1 + np.array([-1.46, -1.31, -2.25, -3.22]) / 100)


def issue_geometry(radius_m: float = 1e-3) -> tuple[Geometry, float]:
    """Issue 14's case: L = 0.1 m, E_r = 1 GPa, nu_r = 0.3, R = 10 mm, nu_m = 0.45, E_m = 1e5 Pa,
    sleeve, sliding matrix ends; (geometry, eta)."""
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=radius_m, length_m=LENGTH_M, poisson=0.3)
    geometry = Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec(radius_m=0.01, poisson=0.45))
    return geometry, 1e5 * LENGTH_M ** 4 / rod.bending_stiffness_nm2


def _bare_deviation(slenderness: float) -> np.ndarray:
    """f_1, f_2 of the bare pinned solid rod over the Timoshenko closed form with the section term."""
    a = LENGTH_M / slenderness
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=a, length_m=LENGTH_M, poisson=0.3)
    geometry = Geometry(outer="sleeve", rod=rod, matrix=MatrixSpec(radius_m=2 * a, poisson=0.3))
    solid = SolidRodHarmonic(geometry, SolidRodMesh(n_x=40, n_rod=4, n_r=2)).solve(1e-9, "pinned", 2)
    beam = pinned_force([1, 2], phi_total_solid_circle(LENGTH_M, a, 0.3), 0.0, 0.25 / slenderness ** 2)
    return solid / beam - 1.0


def test_bare_pinned_solid_rod_is_timoshenko_up_to_second_order_3d_terms():
    """The bare pinned solid rod (matrix at eta = 1e-9: a sleeve of the rod's radius x 2 that holds
    nothing) against P of the Timoshenko rod with the tilting-section term: what is left is 3D, of
    order (n a / L)^2: measured 7.4e-4 / 2.8e-3 (n = 1 / 2) at L/a = 20, 1.9e-4 / 7.4e-4 at L/a = 40,
    i.e. 0.30 (n a/L)^2 and 0.28 (n a/L)^2, the ratio between the two slendernesses 3.9 / 3.7 (4
    for order 2). Mesh error: 3e-6 (n_x 40 vs 80). Without the section term the deviation would be
    -5e-3 / -1.8e-2 at L/a = 20."""
    coarse, fine = _bare_deviation(20.0), _bare_deviation(40.0)
    for n, (d20, d40) in enumerate(zip(coarse, fine), start=1):
        scale = (n / 20.0) ** 2
        assert 0.15 * scale < d20 < 0.5 * scale
        assert 3.2 < d20 / d40 < 4.8


def test_bonded_solid_rod_matches_the_independent_solid_peer():
    """Issue 14's clamped fat rod (L/a = 100, eta = 12732): f_1..f_4 of the solid-rod harmonic model
    (100 axial elements, 4 radial layers in the rod, 24 in the matrix) against the peer's solid-rod
    values (the tool's Euler-Bernoulli numbers times the issue's relative differences, rounded to
    1e-4): measured 1.7e-4, 6.5e-5, 2.0e-4, 2.9e-4 high, converging from above (at 200 x 8 x 48:
    7e-5, 3e-5, 3.7e-5, 1.5e-5); asserted 1e-3, 3x the largest."""
    geometry, eta = issue_geometry()
    f = SolidRodHarmonic(geometry, SolidRodMesh(n_x=100, n_rod=4, n_r=24)).solve(eta, "clamped", 4)
    np.testing.assert_allclose(f, ISSUE_PEER, rtol=1e-3)


@pytest.mark.slow
def test_solid_model_converges():
    """Mesh series 50 x 2 x 12, 100 x 4 x 24, 200 x 8 x 48 on the issue's case: successive changes of
    f_1 fall by 6.1x (observed order 2.6; asserted > 1.5), monotonically from above."""
    geometry, eta = issue_geometry()
    f = [SolidRodHarmonic(geometry, SolidRodMesh(n_x=50 * k, n_rod=2 * k, n_r=12 * k)).solve(eta, "clamped", 1)[0]
         for k in (1, 2, 4)]
    assert f[0] > f[1] > f[2]
    assert np.log2((f[0] - f[1]) / (f[1] - f[2])) > 1.5


@pytest.mark.slow
def test_timoshenko_rod_within_its_target_of_the_solid_rod():
    """Issue 14's verification on its case: the harmonic model with the Timoshenko rod (fine level)
    against the solid-rod model (100 x 4 x 24): measured -0.08, -0.04, -0.13, -0.20 % on f_1..f_4
    (the Euler-Bernoulli rod: +1.5 ... +3.3 %); asserted 0.3 % (the solid mesh's own error is
    +0.02 % on f_1, +0.03 % on f_4). Delta f / f_cr: 0.02268 against 0.02226 (+1.9 %; the issue's
    target of 1 % is NOT met at L/a = 100; the Euler-Bernoulli rod is -6.4 % off), asserted as the
    measured finding within 3 %."""
    from fem_rodmatrix import models

    geometry, eta = issue_geometry()
    solid = SolidRodHarmonic(geometry, SolidRodMesh(n_x=100, n_rod=4, n_r=24)).solve(eta, "clamped", 4)
    prepared = models.prepare("axisym", geometry, models.ModelOptions(level="fine", rod_theory="timoshenko"))
    result = prepared.solve(eta, "clamped", n_modes=4)
    timoshenko = np.array([m.f for m in result.modes][:4])
    np.testing.assert_allclose(timoshenko, solid, rtol=3e-3)
    gap_ratio = (timoshenko[1] - timoshenko[0]) / timoshenko[0] / ((solid[1] - solid[0]) / solid[0])
    assert abs(gap_ratio - 1.0) < 0.03


def test_solid_result_labels_modes_like_the_beam_model():
    """The solid model's BucklingResult on issue 14's case: its f are solve()'s, its modes carry the
    symmetries of the Timoshenko harmonic model's modes in the same order and the same half-wave
    counts where the label is clear (purity > 0.5 in both: measured 4, 5, -, 6; the third clamped mode
    is a mix, purity 0.40, labelled 7 here and 3 by the beam model), all local in the sleeve; with a
    free outer surface the lowest modes are global (the matrix column bends with the rod), as the
    beam models classify them."""
    from fem_rodmatrix import models

    geometry, eta = issue_geometry()
    solid = SolidRodHarmonic(geometry, SolidRodMesh(n_x=50, n_rod=2, n_r=12))
    result = solid.result(eta, "clamped", 4)
    np.testing.assert_allclose(result.f, solid.solve(eta, "clamped", 4), rtol=1e-12)
    beam = models.prepare("axisym", geometry, models.ModelOptions(level="coarse", rod_theory="timoshenko"))
    expected = beam.solve(eta, "clamped", n_modes=4).modes[:4]
    assert [m.symmetry for m in result.modes] == [m.symmetry for m in expected]
    clear = [(m.n, e.n) for m, e in zip(result.modes, expected) if min(m.purity, e.purity) > 0.5]
    assert len(clear) >= 3 and all(a == b for a, b in clear)
    assert {m.kind for m in result.modes} == {"local"} and result.residual_max < 1e-8
    free = geometry.__class__(outer="free", matrix_ends="sliding", rod=geometry.rod, matrix=geometry.matrix)
    lowest = SolidRodHarmonic(free, SolidRodMesh(n_x=50, n_rod=2, n_r=12)).result(eta, "clamped", 2).modes[0]
    assert lowest.kind == "global" and lowest.participation > 0.5


def test_buckle_coupling_solid_on_the_command_line(capsys):
    """``buckle --coupling solid``: the solid-rod reference through the CLI gives the model's own f
    (the same mesh: 50 axial, 12 radial, 2 rod layers from a/L = 0.01) and says so in its JSON."""
    import json

    from fem_rodmatrix.cli import main

    geometry, eta = issue_geometry()
    argv = ["-q", "buckle", "--eta", f"{eta!r}", "--ends", "clamped", "--coupling", "solid", "--n-x", "50",
            "--n-r", "12", "--modes", "4", "--json", "--rod-youngs-modulus-pa", "1e9", "--rod-radius-m", "1e-3",
            "--length-m", "0.1", "--rod-poisson", "0.3", "--matrix-radius-m", "0.01", "--matrix-poisson", "0.45"]
    assert main(argv) == 0
    out = json.loads(capsys.readouterr().out)
    direct = SolidRodHarmonic(geometry, SolidRodMesh(n_x=50, n_rod=2, n_r=12)).solve(eta, "clamped", 4)
    assert out["coupling"] == "solid" and out["mesh"]["rod_theory"] == "solid"
    np.testing.assert_allclose([m["f"] for m in out["modes"]], direct, rtol=1e-10)
