"""The 3D model with the shear-deformable (Timoshenko) rod (issue 14, docs/rod_theory.md section 9).

The rod is tied to the hole as a rigid section that rotates by its own rotation psi, ``u_x = -((y -
y_k) psi_y + (z - z_k) psi_z)``; K_G carries the section term. Checks:

* against the harmonic model's Timoshenko rod on the concentric scene (the same physics; the same rod
  nodes, so the same rod discretisation): the 3D-harmonic difference of f_1..f_4 is the matrix mesh's,
  the same with either rod theory; the Timoshenko-minus-Euler-Bernoulli shift is the harmonic model's
  (at L/a = 100 and, where the tie through psi instead of w' moves the shift by 4-13 %, at L/a = 25);
* the mirror-symmetry-reduced model (quarter with y/z twins, half) equals the full one
  (``symmetry="off"``), the full pencil the condensed one, the condensed participation the lifted one;
* switching theory keeps the K_ff object and its factorisation, and equals a model prepared with
  that theory (one rod, twin-reduced, half-reduced, several rods, the line coupling);
* ``mpi``: the switched models on 2 ranks equal the serial ones.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import MPI_RESULT, run_under_mpi

from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym import prepare_model as harmonic_model
from fem_rodmatrix.fem.solid3d import Solid3DPrepared, mesh_spec_3d, prepare_model
from fem_rodmatrix.fem.symmetry3d import TwinCondensation
from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
from fem_rodmatrix.rod.timoshenko import TimoshenkoBeam
from fem_rodmatrix.solve.case import BucklingCase

#: issue 14's fat rod (L = 0.1 m, a = 1 mm: L/a = 100) and matrix (R = 1 cm, nu_m = 0.45); eta = 12732 is
#: E_m = 1e5 Pa (sleeve, sliding matrix ends)
ETA = 12732.0
MATRIX = MatrixSpec(radius_m=0.01, poisson=0.45)
#: axial elements of both models (3D axial layers = harmonic n_x: the same uniform rod nodes)
N_X = 24
#: harmonic radial elements: its radial error (f moves by <= 3e-5 from 24 to 48) is well below the
#: 3D section mesh's (~5e-4), so the difference measures the 3D model's mesh error
N_R = 24


def _rod(l_over_a: float) -> RodSpec:
    return RodSpec(youngs_modulus_pa=1e9, radius_m=0.1 / l_over_a, length_m=0.1, poisson=0.3)


def _case(l_over_a: float = 100.0, matrix=MATRIX, outer: str = "sleeve", eta: float = ETA) -> BucklingCase:
    return BucklingCase(eta=eta, outer=outer, rod=_rod(l_over_a), matrix=matrix)


def _spec(matrix=MATRIX, n_x: int = N_X):
    """The coarse section (12 elements around the hole) with n_x uniform axial layers."""
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=0.1 / n_x, n_max=8)


def _forces(model, ends: str, n: int = 4, eta: float = ETA, **kwargs) -> np.ndarray:
    return np.array([m.f for m in model.solve(eta, ends, n, **kwargs).modes[:n]])


def _pair_forces(l_over_a: float) -> dict:
    """(model, theory, ends) -> f_1..f_4 of the 3D (quarter, default symmetry) and harmonic models,
    Euler-Bernoulli prepared and switched to Timoshenko; also the models under ``models``."""
    case = _case(l_over_a)
    eb3 = prepare_model(case, _spec(), use_cache=False)
    eba = harmonic_model(case, MeridianMeshSpec(n_x=N_X, n_r=N_R))
    models = {("3d", "eb"): eb3, ("3d", "t"): eb3.with_rod_theory("timoshenko"),
              ("axisym", "eb"): eba, ("axisym", "t"): eba.with_rod_theory("timoshenko")}
    out = {key + (ends,): _forces(m, ends) for key, m in models.items() for ends in ("pinned", "clamped")}
    out["models"] = models
    return out


@pytest.fixture(scope="module")
def fat():
    """L/a = 100: 17k dofs (quarter), ~3 s."""
    return _pair_forces(100.0)


def _shift(forces, model, ends):
    return forces[model, "t", ends] / forces[model, "eb", ends] - 1.0


# -- against the harmonic model ------------------------------------------------------------------------
def test_same_rod_nodes_as_the_harmonic_model(fat):
    np.testing.assert_allclose(fat["models"]["3d", "t"].beam.nodes, fat["models"]["axisym", "t"].beam.nodes,
                               atol=1e-12)
    assert isinstance(fat["models"]["3d", "t"].beam, TimoshenkoBeam)


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_timoshenko_3d_agrees_with_the_harmonic_model_to_the_mesh_error(fat, ends):
    """f_1..f_4, 3D / harmonic - 1 on the same rod nodes. Euler-Bernoulli (the mesh error of the 3D
    section, measured first): 0.9e-4 .. 8.3e-4 pinned, 2.1e-4 .. 4.9e-4 clamped. Timoshenko: the same
    size, per mode within 1.7e-5 of the Euler-Bernoulli difference (the matrix mesh does not see the
    rod theory). Asserted: the Euler-Bernoulli difference below 1.5e-3 (the issue's "3D coarse agrees
    to 5e-4", x 3), the Timoshenko one at most 1.25 x it, and per mode within 0.1 x it (x 6 the
    measured 0.02)."""
    d_eb = fat["3d", "eb", ends] / fat["axisym", "eb", ends] - 1.0
    d_t = fat["3d", "t", ends] / fat["axisym", "t", ends] - 1.0
    size = np.max(np.abs(d_eb))
    assert size < 1.5e-3, d_eb
    assert np.max(np.abs(d_t)) <= 1.25 * size, (d_t, d_eb)
    np.testing.assert_allclose(d_t, d_eb, atol=0.1 * size, rtol=0)


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_timoshenko_shift_equals_the_harmonic_models_at_l_over_a_100(fat, ends):
    """The Timoshenko - Euler-Bernoulli shift of f_1..f_4 (-0.37 .. -3.3 %, docs/rod_theory.md section
    5), 3D over harmonic: measured within 1.0e-3 of the shift (relative); asserted 2e-2 ("a few %")."""
    s3, sa = _shift(fat, "3d", ends), _shift(fat, "axisym", ends)
    assert np.all(sa < -3e-3), sa
    np.testing.assert_allclose(s3, sa, rtol=2e-2)


def test_the_tie_through_psi_decides_the_shift_at_l_over_a_25(monkeypatch):
    """L/a = 25 (R/a = 2.5), the same meshes: the shift (-21 .. -37 %) is the harmonic model's to
    3.6e-4 of itself (measured; asserted 1e-2). The same 3D rod tied through the slope w' of its
    deflection instead of psi (the Euler-Bernoulli tie, here wrong) is 3.9-13 % off the harmonic
    shift on every mode (measured), so it fails that check: the check sees the tie. At L/a = 100 the
    wrong tie moves the shift by only ~0.4 %."""
    forces = _pair_forces(25.0)
    eb3 = forces["models"]["3d", "eb"]
    monkeypatch.setattr(TimoshenkoBeam, "section_rotation_matrix",
                        lambda beam, x, derivative=0: beam.interpolation_matrix(x, 1 + derivative))
    slope_tied = eb3.with_rod_theory("timoshenko")
    monkeypatch.undo()
    for ends in ("pinned", "clamped"):
        sa = _shift(forces, "axisym", ends)
        np.testing.assert_allclose(_shift(forces, "3d", ends), sa, rtol=1e-2, err_msg=ends)
        wrong = _forces(slope_tied, ends) / forces["3d", "eb", ends] - 1.0
        assert np.min(np.abs(wrong / sa - 1.0)) > 2e-2, (ends, wrong, sa)


# -- switching theory: the factorisation is kept ------------------------------------------------------
def _assert_switched(eb, switched, fresh, ends="clamped", eta=ETA, rtol=1e-10):
    """The same K_ff object and factorisation, no new factorisation; the fresh model's forces (same
    matrices up to the assembly's round-off: measured 0 to 1e-13); back to Euler-Bernoulli."""
    assert type(switched) is Solid3DPrepared
    assert switched.blocks.k_ff is eb.blocks.k_ff
    assert switched.condensation.ksp is eb.condensation.ksp
    assert "factorisation" not in switched.timings and "factorisation" in eb.timings
    f_switched = _forces(switched, ends, eta=eta)
    np.testing.assert_allclose(f_switched, _forces(fresh, ends, eta=eta), rtol=rtol)
    np.testing.assert_allclose(_forces(switched.with_rod_theory("euler-bernoulli"), ends, eta=eta),
                               _forces(eb, ends, eta=eta), rtol=rtol)
    assert np.all(f_switched < _forces(eb, ends, eta=eta))


