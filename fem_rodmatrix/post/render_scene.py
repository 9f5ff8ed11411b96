"""PNG picture of a mode of a scene without axial symmetry (docs/scenes.md): an off-axis rod, a block,
several rods. The concentric cylinder keeps its axial-section picture (:mod:`fem_rodmatrix.post.render`).

One figure per mode, three panels, lengths in mm, each rod in its own colour in every panel
(:data:`ROD_COLOURS`, rod k = the k-th centre of the scene):

* **3D view**: the matrix as a translucent cylinder or box (its true size: the axes are to scale,
  equal in x, y, z), the rods' axes deflected by the mode (peak drawn as :data:`DRAWN_PEAK` of the
  matrix's half-width, stated in the panel) over their straight positions (grey dashes), and the
  cross-section at the peak coloured by the matrix displacement along the deflection;
* **cross-section** at the peak, in the scene's own axes (y, z), zoomed to where the field is visible:
  the matrix displacement along the deflection direction d of the most deflected rod (colour, / its
  peak), in-plane arrows, the rods to scale with their numbers, the outer surface where it is in view;
* **rod deflections** along x: each rod's deflection along d (/ the peak), so rods in phase lie on one
  curve and rods in opposition mirror each other; the legend gives each rod's centre, its amplitude
  (K_G-like norm of the samples over the largest) and its phase with the most deflected rod.

Reads the VTK of :mod:`fem_rodmatrix.post.vtk_files` with pyvista (slices), draws with matplotlib.
"""

from __future__ import annotations

import numpy as np

from .vtk_files import DISPLACEMENT, matrix_name, rod_name

MM = 1e3
#: the largest rod deflection is drawn in 3D as this share of the matrix's smaller half-width
DRAWN_PEAK = 0.3
#: rod k's colour (matplotlib's tab10 order, the same in every panel and every picture)
ROD_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#17becf")
MATRIX_COLOUR = "#9aa5b1"
VISIBLE = 0.02  # the cross-section shows where |u| exceeds this share of the rod's peak deflection


def split_rods(rod_mesh) -> list[dict]:
    """The rods of a rod file (one polyline per rod at its centre (y, z)), in the written order:
    per rod ``centre`` (m), ``x`` (m, ascending) and ``w`` ((points, 2): w_y, w_z)."""
    points = np.asarray(rod_mesh.points)
    w = np.asarray(rod_mesh.point_data[DISPLACEMENT])[:, 1:]
    key = np.round(points[:, 1:] / max(np.abs(points[:, 0]).max(), 1e-300), 9)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    rods = []
    for label in np.argsort(first):  # the order the rods were written in
        sel = np.flatnonzero(inverse.ravel() == label)
        sel = sel[np.argsort(points[sel, 0])]
        rods.append({"centre": points[sel[0], 1:], "x": points[sel, 0], "w": w[sel]})
    return rods


def rod_phases(rods: list[dict]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(d, amplitude, phase)``: the unit deflection direction (y, z) of the most deflected rod
    (principal axis of its samples, signed so its peak nearest mid-span is > 0), each rod's sample
    norm over the largest, and each rod's correlation with the most deflected one (+1 in phase,
    -1 opposed)."""
    norms = np.array([np.linalg.norm(r["w"]) for r in rods])
    top_rod = rods[int(np.argmax(norms))]
    top = top_rod["w"]
    _, _, vt = np.linalg.svd(top, full_matrices=False)
    d = vt[0]
    along = top @ d
    near = np.abs(along) >= 0.98 * np.abs(along).max()
    middle = 0.5 * (top_rod["x"][0] + top_rod["x"][-1])
    if along[near][np.argmin(np.abs(top_rod["x"][near] - middle))] < 0:
        d = -d
    phase = np.array([np.sum(r["w"] * top) / max(np.linalg.norm(r["w"]) * norms.max(), 1e-300) for r in rods])
    return d, norms / max(norms.max(), 1e-300), phase


def load_scene_mode(directory, index: int, meta: dict) -> dict:
    """Rods, matrix and the deflection frame of mode ``index`` of a scene's VTK directory."""
    import pyvista as pv

    rods = split_rods(pv.read(str(directory / rod_name(index))))
    d, amplitude, phase = rod_phases(rods)
    peak = max(max(np.abs(r["w"] @ d).max() for r in rods), 1e-300)
    path = directory / matrix_name(index)
    return {"rods": rods, "d": d, "amplitude": amplitude, "phase": phase, "peak": peak, "meta": meta,
            "matrix": pv.read(str(path)) if path.exists() else None}


