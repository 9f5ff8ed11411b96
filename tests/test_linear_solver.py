"""The linear solver of K_ff (fem_rodmatrix/solve/factorize.py, pardiso.py): PARDISO and MUMPS agree
(two independent direct solvers: different orderings, pivoting and libraries), the residual check
refuses a wrong factor, and the choice follows configure() / the environment / what is installed.

Models (mixed u-p formulation, so K_ff is a symmetric indefinite saddle-point matrix): the harmonic
coarse mesh (3663 matrix dofs) and the 3D ``line`` coarse mesh (2579), R = 1 cm sleeve, eta = 1e5;
``slow``: the 3D ``surface`` coarse mesh (29 880).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

from fem_rodmatrix.config import MatrixSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve import factorize as fz
from fem_rodmatrix.solve import pardiso
from fem_rodmatrix.solve.case import BucklingCase
from fem_rodmatrix.solve.condensation import Condensation, condensed_buckling_modes
from fem_rodmatrix.solve.linalg import petsc_local_csr, scipy_to_petsc

ETA = 1e5
SLEEVE = MatrixSpec(radius_m=0.01)
needs_pardiso = pytest.mark.skipif(pardiso.unavailable_reason() is not None,
                                   reason=f"PARDISO not available here: {pardiso.unavailable_reason()}")


@pytest.fixture(autouse=True)
def fresh_choice(monkeypatch):
    """Every test starts from the defaults (no configure(), no environment variables)."""
    monkeypatch.setattr(fz, "_config", {"linear_solver": None, "threads": None})
    for name in (fz.ENV_SOLVER, fz.ENV_THREADS, "OMP_NUM_THREADS"):
        monkeypatch.delenv(name, raising=False)


def _model(kind: str):
    """The blocks of a model, assembled without factorising (``method="full"``)."""
    case = BucklingCase(eta=ETA, outer="sleeve", matrix=SLEEVE)
    if kind == "harmonic":
        from fem_rodmatrix.fem.axisym import AxisymModel
        from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

        return AxisymModel(case, MeridianMeshSpec(level="coarse"), method="full")
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d

    return Solid3DModel(case, mesh_spec_3d("coarse", kind, SLEEVE), method="full")


@pytest.fixture(scope="module")
def harmonic():
    return _model("harmonic")


def _k_ff(model):
    k = model.blocks.k_ff
    return scipy_to_petsc(k) if not hasattr(k, "getSize") else k


def _condensed(model, solver: str, threads: int):
    """(S_1, f_1..8 pinned) with the factorisation of ``solver``."""
    fz.configure(solver, threads)
    b = model.blocks
    c = Condensation(_k_ff(model), b.k_fr, b.k_rr)
    assert c.factorisation.name == solver and c.factorisation.threads == threads
    f = condensed_buckling_modes(c.S1, model.k_rod, model.k_g, ETA, model.free_rod_dofs("pinned"), 8).f
    c.factorisation.destroy()
    return c.S1, f


def _assert_same_condensation(model, pairs):
    """S_1 and f_n of every (solver, threads) in ``pairs`` equal the first's to 1e-9 relative.
    Measured differences: S_1 6e-15 / 5e-16 / 1.2e-13 (harmonic / line / surface coarse), f_n <= 1.6e-14;
    the margin covers the condition number of finer meshes and other BLAS builds."""
    ref_s1, ref_f = _condensed(model, *pairs[0])
    for solver, threads in pairs[1:]:
        s1, f = _condensed(model, solver, threads)
        assert np.abs(s1 - ref_s1).max() <= 1e-9 * np.abs(ref_s1).max(), (solver, threads)
        np.testing.assert_allclose(f, ref_f, rtol=1e-9)


@needs_pardiso
def test_pardiso_and_mumps_give_the_same_harmonic_condensation(harmonic):
    _assert_same_condensation(harmonic, [("mumps", 1), ("pardiso", 1), ("pardiso", 2), ("mumps", 2)])


@needs_pardiso
def test_pardiso_and_mumps_give_the_same_3d_line_condensation():
    _assert_same_condensation(_model("line"), [("mumps", 1), ("pardiso", 2)])


@needs_pardiso
@pytest.mark.slow
def test_pardiso_and_mumps_give_the_same_3d_surface_condensation():
    _assert_same_condensation(_model("surface"), [("mumps", 1), ("pardiso", 2)])


@needs_pardiso
def test_residual_check_refuses_pardiso_with_mkl_default_settings(harmonic):
    """MKL's default iparm (no matching/scaling) perturbs pivots of the saddle-point block and the
    factor is wrong (measured: 3 perturbed pivots, relative residual 2.4e-3 > 1e-8); the project's
    settings perturb none and pass (6.3e-13)."""
    k = _k_ff(harmonic)
    bad = pardiso.PardisoFactorisation(petsc_local_csr(k), "cholesky", 1, iparm={})
    assert bad.perturbed_pivots > 0
    with pytest.raises(RuntimeError, match="pardiso factorisation of the matrix block is wrong"):
        fz.check_residual(k, bad)
    good = pardiso.PardisoFactorisation(petsc_local_csr(k), "cholesky", 1)
    assert good.perturbed_pivots == 0 and fz.check_residual(k, good) < 1e-10


@needs_pardiso
def test_pardiso_threads_take_effect_after_a_mumps_factorisation(harmonic, monkeypatch):
    """MUMPS limits OpenBLAS threads through threadpoolctl; PARDISO must still factorise with its
    own count (MKL's thread-local one: threadpoolctl's MKL limit used to pin it to 1 or 2)."""
    import pypardiso
    from threadpoolctl import threadpool_limits

    k = _k_ff(harmonic)
    with threadpool_limits(limits=1, user_api="blas"):  # pins MKL's local count too
        pass
    fz.MumpsFactorisation(k, "cholesky", 1).destroy()
    seen, original = [], pypardiso.PyPardisoSolver.factorize

    def spy(solver, a):
        seen.append(solver.libmkl.MKL_Get_Max_Threads())
        return original(solver, a)

    monkeypatch.setattr(pypardiso.PyPardisoSolver, "factorize", spy)
    for threads in (3, 1):
        pardiso.PardisoFactorisation(petsc_local_csr(k), "cholesky", threads).destroy()
    assert seen == [3, 1]


def test_residual_check_refuses_a_factor_of_another_matrix(harmonic):
    """A correct MUMPS factor of K_ff + 1e-6 max|diag| I solves the wrong system: the check must
    fire (solver-independent: a corrupted factor looks like this)."""
    k = _k_ff(harmonic)
    shifted = k.copy()
    shifted.shift(1e-6 * float(np.abs(k.getDiagonal().getArray()).max()))
    fact = fz.MumpsFactorisation(shifted, "cholesky", 1)
    with pytest.raises(RuntimeError, match="relative residual"):
        fz.check_residual(k, fact)
    assert fz.check_residual(shifted, fact) < 1e-10


def test_auto_is_mumps_and_pardiso_is_refused_where_it_cannot_run(harmonic, monkeypatch):
    """``auto`` is MUMPS (the measured choice, docs/benchmarks.md); ``pardiso`` without pypardiso
    (its import fails) or on a matrix over several ranks is bad input."""
    fz.configure("auto", 2)
    assert fz.choose(1) == ("mumps", 2) and fz.choose(2) == ("mumps", 2)
    fz.configure("pardiso")
    if pardiso.unavailable_reason() is None:
        assert fz.choose(1)[0] == "pardiso"
        with pytest.raises(ParameterError, match="shared-memory only"):
            fz.choose(2)
    monkeypatch.setitem(sys.modules, "pypardiso", None)  # import raises ImportError
    monkeypatch.setattr(pardiso, "_state", {})
    with pytest.raises(ParameterError, match="not installed here"):
        fz.factorize(_k_ff(harmonic))
    fz.configure("auto")
    assert fz.factorize(_k_ff(harmonic)).name == "mumps"


def test_default_threads(monkeypatch):
    """All the cores this process may use when it runs alone, 1 per rank under mpirun,
    OMP_NUM_THREADS when set (make sets 1), FEM_RODMATRIX_THREADS over that."""
    import os

    assert fz.choose(1)[1] == len(os.sched_getaffinity(0))
    assert fz.choose(2)[1] == 1
    monkeypatch.setattr(fz, "_world_size", lambda: 2)
    assert fz.choose(1)[1] == 1  # a one-rank matrix of an mpirun run (a case dealt to a rank)
    monkeypatch.setenv("OMP_NUM_THREADS", "1")
    assert fz.choose(1) == ("mumps", 1)
    monkeypatch.setenv(fz.ENV_THREADS, "2")
    assert fz.choose(1)[1] == 2


def test_environment_and_configure(monkeypatch):
    monkeypatch.setenv(fz.ENV_SOLVER, "MUMPS")
    monkeypatch.setenv(fz.ENV_THREADS, "3")
    assert fz.choose(1) == ("mumps", 3)
    fz.configure("mumps", 1)  # configure() wins over the environment
    assert fz.choose(1) == ("mumps", 1)
    fz.configure(None, None)  # both from the environment again (CLI options not given)
    assert fz.choose(1) == ("mumps", 3)


@pytest.mark.parametrize("name, value", [(fz.ENV_SOLVER, "superlu"), (fz.ENV_THREADS, "0"),
                                         (fz.ENV_THREADS, "two"), (fz.ENV_THREADS, "-1")])
def test_bad_environment_is_refused(monkeypatch, name, value):
    monkeypatch.setenv(name, value)
    with pytest.raises(ParameterError, match=name):
        fz.choose(1)


@pytest.mark.parametrize("kwargs", [{"linear_solver": "umfpack"}, {"threads": 0}, {"threads": 1.5}])
def test_bad_configure_is_refused(kwargs):
    with pytest.raises(ParameterError):
        fz.configure(**kwargs)


def test_versions_record_the_linear_solver_of_the_last_factorisation(harmonic, monkeypatch):
    from fem_rodmatrix.versions import software_versions

    monkeypatch.setattr(fz, "_record", {})
    assert software_versions()["linear_solver"] == "auto"  # before any factorisation: the choice
    fz.configure("mumps", 2)
    fz.factorize(_k_ff(harmonic)).destroy()
    versions = software_versions()
    assert (versions["linear_solver"], versions["linear_solver_threads"]) == ("mumps", "2")
    assert versions["threadpoolctl"] != "not installed"
