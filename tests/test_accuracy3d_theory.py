"""--accuracy on the 3D model picks the rod theory (issue 14): the Timoshenko rod where the Euler-Bernoulli
rod's own error takes more than a third of the request (solve/accuracy3d.py, "the rule"), and the model
so chosen delivers the request against independent references: issue 14's solid-rod peer (clamped) and
the harmonic model's Timoshenko rod on a fine meridian mesh (an independent FE discretisation of the
same Timoshenko problem on the concentric cylinder)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from fem_rodmatrix import models
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.accuracy3d import accuracy_warnings_3d, choose_3d
from fem_rodmatrix.solve.accuracy3d_choice import choose_model
from fem_rodmatrix.solve.case import Geometry

ETA = 12732.0  # issue 14's eta (E_m = 1e5 Pa, E_r = 1e9 Pa, nu_m = 0.45, L/a = 100)
FAT_ROD = RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1, poisson=0.3)  # L/a = 100
FAT_MATRIX = dict(radius_m=0.01, poisson=0.45)
FAT = Geometry(outer="sleeve", rod=FAT_ROD, matrix=MatrixSpec(**FAT_MATRIX))
FAT_OFFSET = Geometry(outer="sleeve", rod=FAT_ROD, matrix=MatrixSpec(rod_offset_m=0.0025, **FAT_MATRIX))  # e = R/4
L200_OFFSET = Geometry(outer="sleeve", rod=RodSpec(youngs_modulus_pa=1e9, radius_m=5e-4, length_m=0.1, poisson=0.3),
                       matrix=MatrixSpec(rod_offset_m=0.0025, **FAT_MATRIX))
WIRE_OFFSET = Geometry(outer="sleeve", matrix=MatrixSpec(radius_m=0.01, rod_offset_m=0.0025))  # the paper's wire
#: issue 14's solid-rod peer (20-node hexahedra bonded to the matrix, mesh-converged to 2e-5), clamped, eta =
#: 12732, sleeve, sliding matrix ends: f_1, f_2 (docs/rod_theory.md section 9.1, 35.264 36.053; 5 digits)
PEER_CLAMPED = np.array([35.264, 36.053])


def _solve_chosen(choice, geometry, ends, n_modes=2):
    """f of the lowest modes of the 3D model prepared as the choice says (mesh_spec and rod theory)."""
    prepared = models.prepare("3d", geometry, choice.model_options())
    result = prepared.solve(ETA, ends, n_modes=n_modes)
    assert dict(result.mesh)["rod_theory"] == choice.rod_theory
    return np.array([m.f for m in result.modes][:2])


def _harmonic_timoshenko(ends, n_x, n_r):
    """f_1, f_2 of the harmonic model's Timoshenko rod on the concentric fat-rod scene."""
    options = models.ModelOptions(n_x=n_x, n_r=n_r, rod_theory="timoshenko")
    return np.array([m.f for m in models.prepare("axisym", FAT, options).solve(ETA, ends, n_modes=2).modes][:2])


# -- (1) which rod theory -------------------------------------------------------------------------------
def test_fat_rod_switches_to_timoshenko_where_euler_bernoulli_cannot_meet_the_request():
    """L/a = 100, off-axis (so the 3D model is chosen), 1e-3: e_EB = 9.8e-3 (pinned) / 1.9e-2 (clamped),
    ten times the request, so the Euler-Bernoulli-only rule (rod_theory="euler-bernoulli", the choice
    before this change) has no mesh that meets it (its estimate stays >= e_EB, warned); the Timoshenko
    rod meets it (pinned: 41 rod elements, 20 around, estimate 9.85e-4)."""
    choice = choose_model(FAT_OFFSET, ETA, "pinned", 1e-3)
    eb_only = choose_3d(FAT_OFFSET, ETA, "pinned", 1e-3, rod_theory="euler-bernoulli")
    assert choice.model == "3d" and choice.rod_theory == "timoshenko" and choice.estimate <= 1e-3
    assert eb_only.rod_theory == "euler-bernoulli" and eb_only.estimate > 9 * 1e-3
    assert accuracy_warnings_3d(choice, 1e-3) == () and len(accuracy_warnings_3d(eb_only, 1e-3)) == 1
    # the residual the choice books is the harmonic choice's 0.3 (m a/L)^2, m = n = 4 (pinned): 4.8e-4
    assert choice.estimate_rod_theory == pytest.approx(0.3 * (4 * 0.01) ** 2, rel=1e-12)
    assert choice.estimate_euler_bernoulli > 10 * choice.estimate_rod_theory


