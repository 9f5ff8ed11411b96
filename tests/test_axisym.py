"""Axisymmetric-harmonic model (issue 5; docs/theory.md sections 4 and 6).

References:
* zero-energy rigid motions of the harmonic (translation V = 1, W = -1; rotation V = x, W = -x,
  U = -r) and of the tied rod (w = 1; w = x - 1/2);
* pinned rod + sliding matrix ends: sines are exact 3D modes, f_n = n^2 + k_n/n^2 with k_n from the
  exact finite-R foundation (fem_rodmatrix.analytic.foundation_exact, an independent
  Papkovich--Neuber solution);
* clamped rod + sliding ends: rod beam on the exact sine-diagonal foundation (analytic Galerkin);
* condensed path = full SLEPc path.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from fem_rodmatrix.analytic.foundation import k_from_eta, stiffness_over_shear
from fem_rodmatrix.analytic.reference import winkler_spectrum
from fem_rodmatrix.config import MatrixSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym import AxisymModel, harmonic_energy_form
from fem_rodmatrix.mesh.meridian import MeridianMeshSpec, meridian_arrays
from fem_rodmatrix.solve.case import BucklingCase

ETA = 1e5
UNBOUNDED = MatrixSpec(radius_m=0.097)  # R = L, free outer surface: the "unbounded" study
PAPER = MatrixSpec()  # R = 1 cm


def _exact_pinned_sliding(case, n_max=40):
    n = np.arange(1, n_max + 1)
    k = k_from_eta(case.eta, n, case.rod, case.matrix, "exact-finite", case.outer)
    return n**2 + k / n**2


@pytest.fixture(scope="module")
def free_free_model():
    case = BucklingCase(eta=ETA, outer="free", matrix_ends="free")
    return AxisymModel(case, MeridianMeshSpec(level="coarse"))


# ------------------------------------------------------------------------------- signs, energy
@pytest.mark.parametrize("formulation", ["mixed", "displacement"])
def test_rigid_motions_cost_zero_energy(formulation):
    from fem_rodmatrix.dolfinx_compat import fem as dfc

    case = BucklingCase(eta=ETA, outer="free", matrix_ends="free")
    model = AxisymModel(case, MeridianMeshSpec(level="coarse"), formulation=formulation, method="full")
    mixed = formulation == "mixed"
    k1 = dfc.assemble_csr(harmonic_energy_form(model.discretisation.space, 0.495, mixed, 6))

    def energy(fn):
        u = dfc.interpolate_displacement(model.discretisation.space, mixed, fn)
        return u @ (k1 @ u)

    def rounding_bound(fn):
        """What floating point can leave of an energy that is zero: the two sums of u^T K u are
        off by at most 2 n eps |u|^T |K| |u| (Higham, Accuracy and Stability, sec 3.1)."""
        u = np.abs(dfc.interpolate_displacement(model.discretisation.space, mixed, fn))
        return 2 * u.size * np.finfo(float).eps * (u @ (abs(k1) @ u))

    bending = energy(lambda x: np.vstack([0 * x[0], np.sin(np.pi * x[0]), -np.sin(np.pi * x[0])]))
    assert bending > 1e-2
    for rigid in (lambda x: np.vstack([0 * x[0], 1 + 0 * x[0], -1 + 0 * x[0]]),  # translation
                  lambda x: np.vstack([-x[1], x[0], -x[0]])):  # rotation
        bound = rounding_bound(rigid)
        assert bound < 1e-4 * bending  # the check below still tells zero from a bending energy
        assert abs(energy(rigid)) <= bound  # measured 6e-13 against a bound of 1.4e-7 (displacement)
    # wrong signs cost energy: W = +1 is not a translation
    assert energy(lambda x: np.vstack([0 * x[0], 1 + 0 * x[0], 1 + 0 * x[0]])) > 1e-3


def test_tied_rod_rigid_motions_cost_zero_energy(free_free_model):
    """The tie V = w, W = -w, U = -a w' moves the whole free matrix rigidly with a rigid rod."""
    m = free_free_model
    s1 = m.s1
    translation = np.zeros(m.beam.ndofs)
    translation[0::2] = 1.0
    rotation = np.zeros(m.beam.ndofs)
    rotation[0::2] = m.beam.nodes - 0.5
    rotation[1::2] = 1.0
    sine = m.beam.sine_dofs(1)
    scale = sine @ s1 @ sine
    # S_1 carries the rounding of the K_ff factorisation: measured 1.3e-14 = 3.6e-12 x scale (default,
    # SandyBridge, Haswell and reference BLAS); 1e-9 x scale leaves ~300x, a wrong tie costs O(scale)
    assert abs(translation @ s1 @ translation) < 1e-9 * scale
    assert abs(rotation @ s1 @ rotation) < 1e-9 * scale
    np.testing.assert_allclose(s1, s1.T, atol=1e-12 * abs(s1).max())


