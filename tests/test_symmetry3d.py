"""The symmetry-reduced 3D model (fem/symmetry3d.py, docs/symmetry.md) against the full model.

The reduced model solves a quarter (rod on the axis: mirrors y -> -y and z -> -z) or a half (off-axis
rod: z -> -z) of the section, one symmetry family per rod plane. On the SAME mesh (the whole section
built as the exact mirror images of the part, ``section="mirrored"``) it must reproduce the full
model's spectrum, labels, planes and participations: both are the same finite-element problem, the
reduced one block-diagonalised by the symmetry, so they differ by round-off only. Tolerance 1e-8 on
f_n (issue 15); measured 1e-14..2e-13 (10 rod elements, eta = 1e3, ~12-32k dofs, 5-10 s a model).

Also: the reduced and mirrored meshes fold onto each other exactly, and today's full O-grid is the
mirror image of its quadrant to 5e-10 L (gmsh's arcs beyond 90 degrees), node for node in the first
quadrant; ``symmetry="off"`` and the scenes the reduction does not apply to give the full model.
``mpi``: the reduced model on 2 ranks equals the serial one.
"""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.solid3d import (Solid3DDiscretisation, SymmetricSolid3DDiscretisation, mesh_spec_3d,
                                       prepare_model)
from fem_rodmatrix.fem.symmetry import HALF, QUARTER, symmetry_plan
from fem_rodmatrix.solve.case import BucklingCase, Geometry
from helpers import MPI_RESULT, run_under_mpi

ETA = 1e3  # critical n = 2-3 on 10 rod elements: inside the resolution check's limits
CONCENTRIC = MatrixSpec(radius_m=0.01)
OFFSET = MatrixSpec(radius_m=0.01, rod_offset_m=0.0025)
RECTANGLE = MatrixSpec(radius_m=0.01, shape="block", block_half_width_m=0.015, block_half_width_z_m=0.01)
#: f_n, participations: round-off of two factorisations of the same problem (measured <= 2e-13), x 5e4
F_TOL = 1e-8
#: mode plane angles (deg): exactly 0 / 90 by the symmetry; the full model's principal axes carry
#: its eigenvectors' round-off (measured <= 4e-11 deg)
ANGLE_TOL = 1e-6


def _spec(matrix):
    """Coarse level, 10 rod elements, far field 2 cm: ~1000 quarter-ring cells per family."""
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=0.0097, far_field_size_m=0.02, n_max=2)


def _mesh(matrix, section, spec=None):
    from mpi4py import MPI

    from fem_rodmatrix.mesh import build_mesh

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_mesh(RodSpec(), matrix, spec or _spec(matrix), MPI.COMM_WORLD, use_cache=False, section=section)


def _pair(matrix, outer):
    """(reduced model, full model on the mirrored mesh)."""
    case = BucklingCase(eta=ETA, outer=outer, matrix=matrix)
    reduced = prepare_model(case, _spec(matrix), use_cache=False)
    full = prepare_model(case, _spec(matrix), mesh_data=_mesh(matrix, "mirrored"))
    assert isinstance(reduced.discretisation, SymmetricSolid3DDiscretisation)
    assert type(full.discretisation) is Solid3DDiscretisation
    return reduced, full


def _assert_same_results(reduced, full, n_modes=6):
    for ends in ("pinned", "clamped"):
        a, b = reduced.solve(ETA, ends, n_modes), full.solve(ETA, ends, n_modes)
        assert len(a.modes) == len(b.modes)
        np.testing.assert_allclose([m.f for m in a.modes], [m.f for m in b.modes], rtol=F_TOL, err_msg=ends)
        assert [(m.n, m.plane, m.kind, m.symmetry) for m in a.modes] == [(m.n, m.plane, m.kind, m.symmetry)
                                                                          for m in b.modes]
        np.testing.assert_allclose([m.participation for m in a.modes], [m.participation for m in b.modes],
                                   rtol=F_TOL, atol=1e-12)
        assert a.residual_max < 1e-8
        ma, mb = dict(a.mesh), dict(b.mesh)
        assert set(mb) <= set(ma) and ma["symmetry"]["section"] == reduced.discretisation.plan.section
        if "mode_plane_angles_deg" in mb:
            np.testing.assert_allclose(ma["mode_plane_angles_deg"], mb["mode_plane_angles_deg"], atol=ANGLE_TOL)


