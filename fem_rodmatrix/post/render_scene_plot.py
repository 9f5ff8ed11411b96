"""The panels of a scene's mode picture (:mod:`fem_rodmatrix.post.render_scene`: what they show)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import atomic_path
from .render_scene import (DRAWN_PEAK, MATRIX_COLOUR, MM, cross_section, load_scene_mode, outline_yz, peak_x,
                           rod_colour, scene_text, section_extent)

CMAP = "RdBu_r"  # as the concentric pictures: matrix displacement along the deflection / peak
LINESTYLES = ("-", "--", "-.", ":")
ZOOM_3D = 1.45  # the slender box (L x 2 W x 2 W) filling the wide 3D panel


def _matrix_surface(ax, meta, length: float) -> None:
    """The matrix's outer surface, translucent, with its end outlines and four generator lines."""
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    ring = outline_yz(meta, 73) * MM
    x = np.array([0.0, length * MM])
    faces = [[(x[0], *ring[i]), (x[1], *ring[i]), (x[1], *ring[i + 1]), (x[0], *ring[i + 1])]
             for i in range(len(ring) - 1)]
    ax.add_collection3d(Poly3DCollection(faces, facecolor=MATRIX_COLOUR, edgecolor="none", alpha=0.10, zorder=1))
    for xe in x:
        ax.plot(np.full(len(ring), xe), ring[:, 0], ring[:, 1], color="0.45", lw=0.8, zorder=2)
    for i in np.linspace(0, len(ring) - 1, 5)[:-1].astype(int):
        ax.plot(x, [ring[i, 0]] * 2, [ring[i, 1]] * 2, color="0.65", lw=0.5, zorder=2)


def _section_3d(ax, section, x0: float, d, norm) -> None:
    """The cross-section at x0 in the 3D view, coloured by the displacement along d."""
    import matplotlib
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    yz, tri, u = section
    value = (u[:, 1:] @ d)[tri].mean(axis=1)
    colours = matplotlib.colormaps[CMAP](norm(value))
    colours[:, 3] = 0.85
    verts = np.concatenate([np.full((*tri.shape, 1), x0 * MM), yz[tri] * MM], axis=2)
    ax.add_collection3d(Poly3DCollection(verts, facecolors=colours, edgecolor="none", zorder=3))


def draw_3d(ax, mode, section, x0: float, norm) -> None:
    """Matrix, section and the deflected rods to scale (the rods' deflection exaggerated)."""
    meta = mode["meta"]
    length, w_y, w_z = meta["length_m"], meta["matrix_half_width_y_m"], meta["matrix_half_width_z_m"]
    ax.computed_zorder = False  # the matrix is translucent: rods drawn over it, as seen through it
    _matrix_surface(ax, meta, length)
    if section is not None:
        _section_3d(ax, section, x0, mode["d"], norm)
    drawn = DRAWN_PEAK * min(w_y, w_z)
    for k, rod in enumerate(mode["rods"]):
        y, z = rod["centre"]
        ax.plot(rod["x"][[0, -1]] * MM, [y * MM] * 2, [z * MM] * 2, color="0.35", lw=0.8, ls=(0, (4, 3)), zorder=4)
        shift = rod["w"] / mode["peak"] * drawn
        ax.plot(rod["x"] * MM, (y + shift[:, 0]) * MM, (z + shift[:, 1]) * MM, color=rod_colour(k), lw=2.2, zorder=5)
    ax.set_xlim(0, length * MM)
    ax.set_ylim(-w_y * MM, w_y * MM)
    ax.set_zlim(-w_z * MM, w_z * MM)
    ax.set_box_aspect((length, 2 * w_y, 2 * w_z), zoom=ZOOM_3D)
    ax.set_proj_type("ortho")  # parallel projection: lengths along each axis to one scale
    ax.view_init(elev=18, azim=-72)
    ax.set_yticks([-w_y * MM, 0, w_y * MM])
    ax.set_zticks([-w_z * MM, 0, w_z * MM])
    ax.tick_params(labelsize=7, pad=1)
    ax.set_xlabel("x (mm)", labelpad=8)
    ax.set_ylabel("y (mm)", labelpad=2)
    ax.set_zlabel("z (mm)", labelpad=0)
    ax.set_title(f"3D view, axes to scale; rod deflection exaggerated (peak drawn as {drawn * MM:.3g} mm); "
                 f"section at x = {x0 * MM:.3g} mm", fontsize=9, loc="left")