def test_switch_keeps_the_factorisation_and_equals_a_fresh_model(fat):
    """The quarter (twin-reduced) fat-rod model: switched = prepared with rod_theory="timoshenko"."""
    eb, switched = fat["models"]["3d", "eb"], fat["models"]["3d", "t"]
    assert isinstance(switched.condensation, TwinCondensation)
    fresh = prepare_model(_case(), _spec(), rod_theory="timoshenko", use_cache=False)
    _assert_switched(eb, switched, fresh)
    assert eb.with_rod_theory("euler-bernoulli") is eb
    result = switched.solve(ETA, "clamped", 4)
    assert dict(result.mesh)["rod_theory"] == "timoshenko"
    assert dict(eb.solve(ETA, "clamped", 4).mesh)["rod_theory"] == "euler-bernoulli"
    assert not any("Euler-Bernoulli rod" in w for w in result.warnings)


def test_unknown_rod_theory_refused(fat):
    with pytest.raises(ParameterError) as err:
        fat["models"]["3d", "eb"].with_rod_theory("shear")
    assert err.value.parameter == "rod_theory"
    with pytest.raises(ParameterError) as err:
        prepare_model(_case(), _spec(), rod_theory="haringx")
    assert err.value.parameter == "rod_theory"


# -- the symmetry-reduced model ------------------------------------------------------------------------
#: f_n, participations: two factorisations of the same problem, measured <= 9e-13 (reduced against
#: symmetry="off", whose O-grid is the mirror image to 5e-10 L), x 1e4
F_TOL = 1e-8
SMALL_ETA = 1e3  # critical n = 2-3 on 10 rod elements
OFFSET = MatrixSpec(radius_m=0.01, poisson=0.45, rod_offset_m=0.0025)


