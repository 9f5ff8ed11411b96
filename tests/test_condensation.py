"""Static condensation and the two eigen paths on a synthetic rod-in-medium problem.

The "matrix" is a scalar elastic membrane on [0, 1] x [0, 1] (bilinear finite differences,
Dirichlet at y = 1), its row y = 0 tied to the rod deflection w(x) by the prolongation
``u = T q``. This exercises exactly the algebra of the FE models (tied dofs, K_rr = T^T K_tt T,
K_fr = K_ft T, Schur complement, lifting, full SLEPc pencil with Dirichlet rows) in a few ms.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem_rodmatrix.rod import HermiteBeam
from fem_rodmatrix.solve.condensation import (
    Condensation,
    condensed_buckling_modes,
    full_system,
    sine_foundation_k_over_eta,
)
from fem_rodmatrix.solve.eigen import slepc_buckling_modes
from fem_rodmatrix.solve.linalg import petsc_to_scipy, vec_to_numpy_all


def _membrane(nx, ny):
    """5-point Laplacian on an (nx+1) x (ny+1) grid of [0,1]^2, natural BCs; node id = j*(nx+1)+i."""
    hx, hy = 1.0 / nx, 1.0 / ny

    def lap1(n, h):
        d = np.full(n + 1, 2.0)
        d[[0, -1]] = 1.0
        return sp.diags([-np.ones(n), d, -np.ones(n)], [-1, 0, 1]) / h

    mx = sp.diags(np.r_[0.5, np.ones(nx - 1), 0.5]) * hx
    my = sp.diags(np.r_[0.5, np.ones(ny - 1), 0.5]) * hy
    return (sp.kron(my, lap1(nx, hx)) + sp.kron(lap1(ny, hy), mx)).tocsr()


@pytest.fixture(scope="module")
def problem():
    nx, ny = 48, 12
    k = _membrane(nx, ny) * 30.0
    nodes = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
    tied, dirichlet = nodes[0], nodes[-1]
    free = np.setdiff1d(nodes.ravel(), np.r_[tied, dirichlet])
    beam = HermiteBeam.uniform(24)
    t = beam.interpolation_matrix(np.linspace(0, 1, nx + 1))
    k_ff = k[free][:, free]
    k_fr = (k[free][:, tied] @ t).tocsr()
    k_rr = (t.T @ k[tied][:, tied] @ t).toarray()
    return beam, k_ff, k_fr, k_rr, k, t, tied, free


def test_schur_complement_matches_dense_formula(problem):
    beam, k_ff, k_fr, k_rr, *_ = problem
    cond = Condensation(k_ff, k_fr, k_rr, chunk=7)  # several chunks
    ref = k_rr - (k_fr.T @ spla.spsolve(k_ff.tocsc(), k_fr.toarray()))
    np.testing.assert_allclose(cond.S1, ref, rtol=1e-10, atol=1e-10 * abs(ref).max())
    assert cond.n_rhs == beam.ndofs
    np.testing.assert_allclose(cond.S1, cond.S1.T)
    assert np.linalg.eigvalsh(cond.S1).min() > -1e-9 * abs(cond.S1).max()  # energy is >= 0


def test_lift_is_the_static_response(problem):
    beam, k_ff, k_fr, k_rr, *_ = problem
    cond = Condensation(k_ff, k_fr, k_rr)
    q = beam.sine_dofs(2)
    u = vec_to_numpy_all(cond.lift(q))
    np.testing.assert_allclose(k_ff @ u, -(k_fr @ q), atol=1e-10)


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
@pytest.mark.parametrize("eta", [0.0, 3.0, 250.0])
def test_condensed_equals_full_slepc(problem, ends, eta):
    beam, k_ff, k_fr, k_rr, *_ = problem
    cond = Condensation(k_ff, k_fr, k_rr)
    k_rod, k_g = beam.stiffness(), beam.geometric_stiffness()
    cpairs = condensed_buckling_modes(cond.S1, k_rod, k_g, eta, beam.free_dofs(ends), 6)
    kk, kg, n_r = full_system(k_ff, k_fr, k_rr, k_rod, k_g, eta, beam.constrained_dofs(ends))
    assert n_r == beam.ndofs
    fpairs = slepc_buckling_modes(kk, kg, 6)
    np.testing.assert_allclose(fpairs.values, cpairs.values, rtol=1e-9)
    assert fpairs.residuals.max() < 1e-10 and cpairs.residuals.max() < 1e-10
    # the rod part of the full eigenvectors is the condensed eigenvector (up to sign and scale)
    for j in range(2):
        x = vec_to_numpy_all(fpairs.vectors[j])[:n_r]
        c = cpairs.vectors[:, j]
        cos = abs(x @ c) / np.linalg.norm(x) / np.linalg.norm(c)
        assert cos > 1 - 1e-8
    # Dirichlet rows: 1 in K, 0 in K_G
    ks, gs = petsc_to_scipy(kk), petsc_to_scipy(kg)
    for d in beam.constrained_dofs(ends):
        assert ks[d, d] == 1.0 and abs(ks[d]).sum() == 1.0 and abs(gs[d]).sum() == 0.0


@pytest.mark.parametrize("eta", [0.3, 40.0])
def test_condensed_stiffness_is_the_coupled_static_response(problem, eta):
    """S(eta) = K_rod + eta S_1 must give the rod displacement of the whole coupled system: solve
    [[eta K_ff, eta K_fr], [eta K_rf, K_rod + eta K_rr]] [u; q] = [0; F] directly (sparse LU of the
    unreduced system, an independent route) and compare q with S(eta)^-1 F."""
    beam, k_ff, k_fr, k_rr, *_ = problem
    cond = Condensation(k_ff, k_fr, k_rr)
    k_rod = beam.stiffness()
    free = beam.free_dofs("pinned")
    load = np.sin(np.linspace(0.3, 2.9, beam.ndofs))  # any rod load
    full = sp.bmat([[eta * k_ff, eta * k_fr], [eta * k_fr.T, k_rod + eta * sp.csr_matrix(k_rr)]]).tocsr()
    keep = np.r_[np.arange(k_ff.shape[0]), k_ff.shape[0] + free]
    q_full = spla.spsolve(full[keep][:, keep].tocsc(), np.r_[np.zeros(k_ff.shape[0]), load[free]])[-free.size:]
    s = cond.stiffness(eta, k_rod)
    q_cond = np.linalg.solve(s[np.ix_(free, free)], load[free])
    # both are backward stable solves of systems with cond ~ 1e6-1e8: 1e-7 leaves ~100x margin
    np.testing.assert_allclose(q_cond, q_full, rtol=1e-7, atol=1e-7 * abs(q_full).max())


def test_ritz_basis_gives_upper_bounds(problem):
    beam, k_ff, k_fr, k_rr, *_ = problem
    k_rod, k_g = beam.stiffness(), beam.geometric_stiffness()
    full = Condensation(k_ff, k_fr, k_rr)
    exact = condensed_buckling_modes(full.S1, k_rod, k_g, 100.0, beam.free_dofs("pinned"), 4).values
    basis = np.column_stack([beam.sine_dofs(n) for n in range(1, 13)])
    ritz = Condensation(k_ff, k_fr, k_rr, basis=basis)
    assert ritz.n_rhs == 12
    approx = condensed_buckling_modes(ritz.S1, k_rod, k_g, 100.0, None, 4, basis=basis).values
    assert np.all(approx >= exact * (1 - 1e-10))
    np.testing.assert_allclose(approx, exact, rtol=2e-2)


def test_sine_foundation_of_a_winkler_bed():
    """For S_1 = consistent Winkler matrix of modulus k0, k_n / eta = k0 for every n."""
    beam = HermiteBeam.uniform(60)
    s1 = beam.foundation(7.0).toarray()
    np.testing.assert_allclose(sine_foundation_k_over_eta(s1, beam, [1, 3, 8]), 7.0, rtol=1e-12)


# ------------------------------------------------------------------ labels, twins, result object
import json  # noqa: E402

from fem_rodmatrix.post.modes import label_modes, merge_plane_twins, spectrum_summary  # noqa: E402
from fem_rodmatrix.result import BucklingResult, ModeRecord, mode_records  # noqa: E402

ISSUE4_FIELDS = {"eta", "ends", "model", "coupling", "f_cr", "delta_f_over_f_cr", "critical_n", "modes",
                 "global_modes", "dofs", "wall_time_s", "residual_max"}


def test_labels_of_bare_rod_modes():
    from fem_rodmatrix.solve.eigen import dense_buckling_modes

    beam = HermiteBeam.uniform(60)
    for ends, expected in (("pinned", [1, 2, 3, 4, 5]), ("clamped", [1, 2, 3, 4, 5])):
        k, g = beam.stiffness().toarray(), beam.geometric_stiffness().toarray()
        fr = beam.free_dofs(ends)
        pairs = dense_buckling_modes(k[np.ix_(fr, fr)], g[np.ix_(fr, fr)], 5)
        q = np.zeros((beam.ndofs, 5))
        q[fr] = pairs.vectors
        labels = label_modes(beam, q, ends)
        assert [lab.n for lab in labels] == expected
        assert [lab.symmetry for lab in labels] == ["symmetric", "antisymmetric"] * 2 + ["symmetric"]
        if ends == "pinned":
            assert min(lab.purity for lab in labels) > 1 - 1e-6


def test_twins_merged_but_distinct_degenerate_shapes_kept():
    beam = HermiteBeam.uniform(30)
    s3, s4 = beam.sine_dofs(3), beam.sine_dofs(4)
    zero = np.zeros_like(s3)
    c, s = np.cos(0.3), np.sin(0.3)
    # (sin3 rotated by 0.3 rad, its twin), then sin3 and sin4 at the SAME f in the y plane only
    qy = np.column_stack([c * s3, -s * s3, s4, s3])
    qz = np.column_stack([s * s3, c * s3, zero, zero])
    f = np.array([10.0, 10.0 + 1e-6, 20.0, 20.0])
    groups = merge_plane_twins(f, qy, qz, beam.geometric_stiffness())
    assert groups == [(0, 1), (2,), (3,)]
    recs = mode_records(beam, "pinned", f, np.vstack([qy, qz]), np.zeros(4), np.zeros(4), planes=2)
    assert [(r.n, r.plane) for r in recs] == [(3, "yz"), (4, "y"), (3, "y")]


def _result(kinds, f):
    modes = tuple(ModeRecord(fi, i + 1, "yz", k) for i, (fi, k) in enumerate(zip(f, kinds)))
    return BucklingResult(model="axisym", coupling="surface", eta=1e5, ends="pinned", outer="free",
                          matrix_ends="sliding", modes=modes, dofs=10, wall_time_s=0.1, residual_max=1e-15)


def test_summary_over_local_modes_and_global_warning():
    res = _result(["global", "local", "global", "local"], [9.5, 60.0, 61.0, 66.0])
    assert res.f_cr == 60.0 and abs(res.delta_f_over_f_cr - 0.1) < 1e-12 and res.critical_n == 2
    assert res.global_critical and "global" in res.warnings[0]
    assert [m.f for m in res.global_modes] == [9.5, 61.0]
    assert spectrum_summary([1.0, 2.0], ["global", "global"])[2] is None


def test_json_has_the_issue4_fields():
    res = _result(["local", "local"], [60.0, 66.0])
    out = json.loads(json.dumps(res.to_json()))
    assert ISSUE4_FIELDS <= set(out)
    assert set(out["modes"][0]) >= {"n", "f", "plane", "kind"}
    assert out["warnings"] == [] and out["f_cr"] == 60.0


# ------------------------------------------------------------------ parallel agreement
_MPI_SCRIPT = r'''
import sys
import numpy as np, scipy.sparse as sp
from petsc4py import PETSc
sys.path.insert(0, sys.argv[1])
from test_condensation import _membrane
from fem_rodmatrix.rod import HermiteBeam
from fem_rodmatrix.solve.condensation import Condensation, condensed_buckling_modes, full_system
from fem_rodmatrix.solve.eigen import slepc_buckling_modes

comm = PETSc.COMM_WORLD
nx, ny = 48, 12
k = _membrane(nx, ny) * 30.0
nodes = np.arange((nx + 1) * (ny + 1)).reshape(ny + 1, nx + 1)
free = np.setdiff1d(nodes.ravel(), np.r_[nodes[0], nodes[-1]])
beam = HermiteBeam.uniform(24)
t = beam.interpolation_matrix(np.linspace(0, 1, nx + 1))
k_ff = k[free][:, free].tocsr()
k_fr = (k[free][:, nodes[0]] @ t).tocsr()
k_rr = (t.T @ k[nodes[0]][:, nodes[0]] @ t).toarray()

def distributed(a, col_layout):
    m = PETSc.Mat().createAIJ(size=((PETSc.DECIDE, a.shape[0]), col_layout), comm=comm)
    m.setPreallocationNNZ((60, 60))
    m.setOption(PETSc.Mat.Option.NEW_NONZERO_ALLOCATION_ERR, False)
    r0, r1 = m.getOwnershipRange()
    for i in range(r0, r1):
        lo, hi = a.indptr[i], a.indptr[i + 1]
        m.setValues(i, a.indices[lo:hi].astype(PETSc.IntType), a.data[lo:hi])
    m.assemble()
    return m

kff = distributed(k_ff, (PETSc.DECIDE, k_ff.shape[1]))
kfr = distributed(k_fr, (beam.ndofs if comm.rank == 0 else 0, beam.ndofs))
cond = Condensation(kff, kfr, k_rr, chunk=10)
c = condensed_buckling_modes(cond.S1, beam.stiffness(), beam.geometric_stiffness(), 250.0,
                             beam.free_dofs("clamped"), 4)
kk, kg, _ = full_system(kff, kfr, k_rr, beam.stiffness(), beam.geometric_stiffness(), 250.0,
                        beam.constrained_dofs("clamped"))
f = slepc_buckling_modes(kk, kg, 4)
if comm.rank == 0:
    np.save(sys.argv[2], np.vstack([c.values, f.values]))
'''


@pytest.mark.mpi
def test_condensation_and_full_solve_agree_on_two_ranks(problem, tmp_path):
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    if shutil.which("mpirun") is None:
        pytest.fail("mpirun not found (mpi-default-bin is part of make setup)")
    beam, k_ff, k_fr, k_rr, *_ = problem
    serial = condensed_buckling_modes(Condensation(k_ff, k_fr, k_rr).S1, beam.stiffness(),
                                      beam.geometric_stiffness(), 250.0, beam.free_dofs("clamped"), 4)
    script = tmp_path / "run.py"
    script.write_text(_MPI_SCRIPT)
    out = tmp_path / "values.npy"
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
               OMPI_MCA_rmaps_base_oversubscribe="1")
    subprocess.run(["mpirun", "-n", "2", sys.executable, str(script), str(Path(__file__).parent), str(out)],
                   check=True, env=env, timeout=300, capture_output=True)
    par = np.load(out)
    np.testing.assert_allclose(par[0], serial.values, rtol=1e-10)
    np.testing.assert_allclose(par[1], serial.values, rtol=1e-9)


def test_mode_records_reports_twin_split():
    beam = HermiteBeam.uniform(30)
    s3 = beam.sine_dofs(3)
    qy = np.column_stack([s3, 0 * s3])
    qz = np.column_stack([0 * s3, s3])
    f = np.array([10.0, 10.05])  # a 0.5 % split, as on a tetrahedral mesh
    recs = mode_records(beam, "pinned", f, np.vstack([qy, qz]), np.zeros(2), np.zeros(2), planes=2)
    assert len(recs) == 2  # the default eigenvalue tolerance (1e-3) keeps them apart
    recs, split = mode_records(beam, "pinned", f, np.vstack([qy, qz]), np.zeros(2), np.zeros(2), planes=2,
                               twin_tol=2e-2, span_tol=0.1, return_split=True)
    assert len(recs) == 1 and recs[0].plane == "yz" and abs(split - 0.005) < 1e-12


def test_failed_factorisation_is_an_error_not_a_silent_inf():
    """A matrix block with a dof held by nothing (zero row and column) is singular: MUMPS reports
    INFOG(1) = -10, which PETSc passes on only as an infinite solution. The condensation must refuse
    it rather than build a Schur complement from it."""
    from fem_rodmatrix.solve.condensation import Condensation

    n = 40
    diag = np.full(n, 2.0)
    diag[10] = 0.0
    k_ff = sp.diags([np.full(n - 1, -1.0), diag, np.full(n - 1, -1.0)], [-1, 0, 1]).tolil()
    k_ff[10, 9] = k_ff[9, 10] = k_ff[10, 11] = k_ff[11, 10] = 0.0
    k_fr = sp.csr_matrix(np.eye(n, 3))
    with pytest.raises(RuntimeError, match=r"INFOG\(1\) = -10.*singular"):
        Condensation(k_ff.tocsr(), k_fr, np.eye(3))


def test_wrong_eigenpairs_are_refused():
    """check_residuals (called by both models before reporting) passes round-off and refuses a pair
    whose backward error is above 1e-8 or not finite."""
    from fem_rodmatrix.solve.eigen import check_residuals

    check_residuals([1e-16, 3e-12])
    for bad in ([1e-16, 1e-6], [np.nan], [np.inf, 1e-16]):
        with pytest.raises(RuntimeError, match="backward error"):
            check_residuals(bad)
