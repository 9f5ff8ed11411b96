"""Mode-shape VTK files and renders (issue 11, section 6 and 4): every file is read back with meshio
and pyvista, in metres, with the mode's field data; the render child ignores the working directory.

Models: harmonic (axisym, coarse, 16 angles), 3D ``line`` (P2 tetrahedra) and 3D ``surface`` (Q2
hexahedra) on the coarse R = 1 cm sleeve mesh, 2 modes each (~15 s).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
import pyvista as pv

from fem_rodmatrix.config import MatrixSpec
from fem_rodmatrix.post.vtk_files import field_text
from fem_rodmatrix.solve.case import BucklingCase

ETA = 1e5
SLEEVE = MatrixSpec(radius_m=0.01)
CASE = BucklingCase(eta=ETA, ends="pinned", outer="sleeve", matrix_ends="sliding", matrix=SLEEVE)
L, A, R = CASE.rod.length_m, CASE.rod.radius_m, SLEEVE.radius_m


def _write(kind: str, directory: Path):
    if kind == "axisym":
        from fem_rodmatrix.fem.axisym import AxisymModel
        from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
        from fem_rodmatrix.post.vtk_axisym import write_axisym_modes

        model = AxisymModel(CASE, MeridianMeshSpec(level="coarse"))
        result = model.solve(n_modes=2)
        return result, write_axisym_modes(directory, model, result, n_modes=2, n_theta=16)
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d

    model = Solid3DModel(CASE, mesh_spec_3d("coarse", kind, SLEEVE))
    solution = model.solve_with_vectors(ETA, "pinned", 2)
    return solution.result, model.write_modes(directory, solution, n_modes=2)


@pytest.fixture(scope="module", params=["axisym", "line", "surface"])
def written(request, tmp_path_factory):
    directory = tmp_path_factory.mktemp(request.param)
    result, paths = _write(request.param, directory)
    return request.param, directory, result, paths


def test_files_and_collection(written):
    kind, directory, _, paths = written
    names = ["mode_00.vtu", "rod_mode_00.vtu", "mode_01.vtu", "rod_mode_01.vtu", "modes.pvd"]
    assert [p.name for p in paths] == names
    assert sorted(p.name for p in directory.iterdir()) == sorted(names)  # no .part left
    reader = pv.get_reader(str(directory / "modes.pvd"))
    assert reader.time_values == [0.0, 1.0]  # one time step per mode, matrix and rod together
    for t in reader.time_values:
        reader.set_active_time_value(t)
        block = reader.read()
        assert block.n_blocks == 2 and block[0].n_cells > 100 and block[1].n_cells > 100


def _both(path):
    mesh_m, mesh_p = meshio.read(path), pv.read(str(path))
    np.testing.assert_allclose(mesh_m.points, mesh_p.points, atol=1e-12)
    np.testing.assert_array_equal(mesh_m.point_data["displacement"], mesh_p.point_data["displacement"])
    return mesh_m, mesh_p


def test_every_file_reads_with_meshio_and_pyvista_in_metres_with_field_data(written):
    kind, directory, result, _ = written
    for j, mode in enumerate(result.modes[:2]):
        for name in (f"mode_{j:02d}.vtu", f"rod_mode_{j:02d}.vtu"):
            m, p = _both(directory / name)
            fd = m.field_data
            assert fd["f"][0] == pytest.approx(mode.f, rel=1e-12) and int(fd["n"][0]) == mode.n
            assert fd["eta"][0] == ETA and int(fd["mode_index"][0]) == j
            assert field_text(fd["kind"]) == mode.kind and field_text(fd["plane"]) == mode.plane
            assert "max |rod deflection| = 1" in field_text(fd["normalisation"])
            assert field_text(p.field_data["ends"]) == "pinned"  # the same through pyvista
            r = np.hypot(m.points[:, 1], m.points[:, 2])
            # metres (float32 coordinates: 1e-7 relative), not lengths / L
            assert m.points[:, 0].min() == pytest.approx(0.0, abs=1e-9) and m.points[:, 0].max() == pytest.approx(L)
            if name.startswith("mode"):
                assert r.max() == pytest.approx(R, rel=1e-6)


def _rod(directory, j):
    rod = meshio.read(directory / f"rod_mode_{j:02d}.vtu")
    order = np.argsort(rod.points[:, 0])
    return rod.points[order, 0], rod.point_data["displacement"][order]


def test_rod_is_the_labelled_distinct_mode(written):
    """One eigenpair per y/z twin: mode_01 of the 3D model was the twin of mode_00 (same shape)
    under the title of the next mode. Pinned rod, sliding ends, sleeve: the modes are sines, so the
    rod deflection changes sign n - 1 times."""
    kind, directory, result, _ = written
    for j, mode in enumerate(result.modes[:2]):
        x, w = _rod(directory, j)
        assert w[:, 0].max() == 0.0 and np.hypot(w[:, 1], w[:, 2]).max() == pytest.approx(1.0, rel=1e-6)
        _, _, vt = np.linalg.svd(w[:, 1:], full_matrices=False)
        along = w[:, 1:] @ vt[0]
        inner = along[np.abs(along) > 1e-3]  # away from the pinned ends and the nodes of the sine
        assert np.count_nonzero(np.diff(np.sign(inner))) == mode.n - 1


def test_matrix_moves_with_the_rod_where_it_is_tied(written):
    """Tied dofs: on the hole (surface, axisym) or the axis (line) the lateral matrix displacement is
    the rod's. Tolerance: linear interpolation between the rod samples (20 per element), ~1e-3."""
    kind, directory, _, _ = written
    for j in range(2):
        m = meshio.read(directory / f"mode_{j:02d}.vtu")
        r = np.hypot(m.points[:, 1], m.points[:, 2])
        tied = r < 1e-6 * L if kind == "line" else np.abs(r - A) < 1e-6 * L
        assert tied.sum() > 20
        x, w = _rod(directory, j)
        for c in (1, 2):
            w_at = np.interp(m.points[tied, 0], x, w[:, c])
            np.testing.assert_allclose(m.point_data["displacement"][tied, c], w_at, atol=3e-3)