# -------------------------------------------------------------------------- exact references
def test_pinned_sliding_unbounded_matches_exact_to_1e4():
    case = BucklingCase(eta=ETA, ends="pinned", outer="free", matrix=UNBOUNDED)
    res = AxisymModel(case, MeridianMeshSpec(n_x=48, n_r=32)).solve(n_modes=4)
    exact = _exact_pinned_sliding(case)
    for mode in res.modes:
        assert mode.purity > 1 - 1e-6, "sliding ends: the modes are exact sines"
        assert abs(mode.f / exact[mode.n - 1] - 1) < 1e-4, (mode, exact[mode.n - 1])
    np.testing.assert_allclose(res.f, np.sort(exact)[:4], rtol=1e-4)
    assert res.residual_max < 1e-12 and not res.global_modes


def test_pinned_sliding_paper_sleeve_default_mesh():
    case = BucklingCase(eta=ETA, ends="pinned", outer="sleeve")
    res = AxisymModel(case).solve(n_modes=4)
    np.testing.assert_allclose(res.f, np.sort(_exact_pinned_sliding(case))[:4], rtol=1e-4)
    assert res.critical_n == 6


def test_clamped_sliding_matches_semi_analytic_reference():
    case = BucklingCase(eta=ETA, ends="clamped", outer="sleeve")
    res = AxisymModel(case, MeridianMeshSpec(n_x=48, n_r=32)).solve(n_modes=4)
    ref, _ = winkler_spectrum(ETA, "clamped", case.rod, case.matrix, "exact-finite", "sleeve", "per-mode", 4)
    np.testing.assert_allclose(res.f, ref.forces[:4], rtol=1e-4)
    assert abs(res.delta_f_over_f_cr - ref.delta_f_over_f_cr) < 2e-3


def test_mesh_refinement_reduces_error_fourth_order_like():
    case = BucklingCase(eta=ETA, ends="pinned", outer="sleeve")
    exact = _exact_pinned_sliding(case)
    errs = []
    for level in ("coarse", "default"):
        res = AxisymModel(case, MeridianMeshSpec(level=level)).solve(n_modes=2)
        errs.append(abs(res.modes[0].f / exact[res.modes[0].n - 1] - 1))
    assert errs[1] < errs[0] / 8, errs


@pytest.mark.slow
@pytest.mark.parametrize("outer,matrix", [("free", UNBOUNDED), ("sleeve", PAPER)])
def test_observed_convergence_order(outer, matrix):
    """f_cr error vs h (both sizes halved): expected order 4 for P2/P1 (eigenvalue = energy^2)."""
    case = BucklingCase(eta=ETA, ends="pinned", outer=outer, matrix=matrix)
    exact = _exact_pinned_sliding(case)
    hs, errs = [], []
    for refine in range(4):
        res = AxisymModel(case, MeridianMeshSpec(n_x=24, n_r=8, refine=refine)).solve(n_modes=2)
        hs.append(2.0**-refine)
        errs.append(abs(res.modes[0].f / exact[res.modes[0].n - 1] - 1))
    order = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert 3.5 < order < 4.5, f"observed order {order:.2f} (errors {errs}), expected 4"
    assert errs[-1] < 1e-5