def _small_spec(matrix):
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=0.01, far_field_size_m=0.02, n_max=2)


@pytest.fixture(scope="module")
def concentric_pair():
    """(reduced quarter, full) fat-rod models, free outer surface, Euler-Bernoulli and switched."""
    case = _case(outer="free", eta=SMALL_ETA)
    reduced = prepare_model(case, _small_spec(MATRIX), use_cache=False)
    full = prepare_model(case, _small_spec(MATRIX), use_cache=False, symmetry="off")
    return reduced, reduced.with_rod_theory("timoshenko"), full, full.with_rod_theory("timoshenko")


def _assert_same(a, b, ends):
    ra, rb = a.solve(SMALL_ETA, ends, 6), b.solve(SMALL_ETA, ends, 6)
    assert len(ra.modes) == len(rb.modes)
    np.testing.assert_allclose([m.f for m in ra.modes], [m.f for m in rb.modes], rtol=F_TOL, err_msg=ends)
    assert [(m.n, m.plane, m.kind) for m in ra.modes] == [(m.n, m.plane, m.kind) for m in rb.modes]
    np.testing.assert_allclose([m.participation for m in ra.modes], [m.participation for m in rb.modes],
                               rtol=F_TOL, atol=F_TOL)
    assert dict(ra.mesh)["rod_theory"] == dict(rb.mesh)["rod_theory"]


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_reduced_quarter_equals_the_full_model(concentric_pair, ends):
    """Timoshenko, quarter with y/z twins (TwinCondensation) against symmetry="off": measured
    <= 7.5e-13 (f), 1e-10 (participations, free outer surface); the factorisation kept by both."""
    reduced_eb, reduced, full_eb, full = concentric_pair
    _assert_same(reduced, full, ends)
    for eb, t in ((reduced_eb, reduced), (full_eb, full)):
        assert t.condensation.ksp is eb.condensation.ksp