def test_cells_fill_the_matrix(written):
    """Volume of the written cells against pi (R^2 - a^2) L. Measured: harmonic hexahedra on 16
    angles are the inscribed 16-gon exactly; the 3D Lagrange cells -1.1 % (VTK integrates them on
    linear sub-cells); with dolfinx 0.5's create_vtk_mesh node order for Q2 hexahedra (edges 18/19
    swapped) they came out -25 %."""
    kind, directory, _, _ = written
    volume = pv.read(str(directory / "mode_00.vtu")).volume
    if kind == "axisym":
        n = 16
        expected = 0.5 * n * np.sin(2 * np.pi / n) * (R**2 - A**2) * L
        assert volume == pytest.approx(expected, rel=1e-5)  # float32 coordinates
    else:
        assert volume == pytest.approx(np.pi * (R**2 - A**2) * L, rel=0.03)


def test_render_child_does_not_import_from_the_working_directory(written, tmp_path, monkeypatch):
    """A json.py in the working directory ran during a sweep (python -c puts the cwd first on the
    import path); the child is started with -I -m."""
    from fem_rodmatrix.post.render import render_modes_isolated

    kind, directory, _, _ = written
    if kind != "axisym":
        pytest.skip("one model is enough")
    marker = tmp_path / "json_py_ran"
    (tmp_path / "json.py").write_text(f"open({str(marker)!r}, 'w').write('ran')\nfrom json import *\n")
    monkeypatch.chdir(tmp_path)
    pngs = render_modes_isolated(directory, 2, ["test case"])
    assert not marker.exists()
    assert [p.name for p in pngs] == ["render_00.png", "render_01.png"]
    for png in pngs:
        assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
    assert not list(directory.glob("*.part"))


def test_sections_zoom_to_the_visible_field():
    """R = L: a local mode decays within a few wavelengths / (2 pi), so the picture shows |y| up to
    where |u| > 2 % of the peak, not the whole 2R (the section was cut off); a column mode keeps R."""
    from fem_rodmatrix.post.render import visible_extent

    y = np.linspace(-0.097, 0.097, 401)
    xy = np.column_stack([np.zeros_like(y), y])
    decaying = np.column_stack([0 * y, np.exp(-np.abs(y) / 0.003), 0 * y])
    extent = visible_extent((xy, None, decaying), 1e-4, 0.097)
    assert extent == pytest.approx(1.15 * 0.003 * np.log(1 / 0.02), rel=0.03)  # grid step 0.5 mm
    column = np.column_stack([0 * y, np.ones_like(y), 0 * y])
    assert visible_extent((xy, None, column), 1e-4, 0.097) == 0.097


