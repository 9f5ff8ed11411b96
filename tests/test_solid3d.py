"""3D solid model (issue 4): the verification ladder of docs/theory.md section 6 on small meshes.

Default tier (~2-3 min on 2 cores): bare rod, K_eff(n) of the ``surface`` coupling against the exact
finite-R foundation, f_cr against the exact reference, condensed = full SLEPc path, no mode on
constrained dofs, Ritz basis, the ``line`` drift between two meshes, bad input, and (marker ``mpi``)
1 vs 2 ranks through ``mpirun``. ``slow``: the ``surface`` convergence order on the unbounded case
over three meshes, the ``line`` drift over three meshes, the condensed/full check on ``surface``.

Running this file as a script (``mpirun -n 2 python tests/test_solid3d.py``) prints the f_n of the
MPI agreement case as JSON on rank 0; :func:`test_mpi_two_ranks_agree_with_serial` does that.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from fem_rodmatrix.analytic.foundation_exact import stiffness_over_shear_exact_finite
from fem_rodmatrix.analytic.reference import winkler_spectrum
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
from fem_rodmatrix.solve.case import BucklingCase
from helpers import MPI_RESULT, run_under_mpi

ETA = 1e5
SLEEVE = MatrixSpec(radius_m=0.01)
UNBOUNDED = MatrixSpec(radius_m=0.097)  # R = L, outer free: the unbounded study


def _case(matrix=SLEEVE, outer="sleeve", **kw):
    return BucklingCase(eta=ETA, outer=outer, matrix=matrix, **kw)


def _exact(ends, matrix, outer, n=6):
    s, _ = winkler_spectrum(ETA, ends, RodSpec(), matrix, foundation="exact-finite", outer=outer, n_modes=n)
    return np.asarray(s.forces)


@pytest.fixture(scope="module")
def surface_model():
    """Coarse structured Q2/Q1 mesh, R = 1 cm, sleeve, sliding ends (~30k dofs)."""
    return Solid3DModel(_case(), mesh_spec_3d("coarse", "surface", SLEEVE))


@pytest.fixture(scope="module")
def line_model():
    """Coarse line mesh (P2/P1 tets), R = 1 cm, sleeve, sliding ends (~2.7k dofs)."""
    return Solid3DModel(_case(), mesh_spec_3d("coarse", "line", SLEEVE))


# -- ladder step 2: bare rod ------------------------------------------------------------------------
@pytest.mark.parametrize("ends, expected", [("pinned", [1.0, 4.0, 9.0]), ("clamped", [4.0, 8.183])])
def test_bare_rod_euler_loads(surface_model, ends, expected):
    res = surface_model.solve(0.0, ends, n_modes=4)
    f = np.array([m.f for m in res.modes])[: len(expected)]
    np.testing.assert_allclose(f, expected, rtol=5e-3, err_msg=f"bare {ends} rod on the coarse 3D mesh")
    assert res.residual_max < 1e-8
    # every lateral mode is a y/z twin on the O-grid (exact 90-degree symmetry): merged to one
    assert all(m.plane == "yz" for m in res.modes), [m.plane for m in res.modes]
    assert dict(res.mesh)["twin_split_max"] < 1e-8


# -- ladder step 4: foundation stiffness -------------------------------------------------------------
def test_surface_k_eff_matches_exact_finite_foundation(surface_model):
    """K_eff(n) = condensed energy of sin(n pi x) / int sin^2, against the exact bonded rigid
    section in a sleeved cylinder (foundation_exact), n = 1..6: within 1.5 % on the coarse mesh
    (measured: +0.3 % at n = 1 to -1.1 % at n = 6, the axial resolution limiting high n)."""
    rod = RodSpec()
    a, big_r = rod.radius_m / rod.length_m, SLEEVE.radius_m / rod.length_m
    res = surface_model.solve(ETA, "pinned")
    for k in res.k_eff[:6]:
        q = k.n * np.pi
        exact = stiffness_over_shear_exact_finite(q * a, q * big_r, SLEEVE.poisson, "sleeve")
        assert abs(k.K_over_G / exact - 1) < 1.5e-2, (k.n, k.K_over_G, exact)


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_surface_f_cr_close_to_exact_reference(surface_model, ends):
    """Sliding ends: the sine modes are exact, so winkler_spectrum(exact-finite) is the answer."""
    res = surface_model.solve(ETA, ends)
    ref = _exact(ends, SLEEVE, "sleeve")
    assert abs(res.f_cr / ref[0] - 1) < 1e-2, (res.f_cr, ref[0])
    assert res.residual_max < 1e-8
    assert all(m.kind == "local" for m in res.modes)  # the sleeve holds the column


# -- eigen solver: condensed = full, no spurious modes ------------------------------------------------
@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_condensed_equals_full(line_model, ends):
    rc = line_model.solve(ETA, ends, n_modes=5, method="condensed")
    rf = line_model.solve(ETA, ends, n_modes=5, method="full")
    fc, ff = (np.array([m.f for m in r.modes]) for r in (rc, rf))
    np.testing.assert_allclose(ff, fc, rtol=1e-6)
    assert rc.residual_max < 1e-8 and rf.residual_max < 1e-8


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_no_mode_supported_on_constrained_dofs(line_model, ends):
    """Full SLEPc path: every returned pair has rod deflection energy (q^T K_G q > 0), vanishing
    constrained rod dofs, and the same eigenvalues as the condensed path (nothing spurious)."""
    values, q, residuals, _ = line_model.eigenpairs(ETA, ends, 10, "full")
    vc, _, _, _ = line_model.eigenpairs(ETA, ends, 10, "condensed")
    kg = line_model.k_g.toarray()
    cons = line_model.constrained_rod_dofs(ends)
    for j in range(q.shape[1]):
        energy = q[:, j] @ kg @ q[:, j]
        assert energy > 1e-6 * (q[:, j] @ q[:, j]), j
        assert np.max(np.abs(q[cons, j])) < 1e-10 * np.max(np.abs(q[:, j])), j
    assert np.all(np.isfinite(values)) and np.all(values > 0)
    np.testing.assert_allclose(values, vc, rtol=1e-6)
    assert np.max(residuals) < 1e-8


def test_ritz_basis_gives_upper_bounds(line_model):
    """A Ritz basis of bare-beam modes: complete basis = rod-dof condensation; truncated basis =
    upper bounds (Rayleigh--Ritz on the same condensed operator). The bases re-use the model's
    factorisation of K_ff."""
    from fem_rodmatrix.fem.solid3d import ritz_basis
    from fem_rodmatrix.solve.condensation import Condensation, condensed_buckling_modes

    m = line_model
    ref = condensed_buckling_modes(m.s1, m.k_rod, m.k_g, ETA, m.free_rod_dofs("clamped"), 8).f
    full_b = ritz_basis(m.beam, "clamped", m.beam.ndofs)  # all free dofs of one plane
    small_b = ritz_basis(m.beam, "clamped", 12)
    for b, tol in ((full_b, 1e-8), (small_b, None)):
        c = Condensation(m.blocks.k_ff, m.blocks.k_fr, m.blocks.k_rr, basis=b, factorisation=m.condensation.ksp)
        assert "factorisation" not in c.timings
        f = condensed_buckling_modes(c.S1, m.k_rod, m.k_g, ETA, None, 8, basis=b).f
        if tol:
            np.testing.assert_allclose(f, ref, rtol=tol)
        else:
            assert np.all(f >= ref * (1 - 1e-10)), (f, ref)
            assert np.all(f <= ref * 1.05), (f, ref)


@pytest.mark.parametrize("basis", ["rod-dofs", "ritz"])
def test_participation_form_equals_lifted_field(basis):
    """Global/local participation two ways: the rod-dof form from the outer-surface rows kept by the
    condensation (what every sweep point uses) and the lifted matrix field of the same deflection
    (one MUMPS solve each). Free outer surface, R = 1 cm: the column mode is there (participation
    ~1) next to local modes (~0)."""
    model = Solid3DModel(_case(outer="free"), mesh_spec_3d("coarse", "line", SLEEVE))
    model.condense(basis=basis, ends="pinned")
    _, q, _, _ = model.eigenpairs(ETA, "pinned", 24, "condensed")
    fields = model.lift_fields(q)
    lifted = np.array([model.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
    np.testing.assert_allclose(model.participation_condensed(q), lifted, rtol=1e-8, atol=1e-10)
    assert lifted.max() > 0.9 and lifted.min() < 0.2, lifted


# -- ladder step 5: line drift -----------------------------------------------------------------------
def _line_f_cr(level, matrix=SLEEVE, outer="sleeve", ends="pinned"):
    model = Solid3DModel(_case(matrix, outer), mesh_spec_3d(level, "line", matrix))
    res = model.solve(ETA, ends)
    return res.f_cr, float(np.max(np.diff(model.beam.nodes))), res


def test_line_coupling_drifts_under_refinement(line_model):
    """``line`` does not converge: the line load's log singularity makes the stiffness felt by the
    rod depend on the element size h at the axis. Halving h (coarse -> default) lowers f_cr by
    roughly 10-15 % (measured at eta = 1e5, R = 1 cm, sleeve); assert that it drifts, in the
    softening direction, by between 3 % and 30 %."""
    f0 = line_model.solve(ETA, "pinned").f_cr
    h0 = float(np.max(np.diff(line_model.beam.nodes)))
    f1, h1, _ = _line_f_cr("default")
    drift = (f1 - f0) / f0
    assert h1 < 0.6 * h0
    assert -0.30 < drift < -0.03, f"line drift coarse -> default {drift:+.3%} (h {h0:.4f} -> {h1:.4f})"


@pytest.mark.slow
def test_line_drift_does_not_shrink_like_convergence():
    """Three line meshes: the successive changes of f_cr do not shrink by the factor ~2^p of a
    converging method (their ratio stays well above 1/4), and the drift per halving stays > 3 %."""
    fs = [_line_f_cr(level)[0] for level in ("coarse", "default", "fine")]
    d1, d2 = fs[1] - fs[0], fs[2] - fs[1]
    assert d1 < 0 and d2 < 0, fs
    assert abs(d2 / d1) > 0.25, fs
    assert abs(d2 / fs[1]) > 0.03, fs


# -- ladder step 5: surface convergence (slow) -------------------------------------------------------
@pytest.mark.slow
def test_surface_close_to_exact_reference_unbounded():
    """surface + pinned + sliding + unbounded matrix (R = L, outer free): the exact f_n
    (foundation_exact, per-mode k_n) to 1e-3 on f_cr and 1.5e-3 on f_1..f_4 at the coarse and
    default levels (measured: f_cr -7.6e-4 / +6.4e-4; the coarse axial error is negative, the
    12-sector cross-section error positive, so f_cr is not monotone over these two levels)."""
    ref = _exact("pinned", UNBOUNDED, "free")
    for level in ("coarse", "default"):
        model = Solid3DModel(_case(UNBOUNDED, "free"), mesh_spec_3d(level, "surface", UNBOUNDED))
        res = model.solve(ETA, "pinned")
        f = np.array([m.f for m in res.local_modes])[:4]
        err = np.abs(f / ref[:4] - 1)
        print(f"surface unbounded pinned {level}: f_cr error {res.f_cr / ref[0] - 1:+.2e}, f_1..4 {err}")
        assert abs(res.f_cr / ref[0] - 1) < 1e-3, (level, res.f_cr, ref[0])
        assert np.all(err < 1.5e-3), (level, f, ref[:4])
        assert all(m.kind == "local" for m in res.modes)


@pytest.mark.slow
def test_surface_axial_convergence_order():
    """Observed order of the axial discretisation (Hermite rod + Q2/Q1 along x) at a fixed O-grid
    cross-section: h = 8, 4, 2 mm, pinned, sliding ends, R = 1 cm sleeve (exact reference exists).
    The order from successive differences (no reference needed) is ~4 (eigenvalue of a 2nd-order
    energy-norm method); the remaining gap to the exact value is the cross-section error."""
    ref = _exact("pinned", SLEEVE, "sleeve")
    fs, hs = [], []
    for size in (8e-3, 4e-3, 2e-3):
        spec = mesh_spec_3d("coarse", "surface", SLEEVE, rod_element_size_m=size, n_max=1,
                            elements_per_half_wavelength=1)
        model = Solid3DModel(_case(), spec)
        res = model.solve(ETA, "pinned")
        fs.append(np.array([m.f for m in res.local_modes])[:4])
        hs.append(float(np.max(np.diff(model.beam.nodes))))
    d1, d2 = np.abs(fs[1] - fs[0]), np.abs(fs[2] - fs[1])
    order = np.log(d1 / d2) / np.log(hs[0] / hs[1])
    print(f"axial series h {hs}: f_1..4 {fs}, observed orders {order}, errors of the finest "
          f"{fs[2] / ref[:4] - 1}")
    assert np.all(order > 2.5), order
    assert np.all(np.abs(fs[2] / ref[:4] - 1) < 2e-3)


@pytest.mark.slow
def test_surface_condensed_equals_full(surface_model):
    for ends in ("pinned", "clamped"):
        rc = surface_model.solve(ETA, ends, n_modes=4)
        rf = surface_model.solve(ETA, ends, n_modes=4, method="full")
        np.testing.assert_allclose([m.f for m in rf.modes], [m.f for m in rc.modes], rtol=1e-6)


# -- bad input ---------------------------------------------------------------------------------------
def test_bad_input_is_refused():
    with pytest.raises(ParameterError, match="matrix_ends"):
        Solid3DModel(_case(outer="free", matrix_ends="free"), mesh_spec_3d("coarse", "line", SLEEVE))
    with pytest.raises(ParameterError, match="formulation"):
        Solid3DModel(_case(), mesh_spec_3d("coarse", "line", SLEEVE), formulation="hybrid")
    with pytest.raises(ParameterError, match="basis"):
        Solid3DModel(_case(), mesh_spec_3d("coarse", "line", SLEEVE), basis="pod")


# -- MPI ---------------------------------------------------------------------------------------------
MPI_CASE = dict(level="coarse", coupling="line")


def _mpi_case_f():
    model = Solid3DModel(_case(), mesh_spec_3d(MPI_CASE["level"], MPI_CASE["coupling"], SLEEVE))
    out = {}
    for ends in ("pinned", "clamped"):
        for method in ("condensed", "full"):
            vals, _, res, _ = model.eigenpairs(ETA, ends, 10, method)
            out[f"{ends}-{method}"] = (vals / np.pi**2).tolist()
            out[f"{ends}-{method}-residual"] = float(np.max(res))
    return out


@pytest.mark.mpi
def test_mpi_two_ranks_agree_with_serial(line_model):
    parallel = run_under_mpi(__file__)
    serial = {}
    for ends in ("pinned", "clamped"):
        vals, _, _, _ = line_model.eigenpairs(ETA, ends, 10, "condensed")
        serial[ends] = vals / np.pi**2
    for key, f in parallel.items():
        if key.endswith("residual"):
            assert f < 1e-8, (key, f)
            continue
        ends = key.split("-")[0]
        np.testing.assert_allclose(f, serial[ends], rtol=1e-6, err_msg=key)


if __name__ == "__main__":  # the parallel side of the MPI test
    from mpi4py import MPI

    result = _mpi_case_f()
    if MPI.COMM_WORLD.rank == 0:
        print(MPI_RESULT + json.dumps(result), flush=True)