@pytest.mark.parametrize("ends,dofs", [("pinned", (22032, 25704)), ("clamped", (25704, 29376))])
def test_timoshenko_is_the_cheaper_way_where_both_rods_meet_the_request(ends, dofs):
    """L/a = 200 off-axis at 5e-3: e_EB = 2.65e-3 / 2.45e-3 is above a third of the request, so the
    Timoshenko rod is chosen; both rods meet 5e-3 (EB estimate 4.9e-3 / 4.7e-3), the Timoshenko one with
    fewer estimated dofs (the values, from solve/accuracy3d.py's estimate, pinned here so that a change
    of the rule shows)."""
    choice = choose_3d(L200_OFFSET, ETA, ends, 5e-3)
    eb_only = choose_3d(L200_OFFSET, ETA, ends, 5e-3, rod_theory="euler-bernoulli")
    assert choice.rod_theory == "timoshenko" and choice.estimate <= 5e-3 and eb_only.estimate <= 5e-3
    assert (choice.dofs_estimate, eb_only.dofs_estimate) == dofs
    assert choice.n_axial < eb_only.n_axial


@pytest.mark.parametrize("eta,ends,rel", [(1e5, "pinned", 1e-3), (1e5, "clamped", 1e-3), (1e4, "pinned", 1e-2)])
def test_the_papers_wire_keeps_euler_bernoulli(eta, ends, rel):
    """The paper's wire (default RodSpec, L/a = 956): e_EB = 2.6e-4 at eta = 1e5, within a third of 1e-3,
    so its 3D choices are those calibrated before the switch (the same mesh as the EB-only rule)."""
    choice = choose_3d(WIRE_OFFSET, eta, ends, rel)
    assert choice.rod_theory == "euler-bernoulli" and choice.estimate_rod_element == 0.0
    assert choice == choose_3d(WIRE_OFFSET, eta, ends, rel, rod_theory="euler-bernoulli")
    assert choice.estimate_rod_theory <= rel / 3


def test_where_no_beam_theory_reaches_the_request_the_warning_names_the_solid_rod():
    """Clamped fat rod at 1e-3: the Timoshenko residual 0.3 (5 a/L)^2 = 7.5e-4 is above half the request;
    the Timoshenko rod is kept (its total 1.35e-3 against the EB rod's 1.9e-2) and warned."""
    choice = choose_3d(FAT_OFFSET, ETA, "clamped", 1e-3)
    (line,) = accuracy_warnings_3d(choice, 1e-3)
    assert choice.rod_theory == "timoshenko" and choice.theory_half_waves == 5
    assert choice.estimate_rod_theory == pytest.approx(7.5e-4, rel=1e-12) and 1e-3 < choice.estimate < 2e-3
    assert "\n" not in line and "Timoshenko" in line and "--coupling solid" in line


def test_bad_rod_theory_is_refused():
    with pytest.raises(ParameterError) as err:
        choose_3d(FAT_OFFSET, ETA, "pinned", 1e-3, rod_theory="reissner")
    assert err.value.parameter == "rod_theory"


# -- (3) deterministic and documented ---------------------------------------------------------------------
def test_choice_is_deterministic_and_documented_in_as_dict():
    first, second = (choose_3d(FAT_OFFSET, ETA, "clamped", 3e-3) for _ in range(2))
    assert first == second and first.as_dict() == second.as_dict()
    d = json.loads(json.dumps(first.as_dict()))
    assert d["rod_theory"] == "timoshenko" and d["model"] == "3d" and d["theory_half_waves"] == 5
    terms = ("estimate_axial", "estimate_rod_element", "estimate_around", "estimate_radial")
    assert d["estimate_mesh"] == pytest.approx(sum(d[k] for k in terms) + 3e-5, rel=2e-3)  # 3e-5: FLOOR
    assert d["estimate"] == pytest.approx(d["estimate_mesh"] + d["estimate_rod_theory"], rel=2e-3)  # 3 digits
    assert d["estimate_euler_bernoulli"] > d["estimate"]
    options = first.model_options()
    assert options.rod_theory == "timoshenko" and options.mesh_spec == first.mesh_spec


# -- (2) delivered accuracy ---------------------------------------------------------------------------------
def test_clamped_fat_rod_delivers_the_request_against_the_solid_rod_peer():
    """Concentric fat rod with model="3d", clamped, 3e-3: Timoshenko, 34 rod elements, 12 around, q = 1.65
    (16.8k dofs on the quarter, ~1.5 s). Against the solid-rod peer (the truth the estimate's total is
    about): measured -9.4e-5 / +2.6e-4 on f_1, f_2, estimate 2.96e-3 (11x). Against the harmonic
    Timoshenko rod (96 x 24, within 1.6e-5 of 384 x 48: 35.24138 36.04072): +5.3e-4 / +5.8e-4, within the
    mesh estimate 2.2e-3 (3.8x; the mesh's own error, the theory's residual being the same rod)."""
    choice = choose_model(FAT, ETA, "clamped", 3e-3, model="3d")
    assert choice.model == "3d" and choice.rod_theory == "timoshenko"
    f = _solve_chosen(choice, FAT, "clamped")
    assert np.max(np.abs(f / PEER_CLAMPED - 1)) <= choice.estimate <= 3e-3
    harmonic = _harmonic_timoshenko("clamped", 96, 24)
    assert np.max(np.abs(f / harmonic - 1)) + 2e-5 <= choice.estimate_mesh  # 2e-5: the reference's own error


