"""Scenes of issue 16 (docs/scenes.md): the off-axis rod, the rectangular block, several rods; study
cases choosing the rod theory.

Each expected value names its source beside it. The 3D cases run on one small structured mesh family
(10 rod elements, eta = 1e4, critical n = 3; ~23k dofs, ~10 s a preparation here), so the fast part
of this file is six preparations (the slow ones check convergence and the far-apart limit).
"""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix import models
from fem_rodmatrix.cli import main
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.case import BucklingCase, Geometry
from fem_rodmatrix.study import CaseSpec, load_study, point_id

ROD = RodSpec()
RADIUS_M = 0.01  # the paper's matrix radius R (sleeve)
ETA = 1e4
#: offsets of the quadratic check: R/16 and R/8 (e / R small; R/4 is in docs/scenes.md)
OFFSETS_M = (0.0, RADIUS_M / 16, RADIUS_M / 8)


def small_spec(matrix: MatrixSpec, grading: float = 2.0):
    """10 rod elements (h = L/10: n = 3 spans 3.3 elements, a-priori error < 0.1 %), far field L/10
    (times R / 1 cm beyond R = 1 cm, as :func:`~fem_rodmatrix.fem.solid3d.mesh_spec_3d` scales it)."""
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d

    h = ROD.length_m / 10
    far = h * max(1.0, matrix.radius_m / RADIUS_M)
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=h, far_field_size_m=far, n_max=3,
                        elements_per_half_wavelength=3, grading=grading)