# -- meshes ------------------------------------------------------------------------------------------
@pytest.mark.parametrize("matrix, part", [(CONCENTRIC, "quarter"), (OFFSET, "half"), (RECTANGLE, "quarter")])
def test_part_is_the_exact_fold_of_the_mirrored_mesh(matrix, part):
    """Every node of the mirrored section folded into the part (|y|, |z| for a quarter, |z| for a
    half) is a node of the part's mesh, to the bit; the cell and facet counts are |G| times."""
    from scipy.spatial import cKDTree

    spec = mesh_spec_3d("coarse", "surface", matrix)
    whole, piece = _mesh(matrix, "mirrored", spec), _mesh(matrix, part, spec)
    folded = whole.mesh.geometry.x.copy()
    folded[:, 2] = np.abs(folded[:, 2])
    if part == "quarter":
        folded[:, 1] = np.abs(folded[:, 1])
    distance, _ = cKDTree(piece.mesh.geometry.x).query(folded)
    assert distance.max() == 0.0
    images = 4 if part == "quarter" else 2
    assert whole.stats.num_cells == images * piece.stats.num_cells
    for group in (2, 3, 4, 5):  # END_X0, END_XL, OUTER, ROD_SURFACE
        assert whole.facet_tags.find(group).size == images * piece.facet_tags.find(group).size


@pytest.mark.parametrize("matrix", [CONCENTRIC, OFFSET])
def test_todays_full_ogrid_is_the_mirror_image_of_its_first_quadrant(matrix):
    """The cylinder's full O-grid (section ``full``) against the mirrored one: the sector y, z >= 0
    node for node to 1e-12 L (measured 1.4e-17 concentric, 4e-14 offset: the mirror-built points on
    the planes are exactly 0 where cos(pi/2) is 6e-17), the others within 1e-9 L (measured 4.9e-10 L:
    gmsh places the nodes of the arcs from 90 to 180 and 270 to 360 degrees that far from the exact
    images)."""
    from scipy.spatial import cKDTree

    spec = mesh_spec_3d("coarse", "surface", matrix)
    full, mirrored = _mesh(matrix, "full", spec).mesh.geometry.x, _mesh(matrix, "mirrored", spec).mesh.geometry.x
    assert full.shape == mirrored.shape
    distance, _ = cKDTree(mirrored).query(full)
    first = (full[:, 1] >= 0) & (full[:, 2] >= 0)
    assert distance[first].max() < 1e-12
    assert distance.max() < 1e-9


# -- the choice --------------------------------------------------------------------------------------
def test_plan_follows_the_scene_and_the_mesh():
    hexes = mesh_spec_3d("coarse", "surface")
    assert symmetry_plan(Geometry(matrix=CONCENTRIC), hexes) is QUARTER
    assert symmetry_plan(Geometry(matrix=RECTANGLE), hexes) is QUARTER
    assert symmetry_plan(Geometry(matrix=OFFSET), hexes) is HALF
    assert symmetry_plan(Geometry(matrix=CONCENTRIC), hexes, "off") is None
    assert symmetry_plan(Geometry(matrix=CONCENTRIC), hexes, mesh_given=True) is None
    assert symmetry_plan(Geometry(matrix=CONCENTRIC), hexes.with_changes(structured_cell="tetrahedron")) is None
    assert symmetry_plan(Geometry(matrix=CONCENTRIC), mesh_spec_3d("coarse", "line")) is None
    two = MatrixSpec(radius_m=0.01, rod_positions_m=((-0.002, 0.0), (0.002, 0.0)))
    assert symmetry_plan(Geometry(matrix=two), hexes) is None
    with pytest.raises(ParameterError) as info:
        symmetry_plan(Geometry(), hexes, "on")
    assert info.value.parameter == "symmetry"


def test_families_hold_the_mirror_conditions():
    """Quarter: the y-plane family is odd under R_y (u_x = u_z = p = 0 on y = 0) and even under R_z
    (u_z = 0 on z = 0); the z-plane family the reverse. Half: even / odd under R_z."""
    y_family, z_family = QUARTER.families
    assert (y_family.rod_plane, z_family.rod_plane) == (0, 1)
    assert y_family.held_components(1) == (0, 2) and y_family.held_components(2) == (2,)
    assert z_family.held_components(1) == (1,) and z_family.held_components(2) == (0, 1)
    assert y_family.pressure_held(1) and not y_family.pressure_held(2)
    assert [f.held_components(2) for f in HALF.families] == [(2,), (0, 1)]
    assert y_family.character((-1, 1)) == -1.0 and y_family.character((1, -1)) == 1.0
    assert QUARTER.multiplicity == 4 and HALF.multiplicity == 2