def _arrows(ax, yz_mm, u_yz, extent_mm: float) -> None:
    """In-plane displacement arrows on a 15 x 15 grid over the panel (linear interpolation)."""
    from scipy.interpolate import LinearNDInterpolator

    _, keep = np.unique(np.round(yz_mm / (1e-6 * extent_mm)), axis=0, return_index=True)
    grid = np.linspace(-extent_mm, extent_mm, 15)
    gy, gz = np.meshgrid(grid, grid)
    uv = LinearNDInterpolator(yz_mm[keep], u_yz[keep])(gy, gz)
    peak = np.nanmax(np.hypot(uv[..., 0], uv[..., 1])) if np.isfinite(uv).any() else np.nan
    if np.isfinite(peak) and peak > 0:  # the longest arrow is 0.9 grid spacings
        ax.quiver(gy, gz, uv[..., 0], uv[..., 1], color="k", angles="xy", scale_units="xy",
                  scale=peak / (0.9 * (grid[1] - grid[0])), width=0.004)


def draw_cross(ax, mode, section, x0: float, norm):
    """The cross-section at x0 in (y, z), zoomed; the rods to scale and numbered; returns the colour art."""
    from matplotlib.patches import Circle

    meta = mode["meta"]
    extent = section_extent(section, mode) * MM
    art = None
    if section is not None:
        yz, tri, u = section
        art = ax.tripcolor(yz[:, 0] * MM, yz[:, 1] * MM, tri, u[:, 1:] @ mode["d"], shading="gouraud", cmap=CMAP,
                           norm=norm)
        _arrows(ax, yz * MM, u[:, 1:], extent)
    ring = outline_yz(meta) * MM
    ax.plot(ring[:, 0], ring[:, 1], color="0.3", lw=1.0)
    a_mm = meta["rod_radius_m"] * MM
    for k, rod in enumerate(mode["rods"]):
        y, z = rod["centre"] * MM
        ax.add_patch(Circle((y, z), a_mm, facecolor=rod_colour(k), edgecolor="k", lw=0.6, zorder=5))
        ax.plot([y], [z], "o", ms=5, mfc=rod_colour(k), mec="k", mew=0.6, zorder=6)
        ax.annotate(str(k + 1), (y, z), xytext=(5, 5), textcoords="offset points", fontsize=8, weight="bold",
                    color=rod_colour(k), zorder=7)
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xlabel("y (mm)")
    ax.set_ylabel("z (mm)")
    zoom = "" if extent >= 0.999 * max(meta["matrix_half_width_y_m"], meta["matrix_half_width_z_m"]) * MM \
        else f", zoomed to |y|, |z| ≤ {extent:.3g} mm"
    ax.set_title(f"cross-section at x = {x0 * MM:.3g} mm{zoom}", fontsize=9, loc="left")
    return art


def draw_rods(ax, mode) -> None:
    """Each rod's deflection along d over x, with its centre, amplitude and phase in the legend."""
    for k, rod in enumerate(mode["rods"]):
        y, z = rod["centre"] * MM
        phase = "in phase" if mode["phase"][k] > 0.5 else "opposed" if mode["phase"][k] < -0.5 else \
            f"corr. {mode['phase'][k]:+.2f}"
        label = f"rod {k + 1} ({y:.3g}, {z:.3g}) mm" + (
            f": {mode['amplitude'][k]:.2f}, {phase}" if len(mode["rods"]) > 1 else "")
        ax.plot(rod["x"] * MM, rod["w"] @ mode["d"] / mode["peak"], color=rod_colour(k),
                ls=LINESTYLES[k % len(LINESTYLES)], lw=1.6, label=label)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_ylim(-1.15, 1.15)
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("deflection along d / peak")
    d_y, d_z = mode["d"] + 0.0  # no "-0.00"
    ax.set_title(f"rod axes: deflection along d = ({d_y:.2f}, {d_z:.2f}) (y, z)", fontsize=9, loc="left")
    ax.legend(fontsize=7, loc="lower right", framealpha=0.85)


def render_scene_mode(directory, index: int, out_png, heading: str, meta: dict) -> Path:
    """Render mode ``index`` of a scene's VTK directory to ``out_png`` (atomic)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import Normalize

    mode = load_scene_mode(Path(directory), index, meta)
    x0 = peak_x(mode)
    section = cross_section(mode, x0)
    norm = Normalize(-1.0, 1.0)
    fig = plt.figure(figsize=(12, 8.6), constrained_layout=True)
    grid = fig.add_gridspec(2, 2, width_ratios=(1, 1.45), height_ratios=(1, 1.05))
    draw_3d(fig.add_subplot(grid[0, :], projection="3d"), mode, section, x0, norm)
    ax_cross = fig.add_subplot(grid[1, 0])
    art = draw_cross(ax_cross, mode, section, x0, norm)
    draw_rods(fig.add_subplot(grid[1, 1]), mode)
    if art is not None:
        fig.colorbar(art, ax=ax_cross, location="right", shrink=0.9,
                     label="matrix displacement along d / peak")
    fig.suptitle(f"{heading}\n{scene_text(meta, mode['rods'])}", fontsize=10)
    with atomic_path(out_png, "render") as tmp:
        fig.savefig(tmp, dpi=130, format="png")
    plt.close(fig)
    return Path(out_png)
