"""Mesh module: spec validation, the three variants' geometry and groups, rod recovery, cache, CLI.

Every mesh here is a coarse level (seconds). MPI-safe: global quantities use allreduce, cache files
are checked on rank 0 only, and the mpirun test skips itself when already running under MPI.
Run in parallel with ``mpirun -n 2 .venv/bin/python -m pytest -q tests/test_mesh.py -k "line or hex"``.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.mesh import Group, MeshSpec, mesh_spec_for_level, resolve_sizes

REPO = Path(__file__).resolve().parents[1]

# a stubby geometry (L/a = 20, R = 5 a) for the graded tet surface mesh, which at the paper's
# L/a ~ 1000 has ~2e5 cells even when coarse
STUBBY_ROD = RodSpec(radius_m=1e-3, length_m=0.02)
STUBBY_MATRIX = MatrixSpec(radius_m=5e-3)
STUBBY_TET = MeshSpec(coupling="surface", surface_mesh="tet", rod_element_size_m=1e-3, far_field_size_m=2e-3,
                      grading=1.5, n_max=2, elements_per_half_wavelength=3, elements_around_hole=12)


# --------------------------------------------------------------------------- spec (no gmsh)

def test_default_spec_is_the_default_surface_level():
    assert MeshSpec() == mesh_spec_for_level("default")
    assert MeshSpec().variant == "surface-hex"
    assert mesh_spec_for_level("coarse", "line").variant == "line"
    assert mesh_spec_for_level("fine", "surface", "tet").variant == "surface-tet"
    assert mesh_spec_for_level("coarse", structured_cell="tetrahedron").variant == "surface-prismtet"


@pytest.mark.parametrize("changes, parameter", [
    ({"coupling": "volume"}, "coupling"),
    ({"surface_mesh": "voxel"}, "surface_mesh"),
    ({"structured_cell": "prism"}, "structured_cell"),
    ({"rod_element_size_m": 0.0}, "rod_element_size_m"),
    ({"rod_element_size_m": -1e-3}, "rod_element_size_m"),
    ({"far_field_size_m": -1.0}, "far_field_size_m"),
    ({"far_field_size_m": 1e-3}, "far_field_size_m"),  # smaller than the rod size 4e-3
    ({"grading": 0.9}, "grading"),
    ({"grading": 5.0}, "grading"),
    ({"n_max": 0}, "n_max"),
    ({"elements_per_half_wavelength": 0}, "elements_per_half_wavelength"),
    ({"elements_around_hole": 8}, "elements_around_hole"),
    ({"elements_around_hole": 14}, "elements_around_hole"),  # structured needs a multiple of 4
    ({"geometry_order": 3}, "geometry_order"),
    ({"rod_element_size_m": float("nan")}, "rod_element_size_m"),
])
def test_bad_spec_names_the_parameter(changes, parameter):
    with pytest.raises(ParameterError) as info:
        MeshSpec().with_changes(**changes)
    assert info.value.parameter == parameter
    assert parameter in str(info.value) and "allowed" in str(info.value)


def test_unknown_option_and_level_are_errors():
    with pytest.raises(ParameterError, match="mesh option"):
        MeshSpec().with_changes(rod_size=1e-3)
    with pytest.raises(ParameterError, match="level"):
        mesh_spec_for_level("medium")
    # 14 around is fine for a tet hole (no quarter sectors)
    assert MeshSpec(surface_mesh="tet", elements_around_hole=14).elements_around_hole == 14


def test_rod_must_fit_in_the_matrix():
    with pytest.raises(ParameterError) as info:
        resolve_sizes(RodSpec(radius_m=0.01), MatrixSpec(radius_m=0.01), MeshSpec())
    assert info.value.parameter == "rod_radius_m"


def test_slenderness_outside_range_warns_with_reason():
    with pytest.warns(UserWarning, match="slenderness L/a"):
        resolve_sizes(RodSpec(radius_m=0.02, length_m=0.1), MatrixSpec(radius_m=0.05),
                      mesh_spec_for_level("coarse"))
    with pytest.warns(UserWarning, match="slenderness L/a"):
        resolve_sizes(RodSpec(radius_m=1e-7, length_m=0.1), MatrixSpec(radius_m=0.01),
                      mesh_spec_for_level("coarse"))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        resolve_sizes(RodSpec(), MatrixSpec(), MeshSpec())  # the paper's case: no warning


def test_tet_surface_with_rod_size_above_radius_warns_and_absurd_request_refused():
    with pytest.warns(UserWarning, match="exceeds the rod radius"):
        sizes = resolve_sizes(RodSpec(), MatrixSpec(), mesh_spec_for_level("coarse", "surface", "tet"))
    assert sizes.size_at_rod == pytest.approx(2 * math.pi * RodSpec().radius_m / 12 / RodSpec().length_m)
    with pytest.raises(ParameterError) as info, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resolve_sizes(RodSpec(), MatrixSpec(), mesh_spec_for_level("fine", "surface", "tet", grading=1.05))
    assert info.value.parameter == "surface_mesh"


def test_axial_resolution_follows_the_highest_mode():
    rod = RodSpec()
    spec = MeshSpec(rod_element_size_m=0.05, far_field_size_m=0.05, n_max=10, elements_per_half_wavelength=4)
    sizes = resolve_sizes(rod, MatrixSpec(), spec)
    assert sizes.axial_layers == 40  # L / (n_max * per half-wave) beats the 5 cm rod size
    sizes = resolve_sizes(rod, MatrixSpec(), spec.with_changes(rod_element_size_m=1e-3))
    assert sizes.axial_layers == 97


def teststructured_radial_layers_are_geometric_and_honour_far_size():
    rod, matrix = RodSpec(), MatrixSpec()
    sizes = resolve_sizes(rod, matrix, MeshSpec())
    a, R = sizes.hole_radius, sizes.outer_radius
    q, n, t0 = sizes.grading, sizes.radial_layers, sizes.first_layer
    assert t0 * (q**n - 1) / (q - 1) == pytest.approx(R - a)
    assert t0 <= 2 * math.pi * a / 12 * (1 + 1e-12)
    last = t0 * q ** (n - 1)
    assert last <= MeshSpec().far_field_size_m / rod.length_m
    capped = resolve_sizes(rod, matrix, MeshSpec(grading=3.0, far_field_size_m=4e-3))
    assert capped.grading < 3.0
    assert capped.first_layer * capped.grading ** (capped.radial_layers - 1) <= 4e-3 / rod.length_m * (1 + 1e-9)


# --------------------------------------------------------------------------- meshes

def _build(spec, cache_dir, rod=None, matrix=None, **kw):
    from mpi4py import MPI

    from fem_rodmatrix.mesh import build_mesh

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_mesh(rod, matrix, spec, MPI.COMM_WORLD, cache_dir=cache_dir, **kw)


@pytest.fixture(scope="module")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("meshes")


@pytest.fixture(scope="module")
def meshes(cache_dir):
    """One coarse mesh of each variant (built once for the module)."""
    return {
        "line": _build(mesh_spec_for_level("coarse", "line"), cache_dir),
        "hex": _build(mesh_spec_for_level("coarse"), cache_dir),
        "prismtet": _build(mesh_spec_for_level("coarse", structured_cell="tetrahedron"), cache_dir),
        "tet": _build(STUBBY_TET, cache_dir, STUBBY_ROD, STUBBY_MATRIX),
    }


VARIANTS = ("line", "hex", "prismtet", "tet")


@pytest.mark.parametrize("name", VARIANTS)
def test_volume_within_half_a_percent(meshes, name):
    from fem_rodmatrix.dolfinx_compat import mesh_io

    data = meshes[name]
    R, a = data.outer_radius, data.hole_radius
    exact = math.pi * (R**2 - (a**2 if data.spec.coupling == "surface" else 0.0))  # length 1 (= L / L)
    volume = mesh_io.integrate_one(data.mesh)
    assert volume == pytest.approx(exact, rel=5e-3), f"{name}: volume {volume} vs {exact}"


@pytest.mark.parametrize("name", VARIANTS)
def test_physical_groups_present(meshes, name):
    from mpi4py import MPI

    from fem_rodmatrix.dolfinx_compat import mesh_io

    data = meshes[name]
    comm = data.mesh.comm
    cells = comm.allreduce(len(mesh_io.tagged_entities(data.cell_tags, Group.MATRIX)), op=MPI.SUM)
    assert cells >= data.stats.num_cells  # ghosts may count twice
    expected = [Group.END_X0, Group.END_XL, Group.OUTER]
    if data.spec.coupling == "surface":
        expected.append(Group.ROD_SURFACE)
    present = set(comm.allreduce(set(mesh_io.tag_values(data.facet_tags).tolist()), op=MPI.BOR))
    assert present == set(int(g) for g in expected)
    R, a = data.outer_radius, data.hole_radius
    areas = {Group.END_X0: math.pi * (R**2 - a**2 * (data.spec.coupling == "surface")),
             Group.OUTER: 2 * math.pi * R, Group.ROD_SURFACE: 2 * math.pi * a}
    areas[Group.END_XL] = areas[Group.END_X0]
    for group in expected:
        area = mesh_io.integrate_one(data.mesh, data.facet_tags, group)
        assert area == pytest.approx(areas[group], rel=5e-3), f"{name}: {group.name}"


@pytest.mark.parametrize("name", ("hex", "prismtet", "tet"))
def test_hole_nodes_on_the_circle(meshes, name):
    """Every geometry node of the hole (vertices and, with quadratic geometry, midpoints) has r = a."""
    from mpi4py import MPI

    from fem_rodmatrix.dolfinx_compat import mesh_io

    data = meshes[name]
    a = data.hole_radius
    x = mesh_io.entity_dof_coordinates(data.mesh, 2, data.hole_facets, degree=data.stats.geometry_order)
    err = np.abs(np.hypot(x[:, 1], x[:, 2]) / a - 1.0).max(initial=0.0)
    assert data.mesh.comm.allreduce(err, op=MPI.MAX) < 1e-9
    assert data.mesh.comm.allreduce(len(x), op=MPI.SUM) > 0
    span = (data.mesh.comm.allreduce(x[:, 0].min(initial=1.0), op=MPI.MIN),
            data.mesh.comm.allreduce(x[:, 0].max(initial=0.0), op=MPI.MAX))
    assert span == pytest.approx((0.0, 1.0), abs=1e-12)


def test_structured_mesh_has_the_requested_layers(meshes):
    data = meshes["hex"]
    s = data.sizes
    assert data.stats.cell_type == "hexahedron"
    assert data.stats.num_cells == data.spec.elements_around_hole * s.radial_layers * s.axial_layers
    assert data.stats.quality_min > 0.9  # sector corners: cos(pi / elements_around_hole)
    assert meshes["prismtet"].stats.num_cells == 6 * data.stats.num_cells
    assert np.allclose(data.rod_node_x, np.linspace(0, 1, s.axial_layers + 1))


def test_line_rod_nodes_exactly_on_axis_spanning_the_rod(meshes):
    from mpi4py import MPI

    from fem_rodmatrix.dolfinx_compat import mesh_io

    data = meshes["line"]
    comm = data.mesh.comm
    n = data.sizes.axial_layers
    # global list: uniform, 0 ... 1, exactly on the axis
    assert np.array_equal(data.rod_node_x, np.sort(data.rod_node_x))
    assert data.rod_node_x[0] == 0.0 and data.rod_node_x[-1] == pytest.approx(1.0, abs=1e-14)
    assert np.allclose(np.diff(data.rod_node_x), 1.0 / n, rtol=1e-9)
    # local vertices: exactly y = z = 0, sorted, and together all rod nodes
    v2g = mesh_io.vertex_to_geometry_node(data.mesh)
    x = mesh_io.geometry_coordinates(data.mesh)[v2g[data.rod_vertices]]
    assert np.all(x[:, 1:] == 0.0)
    assert np.all(np.diff(data.rod_vertex_x) > 0)
    gathered = np.sort(np.concatenate(comm.allgather(data.rod_vertex_x[data.rod_vertex_owned])))
    assert np.allclose(gathered, data.rod_node_x, rtol=0, atol=1e-14)
    # edges: n of them globally, joining consecutive rod vertices
    ev = mesh_io.edge_vertices(data.mesh)[data.rod_edges]
    assert np.all(np.isin(ev, data.rod_vertices))
    owned_edges = np.count_nonzero(data.rod_edges < mesh_io.num_owned_entities(data.mesh, 1))
    assert comm.allreduce(owned_edges, op=MPI.SUM) == n
    xv = mesh_io.geometry_coordinates(data.mesh)[:, 0]
    lengths = np.abs(xv[v2g[ev[:, 1]]] - xv[v2g[ev[:, 0]]])
    assert np.allclose(lengths, 1.0 / n)
    # no geometry node strays off the axis among the rod edges' P2 nodes either
    xe = mesh_io.entity_dof_coordinates(data.mesh, 1, data.rod_edges, degree=2)
    assert np.abs(xe[:, 1:]).max(initial=0.0) < 1e-14  # pushed forward, so round-off only
    assert data.hole_facets.size == 0


def test_stats_are_sane(meshes):
    for name, data in meshes.items():
        s = data.stats
        assert s.num_cells > 0 and s.num_nodes > s.num_vertices > 0, name
        assert 0.0 < s.quality_min <= s.quality_mean <= 1.0 + 1e-12, name
        assert s.p2_vector_dofs == 3 * s.num_nodes, name  # quadratic geometry nodes = P2 nodes


# --------------------------------------------------------------------------- cache

def test_second_identical_request_reuses_the_cache(cache_dir, meshes):
    from mpi4py import MPI

    first = meshes["hex"]
    again = _build(mesh_spec_for_level("coarse"), cache_dir)
    assert again.cache_hit and again.key == first.key
    assert again.stats.num_cells == first.stats.num_cells
    assert again.stats.build_seconds == first.stats.build_seconds  # from the record, not rebuilt
    other = _build(mesh_spec_for_level("coarse", grading=1.8), cache_dir)
    assert not other.cache_hit and other.key != first.key
    if MPI.COMM_WORLD.rank == 0:
        assert first.path.parent == Path(cache_dir) and first.path.is_file()
        record = json.loads(first.path.with_suffix(".json").read_text())
        assert record["key"] == first.key and record["stats"]["num_cells"] == first.stats.num_cells
        assert not list(Path(cache_dir).glob(".*part*")), "temporary files left behind"


def test_scaled_geometry_shares_the_dimensionless_mesh(cache_dir, meshes):
    rod = RodSpec(radius_m=2 * 101.5e-6, length_m=2 * 0.097)
    scaled = _build(mesh_spec_for_level("coarse", rod_element_size_m=16e-3, far_field_size_m=16e-3),
                    cache_dir, rod, MatrixSpec(radius_m=0.02))
    assert scaled.cache_hit and scaled.key == meshes["hex"].key
    assert scaled.length_scale_m == pytest.approx(0.194)


def test_incomplete_entry_is_rebuilt_and_no_cache_leaves_dir_alone(tmp_path):
    from mpi4py import MPI

    spec = mesh_spec_for_level("coarse", "line")
    first = _build(spec, tmp_path)
    if MPI.COMM_WORLD.rank == 0:
        first.path.with_suffix(".json").unlink()  # as if interrupted between the two renames
    MPI.COMM_WORLD.barrier()
    again = _build(spec, tmp_path)
    assert not again.cache_hit and again.key == first.key
    empty = tmp_path / "untouched"
    data = _build(spec, empty, use_cache=False)
    assert data.path is None and not data.cache_hit and not empty.exists()


# --------------------------------------------------------------------------- CLI

def _cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "mesh", *args], capture_output=True,
                          text=True, cwd=REPO, env=env, timeout=300)


def _serial_only():
    from mpi4py import MPI

    if MPI.COMM_WORLD.size > 1:
        pytest.skip("launches its own processes; run serially")


def test_cli_writes_msh_vtu_xdmf_and_prints_counts(tmp_path):
    _serial_only()
    out = tmp_path / "out" / "rod"
    proc = _cli("--coupling", "line", "--level", "coarse", "--out", str(out), "--cache-dir", str(tmp_path / "c"))
    assert proc.returncode == 0, proc.stderr
    assert "cells" in proc.stdout and "nodes" in proc.stdout and "quality" in proc.stdout
    for suffix in (".msh", ".vtu", ".xdmf", ".h5"):
        assert out.with_suffix(suffix).is_file(), suffix
    import meshio

    vtu = meshio.read(out.with_suffix(".vtu"))
    assert "tetra10" in vtu.cells_dict
    proc = _cli("--coupling", "line", "--level", "coarse", "--json", "--cache-dir", str(tmp_path / "c"))
    row = json.loads(proc.stdout)
    assert row["cache_hit"] and row["variant"] == "line" and row["quality_min"] > 0


@pytest.mark.parametrize("args, parameter", [
    (("--coupling", "volume"), "coupling"),
    (("--far-field-size-m", "1e-3"), "far_field_size_m"),
    (("--rod-element-size-m", "-1"), "rod_element_size_m"),
    (("--matrix-radius-m", "5e-5"), "rod_radius_m"),
    (("--level", "all", "--out", "x"), "out"),
])
def test_cli_bad_input_exit_2_naming_the_parameter(args, parameter):
    _serial_only()
    proc = _cli(*args)
    assert proc.returncode == 2 and parameter in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


# --------------------------------------------------------------------------- MPI

@pytest.mark.mpi
def test_two_ranks_agree_with_one(tmp_path):
    """Build line and hex meshes on 2 ranks (rank 0 runs gmsh) and compare with the serial counts."""
    _serial_only()
    script = tmp_path / "two_ranks.py"
    script.write_text(
        "import sys, json, warnings\n"
        "from mpi4py import MPI\n"
        "from fem_rodmatrix.mesh import build_mesh, mesh_spec_for_level\n"
        "from fem_rodmatrix.dolfinx_compat import mesh_io\n"
        "warnings.simplefilter('ignore')\n"
        "out = {}\n"
        "for name, spec in [('line', mesh_spec_for_level('coarse', 'line')), ('hex', mesh_spec_for_level('coarse'))]:\n"
        "    d = build_mesh(spec=spec, comm=MPI.COMM_WORLD, cache_dir=sys.argv[1])\n"
        "    own = int(d.rod_vertex_owned.sum())\n"
        "    out[name] = dict(volume=mesh_io.integrate_one(d.mesh), cells=mesh_io.global_entity_count(d.mesh, 3),\n"
        "        rod=MPI.COMM_WORLD.allreduce(own), local_cells=MPI.COMM_WORLD.allgather(mesh_io.num_owned_entities(d.mesh, 3)))\n"
        "if MPI.COMM_WORLD.rank == 0: print(json.dumps(out))\n")
    env = dict(os.environ, OMP_NUM_THREADS="1")
    if hasattr(os, "geteuid") and os.geteuid() == 0:  # Open MPI refuses root unless told (CI runs as root)
        env.update(OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    proc = subprocess.run(["mpirun", "-n", "2", sys.executable, str(script), str(tmp_path / "c")],
                          capture_output=True, text=True, env=env, timeout=300, cwd=REPO)
    assert proc.returncode == 0, proc.stderr[-2000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    for name, spec in [("line", mesh_spec_for_level("coarse", "line")), ("hex", mesh_spec_for_level("coarse"))]:
        serial = _build(spec, tmp_path / "c")
        assert serial.cache_hit  # made by the 2-rank run
        from fem_rodmatrix.dolfinx_compat import mesh_io

        assert result[name]["cells"] == serial.stats.num_cells
        assert result[name]["volume"] == pytest.approx(mesh_io.integrate_one(serial.mesh), rel=1e-12)
        assert all(n > 0 for n in result[name]["local_cells"]), "one rank got no cells"
        if name == "line":
            assert result[name]["rod"] == len(serial.rod_node_x)