@pytest.fixture(scope="module")
def offset_results():
    """e -> (BucklingResult at ETA, pinned, sleeve, sliding ends) on the small mesh family."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    out = {}
    for e in OFFSETS_M:
        matrix = MatrixSpec(radius_m=RADIUS_M, rod_offset_m=e)
        out[e] = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix), small_spec(matrix)).solve(ETA, "pinned", n_modes=4)
    return out


def plane_mode(result, n: int, plane: str) -> float:
    """f of the n-half-wave mode in ``plane`` (y: along the offset, z: across it)."""
    (f,) = [m.f for m in result.modes if m.n == n and m.plane == plane]
    return f


# -- off-axis rod: refusals ---------------------------------------------------------------------------
@pytest.mark.parametrize("offset, allowed", [(-1e-3, r"in \[0, matrix_radius_m - rod_radius_m\)"),
                                             (float("nan"), r"in \[0, matrix_radius_m - rod_radius_m\)"),
                                             (0.0099, r"in \[0, 0.0098985\) m \(e \+ a < R")])
def test_offset_outside_the_matrix_is_refused(offset, allowed):
    with pytest.raises(ParameterError, match="rod_offset_m.*" + allowed):
        Geometry(matrix=MatrixSpec(radius_m=RADIUS_M, rod_offset_m=offset))


def test_offset_refusals_on_the_command_line_write_nothing(capsys, tmp_path):
    vtk = tmp_path / "vtk"
    for argv, message in (
            (["--rod-offset-m=-0.001"], "invalid rod_offset_m = -0.001: allowed a length in [0, "),
            (["--rod-offset-m", "0.0099"], "invalid rod_offset_m = 0.0099: allowed in [0, 0.0098985) m"),
            (["--rod-offset-m", "0.0025", "--model", "axisym"], "allowed 0 for model axisym"),
            (["--rod-offset-m", "0.0025", "--model", "3d", "--coupling", "line"], "surface for an off-axis rod")):
        assert main(["buckle", "--eta", "1e4", "--vtk", str(vtk), *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err
    assert not vtk.exists()


def test_axisymmetric_models_refuse_an_offset():
    geometry = Geometry(matrix=MatrixSpec(rod_offset_m=0.002))
    for name in ("axisym", "winkler"):
        with pytest.raises(ParameterError, match=f"rod_offset_m.*0 for model {name}"):
            models.prepare(name, geometry)
    with pytest.raises(ParameterError, match=r"case\.0\.model.*3d for this scene \(matrix.rod_offset_m = 0.002 m"):
        load_study("template", ["matrix.rod_offset_m=0.002"])  # case 0 of template is winkler


# -- off-axis rod: physics ----------------------------------------------------------------------------
def test_small_offset_recovers_the_concentric_result(offset_results):
    """e -> 0: f(e) is even in e on this mesh family (mirror-symmetric meshes), so the Richardson
    limit (4 f(e) - f(2e)) / 3 of each plane's critical mode removes the e^2 term and must give the
    concentric mesh's twin f to O(e^4) (measured 5e-6 relative; 3e-5 allowed). The concentric 3D f
    itself is the harmonic model's (independent, exact 3D for this scene; default meridian mesh,
    converged to 1e-5 against the fine one) to the 3D cross-section's mesh error (measured +3.4e-4;
    1e-3 allowed)."""
    f0 = plane_mode(offset_results[0.0], 3, "yz")
    e1, e2 = OFFSETS_M[1:]
    for plane in ("y", "z"):
        limit = (4 * plane_mode(offset_results[e1], 3, plane) - plane_mode(offset_results[e2], 3, plane)) / 3
        assert limit == pytest.approx(f0, rel=3e-5), plane
    harmonic = models.prepare("axisym", Geometry(matrix=MatrixSpec(radius_m=RADIUS_M))).solve(ETA, "pinned")
    assert f0 == pytest.approx(harmonic.f_cr, rel=1e-3)


def test_offset_shift_is_quadratic_in_e(offset_results):
    """f(e) - f(0) for e and 2e: ratio 4 for a shift ~ e^2 (an odd, linear term is forbidden by the
    mirror symmetry e -> -e; it would give 2, a cubic 8). The e^4 term moves the ratio by
    12 (c4 / c2) e^2: measured 4.035 at (R/16, R/8) in both planes and 4.146 at (R/8, R/4), the 4x
    growth of that term; 0.1 allowed (~3x the measured deviation)."""
    f0 = plane_mode(offset_results[0.0], 3, "yz")
    e1, e2 = OFFSETS_M[1:]
    for plane in ("y", "z"):
        ratio = (plane_mode(offset_results[e2], 3, plane) - f0) / (plane_mode(offset_results[e1], 3, plane) - f0)
        assert ratio == pytest.approx(4.0, abs=0.1), plane


def test_critical_mode_deflects_across_the_offset(offset_results):
    """The mirror symmetry z -> -z makes every mode deflect exactly along (0 deg) or across (90 deg)
    the offset; the critical one is across it (measured f_z < f_y at every e > 0: 20.3217 < 20.3333
    at R/16). Physically: the rod nearer the held sleeve on +y finds the thin matrix wall between
    them stiffest when it moves towards it (squeezing the nearly incompressible ligament), less when
    it slides parallel to it; both planes stiffen against the concentric rod."""
    f0 = plane_mode(offset_results[0.0], 3, "yz")
    for e in OFFSETS_M[1:]:
        result = offset_results[e]
        angles = dict(result.mesh)["mode_plane_angles_deg"]
        assert len(angles) == len(result.modes)
        for mode, angle in zip(result.modes, angles):
            assert angle == pytest.approx({"y": 0.0, "z": 90.0}[mode.plane], abs=1e-4)
        assert result.modes[0].plane == "z" and result.f_cr == plane_mode(result, 3, "z")
        assert f0 < plane_mode(result, 3, "z") < plane_mode(result, 3, "y")
        assert dict(result.mesh)["rod_offset_m"] == e


# -- study cases choose the rod theory ----------------------------------------------------------------
def test_case_rod_theory_is_validated_like_the_cli():
    for model in ("axisym", "winkler"):
        assert CaseSpec(model=model, rod_theory="timoshenko").rod_theory == "timoshenko"
    assert CaseSpec(model="axisym", rod_theory="timoshenko").label.endswith("-timoshenko")
    with pytest.raises(ParameterError, match="case.rod_theory.*euler-bernoulli, timoshenko"):
        CaseSpec(rod_theory="kirchhoff")
    # as buckle --rod-theory: the 3D model has the Timoshenko rod too (docs/rod_theory.md section 9)
    assert CaseSpec(model="3d", rod_theory="timoshenko").label.endswith("-timoshenko")


def test_case_rod_theory_in_a_study_file_names_the_case():
    assert load_study("coupling", ["case.0.rod_theory=timoshenko"]).cases[0].rod_theory == "timoshenko"  # 3d
    with pytest.raises(ParameterError, match=r"case\.0\.rod_theory"):
        load_study("coupling", ["case.0.rod_theory=kirchhoff"])


def test_point_ids_of_earlier_studies_are_unchanged_by_the_new_field():
    """A case at the default rod theory and a concentric matrix keep the point id they had before
    those fields existed (the hash of the earlier key, recomputed here from the same recipe)."""
    import hashlib
    import json
    from dataclasses import asdict

    study = load_study("template")
    case = study.cases[0]
    from fem_rodmatrix.later_fields import LATER_FIELDS
    from fem_rodmatrix.study import CASE_LATER_FIELDS

    # the case's fields before the later ones (rod_theory, the scene table, accuracy, ...) existed
    later = set(LATER_FIELDS) | set(CASE_LATER_FIELDS)
    old = {k: v for k, v in asdict(case).items() if k not in later} | {"eta_values": None}
    key = {"rod": asdict(study.rod), "matrix": {"radius_m": study.matrix.radius_m, "poisson": study.matrix.poisson},
           "case": old, "ends": "pinned", "eta": 1e5}
    expected = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    assert point_id(study, case, "pinned", 1e5) == expected


def test_timoshenko_case_reaches_its_model(tmp_path):
    """A study case's rod_theory reaches the model through the sweep: the row's f_cr is the one the
    registry gives for that rod theory directly (same computation by another route: 1e-10), and the
    Timoshenko rod, shear-flexible, buckles below the Euler-Bernoulli one (harmonic and Winkler)."""
    from fem_rodmatrix.study import study_from_document
    from fem_rodmatrix.sweep import run_sweep

    cases = [{"model": model, "mesh": "coarse", "rod_theory": theory, "label": f"{model}-{theory}"}
             for model in ("axisym", "winkler") for theory in ("euler-bernoulli", "timoshenko")]
    document = {"study": {"name": "rod_theory", "ends": ["pinned"]}, "eta": {"start": 1e5, "stop": 1e5, "points": 1},
                "case": cases}
    rows = {r["label"]: r for r in run_sweep(study_from_document(document, "rod_theory"), tmp_path, log=lambda *_: None)}
    direct = models.prepare("axisym", Geometry(), models.ModelOptions(level="coarse", rod_theory="timoshenko"))
    assert rows["axisym-timoshenko"]["f_cr"] == pytest.approx(direct.solve(1e5, "pinned").f_cr, rel=1e-10)
    for model in ("axisym", "winkler"):
        assert rows[f"{model}-timoshenko"]["f_cr"] < rows[f"{model}-euler-bernoulli"]["f_cr"]



@pytest.mark.slow
def test_offset_shift_is_the_same_on_a_tetrahedral_mesh():
    """An independent discretisation of the same off-axis scene: the OpenCASCADE cut cylinder meshed
    with graded tetrahedra (no O-grid, no mirror symmetry) against the O-grid, for a thick rod (a = 2 mm,
    e = 3 mm, eta = 1e3, where a tet mesh stays small). The meshes differ by 0.34 % in f itself, but the
    offset's effect f(e) / f(0) of the critical (across) and of the along mode agrees: measured
    1.02073 / 1.02043 and 1.06613 / 1.06499 (3e-4 and 1.1e-3); 3e-3 allowed (the ratio of two
    0.3 %-level mesh errors, ~2x the larger difference)."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
    from fem_rodmatrix.mesh import mesh_spec_for_level

    rod, eta = RodSpec(radius_m=0.002), 1e3
    shifts = {}
    for kind in ("structured", "tet"):
        f = {}
        for e in (0.0, 0.003):
            matrix = MatrixSpec(radius_m=RADIUS_M, rod_offset_m=e)
            spec = (mesh_spec_3d("coarse", "surface", matrix) if kind == "structured"
                    else mesh_spec_for_level("coarse", "surface", "tet"))
            f[e] = Solid3DModel(BucklingCase(eta=eta, rod=rod, matrix=matrix), spec).solve(eta, "pinned", n_modes=4)
        f0 = f[0.0].f_cr
        shifts[kind] = [plane_mode(f[0.003], 3, plane) / f0 for plane in ("z", "y")]
    np.testing.assert_allclose(shifts["tet"], shifts["structured"], rtol=3e-3)

