"""The Timoshenko rod in the harmonic model (issue 14; docs/rod_theory.md section 5).

(a) bare rod against the closed forms, (b) the paper's slender rod, (c) issue 14's thick clamped rod
against the solid-rod peer. Fast (coarse meridian meshes)."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic import timoshenko as closed
from fem_rodmatrix.cli import main
from fem_rodmatrix.config import MatrixSpec, RodSpec, eta_from_matrix_modulus
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym import prepare_model
from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
from fem_rodmatrix.models import ModelOptions, check_options
from fem_rodmatrix.rod.timoshenko import phi_total_solid_circle
from fem_rodmatrix.solve.case import Geometry

#: issue 14's solid-rod peer, relative to the Euler-Bernoulli rod, f_1..f_4 (clamped, L/a = 100)
PEER_SHIFT = np.array([-1.46, -1.31, -2.25, -3.22]) / 100


def forces(model, eta, ends, n=4):
    result = model.solve(eta, ends, n)
    return np.array([m.f for m in result.modes[:n]]), result


@pytest.fixture(scope="module")
def thick_rod_model():
    """L/a = 20 bare-rod geometry (the matrix is there but eta = 0)."""
    g = Geometry(rod=RodSpec(1e9, 5e-3, 0.1, 0.3), matrix=MatrixSpec(0.02, 0.45))
    return prepare_model(g, MeridianMeshSpec(n_x=80, n_r=4), rod_theory="timoshenko")


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_bare_rod_matches_closed_form(thick_rod_model, ends):
    phi, g2 = phi_total_solid_circle(0.1, 5e-3, 0.3), (5e-3 / 0.1) ** 2 / 4
    f, result = forces(thick_rod_model, 0.0, ends)
    ref = closed.pinned_force(np.arange(1, 5), phi, 0.0, g2) if ends == "pinned" else closed.clamped_forces(phi, g2, 4)
    # measured 3.3e-4 (pinned) / 5.9e-4 (clamped) at 80 elements, order 2 (1.3e-3 / 2.4e-3 at 40)
    assert np.max(np.abs(f / ref - 1)) < 1e-3
    assert result.residual_max < 1e-12
    eb = closed.pinned_force(np.arange(1, 5), 0.0) if ends == "pinned" else closed.clamped_forces(0.0, 0.0, 4)
    assert np.all(f < eb * (1 - 0.01))  # the shear and section softening is resolved, not lost


def test_paper_rod_is_euler_bernoulli_to_its_slenderness():
    """L/a = 956, eta = 1e5: Timoshenko below Euler-Bernoulli by ~1e-4 (the phi (n pi)^2 and
    (a/L)^2 (n pi)^2 / 4 terms of the critical n ~ 6 modes; docs/rod_theory.md section 3 table: -0.026 %)."""
    g, spec = Geometry(), MeridianMeshSpec(level="coarse")
    f_eb, _ = forces(prepare_model(g, spec), 1e5, "pinned")
    f_t, result = forces(prepare_model(g, spec, rod_theory="timoshenko"), 1e5, "pinned")
    rel = f_t / f_eb - 1
    assert np.all(rel < 0) and np.all(rel > -6e-4), rel  # measured -2.5e-4 .. -0.7e-4
    assert result.residual_max < 1e-12


def test_thick_clamped_rod_against_solid_peer():
    """Issue 14's table case (eta = 12732, sleeve, sliding ends): shifts -1.5 .. -3.4 %, within
    0.15 points of the solid-rod peer on the coarse mesh."""
    rod = RodSpec(1e9, 1e-3, 0.1, 0.3)
    g, spec = Geometry(rod=rod, matrix=MatrixSpec(0.01, 0.45)), MeridianMeshSpec(level="coarse")
    eta = eta_from_matrix_modulus(1e5, rod)
    f_eb, r_eb = forces(prepare_model(g, spec), eta, "clamped")
    f_t, r_t = forces(prepare_model(g, spec, rod_theory="timoshenko"), eta, "clamped")
    rel = f_t / f_eb - 1
    assert np.all(rel < -0.01) and np.all(rel > -0.036), rel
    assert np.max(np.abs((1 + rel) / (1 + PEER_SHIFT) - 1)) < 5e-3
    assert r_t.delta_f_over_f_cr > r_eb.delta_f_over_f_cr


def test_euler_bernoulli_default_unchanged():
    g, spec = Geometry(), MeridianMeshSpec(level="coarse")
    a = prepare_model(g, spec).solve(1e5, "pinned", 4)
    b = prepare_model(g, spec, rod_theory="euler-bernoulli").solve(1e5, "pinned", 4)
    assert [m.f for m in a.modes] == [m.f for m in b.modes]


def test_bad_values_are_one_line_parameter_errors():
    with pytest.raises(ParameterError, match="rod_poisson"):
        RodSpec(poisson=0.6)
    with pytest.raises(ParameterError, match="rod_poisson"):
        RodSpec(poisson=-1.0)
    with pytest.raises(ParameterError, match="rod_poisson"):
        RodSpec(poisson=float("nan"))
    assert RodSpec(poisson=0.5).poisson == 0.5
    with pytest.raises(ParameterError, match="rod_theory"):
        prepare_model(Geometry(), MeridianMeshSpec(level="coarse"), rod_theory="reissner")
    check_options("3d", ModelOptions(rod_theory="timoshenko"))  # the 3D model has it too (docs/rod_theory.md 9)


@pytest.mark.parametrize("argv", [["--rod-theory", "reissner"], ["--rod-poisson", "0.7"]])
def test_cli_refuses(argv, capsys):
    assert main(["buckle", "--eta", "1e5", "--level", "coarse", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("rod_theory" in err[0] or "rod_poisson" in err[0]), err


def test_cli_timoshenko_runs(capsys):
    assert main(["-q", "buckle", "--eta", "1e5", "--level", "coarse", "--rod-theory", "timoshenko", "--json"]) == 0


def test_full_solver_and_ritz_basis_agree():
    """The full pencil (SLEPc shift-and-invert at 0, K_G singular on psi is harmless there) and a
    Ritz basis of bare Timoshenko modes give the condensed forces."""
    from fem_rodmatrix.core import PreparedModel
    from fem_rodmatrix.fem.axisym import AxisymDiscretisation

    rod = RodSpec(1e9, 1e-3, 0.1, 0.3)
    g, spec = Geometry(rod=rod, matrix=MatrixSpec(0.01, 0.45)), MeridianMeshSpec(level="coarse")
    eta = eta_from_matrix_modulus(1e5, rod)
    model = prepare_model(g, spec, rod_theory="timoshenko")
    for ends in ("pinned", "clamped"):
        f_c, _ = forces(model, eta, ends)
        full = model.solve(eta, ends, 4, method="full")
        assert np.allclose([m.f for m in full.modes[:4]], f_c, rtol=1e-10, atol=0)
    ritz = PreparedModel(AxisymDiscretisation(g, spec, rod_theory="timoshenko"), basis="ritz", ritz_ends="clamped")
    f_r, _ = forces(ritz, eta, "clamped")
    assert np.all(f_r >= f_c * (1 - 1e-12)) and np.max(f_r / f_c - 1) < 1e-3  # Rayleigh-Ritz: from above


def test_the_result_says_which_rod_theory_produced_it():
    from fem_rodmatrix import api

    for theory in ("euler-bernoulli", "timoshenko"):
        result = api.buckle(1e4, "pinned", model="axisym", level="coarse", rod_theory=theory)
        assert dict(result.mesh)["rod_theory"] == theory
        assert result.to_json()["mesh"]["rod_theory"] == theory
