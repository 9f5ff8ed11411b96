"""PNG pictures of written mode shapes (pyvista slices the VTK files, matplotlib draws; no display).

One figure per mode (``render_NN.png`` beside ``mode_NN.vtu``). A scene without axial symmetry (an
off-axis rod, a block, several rods: field data ``axisymmetric`` = 0) is drawn in 3D by
:mod:`fem_rodmatrix.post.render_scene_plot`; the concentric cylinder as follows: the rod's deflection along x; the
matrix on the axial section through the axis in the plane of the deflection; and the cross-section
at the rod's peak deflection nearest mid-span (colour: displacement along the deflection direction
relative to the rod's peak; arrows: in-plane displacement). Lengths in mm; the sections are zoomed to
where the field is visible (> 2 % of the peak), which the panel titles state.

Run in a child process (:func:`render_modes_isolated`): the VTK wheel pyvista uses and the
dolfinx/PETSc libraries of a running FE process do not mix in one process.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ..atomic import OutputError, atomic_path
from ..errors import ParameterError
from .vtk_files import DISPLACEMENT, field_text, matrix_name, rod_name

VISIBLE = 0.02  # the sections show where |u| exceeds this share of the rod's peak deflection
MM = 1e3
_KINDS = {"local": "local mode", "global": "global (column) mode"}


def _meta(mesh) -> dict:
    return {k: (field_text(v) if np.asarray(v).dtype == np.uint8 else float(np.asarray(v).ravel()[0]))
            for k, v in mesh.field_data.items()}


def load_mode(directory, index: int) -> dict:
    """The rod, matrix and field data of mode ``index`` and the deflection's own frame: ``d`` (unit
    direction of the deflection in y, z) and ``t`` (the perpendicular lateral direction)."""
    import pyvista as pv

    directory = Path(directory)
    rod = pv.read(str(directory / rod_name(index)))
    w = np.asarray(rod.point_data[DISPLACEMENT])[:, 1:]
    _, _, vt = np.linalg.svd(w, full_matrices=False)  # principal direction of the deflection
    d, t = np.array([0.0, vt[0, 0], vt[0, 1]]), np.array([0.0, -vt[0, 1], vt[0, 0]])
    w_along = w @ vt[0]
    if w_along[np.argmax(np.abs(w_along))] < 0:
        d, t, w_along = -d, -t, -w_along
    matrix_path = directory / matrix_name(index)
    matrix = pv.read(str(matrix_path)) if matrix_path.exists() else None
    return {"x": np.asarray(rod.points[:, 0]), "w": w_along, "peak": max(np.abs(w_along).max(), 1e-300),
            "d": d, "t": t, "matrix": matrix, "meta": _meta(rod)}


def _section(mesh, normal, origin, axes, mode):
    """Triangulated slice: 2D coordinates (m) along ``axes``, triangles, displacement (n, 3) / peak."""
    cut = mesh.slice(normal=normal, origin=origin)
    if not cut.n_points:
        return None
    cut = cut.triangulate()
    tri = np.asarray(cut.faces).reshape(-1, 4)[:, 1:]
    xy = np.column_stack([np.asarray(cut.points) @ a for a in axes])
    return xy, tri, np.asarray(cut.point_data[DISPLACEMENT]) / mode["peak"]


def _sections(mode):
    """(axial, cross, x0): the axial section in (x, d) and the cross-section at x0 in (d, t)."""
    mesh, d, t = mode["matrix"], mode["d"], mode["t"]
    length = mode["meta"]["length_m"]
    tiny = 1e-9 * length  # a hair off exact grid planes, so no cut is degenerate
    axial = _section(mesh, t, tiny * t + [0.5 * length, 0, 0], (np.array([1.0, 0, 0]), d), mode)
    near = np.abs(mode["w"]) >= 0.98 * mode["peak"]
    x0 = mode["x"][near][np.argmin(np.abs(mode["x"][near] - 0.5 * length))]
    x0 = min(max(x0, 1e-6 * length), (1 - 1e-6) * length)
    cross = _section(mesh, (1.0, 0, 0), (x0 + tiny, 0, 0), (d, t), mode)
    return axial, cross, x0


def visible_extent(section, rod_radius_m: float, matrix_radius_m: float) -> float:
    """Lateral half-width (m) of the region where |u| > VISIBLE x peak, at least 5 rod radii, at most R."""
    xy, _, u = section
    shown = np.linalg.norm(u, axis=1) > VISIBLE
    reach = np.abs(xy[shown, 1]).max() if shown.any() else matrix_radius_m
    return float(min(matrix_radius_m, max(1.15 * reach, 5 * rod_radius_m)))


def _draw_rod(ax, mode):
    ax.plot(mode["x"] * MM, mode["w"] / mode["peak"], "k-", lw=1.5)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_ylabel("rod deflection\n/ peak")
    ax.set_ylim(-1.15, 1.15)
    ax.set_title("rod axis", fontsize=9, loc="left")


def _draw_axial(ax, section, extent, mode, norm):
    xy, tri, u = section
    art = ax.tripcolor(xy[:, 0] * MM, xy[:, 1] * MM, tri, u @ mode["d"], shading="gouraud", cmap="RdBu_r", norm=norm)
    ax.set_ylim(-extent * MM, extent * MM)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("lateral position\nin the deflection plane (mm)")
    zoom = "" if extent >= 0.999 * mode["meta"]["matrix_radius_m"] else f", zoomed to |y| ≤ {extent * MM:.3g} mm"
    ax.set_title(f"axial section (matrix radius R = {mode['meta']['matrix_radius_m'] * MM:.3g} mm{zoom})",
                 fontsize=9, loc="left")
    return art


def _arrows(ax, s, u_d, u_t, extent_mm: float):
    """In-plane displacement arrows on a 15 x 15 grid (linear interpolation of the slice points)."""
    from scipy.interpolate import LinearNDInterpolator

    _, keep = np.unique(np.round(s / (1e-6 * extent_mm)), axis=0, return_index=True)
    grid = np.linspace(-extent_mm, extent_mm, 15)
    gx, gy = np.meshgrid(grid, grid)
    uv = LinearNDInterpolator(s[keep], np.column_stack([u_d, u_t])[keep])(gx, gy)
    peak = np.nanmax(np.hypot(uv[..., 0], uv[..., 1]))
    if np.isfinite(peak) and peak > 0:  # the longest arrow is 0.9 grid spacings
        ax.quiver(gx, gy, uv[..., 0], uv[..., 1], color="k", angles="xy", scale_units="xy",
                  scale=peak / (0.9 * (grid[1] - grid[0])), width=0.004)


def _draw_cross(ax, section, extent, x0, mode, norm):
    from matplotlib.patches import Circle

    xy, tri, u = section
    s = xy * MM
    ax.tripcolor(s[:, 0], s[:, 1], tri, u @ mode["d"], shading="gouraud", cmap="RdBu_r", norm=norm)
    _arrows(ax, s, u @ mode["d"], u @ mode["t"], extent * MM)
    meta = mode["meta"]
    for radius in (meta["rod_radius_m"], meta["matrix_radius_m"]):
        ax.add_patch(Circle((0, 0), radius * MM, fill=False, color="k", lw=0.8))
    ax.set_xlim(-extent * MM, extent * MM)
    ax.set_ylim(-extent * MM, extent * MM)
    ax.set_aspect("equal")
    ax.set_xlabel("along the deflection (mm)")
    ax.set_ylabel("across (mm)")
    ax.set_title(f"cross-section at x = {x0 * MM:.3g} mm", fontsize=9, loc="left")


def is_scene(meta: dict, rod_points) -> bool:
    """Whether a mode's files hold a scene without axial symmetry (drawn in 3D). Files written before
    the scene's field data existed: a rod off the axis (an offset, several rods) is one, taken to lie
    in the cylinder of ``matrix_radius_m`` (a block of that time is drawn as the concentric scene)."""
    if "axisymmetric" in meta:
        return not int(meta["axisymmetric"])
    if np.abs(np.asarray(rod_points)[:, 1:]).max() == 0.0:
        return False
    radius = meta["matrix_radius_m"]
    meta.update(matrix_shape="cylinder", matrix_half_width_y_m=radius, matrix_half_width_z_m=radius)
    return True


def _heading(mode, title: str) -> str:
    m = mode["meta"]
    info = (f"mode {int(m.get('mode_index', 0))}: f = {m['f']:.5g} (F = {m['f_force_n'] * 1e3:.4g} mN), "
            f"n = {int(m['n'])} half-wave{'s' if int(m['n']) != 1 else ''}, {_KINDS.get(m['kind'], m['kind'])}, η = {m['eta']:.4g}, {m['ends']} rod ends")
    return f"{title}\n{info}" if title else info


def render_mode(directory, index: int, out_png, title: str = "") -> Path:
    """Render mode ``index`` of a VTK directory written by the FE models to ``out_png`` (atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    import pyvista as pv

    rod = pv.read(str(Path(directory) / rod_name(index)))
    meta = _meta(rod)
    if is_scene(meta, np.asarray(rod.points)):
        from .render_scene_plot import render_scene_mode

        return render_scene_mode(Path(directory), index, out_png, _heading({"meta": meta}, title), meta)
    mode = load_mode(directory, index)
    fig = plt.figure(figsize=(11, 5.6), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=(2.4, 1), height_ratios=(1, 1.6))
    ax_rod, ax_axial, ax_cross = fig.add_subplot(grid[0, 0]), fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[:, 1])
    ax_axial.sharex(ax_rod)
    _draw_rod(ax_rod, mode)
    norm = Normalize(-1.0, 1.0)
    if mode["matrix"] is not None:
        axial, cross, x0 = _sections(mode)
        meta = mode["meta"]
        extent = visible_extent(axial, meta["rod_radius_m"], meta["matrix_radius_m"])
        art = _draw_axial(ax_axial, axial, extent, mode, norm)
        if cross is not None:
            _draw_cross(ax_cross, cross, extent, x0, mode, norm)
        fig.colorbar(art, ax=[ax_axial, ax_cross], location="bottom", shrink=0.6, aspect=40,
                     label="matrix displacement along the deflection / peak rod deflection")
    fig.suptitle(_heading(mode, title), fontsize=10)
    with atomic_path(out_png, "render") as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)
    return Path(out_png)


