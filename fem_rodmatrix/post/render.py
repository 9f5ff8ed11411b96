"""Off-screen PNG renders of written mode shapes (pyvista; no display needed).

One picture per mode: the matrix displacement on the meridian slice through the axis in the plane of
the rod's deflection (colour: lateral displacement relative to the rod's peak deflection), and the
deflected rod centreline above it, exaggerated so the half-waves are visible.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np


def _matrix_file(directory: Path, index: int) -> Path | None:
    for name in (f"mode_{index:02d}.pvd", f"mode_{index:02d}.vtk"):
        if (directory / name).exists():
            return directory / name
    return None


def _read_mesh(path: Path):
    import pyvista as pv

    mesh = pv.read(str(path))
    if isinstance(mesh, pv.MultiBlock):
        mesh = mesh.combine()
    return mesh


def render_mode(directory, index: int, out_png, title: str = "") -> Path:
    """Render mode ``index`` of a VTK directory written by the FE models to ``out_png``.

    The picture plane is the plane of the rod's deflection (found from the polyline, so the y/z
    twins of the 3D model, which may lie in any direction, render the same); the colour is the
    displacement along the deflection direction, relative to the rod's peak deflection."""
    import pyvista as pv

    pv.OFF_SCREEN = True
    directory, out_png = Path(directory), Path(out_png)
    rod = pv.read(str(directory / f"rod_mode_{index:02d}.vtk"))
    w = np.asarray(rod.point_data["w"])[:, 1:]
    peak = max(np.abs(w).max(), 1e-300)
    # principal direction of the deflection in the (y, z) plane
    _, _, vt = np.linalg.svd(w, full_matrices=False)
    direction = np.array([0.0, vt[0, 0], vt[0, 1]])
    normal = np.array([0.0, -vt[0, 1], vt[0, 0]])
    w_along = w @ vt[0]
    plotter = pv.Plotter(off_screen=True, window_size=(1400, 500))
    matrix_path = _matrix_file(directory, index)
    height = 0.1
    if matrix_path is not None:
        mesh = _read_mesh(matrix_path)
        name = next(n for n in mesh.point_data.keys() if mesh.point_data[n].ndim == 2)
        mesh.point_data["u_along"] = np.asarray(mesh.point_data[name]) @ direction / peak
        # a hair off the exact plane, so cut cells are never degenerate on grid lines
        slice_ = mesh.slice(normal=normal, origin=1e-9 * normal + np.array([0.5, 0.0, 0.0]))
        if slice_.n_points:
            # show the cut in the picture plane: rotate the deflection direction onto +y
            angle = np.degrees(np.arctan2(direction[2], direction[1]))
            slice_ = slice_.rotate_x(-angle, point=(0, 0, 0))
            plotter.add_mesh(slice_, scalars="u_along", cmap="coolwarm", clim=(-1, 1),
                             scalar_bar_args={"title": "lateral displacement / rod peak"})
            height = slice_.bounds[3] - slice_.bounds[2]
    shift = 0.5 * height + 0.35 * height
    pts = rod.points.copy()
    pts[:, 1] = shift + 0.25 * height * w_along / np.abs(w_along).max()
    pts[:, 2] = 0.0
    plotter.add_mesh(pv.lines_from_points(pts), color="black", line_width=3)
    plotter.add_mesh(pv.Line((0, shift, 0), (1, shift, 0)), color="gray", line_width=1)
    plotter.add_text(title or f"mode {index}", font_size=10)
    plotter.view_xy()
    plotter.camera.zoom(1.4)
    tmp = out_png.with_name(out_png.stem + ".part.png")
    plotter.screenshot(str(tmp))
    plotter.close()
    tmp.replace(out_png)
    return out_png


def render_modes(directory, n_modes: int, titles=()) -> list[Path]:
    """Render ``mode_00`` .. of ``directory`` to ``render_NN.png`` beside them."""
    directory = Path(directory)
    out = []
    for j in range(n_modes):
        if not (directory / f"rod_mode_{j:02d}.vtk").exists():
            break
        title = titles[j] if j < len(titles) else ""
        out.append(render_mode(directory, j, directory / f"render_{j:02d}.png", title))
    return out


def render_modes_isolated(directory, n_modes: int, titles=()) -> list[Path]:
    """``render_modes`` in a child process: the VTK wheel pyvista uses and the dolfinx/PETSc
    libraries of a running FE process do not mix in one process (std::bad_alloc in VTK)."""
    import json
    import subprocess
    import sys

    code = ("import json, sys; from fem_rodmatrix.post.render import render_modes; "
            "print(json.dumps([str(p) for p in render_modes(sys.argv[1], int(sys.argv[2]), json.loads(sys.argv[3]))]))")
    proc = subprocess.run([sys.executable, "-c", code, str(directory), str(n_modes), json.dumps(list(titles))],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError(f"rendering {directory} failed: {proc.stderr.strip()[-500:]}")
    return [Path(p) for p in json.loads(proc.stdout.strip().splitlines()[-1])]