def peak_x(mode) -> float:
    """x (m) of the most deflected rod's peak nearest mid-span (a hair inside the ends)."""
    length = mode["meta"]["length_m"]
    rod = mode["rods"][int(np.argmax(mode["amplitude"]))]
    along = np.abs(rod["w"] @ mode["d"])
    near = along >= 0.98 * along.max()
    x0 = rod["x"][near][np.argmin(np.abs(rod["x"][near] - 0.5 * length))]
    return float(min(max(x0, 1e-6 * length), (1 - 1e-6) * length)) + 1e-9 * length


def cross_section(mode, x0: float):
    """The matrix slice at x0: (y, z) in m, triangles, displacement (n, 3) / peak; None if empty."""
    if mode["matrix"] is None:
        return None
    cut = mode["matrix"].slice(normal=(1.0, 0.0, 0.0), origin=(x0, 0.0, 0.0))
    if not cut.n_points:
        return None
    cut = cut.triangulate()
    tri = np.asarray(cut.faces).reshape(-1, 4)[:, 1:]
    return np.asarray(cut.points)[:, 1:], tri, np.asarray(cut.point_data[DISPLACEMENT]) / mode["peak"]


def section_extent(section, mode) -> float:
    """Half-width (m) of the cross-section panel about the matrix axis: the rods and where |u| >
    VISIBLE x peak, at least 5 rod radii beyond the outermost rod, at most the matrix's half-width."""
    meta = mode["meta"]
    w_max = max(meta["matrix_half_width_y_m"], meta["matrix_half_width_z_m"])
    rods = max(np.abs(r["centre"]).max() for r in mode["rods"]) + 5 * meta["rod_radius_m"]
    reach = 0.0
    if section is not None:
        yz, _, u = section
        shown = np.linalg.norm(u[:, 1:], axis=1) > VISIBLE
        reach = np.abs(yz[shown]).max() if shown.any() else w_max
    return float(min(w_max, max(1.15 * reach, rods)))


def outline_yz(meta, points: int = 181) -> np.ndarray:
    """The matrix's outer boundary in (y, z) (m): a circle of radius R or the block's rectangle."""
    if meta.get("matrix_shape") == "block":
        w_y, w_z = meta["matrix_half_width_y_m"], meta["matrix_half_width_z_m"]
        return np.array([[w_y, w_z], [-w_y, w_z], [-w_y, -w_z], [w_y, -w_z], [w_y, w_z]])
    t = np.linspace(0.0, 2 * np.pi, points)
    return meta["matrix_radius_m"] * np.column_stack([np.cos(t), np.sin(t)])


def rod_colour(k: int) -> str:
    return ROD_COLOURS[k % len(ROD_COLOURS)]


def scene_text(meta, rods) -> str:
    """The scene in one line (mm)."""
    if meta.get("matrix_shape") == "block":
        shape = f"block {2 * meta['matrix_half_width_y_m'] * MM:.3g} x {2 * meta['matrix_half_width_z_m'] * MM:.3g} mm"
    else:
        shape = f"cylinder R = {meta['matrix_radius_m'] * MM:.3g} mm"
    if len(rods) == 1:
        y, z = rods[0]["centre"]
        where = f"rod (a = {meta['rod_radius_m'] * MM:.3g} mm) at (y, z) = ({y * MM:.3g}, {z * MM:.3g}) mm"
    else:
        where = f"{len(rods)} rods (a = {meta['rod_radius_m'] * MM:.3g} mm)"
    return f"{shape}, {where}, outer {meta.get('outer', '?')}, L = {meta['length_m'] * MM:.3g} mm"