def test_switched_quarter_full_pencil_and_lifted_fields(concentric_pair):
    """The switched twin-reduced model's full pencil (both families' blocks of the new tie; SLEPc on
    the Timoshenko K_G, singular on psi) equals its condensed solve (measured 3e-13), and the condensed
    participation its lifted fields' (the second family's lift, measured ~1e-10; 1e-6 asserted, as
    test_scenes)."""
    reduced = concentric_pair[1]
    np.testing.assert_allclose(_forces(reduced, "pinned", eta=SMALL_ETA, method="full"),
                               _forces(reduced, "pinned", eta=SMALL_ETA), rtol=F_TOL)
    q = reduced.solve_with_vectors(SMALL_ETA, "pinned", 4).rod_vectors[:, :4]
    fields = reduced.lift_fields(q)
    lifted = np.array([reduced.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
    np.testing.assert_allclose(reduced.participation_condensed(q), lifted, rtol=1e-6, atol=1e-8)


def test_reduced_half_equals_the_full_model():
    """Off-axis rod (e = R / 4, sleeve): the half (two families stacked, no twins) switched from
    Euler-Bernoulli against symmetry="off" prepared with the Timoshenko rod (measured <= 9e-13); ~6 s."""
    case = _case(matrix=OFFSET, eta=SMALL_ETA)
    reduced_eb = prepare_model(case, _small_spec(OFFSET), use_cache=False)
    reduced = reduced_eb.with_rod_theory("timoshenko")
    assert not reduced.discretisation.twins and reduced.discretisation.plan.section == "half"
    full = prepare_model(case, _small_spec(OFFSET), use_cache=False, symmetry="off", rod_theory="timoshenko")
    for ends in ("pinned", "clamped"):
        _assert_same(reduced, full, ends)
    assert reduced.condensation.ksp is reduced_eb.condensation.ksp
    assert reduced.blocks.k_ff is reduced_eb.blocks.k_ff


# -- several rods ---------------------------------------------------------------------------------------
def test_several_rods_switch():
    """Two fat rods 5 a apart (the full model: several rods are not mirror-reduced): the switched model
    is the fresh Timoshenko one with the same factorisation, and the shift f_EB / f_T - 1 of each of
    the 4 lowest pinned modes (n = 2, 3 of each rod's planes, in phase and in opposition: 2.1e-3 ..
    7.3e-3) is the first-order estimate of docs/rod_theory.md section 7, ``pi^2 n^2 (phi min(n^2 / f,
    1) + (a/L)^2 / 4)``, to estimate / measured 1.018 .. 1.053 (the single rod on this mesh: 1.02 ..
    1.05; exact sines 0.99 .. 1.00, the 10-element rod's own error adds the rest); asserted (0.95,
    1.15). ~20 s."""
    from fem_rodmatrix.analytic.rod_theory_error import mode_error

    matrix = MatrixSpec(radius_m=0.01, poisson=0.45, rod_positions_m=[[-0.0025, 0.0], [0.0025, 0.0]])
    case = _case(matrix=matrix, eta=SMALL_ETA)
    eb = prepare_model(case, _small_spec(matrix), use_cache=False)
    switched = eb.with_rod_theory("timoshenko")
    # on the same mesh: two builds of a several-rod mesh in one process may differ (measured: 970, 980
    # and 990 cells, the forces then 1e-3 apart)
    fresh = prepare_model(case, _small_spec(matrix), rod_theory="timoshenko", mesh_data=eb.discretisation.mesh_data)
    _assert_switched(eb, switched, fresh, ends="pinned", eta=SMALL_ETA)
    modes_eb = eb.solve(SMALL_ETA, "pinned", 4).modes[:4]
    result = switched.solve(SMALL_ETA, "pinned", 4)
    assert [(m.n, m.plane) for m in result.modes[:4]] == [(m.n, m.plane) for m in modes_eb]
    measured = np.array([e.f / t.f - 1.0 for e, t in zip(modes_eb, result.modes)])
    estimate = mode_error([m.n for m in modes_eb], [m.f for m in modes_eb], 0.01, 0.3, "pinned")
    assert np.all((0.95 < estimate / measured) & (estimate / measured < 1.15)), (estimate, measured)
    mesh = dict(result.mesh)
    assert mesh["rod_theory"] == "timoshenko" and len(mesh["mode_rod_correlations"][0]) == 2


def test_line_coupling_switch():
    """The line coupling ties w only (u_x = 0 on the axis): the switched model is the fresh one and the
    shift has the fat rod's size (measured -0.4 .. -3.0 % on the coarse line mesh, 1.9k dofs)."""
    case = _case()
    spec = mesh_spec_3d("coarse", "line", MATRIX)
    eb = prepare_model(case, spec, use_cache=False)
    switched = eb.with_rod_theory("timoshenko")
    fresh = prepare_model(case, spec, rod_theory="timoshenko", mesh_data=eb.discretisation.mesh_data)
    _assert_switched(eb, switched, fresh, ends="pinned")
    shift = _forces(switched, "pinned") / _forces(eb, "pinned") - 1.0
    assert np.all((-4e-2 < shift) & (shift < -3e-3)), shift


# -- MPI ------------------------------------------------------------------------------------------------
def _mpi_values() -> dict:
    """Switched Timoshenko models (quarter, half, full; free outer surface): f, participations of the
    condensed route and of the lifted fields (the distributed tie rows, K_fr and the twin lift)."""
    out = {}
    for name, matrix, symmetry in (("quarter", MATRIX, "auto"), ("half", OFFSET, "auto"), ("full", MATRIX, "off")):
        case = _case(matrix=matrix, outer="free", eta=SMALL_ETA)
        model = prepare_model(case, _small_spec(matrix), use_cache=False, symmetry=symmetry).with_rod_theory("timoshenko")
        solution = model.solve_with_vectors(SMALL_ETA, "pinned", 4)
        q = solution.rod_vectors[:, :2]
        fields = model.lift_fields(q)
        out[name] = [m.f for m in solution.result.modes]
        out[name + "-participation"] = [m.participation for m in solution.result.modes]
        out[name + "-lifted"] = [model.participation(q[:, j], fields[j]) for j in range(2)]
    return out


@pytest.mark.mpi
@pytest.mark.slow
def test_mpi_two_ranks_agree_with_serial():
    """2 ranks against 1: measured f 2.4e-13, participations 1.2e-12, lifted 6e-11; asserted 1e-8
    (round-off of two factorisation orders, as tests/test_symmetry3d.py)."""
    parallel, serial = run_under_mpi(__file__), _mpi_values()
    for key, values in serial.items():
        np.testing.assert_allclose(parallel[key], values, rtol=F_TOL, atol=1e-12, err_msg=key)


if __name__ == "__main__":  # the parallel side of the MPI test
    from mpi4py import MPI

    values = _mpi_values()
    if MPI.COMM_WORLD.rank == 0:
        print(MPI_RESULT + json.dumps(values), flush=True)