# ------------------------------------------------------------------ condensed vs full, K_eff
@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_condensed_equals_full_slepc(ends):
    case = BucklingCase(eta=ETA, ends=ends, outer="free", matrix_ends="glued")
    model = AxisymModel(case, MeridianMeshSpec(level="coarse"))
    cond = model.solve(n_modes=6, method="condensed")
    full = model.solve(n_modes=6, method="full")
    np.testing.assert_allclose(full.f, cond.f, rtol=1e-6)
    assert full.residual_max < 1e-10 and cond.residual_max < 1e-10
    assert [m.kind for m in full.modes] == [m.kind for m in cond.modes]
    assert [m.n for m in full.modes] == [m.n for m in cond.modes]
    # participation: precomputed rod-dof form (condensed, no lift) vs the SLEPc eigenvector's own
    # matrix field (full) -- two routes to the same number
    np.testing.assert_allclose([m.participation for m in cond.modes], [m.participation for m in full.modes],
                               rtol=1e-6, atol=1e-9)
    assert max(m.participation for m in cond.modes) > 0.5  # the column mode is among them: not all ~0


def test_k_eff_matches_exact_foundation_and_eq7():
    for outer, matrix in (("free", UNBOUNDED), ("sleeve", PAPER), ("free", PAPER)):
        case = BucklingCase(eta=ETA, outer=outer, matrix=matrix)
        model = AxisymModel(case, MeridianMeshSpec(n_x=48, n_r=32))
        n = np.arange(1, 9)
        fe = np.array([model.k_eff(ETA, 8)[i].K_over_G for i in range(8)])
        exact = stiffness_over_shear(n, case.rod, case.matrix, "exact-finite", outer)
        np.testing.assert_allclose(fe, exact, rtol=1e-4)
        k = np.array([k.k for k in model.k_eff(ETA, 8)])
        np.testing.assert_allclose(k, k_from_eta(ETA, n, case.rod, case.matrix, "exact-finite", outer), rtol=1e-4)
    # unbounded: eq 7 holds (qa < 0.1) once qR >> 1
    eq7 = stiffness_over_shear(n[2:], case.rod, UNBOUNDED, "eq7")
    model = AxisymModel(BucklingCase(eta=ETA, outer="free", matrix=UNBOUNDED), MeridianMeshSpec(n_x=48, n_r=32))
    fe = np.array([k.K_over_G for k in model.k_eff(ETA, 8)])[2:]
    np.testing.assert_allclose(fe, eq7, rtol=1e-3)


# ---------------------------------------------------------------------- global / local modes
def test_free_thin_matrix_has_global_column_mode():
    case = BucklingCase(eta=ETA, ends="pinned", outer="free")  # R = 1 cm
    res = AxisymModel(case, MeridianMeshSpec(level="coarse")).solve(n_modes=6)
    first = res.modes[0]
    column = 1 + ETA * np.pi * (0.01 / 0.097) ** 4 / 4  # Euler-Bernoulli column, no shear: 9.9
    assert first.kind == "global" and first.n == 1 and first.participation > 0.95
    assert 0.85 * column < first.f < column
    assert res.global_critical and res.warnings and "global" in res.warnings[0]
    assert res.f_cr > 40 and len(res.local_modes) >= 2
    sleeve = AxisymModel(BucklingCase(eta=ETA, outer="sleeve"), MeridianMeshSpec(level="coarse")).solve()
    assert not sleeve.global_modes and not sleeve.warnings


def test_bare_rod_inside_the_matrix(free_free_model):
    pinned = free_free_model.solve(eta=0.0, ends="pinned", n_modes=3)
    np.testing.assert_allclose(pinned.f, [1, 4, 9], rtol=1e-4)  # 24 Hermite elements
    clamped = free_free_model.solve(eta=0.0, ends="clamped", n_modes=2)
    np.testing.assert_allclose(clamped.f, [4, 8.182995], rtol=1e-4)