# -- rectangular block --------------------------------------------------------------------------------
def harmonic_f_cr(radius_m: float, outer: str) -> float:
    """f_cr of the concentric cylinder by the harmonic model (default meridian mesh, ETA, pinned)."""
    geometry = Geometry(outer=outer, matrix=MatrixSpec(radius_m=radius_m))
    return models.prepare("axisym", geometry).solve(ETA, "pinned").f_cr


def block_result(w_y: float, w_z: float, outer: str = "fixed"):
    """The block |y| <= w_y, |z| <= w_z on the small mesh family (pinned, sliding ends, ETA)."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    matrix = MatrixSpec(shape="block", block_half_width_m=w_y, block_half_width_z_m=w_z)
    case = BucklingCase(eta=ETA, outer=outer, matrix=matrix)
    return Solid3DModel(case, small_spec(matrix)).solve(ETA, "pinned", n_modes=4)


@pytest.mark.parametrize("matrix, parameter, allowed", [
    (dict(shape="prism"), "matrix_shape", "one of cylinder, block"),
    (dict(block_half_width_m=0.02), "block_half_width_m", "unset for matrix_shape cylinder"),
    (dict(shape="block", block_half_width_z_m=-1.0), "block_half_width_z_m", "> 0"),
    (dict(shape="block", block_half_width_m=0.005, rod_offset_m=0.005), "rod_offset_m",
     r"in \[0, 0.0048985\) m \(e \+ a < W_y"),
])
def test_block_refusals(matrix, parameter, allowed):
    with pytest.raises(ParameterError, match=f"invalid {parameter} = .*allowed {allowed}"):
        Geometry(matrix=MatrixSpec(**matrix))


def test_block_refusals_on_the_command_line(capsys):
    for argv, message in ((["--matrix-shape", "block", "--model", "axisym"], "invalid matrix_shape = 'block': "
                           "allowed cylinder for model axisym"),
                          (["--block-half-width-m", "0.02"], "invalid block_half_width_m = 0.02: allowed unset"),
                          (["--matrix-shape", "block", "--model", "3d", "--coupling", "line"], "or a block")):
        assert main(["buckle", "--eta", "1e4", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err


def test_square_block_modes_come_in_degenerate_pairs():
    """A centred square block maps onto itself under a 90-degree turn, so every lateral mode is a
    degenerate y/z pair; its O-grid (hole points at 45 degrees joined to the corners) has that
    symmetry too, so the pairs are degenerate to round-off (measured split 3e-13; 1e-9 allowed, far
    below the mesh error ~3e-4) and merged ("yz"). With the outer faces fixed the block's f_cr lies
    between the concentric cylinders it contains and is contained in (R = W: 21.45, R = sqrt(2) W:
    20.11, harmonic model; domain monotonicity of the energy with u = 0 outside): measured 21.11,
    1.6 % above the lower and 5 % below the upper bound, ~50x the mesh error."""
    w = RADIUS_M
    result = block_result(w, w)
    assert all(m.plane == "yz" for m in result.modes), [m.plane for m in result.modes]
    assert dict(result.mesh)["twin_split_max"] < 1e-9
    assert "mode_plane_angles_deg" not in dict(result.mesh)
    assert harmonic_f_cr(np.sqrt(2) * w, "fixed") < result.f_cr < harmonic_f_cr(w, "fixed")


def test_rectangular_block_buckles_towards_its_far_walls():
    """W_y = 1.5 W_z: the modes come apart in the two planes (exactly along y or z by the mirror
    symmetries); the critical one deflects along y, towards the farther walls (measured 20.196 along
    y, 20.618 along z for n = 3), and f_cr lies between the cylinders R = W_z and R = |(W_y, W_z)|
    (harmonic, outer fixed, as for the square)."""
    w_y, w_z = 1.5 * RADIUS_M, RADIUS_M
    result = block_result(w_y, w_z)
    angles = dict(result.mesh)["mode_plane_angles_deg"]
    for mode, angle in zip(result.modes, angles):
        assert angle == pytest.approx({"y": 0.0, "z": 90.0}[mode.plane], abs=1e-4)
    assert result.modes[0].plane == "y" and plane_mode(result, 3, "y") < plane_mode(result, 3, "z")
    assert harmonic_f_cr(np.hypot(w_y, w_z), "fixed") < result.f_cr < harmonic_f_cr(w_z, "fixed")


@pytest.mark.slow
def test_large_block_converges_to_the_unbounded_foundation():
    """Square blocks of half-width L/4, L/2, L (outer faces fixed) against the exact unbounded
    foundation (analytic exact-infinite: the rigid bonded section in an infinite matrix, sliding
    ends, f_cr = 18.0849 at n = 3): the excess falls monotonically, measured +2.27 %, +0.168 %,
    +0.131 %, the last two at this mesh's floor (the small family's cross-section and far-field
    error); 0.3 % allowed for the largest (~2x that floor), and each step must not grow."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum

    spectrum, _ = winkler_spectrum(ETA, "pinned", ROD, MatrixSpec(), foundation="exact-infinite", outer="free", n_modes=4)
    unbounded = float(np.min(spectrum.forces))
    excess = [block_result(w, w).f_cr / unbounded - 1.0 for w in (ROD.length_m / 4, ROD.length_m / 2, ROD.length_m)]
    assert all(x > 0 for x in excess), excess  # a fixed outer face only stiffens
    assert excess[0] > excess[1] > excess[2], excess
    assert excess[2] < 3e-3, excess