def test_buckle_vtk_on_a_full_disk_leaves_nothing_partial(tmp_path):
    """A full disk (simulated by a file size limit of 500 kB; a mode file is ~2 MB) is one line, exit 1,
    no truncated mode_00.vtu and no .part file."""
    proc = _limited_cli(tmp_path, 500_000, ["buckle", "--eta", "1e5", "--level", "coarse", "--modes", "2",
                                            "--vtk", str(tmp_path / "v")])
    assert proc.returncode == 1, proc.stderr[-2000:]
    _one_error_line(proc, "cannot write vtk file")
    out = tmp_path / "v"
    assert not out.exists() or list(out.iterdir()) == []


def _one_error_line(proc, text: str) -> None:
    """One error line (the last; progress lines before it are allowed), no traceback."""
    errors = [line for line in proc.stderr.splitlines() if "error" in line.lower()]
    assert len(errors) == 1 and text in errors[0], proc.stderr[-2000:]
    assert proc.stderr.strip().splitlines()[-1] == errors[0] and "Traceback" not in proc.stderr


LIMITED = """import resource, signal, sys
from mpi4py import MPI  # MPI start-up writes large shared-memory files: limit after it
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
resource.setrlimit(resource.RLIMIT_FSIZE, ({limit}, {limit}))
from fem_rodmatrix.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _limited_cli(tmp_path: Path, limit: int, argv):
    """The CLI with a file size limit (writes beyond it fail with EFBIG, as on a full disk)."""
    script = tmp_path / "limited_cli.py"
    script.write_text(LIMITED.format(limit=limit))
    return subprocess.run([sys.executable, str(script), *argv], capture_output=True, text=True, timeout=300,
                          cwd=tmp_path)


def test_mesh_out_in_metres_and_full_disk(tmp_path):
    """``mesh --out``: .msh, .vtu and .xdmf/.h5 in metres (x ran 0..1); on a full disk one line and
    no file at all (the .h5 space is checked first: dolfinx 0.5 segfaults when HDF5 fails)."""
    import h5py

    argv = ["mesh", "--level", "coarse", "--coupling", "line", "--cache-dir", str(tmp_path / "cache")]
    proc = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", *argv, "--out", str(tmp_path / "ok" / "m")],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    for suffix in (".msh", ".vtu"):
        mesh = meshio.read(tmp_path / "ok" / f"m{suffix}")
        np.testing.assert_allclose(mesh.points.max(axis=0), [L, R, R], rtol=1e-6)
    assert {"MATRIX", "OUTER", "ROD_LINE"} <= set(meshio.read(tmp_path / "ok" / "m.msh").field_data)
    with h5py.File(tmp_path / "ok" / "m.h5") as h5:
        np.testing.assert_allclose(h5["Mesh/mesh/geometry"][:].max(axis=0), [L, R, R], rtol=1e-9)
    proc = _limited_cli(tmp_path, 60_000, [*argv, "--out", str(tmp_path / "full" / "m")])
    assert proc.returncode == 1, proc.stderr[-2000:]
    _one_error_line(proc, "cannot write")
    assert list((tmp_path / "full").iterdir()) == []


def test_msh_writer_refuses_a_truncated_file(tmp_path):
    """gmsh does not report a failed write: a truncated .msh (file size limit) is caught, nothing left."""
    from mpi4py import MPI

    from fem_rodmatrix.config import RodSpec
    from fem_rodmatrix.mesh import build_mesh, mesh_spec_for_level

    data = build_mesh(RodSpec(), SLEEVE, mesh_spec_for_level("coarse", "line"), MPI.COMM_WORLD,
                      cache_dir=tmp_path / "cache")
    out = tmp_path / "out"
    out.mkdir()
    code = (LIMITED.format(limit=20_000).split("from fem_rodmatrix.cli")[0]
            + "from pathlib import Path\nfrom fem_rodmatrix.post.mesh_files import write_msh_in_metres\n"
            + "from fem_rodmatrix.atomic import OutputError\n"
            + f"try:\n    write_msh_in_metres({str(data.path)!r}, Path({str(out / 'm.msh')!r}), 0.097)\n"
            + "except OutputError as exc:\n    print(exc)\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=out)
    assert "incomplete" in proc.stdout, (proc.stdout, proc.stderr[-2000:])
    assert list(out.iterdir()) == []


# -- renders of scenes without axial symmetry (docs/scenes.md) ------------------------------------------
def _synthetic_scene(directory: Path, centres_mm, phases, shape: str = "cylinder") -> None:
    """Mode files of a scene without FE: a matrix grid (cylinder R or block 1.5R x R) whose field is
    each rod's sine deflection decaying away from it, and the rods (one polyline each, as
    solid3d.write_rods writes them), n = 3 half-waves along y, rod k scaled by ``phases[k]``."""
    from fem_rodmatrix.post import vtk_files as vf

    w_y, w_z = (1.5 * R, R) if shape == "block" else (R, R)
    meta = {"model": "3d", "mode_index": 0, "f": 20.3, "f_force_n": 0.01, "n": 3, "plane": "y", "kind": "local",
            "eta": 1e4, "ends": "pinned", "outer": "sleeve", "matrix_ends": "sliding", "length_m": L,
            "rod_radius_m": A, "matrix_radius_m": R, "matrix_shape": shape, "matrix_half_width_y_m": w_y,
            "matrix_half_width_z_m": w_z, "rod_count": len(centres_mm), "axisymmetric": 0,
            "normalisation": vf.NORMALISATION}
    if shape == "block":
        grid = pv.ImageData(dimensions=(25, 31, 21), spacing=(L / 24, 2 * w_y / 30, 2 * w_z / 20),
                            origin=(0.0, -w_y, -w_z)).cast_to_unstructured_grid()
    else:
        grid = pv.CylinderStructured(radius=np.linspace(A, R, 12), height=L, direction=(1, 0, 0),
                                     center=(L / 2, 0, 0), theta_resolution=48, z_resolution=25)
        grid = grid.cast_to_unstructured_grid()
    x = np.linspace(0.0, L, 201)
    centres = np.array(centres_mm) * 1e-3
    u = np.zeros((grid.n_points, 3))
    for (y, z), p in zip(centres, phases):
        distance = np.hypot(grid.points[:, 1] - y, grid.points[:, 2] - z)
        u[:, 1] += p * np.sin(3 * np.pi * grid.points[:, 0] / L) * np.exp(-distance / 2e-3)
    grid.point_data["displacement"] = u
    grid.save(str(directory / vf.matrix_name(0)))
    n = x.size
    points = np.vstack([np.column_stack([x, np.full(n, y), np.full(n, z)]) for y, z in centres])
    disp = np.vstack([np.column_stack([0 * x, p * np.sin(3 * np.pi * x / L), 0 * x]) for p in phases])
    conn = np.concatenate([np.column_stack([np.arange(n - 1), np.arange(1, n)]).ravel() + k * n
                           for k in range(len(centres))])
    segments = len(centres) * (n - 1)
    text = vf.vtu_text(points, conn, 2 * np.arange(1, segments + 1), np.full(segments, vf.VTK_LINE),
                       {"displacement": disp}, {**meta, "part": "rod"})
    (directory / vf.rod_name(0)).write_text(text)


@pytest.mark.parametrize("centres_mm, phases, shape", [
    ([(-0.5, 0.0), (0.5, 0.0)], [1.0, -1.0], "cylinder"),  # a pair in opposition
    ([(0.586, 0.0), (-0.293, 0.5075), (-0.293, -0.5075)], [1.0, 1.0, 1.0], "cylinder"),  # a ring of 3
    ([(2.5, 0.0)], [1.0], "block"),  # an off-axis rod in a rectangular block
])
def test_scene_render_draws_the_rods_in_3d(tmp_path, centres_mm, phases, shape):
    """A scene's picture (3D view, cross-section, rod deflections) is made by the isolated render child
    and is a PNG (no pixel check: that it runs, and what the rods' phases read back as)."""
    from fem_rodmatrix.post.render import render_modes_isolated
    from fem_rodmatrix.post.render_scene import rod_phases, split_rods

    _synthetic_scene(tmp_path, centres_mm, phases, shape)
    rods = split_rods(pv.read(str(tmp_path / "rod_mode_00.vtu")))
    # in the written order; the files hold float32 (6e-8 relative): 1e-6 allowed
    np.testing.assert_allclose([r["centre"] * 1e3 for r in rods], centres_mm, rtol=1e-6)
    d, amplitude, phase = rod_phases(rods)
    np.testing.assert_allclose(np.abs(d), [1.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(amplitude, 1.0, rtol=1e-6)
    np.testing.assert_allclose(phase, np.array(phases) * phases[int(np.argmax(amplitude))], atol=1e-6)
    (png,) = render_modes_isolated(tmp_path, 1, ["scene test"])
    assert png.name == "render_00.png" and png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