def test_displacement_formulation_locks_at_the_papers_poisson_ratio():
    case = BucklingCase(eta=ETA, ends="pinned", outer="sleeve")
    exact = np.sort(_exact_pinned_sliding(case))[0]
    err = {}
    for formulation in ("mixed", "displacement"):
        res = AxisymModel(case, MeridianMeshSpec(level="coarse"), formulation=formulation).solve(n_modes=2)
        err[formulation] = abs(res.f_cr / exact - 1)
    assert err["displacement"] > 5 * err["mixed"], err


def test_mesh_is_mirror_symmetric_and_modes_have_parity():
    pts, cells = meridian_arrays(1e-3, 0.1, 8, 3)
    mirrored = {tuple(sorted(map(tuple, np.round(np.column_stack([1 - pts[c, 0], pts[c, 1]]), 12))))
                for c in cells}
    original = {tuple(sorted(map(tuple, np.round(pts[c], 12)))) for c in cells}
    assert mirrored == original
    case = BucklingCase(eta=ETA, ends="clamped", outer="sleeve", matrix_ends="glued")
    res = AxisymModel(case, MeridianMeshSpec(level="coarse")).solve(n_modes=4)
    assert all(m.symmetry in ("symmetric", "antisymmetric") for m in res.modes)


def test_invalid_input():
    case = BucklingCase(eta=ETA)
    with pytest.raises(ParameterError):
        AxisymModel(case, formulation="hybrid")
    with pytest.raises(ParameterError):
        MeridianMeshSpec(level="ultra")
    with pytest.raises(ParameterError):
        MeridianMeshSpec(n_r=1)
    with pytest.raises(ParameterError):
        BucklingCase(eta=-1.0)
    with pytest.raises(ParameterError):
        BucklingCase(eta=1.0, matrix_ends="welded")


# ------------------------------------------------------------------------------------- CLI
def _cli(*argv):
    return subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "buckle", *argv],
                          capture_output=True, text=True, timeout=300)