# -- reduced = full on the same mesh ---------------------------------------------------------------
def test_concentric_quarter_equals_full():
    """Free outer surface, y/z twins merged alike. The first quarter family alone is factorised (its
    S_1 copied to the z plane); the second is factorised for the lifted fields, whose participations
    must equal the condensed ones; solving both families instead gives the same S_1 to 1e-9 of its
    largest entry (measured 3.8e-10: the quarter mesh is its own diagonal image only to ~5e-10 L,
    gmsh's arc nodes)."""
    from fem_rodmatrix.fem.solid3d import Solid3DPrepared
    from fem_rodmatrix.fem.symmetry import QUARTER

    reduced, full = _pair(CONCENTRIC, "free")
    assert reduced.discretisation.twins
    _assert_same_results(reduced, full)
    scale = np.abs(full.s1).max()
    np.testing.assert_allclose(reduced.foundation_s1, full.foundation_s1, rtol=0, atol=1e-9 * scale)
    q = reduced.solve_with_vectors(ETA, "pinned", 4).rod_vectors[:, :6]
    fields = reduced.lift_fields(q)
    lifted = [reduced.participation(q[:, j], fields[j]) for j in range(q.shape[1])]
    np.testing.assert_allclose(reduced.participation_condensed(q), lifted, rtol=1e-8)
    case = BucklingCase(eta=ETA, outer="free", matrix=CONCENTRIC)
    both = Solid3DPrepared(SymmetricSolid3DDiscretisation(Geometry(matrix=CONCENTRIC, outer="free"), _spec(CONCENTRIC),
                                                          plan=QUARTER, twins=False), defaults=case)
    assert not both.discretisation.twins
    np.testing.assert_allclose(both.foundation_s1, reduced.foundation_s1, rtol=0, atol=1e-9 * scale)


def test_offset_half_equals_full_with_participations_and_fields(tmp_path):
    """Free outer surface (participations of global modes ~1): the condensed participations, the
    lifted fields' and the VTK fields (the half and its mirror image, each family with its sign)."""
    reduced, full = _pair(OFFSET, "free")
    _assert_same_results(reduced, full)
    solved = reduced.solve_with_vectors(ETA, "pinned", 4)
    q = solved.rod_vectors[:, :4]
    fields = reduced.lift_fields(q)
    lifted = [reduced.participation(q[:, j], fields[j]) for j in range(4)]
    np.testing.assert_allclose(reduced.participation_condensed(q), lifted, rtol=1e-8)
    _assert_same_vtk(reduced, full, tmp_path)


def _assert_same_vtk(reduced, full, tmp_path):
    """The written matrix fields agree point by point (a point on a mirror plane is written once per
    image: each copy must carry the full model's value), up to the eigenvector's sign; the cells'
    signed volumes add up to the full model's (the mirrored images' cells reordered; without that
    they cancelled: volume 0)."""
    import meshio
    from scipy.spatial import cKDTree

    paths = {}
    for name, model in (("reduced", reduced), ("full", full)):
        model.write_modes(tmp_path / name, model.solve_with_vectors(ETA, "pinned", 2), 2)
        paths[name] = meshio.read(tmp_path / name / "mode_00.vtu")
    a, b = paths["reduced"], paths["full"]
    distance, index = cKDTree(b.points).query(a.points)
    assert distance.max() < 1e-12 and np.unique(index).size == len(b.points)
    ua, ub = a.point_data["displacement"], b.point_data["displacement"][index]
    sign = np.sign(np.sum(ua * ub))
    np.testing.assert_allclose(ua, sign * ub, atol=1e-6 * np.abs(ub).max())  # float32 files
    import pyvista as pv  # the mirrored cells keep a positive orientation: signed volumes add up

    volumes = [pv.read(str(tmp_path / name / "mode_00.vtu")).volume for name in ("reduced", "full")]
    assert volumes[0] == pytest.approx(volumes[1], rel=1e-6)