def test_pinned_fat_rod_delivers_the_request_against_the_harmonic_timoshenko_rod():
    """Concentric fat rod with model="3d", pinned, 1e-3: Timoshenko, 41 rod elements, 20 around, q = 1.35
    (48.8k dofs on the quarter, ~7 s at load 3). Against the harmonic Timoshenko rod at 192 x 32 (within
    2e-6 / 5e-6 of 384 x 48: 31.57858 34.50058): measured +1.1e-4 / +1.9e-4, within the mesh estimate
    5.05e-4 (2.6x); with the Timoshenko residual booked (4.8e-4) the total is within 1e-3. No solid-rod
    peer exists for pinned ends."""
    choice = choose_model(FAT, ETA, "pinned", 1e-3, model="3d")
    assert choice.rod_theory == "timoshenko"
    f = _solve_chosen(choice, FAT, "pinned")
    error = np.max(np.abs(f / _harmonic_timoshenko("pinned", 192, 32) - 1))
    assert error + 1e-5 <= choice.estimate_mesh and error + choice.estimate_rod_theory <= 1e-3


@pytest.mark.slow
def test_clamped_fat_rod_at_1e_3_is_within_the_request_of_the_peer_though_warned():
    """Clamped, 1e-3 (warned: the residual estimate 7.5e-4 is above half of it): 51 rod elements, 28
    around, q = 1.3 (102k dofs on the quarter, ~19 s). Measured against the peer -5.4e-4 / -2.5e-4, within
    the request (the residual is 6.3e-4 measured, 7.5e-4 estimated) and within the total estimate 1.35e-3."""
    choice = choose_model(FAT, ETA, "clamped", 1e-3, model="3d")
    f = _solve_chosen(choice, FAT, "clamped")
    error = np.max(np.abs(f / PEER_CLAMPED - 1))
    assert choice.rod_theory == "timoshenko" and error <= 1e-3 < choice.estimate


def test_summary_line_names_the_rod_theory_and_its_shear_term():
    from fem_rodmatrix.solve.accuracy3d_choice import choice_summary

    for geometry, theory in ((FAT_OFFSET, "timoshenko rod"), (WIRE_OFFSET, "euler-bernoulli rod")):
        choice = choose_model(geometry, 1e5 if geometry is WIRE_OFFSET else ETA, "pinned", 1e-3)
        line = choice_summary(choice, 1e-3)
        assert "\n" not in line and theory in line and ("+ shear" in line) == (choice.rod_theory == "timoshenko")


def test_the_papers_wire_switches_below_three_times_its_euler_bernoulli_error():
    """The paper's wire, concentric with model="3d", eta = 1e5 pinned, 3e-4: e_EB = 2.6e-4 is above a third
    of it, so the Timoshenko rod (residual 1.2e-5) with 32 rod elements, 24 around, q = 1.5 (254.6k
    estimated dofs on the full model, ~7 s on the quarter) where the Euler-Bernoulli-only rule took 38 x 28,
    q = 1.4 (434k) and still missed the request (estimate 4.1e-4, warned). Delivered against the analytic
    exact-finite Timoshenko reference (the harmonic Timoshenko rod on the fat rod agrees with it to 2e-6):
    +5.5e-5 / +7.8e-5, within the mesh estimate 2.8e-4 (3.6x)."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum

    wire = Geometry(outer="sleeve")
    choice = choose_model(wire, 1e5, "pinned", 3e-4, model="3d")
    eb_only = choose_3d(wire, 1e5, "pinned", 3e-4, rod_theory="euler-bernoulli")
    assert choice.rod_theory == "timoshenko" and choice.dofs_estimate < eb_only.dofs_estimate
    assert choice.estimate <= 3e-4 < eb_only.estimate
    result = models.prepare("3d", wire, choice.model_options()).solve(1e5, "pinned", n_modes=2)
    f = np.array([m.f for m in result.modes][:2])
    exact, _ = winkler_spectrum(1e5, "pinned", wire.rod, wire.matrix, "exact-finite", "sleeve", n_modes=2,
                                rod_theory="timoshenko")
    error = np.max(np.abs(f / np.sort(exact.forces[:2]) - 1))
    assert error <= choice.estimate_mesh and error + choice.estimate_rod_theory <= 3e-4