def test_cli_json_fields():
    out = _cli("--model", "axisym", "--eta", "1e5", "--ends", "pinned", "--outer", "free",
               "--matrix-ends", "sliding", "--level", "coarse", "--modes", "4", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("eta", "ends", "model", "coupling", "f_cr", "delta_f_over_f_cr", "critical_n", "modes",
                "global_modes", "dofs", "wall_time_s", "residual_max", "k_eff"):
        assert key in data
    assert data["model"] == "axisym" and data["coupling"] == "surface"
    assert data["global_modes"] and data["modes"][0]["kind"] == "global"
    assert "warning" in out.stderr and "global" in out.stderr
    assert [m["f"] for m in data["modes"]] == sorted(m["f"] for m in data["modes"])


def test_cli_matrix_modulus_instead_of_eta_and_force_in_newtons():
    """--matrix-youngs-modulus-pa E_m is eta = E_m L^4 / (E_r I_r) (Su et al. 2014, eq 1); the critical force
    in newtons is f_cr pi^2 E_r I_r / L^2 (paper units), both from the paper rod's own numbers."""
    e_r, a, length = 59e9, 101.5e-6, 0.097
    ei = e_r * np.pi * a**4 / 4
    e_m = 5000.0
    by_modulus = json.loads(_cli("--matrix-youngs-modulus-pa", str(e_m), "--level", "coarse", "--json").stdout)
    by_eta = json.loads(_cli("--eta", repr(e_m * length**4 / ei), "--level", "coarse", "--json").stdout)
    assert by_modulus["eta"] == pytest.approx(e_m * length**4 / ei, rel=1e-12)
    assert by_modulus["matrix_youngs_modulus_pa"] == pytest.approx(e_m, rel=1e-12)
    assert by_modulus["f_cr"] == pytest.approx(by_eta["f_cr"], rel=1e-12)
    assert by_modulus["f_cr_force_n"] == pytest.approx(by_modulus["f_cr"] * np.pi**2 * ei / length**2, rel=1e-12)


def test_cli_bad_input_exits_2():
    out = _cli("--eta", "1e5", "--outer", "bogus")
    assert out.returncode == 2 and "outer" in out.stderr and "Traceback" not in out.stderr
    out = _cli("--eta", "1e5", "--coupling", "line")
    assert out.returncode == 2 and "coupling" in out.stderr


# ------------------------------------------------------------------------------------- VTK
def test_vtk_revolved_mode_and_rod_polyline(tmp_path):
    import pyvista as pv  # dev dependency (make setup): a missing reader is a failure, not a skip

    from fem_rodmatrix.post.vtk_axisym import write_axisym_modes

    case = BucklingCase(eta=ETA, ends="pinned", outer="free")
    model = AxisymModel(case, MeridianMeshSpec(level="coarse"))
    res = model.solve(n_modes=3)
    paths = write_axisym_modes(tmp_path, model, res, n_modes=2, n_theta=16)
    assert [p.name for p in paths] == ["mode_00.vtu", "rod_mode_00.vtu", "mode_01.vtu", "rod_mode_01.vtu",
                                       "modes.pvd"]
    grid = pv.read(paths[0])
    assert grid.n_points == (2 * 24 + 1) * (2 * 12 + 1) * 16
    length = case.rod.length_m
    pts, u = grid.points / length, grid["displacement"]
    a = case.a_over_l
    hole = np.abs(np.hypot(pts[:, 1], pts[:, 2]) - a) < 1e-6  # float32 coordinates in metres
    rod = pv.read(paths[1])
    # on the hole every point moves laterally with the rod section: u_y = w, u_z = 0
    w_at = np.interp(pts[hole, 0], rod.points[:, 0] / length, rod["displacement"][:, 1])
    np.testing.assert_allclose(u[hole, 1], w_at, atol=2e-3)
    np.testing.assert_allclose(u[hole, 2], 0.0, atol=1e-6)
    assert abs(np.abs(rod["displacement"][:, 1]).max() - 1.0) < 1e-6  # scaled to max |w| = 1


def test_cli_vtk_option(tmp_path):
    out = _cli("--eta", "1e5", "--level", "coarse", "--modes", "2", "--vtk", str(tmp_path / "v"))
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "v" / "mode_00.vtu").exists() and (tmp_path / "v" / "rod_mode_01.vtu").exists()


# ------------------------------------------------------------------------- against the 3D model
@pytest.mark.slow
@pytest.mark.parametrize("ends,matrix_ends", [("pinned", "sliding"), ("clamped", "glued")])
def test_agrees_with_3d_surface_model_within_its_discretisation_error(ends, matrix_ends):
    """The harmonic model is the 3D problem: the 3D ``surface`` model on its coarse mesh must sit
    within its own discretisation error (measured against the exact reference where one exists,
    bounded by 0.5 % otherwise) of the converged harmonic result."""
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d, solve_buckling

    case = BucklingCase(eta=ETA, ends=ends, outer="sleeve", matrix_ends=matrix_ends)
    ax = AxisymModel(case, MeridianMeshSpec(level="fine")).solve(n_modes=3)
    d3 = solve_buckling(case, mesh_spec_3d("coarse", "surface", case.matrix))
    gap = abs(d3.f_cr / ax.f_cr - 1)
    if matrix_ends == "sliding":
        exact = np.sort(_exact_pinned_sliding(case))[0]
        assert abs(ax.f_cr / exact - 1) < 1e-5
        err_3d = abs(d3.f_cr / exact - 1)
        assert abs(gap - err_3d) < 1e-5, (gap, err_3d)  # the 3D error is the whole gap
    assert gap < 5e-3, gap
    assert d3.critical_n == ax.critical_n