# -- several rods -------------------------------------------------------------------------------------
def rods_result(positions, radius_m: float, grading: float = 2.0, n_modes: int = 4):
    """Rods at ``positions`` in a cylinder (sleeve, sliding ends, ETA, pinned) on the small family."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    matrix = MatrixSpec(radius_m=radius_m, rod_positions_m=positions)
    case = BucklingCase(eta=ETA, matrix=matrix)
    return Solid3DModel(case, small_spec(matrix, grading)).solve(ETA, "pinned", n_modes=n_modes)


@pytest.mark.parametrize("matrix, allowed", [
    (dict(rod_positions_m=[[0.0, 0.0], [1e-4, 0.0]]), r"rods apart \(centre distance > 2 a = 0.000203 m; rods 0 and 1"),
    (dict(rod_positions_m=[[0.0099, 0.0]]), r"rod centres inside the matrix \(\|\(y, z\)\| \+ a < R = 0.01 m"),
    (dict(rod_positions_m=[[0.0, 0.0]] * 9), r"a list of 1..8 rod centres"),
    (dict(rod_positions_m=[[0.0, "a"]]), r"a list of 1..8 rod centres"),
    (dict(rod_positions_m=[[0.0, float("inf")]]), r"a list of 1..8 rod centres"),
    (dict(rod_positions_m=[[0.002, 0.0]], rod_offset_m=0.001), r"0 with rod_positions_m"),
])
def test_rod_position_refusals(matrix, allowed):
    with pytest.raises(ParameterError, match=allowed):
        Geometry(matrix=MatrixSpec(**matrix))


def test_rod_position_refusals_on_the_command_line(capsys):
    two = "--rod-positions-m=-0.002,0;0.002,0"
    for argv, message in (([two, "--model", "axisym"], "invalid rod_positions_m = [[-0.002, 0.0], [0.002, 0.0]]: "
                           "allowed unset for model axisym"),
                          (["--rod-positions-m", "0.001"], "invalid rod_positions_m = '0.001': allowed rod centres Y,Z"),
                          ([two, "--model", "3d", "--coupling", "line"], "several rods")):
        assert main(["buckle", "--eta", "1e4", *argv]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err


def test_close_pair_buckles_in_phase_first():
    """Two rods 10 a apart (centres at +-5 a on y): the mirror y -> -y maps each rod onto the other,
    so every mode moves both alike, in phase or in opposition (amplitude ratio and |correlation|
    1 to the mesh's asymmetry: measured >= 0.99984 and 1 to 6 digits; 1e-2 and 1e-3 allowed). The
    lowest modes are in phase, the first in opposition well above (measured f_cr 16.28 along y,
    17.45 across; opposition from 25.69): moving together the rods share the matrix between them,
    which lowers the foundation per rod, below the single concentric rod's f_cr (harmonic model,
    20.31)."""
    spacing = 10 * ROD.radius_m
    result = rods_result([[-spacing / 2, 0.0], [spacing / 2, 0.0]], RADIUS_M, n_modes=8)
    mesh = dict(result.mesh)
    for amplitudes, correlations in zip(mesh["mode_rod_amplitudes"], mesh["mode_rod_correlations"]):
        assert min(amplitudes) > 0.99 and min(abs(c) for c in correlations) > 0.999
    phases = [np.sign(min(c)) for c in mesh["mode_rod_correlations"]]
    assert phases[:2] == [1.0, 1.0] and -1.0 in phases, phases
    assert result.modes[0].plane == "y" and result.modes[1].plane == "z"
    assert result.f_cr < harmonic_f_cr(RADIUS_M, "sleeve")


def test_pair_participation_by_both_routes_and_opposition_is_local():
    """A thin free matrix (R = 3 mm, outer free) around a close pair: the column modes (f ~ 1, 4, 9:
    the Euler column, both rods and the matrix moving together) are global, the first mode in
    opposition is local (the rods' mean deflection vanishes, the outer surface stays still). The
    participation from the condensation's kept rows equals the one from the lifted fields (two
    routes: measured to 1e-9 relative, 1e-6 allowed; absolutely 1e-8 for the opposition modes'
    ~3e-14)."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    spacing = 10 * ROD.radius_m
    matrix = MatrixSpec(radius_m=0.003, rod_positions_m=[[-spacing / 2, 0.0], [spacing / 2, 0.0]])
    model = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix, outer="free"), small_spec(matrix))
    solution = model.solve_with_vectors(ETA, "pinned", n_modes=8)
    q = solution.rod_vectors[:, :8]
    fields = model.lift_fields(q)
    lifted = np.array([model.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
    np.testing.assert_allclose(model.participation_condensed(q), lifted, rtol=1e-6, atol=1e-8)
    result, mesh = solution.result, dict(solution.result.mesh)
    kinds = {("in phase" if min(c) > 0 else "opposition", m.kind) for m, c in zip(result.modes, mesh["mode_rod_correlations"])}
    assert ("opposition", "local") in kinds and ("in phase", "global") in kinds
    assert result.modes[0].kind == "global" and result.modes[0].f == pytest.approx(1.0, abs=0.01)

@pytest.mark.slow
def test_rods_far_apart_recover_the_single_rod():
    """Rods at y = +-L/2 (spacing L, qd = 3 pi ~ 9.4 for the critical n = 3) in a sleeve of R = 2L:
    their interaction ~exp(-qd) is negligible, so the four n = 3 modes (two planes, in phase and in
    opposition) must be the single rod's at (L/2, 0) on the same mesh family (each rod's O-grid the
    same): measured within 5.8e-5 of it and within 1.0e-4 of each other; 1e-3 allowed (issue 16)."""
    half = ROD.length_m / 2
    pair = rods_result([[-half, 0.0], [half, 0.0]], 2 * ROD.length_m)
    single = rods_result([[half, 0.0]], 2 * ROD.length_m)
    f_pair = sorted(m.f for m in pair.modes if m.n == 3)
    f_single = [m.f for m in single.modes if m.n == 3]
    assert len(f_pair) == 4 and len(f_single) == 2
    for f in f_pair:
        assert min(abs(f / g - 1.0) for g in f_single) < 1e-3, (f_pair, f_single)
    assert f_pair[-1] / f_pair[0] - 1.0 < 1e-3



@pytest.mark.slow
def test_square_array_modes_come_in_degenerate_pairs():
    """Four rods at the corners (+-5 a, +-5 a) of a square: a quarter turn maps the scene onto
    itself, so its lateral modes pair up (the vector representation of the square's symmetry group).
    The square array is a ring of 4, meshed by turns (C_4-symmetric): the lowest six eigenpairs are
    three pairs (n = 3, 2, 4; measured splits 6.2e-15, 0, 4.7e-15 against 17 % between pairs; 5e-4
    allowed, the bound the earlier whole-section mesh needed), and each pair is reported as one mode
    (plane "yz"), so Delta f/f_cr is the 17 % gap, not a split."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    s = 5 * ROD.radius_m
    matrix = MatrixSpec(radius_m=RADIUS_M, rod_positions_m=[[s, s], [-s, s], [-s, -s], [s, -s]])
    solution = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix), small_spec(matrix)).solve_with_vectors(
        ETA, "pinned", n_modes=4)
    f = np.asarray(solution.f)[:6]
    for lower, upper in zip(f[0::2], f[1::2]):
        assert upper / lower - 1.0 < 5e-4, f
    assert f[2] / f[1] - 1.0 > 0.1, f  # distinct pairs stay apart
    modes = solution.result.modes[:3]
    assert [m.n for m in modes] == [3, 2, 4] and all(m.plane == "yz" for m in modes), modes
    np.testing.assert_allclose([m.f for m in modes], f[0::2], rtol=1e-12)
    assert solution.result.delta_f_over_f_cr > 0.1

# -- scenes in studies --------------------------------------------------------------------------------
def scene_document(matrix: dict) -> dict:
    """A one-case 3D study of one scene: the coarse level (13 rod elements), ETA, pinned."""
    return {"study": {"name": "scene", "ends": ["pinned"]}, "matrix": matrix,
            "eta": {"start": ETA, "stop": ETA, "points": 1},
            "case": [{"model": "3d", "mesh": "coarse"}]}


def test_scene_fields_enter_the_point_id():
    from fem_rodmatrix.study import study_from_document

    ids = set()
    for matrix in ({}, {"rod_offset_m": 0.001}, {"rod_offset_m": 0.002}, {"shape": "block"},
                   {"rod_positions_m": [[-0.002, 0.0], [0.002, 0.0]]}):
        study = study_from_document(scene_document(matrix), "scene")
        ids.add(point_id(study, study.cases[0], "pinned", ETA))
    assert len(ids) == 5


@pytest.mark.slow
def test_offset_study_sweeps_and_reports_mode_planes(tmp_path):
    """A study file's [matrix] rod_offset_m reaches the 3D model through a sweep: its row carries the
    scene and every mode's plane angle (0 or 90 by the mirror symmetry)."""
    from fem_rodmatrix.study import study_from_document
    from fem_rodmatrix.sweep import run_sweep

    study = study_from_document(scene_document({"radius_m": RADIUS_M, "rod_offset_m": RADIUS_M / 4}), "scene")
    (row,) = run_sweep(study, tmp_path, log=lambda *_: None)
    assert row["mesh"]["rod_offset_m"] == RADIUS_M / 4 and row["residual_max"] < 1e-8
    angles = row["mesh"]["mode_plane_angles_deg"]
    assert len(angles) == len(row["modes"]) and all(min(a, 90 - a) < 1e-4 for a in angles)
    assert row["modes"][0]["plane"] == "z"  # across the offset, as test_critical_mode_deflects_across_the_offset


@pytest.mark.slow
@pytest.mark.mpi
def test_pair_under_two_ranks_equals_serial():
    """The several-rod tie, rod blocks and outer forms on a distributed mesh: `buckle` of the close
    pair under mpirun -n 2 gives the serial f_n (measured 6e-14 apart; 1e-8 allowed, the ranks'
    different summation order only) and the same rod phases (stored to 6 digits: 1e-5)."""
    import json
    import os
    import subprocess
    import sys
    from pathlib import Path

    from helpers import mpirun

    argv = [sys.executable, "-m", "fem_rodmatrix.cli", "-q", "buckle", "--model", "3d", "--eta", "1e4", "--level",
            "coarse", f"--rod-positions-m=-{5 * ROD.radius_m},0;{5 * ROD.radius_m},0", "--json"]
    parallel = mpirun()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    repo = Path(__file__).resolve().parents[1]
    out = [json.loads(subprocess.run(cmd, capture_output=True, text=True, timeout=900, env=env, cwd=repo,
                                     check=True).stdout) for cmd in (argv, parallel + argv)]
    assert out[1]["mesh"]["ranks"] == 2
    np.testing.assert_allclose([m["f"] for m in out[1]["modes"]], [m["f"] for m in out[0]["modes"]], rtol=1e-8)
    np.testing.assert_allclose(out[1]["mesh"]["mode_rod_correlations"], out[0]["mesh"]["mode_rod_correlations"],
                               atol=1e-5)  # stored to 6 digits


def test_several_rod_section_mesh_is_reproducible():
    """Two builds of one several-rod section (fresh gmsh sessions) give the same mesh to the bit: the
    section is triangulated by Delaunay or Frontal-Delaunay (geometry.SECTION_ALGORITHMS), not BAMG,
    whose meshes differed at every build (1590-1640 cells for this pair before), and an arrangement
    that needs the retry (three rods at no symmetry: Delaunay leaves triangles) is reproducible too."""
    from fem_rodmatrix.mesh.spec import resolve_sizes
    from helpers import gmsh_cells

    a = ROD.radius_m
    for positions in ([[-5 * a, 2 * a], [5 * a, 2 * a]], [[-6 * a, 0.0], [5 * a, 3 * a], [2 * a, -7 * a]]):
        matrix = MatrixSpec(radius_m=RADIUS_M, rod_positions_m=positions)
        spec = small_spec(matrix)
        sizes = resolve_sizes(ROD, matrix, spec, warn=False)
        builds = [gmsh_cells(sizes, spec) for _ in range(2)]
        assert np.array_equal(builds[0][0], builds[1][0]) and np.array_equal(builds[0][1], builds[1][1])