def render_modes(directory, n_modes: int, titles=()) -> list[Path]:
    """Render ``mode_00`` .. of ``directory`` to ``render_NN.png`` beside them."""
    directory = Path(directory)
    out = []
    for j in range(n_modes):
        if not (directory / rod_name(j)).exists():
            break
        title = titles[j] if j < len(titles) else ""
        out.append(render_mode(directory, j, directory / f"render_{j:02d}.png", title))
    return out


def render_modes_isolated(directory, n_modes: int, titles=()) -> list[Path]:
    """``render_modes`` in a child process started isolated (``python -I -m``: neither the working
    directory nor PYTHON* variables reach its import path)."""
    import subprocess

    proc = subprocess.run([sys.executable, "-I", "-m", "fem_rodmatrix.post.render", str(directory), str(n_modes),
                           json.dumps(list(titles))], capture_output=True, text=True)
    if proc.returncode == 2:  # a refused output (e.g. a full disk): its one line
        raise OutputError(directory, proc.stderr.strip().splitlines()[-1], "render")
    if proc.returncode != 0:
        raise RuntimeError(f"rendering {directory} failed: {proc.stderr.strip()[-500:]}")
    return [Path(p) for p in json.loads(proc.stdout.strip().splitlines()[-1])]


def main(argv) -> int:
    """``python -m fem_rodmatrix.post.render DIRECTORY N_MODES TITLES_JSON``: prints the PNG paths."""
    directory, n_modes, titles = argv[0], int(argv[1]), json.loads(argv[2]) if len(argv) > 2 else []
    try:
        paths = render_modes(directory, n_modes, titles)
    except (ParameterError, OutputError) as exc:
        print(exc, file=sys.stderr)
        return 2
    print(json.dumps([str(p) for p in paths]))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