def test_rectangular_block_quarter_equals_full():
    """Fixed outer faces, W_y = 1.5 W_z: no twins, both quarter families needed."""
    reduced, full = _pair(RECTANGLE, "fixed")
    assert not reduced.discretisation.has_twins
    _assert_same_results(reduced, full)


def test_bad_symmetry_choice_is_refused_before_any_mesh(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case = BucklingCase(eta=ETA, outer="sleeve", matrix=CONCENTRIC)
    with pytest.raises(ParameterError) as info:
        prepare_model(case, _spec(CONCENTRIC), symmetry="quarter")
    assert info.value.parameter == "symmetry" and "auto" in str(info.value)
    assert not list(tmp_path.iterdir())


def test_symmetry_off_is_todays_full_model_and_equal_to_the_reduced_one():
    """``symmetry="off"``: the full model on today's O-grid (no ``symmetry`` entry, the full mesh's
    cache key as before: no ``section`` in it); its f_n equal the reduced model's to 1e-8 although
    that O-grid is the quarter's mirror image only to 5e-10 L (measured 7e-14)."""
    from fem_rodmatrix.mesh.build import cache_parameters
    from fem_rodmatrix.mesh.spec import resolve_sizes

    sizes = resolve_sizes(RodSpec(), CONCENTRIC, _spec(CONCENTRIC))
    params = cache_parameters(RodSpec(), CONCENTRIC, _spec(CONCENTRIC), sizes)
    assert "section" not in params
    assert params == cache_parameters(RodSpec(), CONCENTRIC, _spec(CONCENTRIC), sizes, "full")
    case = BucklingCase(eta=ETA, outer="sleeve", matrix=CONCENTRIC)
    full = prepare_model(case, _spec(CONCENTRIC), symmetry="off", use_cache=False)
    reduced = prepare_model(case, _spec(CONCENTRIC), use_cache=False)
    assert type(full.discretisation) is Solid3DDiscretisation
    a, b = reduced.solve(ETA, "pinned", 6), full.solve(ETA, "pinned", 6)
    assert "symmetry" not in dict(b.mesh)
    np.testing.assert_allclose([m.f for m in a.modes], [m.f for m in b.modes], rtol=F_TOL)


@pytest.mark.slow
@pytest.mark.parametrize("matrix", [OFFSET, CONCENTRIC])
def test_reduced_full_pencil_equals_condensed(matrix):
    """The full SLEPc pencil of the reduced blocks (both families stacked, also for the twin-reduced
    concentric model; fields from the stacked families) against the condensed solve."""
    case = BucklingCase(eta=ETA, outer="free", matrix=matrix)
    model = prepare_model(case, _spec(matrix), use_cache=False)
    a, b = model.solve(ETA, "pinned", 4), model.solve(ETA, "pinned", 4, method="full")
    np.testing.assert_allclose([m.f for m in a.modes], [m.f for m in b.modes], rtol=1e-8)
    np.testing.assert_allclose([m.participation for m in a.modes], [m.participation for m in b.modes], rtol=1e-6)


# -- MPI ---------------------------------------------------------------------------------------------
def _mpi_f() -> dict:
    out = {}
    for name, matrix in (("concentric", CONCENTRIC), ("offset", OFFSET)):
        model = prepare_model(BucklingCase(eta=ETA, outer="free", matrix=matrix), _spec(matrix), use_cache=False)
        for ends in ("pinned", "clamped"):
            result = model.solve(ETA, ends, 6)
            out[f"{name}-{ends}"] = [m.f for m in result.modes]
            out[f"{name}-{ends}-participation"] = [m.participation for m in result.modes]
    return out


@pytest.mark.mpi
@pytest.mark.slow
def test_mpi_two_ranks_agree_with_serial():
    """2 ranks (distributed mesh, the families' blocks stacked per rank) against 1: f_n and
    participations to 1e-8 (round-off of two factorisation orders)."""
    parallel, serial = run_under_mpi(__file__), _mpi_f()
    for key, values in serial.items():
        np.testing.assert_allclose(parallel[key], values, rtol=F_TOL, atol=1e-12, err_msg=key)


if __name__ == "__main__":  # the parallel side of the MPI test
    from mpi4py import MPI

    result = _mpi_f()
    if MPI.COMM_WORLD.rank == 0:
        print(MPI_RESULT + json.dumps(result), flush=True)
