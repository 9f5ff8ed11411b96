"""gmsh models of the matrix around the rod (dimensionless: lengths / L): the cylinder r <= R or the
block |y| <= W_y, |z| <= W_z, the rod's centre on the axis or at (y, z) = (e, 0) (docs/scenes.md).

Each ``add_*`` function builds the geometry, the physical groups (``Group``) and the mesh of one
variant in the current gmsh model; gmsh must be initialised (``fem_rodmatrix.mesh.build`` does that
on rank 0 only). The axis is the x axis, x in [0, 1]; the cross-section is the (y, z) plane.

Variants
--------
line
    OpenCASCADE cylinder r <= R fragmented with the axis segment, so the segment is an embedded
    curve of the volume and its end points are embedded in the end discs. The axis gets exactly
    ``axial_layers`` equal edges (transfinite curve); the tet size grows away from it like
    ``min(h_rod + (grading - 1) r, h_far)``.
surface, structured
    Built-in kernel O-grid of the section around the hole: four sectors, each a transfinite
    patch with ``elements_around_hole / 4`` arcs and ``radial_layers`` radial layers in geometric
    progression (ratio ``grading``) from the hole, extruded along x in ``axial_layers`` uniform
    layers: hexahedra (recombined) or tetrahedra (each extruded prism split into three). Around an
    off-axis hole the radial lines' layers scale with their lengths (one mesh family in e); a
    block's sectors end on its four sides (:func:`_section_curves`).
surface, several rods (``rod_centres``)
    The same O-grid annulus a <= r <= r_0 around every rod; the rest of the section triangulated
    (:data:`SECTION_ALGORITHMS`) with graded size and recombined into quadrilaterals (or triangles for
    ``structured_cell = "tetrahedron"``), all extruded in ``axial_layers`` uniform layers
    (:func:`add_surface_section_model`). A ring of three or more rods about the cylinder's axis
    (:func:`.spec.ring_order`) is instead meshed on the sector about one rod in transfinite patches
    and turned N times (:func:`add_surface_ring_model`): a C_N-symmetric mesh.
surface, tet
    OpenCASCADE cylinder r <= R (or box) minus the cylinder of radius a, meshed with graded
    tetrahedra of size ``min(h_hole + (grading - 1) d, h_far)``, d the distance from the hole; the
    hole circles get exactly ``elements_around_hole`` edges.

With ``geometry_order = 2`` gmsh places the edge (and face/cell) midpoints on the true geometry, so
every node of the hole surface is on r = a, not only the vertices.
"""

from __future__ import annotations

import math

import gmsh
import numpy as np

from .groups import Group
from .spec import MeshSpec, ResolvedSizes, mirror_sector_elements, ring_order, structured_radial_layers

_BBOX_TOL = 1e-6  # gmsh/OCC bounding boxes are padded by ~1e-7
#: (gmsh 2D algorithm, size factor) for the section of several rods with hexahedra, tried in turn until
#: the Blossom recombination leaves quadrilaterals only: Delaunay (5) and Frontal-Delaunay (6) at the
#: graded size and at 0.92 and 0.85 of it (the triangulated region only: the O-grids and the outer
#: loop are transfinite), then BAMG (7). gmsh 4.8's BAMG recombined all 13 arrangements tried but gives
#: a different mesh at every build, even in a fresh process (1590-1640 hexahedra for one two-rod spec),
#: so results moved by ~1e-3 between builds and machines; Delaunay and Frontal-Delaunay are
#: reproducible (3 builds equal to the bit)
SECTION_ALGORITHMS = tuple((a, s) for s in (1.0, 0.92, 0.85) for a in (5, 6)) + ((7, 1.0),)


def _quiet_options() -> None:
    gmsh.option.setNumber("General.Terminal", 0)
    gmsh.option.setNumber("General.Verbosity", 2)


def _size_field_options() -> None:
    """Sizes come from the background field only (not from points, curvature or the boundary)."""
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)


def _distance_expression(y: float, z: float) -> str:
    """MathEval text of the distance from (y, z) in the section plane (its parser refuses ``y - -c``)."""
    dy = f"(y - {y!r})" if y >= 0 else f"(y + {-y!r})"
    dz = f"(z - {z!r})" if z >= 0 else f"(z + {-z!r})"
    return f"Sqrt({dy} * {dy} + {dz} * {dz})"


def _set_background_size(expression: str) -> None:
    field = gmsh.model.mesh.field.add("MathEval")
    gmsh.model.mesh.field.setString(field, "F", expression)
    gmsh.model.mesh.field.setAsBackgroundMesh(field)


def _classify_surfaces(surfaces, half_widths: tuple, hole_radius: float, hole_centre_y: float = 0.0) -> dict:
    """Map each OCC surface to its Group by its bounding box: end faces at x = 0, 1; the outer
    surface reaches |y| = W_y or |z| = W_z (the cylinder: W_y = W_z = R); the hole spans y in
    centre +- a."""
    groups: dict = {Group.END_X0: [], Group.END_XL: [], Group.OUTER: [], Group.ROD_SURFACE: []}
    for dim, tag in surfaces:
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if abs(x1 - x0) < _BBOX_TOL:
            groups[Group.END_X0 if abs(x0) < _BBOX_TOL else Group.END_XL].append(tag)
        elif (abs(max(-y0, y1) - half_widths[0]) < _BBOX_TOL) or (abs(max(-z0, z1) - half_widths[1]) < _BBOX_TOL):
            groups[Group.OUTER].append(tag)
        elif hole_radius > 0 and _is_hole_span(y0, y1, hole_radius, hole_centre_y):
            groups[Group.ROD_SURFACE].append(tag)
        else:
            raise RuntimeError(f"unclassified surface {tag} with bounding box {(x0, y0, z0, x1, y1, z1)}")
    return groups


def _half_widths(sizes: ResolvedSizes) -> tuple:
    """(W_y, W_z) / L of the block, (R, R) / L of the cylinder."""
    return sizes.block_half_widths or (sizes.outer_radius, sizes.outer_radius)


def _is_hole_span(y0: float, y1: float, hole_radius: float, hole_centre_y: float) -> bool:
    """Whether the bounding-box span [y0, y1] is the hole's, centre +- a."""
    return abs(y1 - hole_centre_y - hole_radius) < _BBOX_TOL and abs(y0 - hole_centre_y + hole_radius) < _BBOX_TOL


def _add_groups(volumes, surface_groups: dict, curves=()) -> None:
    gmsh.model.addPhysicalGroup(3, list(volumes), Group.MATRIX)
    gmsh.model.setPhysicalName(3, Group.MATRIX, Group.MATRIX.name)
    for group, tags in surface_groups.items():
        if tags:
            gmsh.model.addPhysicalGroup(2, tags, group)
            gmsh.model.setPhysicalName(2, group, group.name)
    if curves:
        gmsh.model.addPhysicalGroup(1, list(curves), Group.ROD_LINE)
        gmsh.model.setPhysicalName(1, Group.ROD_LINE, Group.ROD_LINE.name)


def add_line_model(sizes: ResolvedSizes, spec: MeshSpec) -> None:
    """Full cylinder with the axis embedded as a chain of ``sizes.axial_layers`` edges."""
    occ = gmsh.model.occ
    cylinder = occ.addCylinder(0, 0, 0, 1, 0, 0, sizes.outer_radius)
    axis = occ.addLine(occ.addPoint(0, 0, 0), occ.addPoint(1, 0, 0))
    occ.fragment([(3, cylinder)], [(1, axis)])
    occ.synchronize()
    axis_curves = []
    for dim, tag in gmsh.model.getEntities(1):
        _, y0, z0, _, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if max(abs(y0), abs(y1), abs(z0), abs(z1)) < _BBOX_TOL:
            axis_curves.append(tag)
    if len(axis_curves) != 1:
        raise RuntimeError(f"expected one axis curve after the fragment, found {axis_curves}")
    volumes = [tag for _, tag in gmsh.model.getEntities(3)]
    _add_groups(volumes, _classify_surfaces(gmsh.model.getEntities(2), _half_widths(sizes), 0.0), axis_curves)
    gmsh.model.mesh.setTransfiniteCurve(axis_curves[0], sizes.axial_layers + 1)
    _size_field_options()
    g = sizes.grading - 1.0
    _set_background_size(f"Min({sizes.size_at_rod!r} + {g!r} * Sqrt(y*y + z*z), {sizes.far_size!r})")
    _generate(3, spec)


def add_surface_tet_model(sizes: ResolvedSizes, spec: MeshSpec) -> None:
    """Cylinder (or block) with a hole of radius a centred at (y, z) = (e, 0), graded tetrahedra."""
    occ = gmsh.model.occ
    a, yc = sizes.hole_radius, sizes.hole_centre_y
    w_y, w_z = _half_widths(sizes)
    if sizes.block_half_widths:
        outer = occ.addBox(0, -w_y, -w_z, 1, 2 * w_y, 2 * w_z)
    else:
        outer = occ.addCylinder(0, 0, 0, 1, 0, 0, sizes.outer_radius)
    hole = occ.addCylinder(0, yc, 0, 1, 0, 0, a)
    occ.cut([(3, outer)], [(3, hole)])
    occ.synchronize()
    volumes = [tag for _, tag in gmsh.model.getEntities(3)]
    _add_groups(volumes, _classify_surfaces(gmsh.model.getEntities(2), (w_y, w_z), a, yc))
    for dim, tag in gmsh.model.getEntities(1):
        _, y0, _, _, y1, _ = gmsh.model.getBoundingBox(dim, tag)
        if _is_hole_span(y0, y1, a, yc):
            gmsh.model.mesh.setTransfiniteCurve(tag, spec.elements_around_hole + 1)
    _size_field_options()
    g = sizes.grading - 1.0
    _set_background_size(f"Min({sizes.size_at_rod!r} + {g!r} * Max({_distance_expression(yc, 0.0)} - {a!r}, 0), "
                         f"{sizes.far_size!r})")
    _generate(3, spec)


def _section_curves(geo, sizes: ResolvedSizes) -> tuple[list, list, list]:
    """(hole arcs, outer curves, radial lines) of the O-grid's four sectors in the plane x = 0.

    Cylinder: the hole's corner points at 0, 90, 180, 270 degrees about its centre (e, 0) join the
    outer circle's at the same angles. Block: at 45, 135, 225, 315 degrees, joined to the corners
    (+-W_y, +-W_z), the outer curves being the block's sides. Either way the section is mirror-
    symmetric about z = 0 for any e (and about y = 0 for e = 0; a centred square or the concentric
    cylinder also has the 90-degree symmetry that makes y/z twins exact)."""
    a, R, yc = sizes.hole_radius, sizes.outer_radius, sizes.hole_centre_y
    centre = geo.addPoint(0, 0, 0)
    hole_centre = geo.addPoint(0, yc, 0) if yc else centre
    block = sizes.block_half_widths
    angles = [(k + (0.5 if block else 0.0)) * math.pi / 2 for k in range(4)]
    p_hole = [geo.addPoint(0, yc + a * math.cos(t), a * math.sin(t)) for t in angles]
    if block:
        p_out = [geo.addPoint(0, math.copysign(block[0], math.cos(t)), math.copysign(block[1], math.sin(t)))
                 for t in angles]
        outer = [geo.addLine(p_out[k], p_out[(k + 1) % 4]) for k in range(4)]
    else:
        p_out = [geo.addPoint(0, R * math.cos(t), R * math.sin(t)) for t in angles]
        outer = [geo.addCircleArc(p_out[k], centre, p_out[(k + 1) % 4]) for k in range(4)]
    arcs_hole = [geo.addCircleArc(p_hole[k], hole_centre, p_hole[(k + 1) % 4]) for k in range(4)]
    radials = [geo.addLine(p_hole[k], p_out[k]) for k in range(4)]  # oriented outwards
    return arcs_hole, outer, radials


def add_surface_structured_model(sizes: ResolvedSizes, spec: MeshSpec) -> None:
    """O-grid of the matrix section around the hole (:func:`_section_curves`: the cylinder or the
    block, the hole centred at (e, 0)) extruded along x: hexahedra or split-prism tetrahedra."""
    geo = gmsh.model.geo
    hexes = spec.structured_cell == "hexahedron"
    arcs_hole, arcs_out, radials = _section_curves(geo, sizes)
    sectors = []
    for k in range(4):
        loop = geo.addCurveLoop([radials[k], arcs_out[k], -radials[(k + 1) % 4], -arcs_hole[k]])
        sectors.append(geo.addPlaneSurface([loop]))
    per_arc = spec.elements_around_hole // 4
    for arc in arcs_hole + arcs_out:
        geo.mesh.setTransfiniteCurve(arc, per_arc + 1)
    for line in radials:  # first layer at the hole, growing by sizes.grading outwards
        geo.mesh.setTransfiniteCurve(line, sizes.radial_layers + 1, "Progression", sizes.grading)
    _transfinite_patches(geo, spec, sectors)
    extruded = geo.extrude([(2, s) for s in sectors], 1, 0, 0, numElements=[sizes.axial_layers],
                           recombine=hexes)
    geo.synchronize()
    # per sector: top, volume, then one lateral surface per loop curve: radial_k, outer arc,
    # radial_(k+1), hole arc
    volumes, ends_xl, outer, rod = [], [], [], []
    for k in range(4):
        top, vol, _, lateral_outer, _, lateral_hole = extruded[6 * k:6 * k + 6]
        assert top[0] == 2 and vol[0] == 3
        volumes.append(vol[1])
        ends_xl.append(top[1])
        outer.append(lateral_outer[1])
        rod.append(lateral_hole[1])
    _add_groups(volumes, {Group.END_X0: sectors, Group.END_XL: ends_xl, Group.OUTER: outer,
                          Group.ROD_SURFACE: rod})
    _generate(3, spec)


#: the parts of the section a mirror-built O-grid covers (``add_surface_mirror_model``): the quadrant
#: y >= 0, z >= 0, the half z >= 0, or the whole section made of the mirror images of those pieces
SECTIONS = ("full", "quarter", "half", "mirrored")
_SECTION_SPAN_DEG = {"quarter": 90, "half": 180, "mirrored": 360}


def _unit(angle_deg: int) -> tuple[float, float]:
    """(cos, sin) of a whole-degree angle, exact at multiples of 90 (points on the mirror planes get
    coordinates that are exactly 0)."""
    exact = {0: (1.0, 0.0), 90: (0.0, 1.0), 180: (-1.0, 0.0), 270: (0.0, -1.0)}
    t = math.radians(angle_deg)
    return exact.get(angle_deg % 360, (math.cos(t), math.sin(t)))


def _mirror_rays(sizes: ResolvedSizes, spec: MeshSpec) -> tuple[list, int]:
    """(ray angles in degrees about the hole centre, elements per sector) of a mirror-built O-grid.

    Cylinder: rays at 0, 90, 180, 270 degrees, ``elements_around_hole / 4`` elements per sector (the
    sectors of :func:`_section_curves`). Block: rays at every 45 degrees (the mirror planes and the
    block's corners), ``ceil(elements_around_hole / 8)`` elements per sector, so a quadrant has two
    sectors mirror-symmetric about its diagonal (:func:`.spec.mirror_sector_elements`)."""
    sectors, per_sector = mirror_sector_elements(spec.elements_around_hole, bool(sizes.block_half_widths))
    return list(range(0, 360, 360 // sectors)), per_sector


def _mirror_outer_point(geo, sizes: ResolvedSizes, angle_deg: int) -> int:
    """The outer end of the ray at ``angle_deg``: on the circle r = R at the same angle (about the
    axis), or on the block: a corner at odd multiples of 45 degrees, else the side's point on the
    ray's line (y = e for the vertical rays)."""
    c, s = _unit(angle_deg)
    if not sizes.block_half_widths:
        return geo.addPoint(0, sizes.outer_radius * c, sizes.outer_radius * s)
    w_y, w_z = sizes.block_half_widths
    if angle_deg % 90:
        return geo.addPoint(0, math.copysign(w_y, c), math.copysign(w_z, s))
    if s == 0.0:
        return geo.addPoint(0, math.copysign(w_y, c), 0.0)
    return geo.addPoint(0, sizes.hole_centre_y, math.copysign(w_z, s))


def _mirror_section(geo, sizes: ResolvedSizes, spec: MeshSpec, section: str) -> tuple[list, list, list]:
    """(sectors, their hole arcs, their outer curves) of the O-grid part ``section`` in the plane x = 0,
    transfinite like :func:`add_surface_structured_model`'s: each sector between two consecutive
    rays of :func:`_mirror_rays` (a ray on a mirror plane is a mesh line), closed for ``mirrored``."""
    rays, per_sector = _mirror_rays(sizes, spec)
    span = _SECTION_SPAN_DEG[section]
    rays = [t for t in rays if t <= span] if span < 360 else rays
    a, yc = sizes.hole_radius, sizes.hole_centre_y
    centre = geo.addPoint(0, 0, 0)
    hole_centre = geo.addPoint(0, yc, 0) if yc else centre
    p_hole = [geo.addPoint(0, yc + a * _unit(t)[0], a * _unit(t)[1]) for t in rays]
    p_out = [_mirror_outer_point(geo, sizes, t) for t in rays]
    radials = [geo.addLine(p, q) for p, q in zip(p_hole, p_out)]  # oriented outwards
    n_sectors = len(rays) if span == 360 else len(rays) - 1
    sectors, holes, outers = [], [], []
    for k in range(n_sectors):
        k1 = (k + 1) % len(rays)
        hole = geo.addCircleArc(p_hole[k], hole_centre, p_hole[k1])
        outer = (geo.addLine(p_out[k], p_out[k1]) if sizes.block_half_widths
                 else geo.addCircleArc(p_out[k], centre, p_out[k1]))
        loop = geo.addCurveLoop([radials[k], outer, -radials[k1], -hole])
        sectors.append(geo.addPlaneSurface([loop]))
        holes.append(hole)
        outers.append(outer)
        for arc in (hole, outer):
            geo.mesh.setTransfiniteCurve(arc, per_sector + 1)
    for line in radials:
        geo.mesh.setTransfiniteCurve(line, sizes.radial_layers + 1, "Progression", sizes.grading)
    return sectors, holes, outers


def add_surface_mirror_model(sizes: ResolvedSizes, spec: MeshSpec, section: str) -> None:
    """A part of the section (``quarter`` y, z >= 0; ``half`` z >= 0) meshed as an O-grid whose mirror
    planes are mesh lines (:func:`_mirror_section`), extruded along x into hexahedra: the domain of
    the symmetry-reduced 3D model (docs/symmetry.md). ``mirrored``: the whole section as the exact
    mirror images of the reduced part (the quarter with the rod on the axis, else the half;
    :func:`_mirror_current_mesh`), the full model's mesh that the reduced model reproduces to
    round-off. The cylinder's quarter and half are sectors of :func:`add_surface_structured_model`'s
    O-grid (node for node); its other sectors are their mirror images only to ~5e-10 L (gmsh places
    the nodes of arcs beyond 90 degrees that far from the exact images). The block's sectors end on
    its corners and on the mirror planes. Faces on the mirror planes carry no group."""
    if spec.structured_cell != "hexahedron":
        raise ValueError("the mirror-built O-grid is meshed in hexahedra only")
    if section == "mirrored":
        part = "quarter" if sizes.hole_centre_y == 0.0 else "half"
        add_surface_mirror_model(sizes, spec, part)
        _mirror_current_mesh(part)
        return
    geo = gmsh.model.geo
    sectors, _, _ = _mirror_section(geo, sizes, spec, section)
    _transfinite_patches(geo, spec, sectors)
    extruded = geo.extrude([(2, s) for s in sectors], 1, 0, 0, numElements=[sizes.axial_layers], recombine=True)
    geo.synchronize()
    # per sector: top, volume, then the lateral surfaces of its loop: radial_k, outer, radial_k+1, hole
    volumes = [extruded[6 * k + 1][1] for k in range(len(sectors))]
    groups = {Group.END_X0: sectors, Group.END_XL: [extruded[6 * k][1] for k in range(len(sectors))],
              Group.OUTER: [extruded[6 * k + 3][1] for k in range(len(sectors))],
              Group.ROD_SURFACE: [extruded[6 * k + 5][1] for k in range(len(sectors))]}
    _add_groups(volumes, groups)
    _generate(3, spec)


def _group_elements(dim: int, group: Group) -> tuple[int, np.ndarray]:
    """(element type, connectivity by zero-based node index) of one physical group's mesh."""
    etypes, conns = [], []
    for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, group):
        types, _, nodes = gmsh.model.mesh.getElements(dim, entity)
        for etype, enodes in zip(types, nodes):
            n_per = gmsh.model.mesh.getElementProperties(etype)[3]
            etypes.append(int(etype))
            conns.append(np.asarray(enodes, dtype=np.int64).reshape(-1, n_per) - 1)
    if len(set(etypes)) != 1:
        raise RuntimeError(f"group {group.name}: element types {sorted(set(etypes))}")
    return etypes[0], np.vstack(conns)


def _reflected_order(etype: int) -> np.ndarray:
    """Permutation P of an element's nodes with node j of the reflected element at the reference
    position of node P[j] mirrored in the first reference coordinate (keeps mirrored cells positively
    oriented)."""
    _, dim, _, n_per, local, _ = gmsh.model.mesh.getElementProperties(etype)
    ref = np.asarray(local).reshape(n_per, dim)
    mirrored = ref.copy()
    mirrored[:, 0] = ref[:, 0].min() + ref[:, 0].max() - ref[:, 0]
    order = np.array([int(np.argmin(np.linalg.norm(ref - m, axis=1))) for m in mirrored])
    if sorted(order.tolist()) != list(range(n_per)):
        raise RuntimeError(f"no node permutation reflects element type {etype}")
    return order


def _mirror_current_mesh(part: str) -> None:
    """Replace the current (meshed) model of a ``quarter`` or ``half`` by a discrete model of the whole
    section: the part and its images under the mirrors y -> -y, z -> -z (``quarter``) or z -> -z
    (``half``), nodes on a mirror plane shared (their coordinates there are exactly 0), the same
    physical groups. Every image coordinate is the exact negation of the part's."""
    signs = [(1, 1), (-1, 1), (1, -1), (-1, -1)] if part == "quarter" else [(1, 1), (1, -1)]
    points, groups = _current_groups()
    images = np.vstack([points * np.array([1.0, sy, sz]) + 0.0 for sy, sz in signs])  # + 0.0: no -0.0
    unique, inverse = np.unique(images, axis=0, return_inverse=True)
    _write_images("mirrored", unique, inverse.reshape(len(signs), -1), groups, [sy * sz < 0 for sy, sz in signs])


def _current_groups() -> tuple[np.ndarray, dict]:
    """(coordinates of the nodes the volume cells use, {(dim, group): (element type, connectivity by
    index into those nodes)}) of the current meshed model's groups (not the arcs' centre points)."""
    _, _, points = volume_cells()
    groups = {(3, Group.MATRIX): _group_elements(3, Group.MATRIX)}
    groups |= {(2, g): _group_elements(2, g) for g in (Group.END_X0, Group.END_XL, Group.OUTER, Group.ROD_SURFACE)}
    used = np.unique(groups[3, Group.MATRIX][1])
    renumber = np.full(points.shape[0], -1, dtype=np.int64)
    renumber[used] = np.arange(used.size)
    return points[used], {key: (etype, renumber[conn]) for key, (etype, conn) in groups.items()}


def _write_images(name: str, unique: np.ndarray, inverse: np.ndarray, groups: dict, flipped: list) -> None:
    """A new discrete gmsh model ``name`` with nodes ``unique`` and, per group of
    :func:`_current_groups`, the cells of every image k (node j of the part is node ``inverse[k, j]``;
    ``flipped[k]``: image k is a reflection, its volume cells' nodes reordered to stay positive)."""
    gmsh.model.add(name)
    volume = gmsh.model.addDiscreteEntity(3)
    gmsh.model.mesh.addNodes(3, volume, np.arange(1, len(unique) + 1), unique.ravel())
    for (dim, group), (etype, conn) in groups.items():
        flip = _reflected_order(etype) if dim == 3 else np.arange(conn.shape[1])
        cells = [inverse[k][conn[:, flip] if flipped[k] else conn] for k in range(len(flipped))]
        entity = volume if dim == 3 else gmsh.model.addDiscreteEntity(2)
        gmsh.model.mesh.addElementsByType(entity, etype, [], (np.vstack(cells) + 1).ravel())
        gmsh.model.addPhysicalGroup(dim, [entity], group)
        gmsh.model.setPhysicalName(dim, group, group.name)


def _outer_loop(geo, sizes: ResolvedSizes, edges_per_curve: int = 0) -> int:
    """The outer boundary of the section: the circle r = R (four arcs) or the block's rectangle;
    with ``edges_per_curve`` each of its four curves gets that many edges (transfinite)."""
    if sizes.block_half_widths:
        w_y, w_z = sizes.block_half_widths
        corners = [geo.addPoint(0, sy * w_y, sz * w_z) for sy, sz in ((1, 1), (-1, 1), (-1, -1), (1, -1))]
        curves = [geo.addLine(corners[k], corners[(k + 1) % 4]) for k in range(4)]
    else:
        centre, R = geo.addPoint(0, 0, 0), sizes.outer_radius
        points = [geo.addPoint(0, R * math.cos(k * math.pi / 2), R * math.sin(k * math.pi / 2)) for k in range(4)]
        curves = [geo.addCircleArc(points[k], centre, points[(k + 1) % 4]) for k in range(4)]
    for curve in curves if edges_per_curve else ():
        geo.mesh.setTransfiniteCurve(curve, edges_per_curve + 1)
    return geo.addCurveLoop(curves)


def _annulus(geo, sizes: ResolvedSizes, spec: MeshSpec, y: float, z: float, turn: float = 0.0) -> tuple[list, list, list]:
    """The O-grid a <= r <= r_0 about (y, z): four transfinite sectors (as the structured variant's:
    quadrilaterals, recombined, or triangles "Alternate") between rays at ``turn + k pi / 2``;
    returns (sectors, the four arcs of its outer circle (arc k from ray k to ray k + 1), the rays'
    outer points)."""
    a, r0 = sizes.hole_radius, sizes.near_field_radius
    centre = geo.addPoint(0, y, z)
    angles = [turn + k * math.pi / 2 for k in range(4)]
    p_hole = [geo.addPoint(0, y + a * math.cos(t), z + a * math.sin(t)) for t in angles]
    p_out = [geo.addPoint(0, y + r0 * math.cos(t), z + r0 * math.sin(t)) for t in angles]
    arcs_hole = [geo.addCircleArc(p_hole[k], centre, p_hole[(k + 1) % 4]) for k in range(4)]
    arcs_out = [geo.addCircleArc(p_out[k], centre, p_out[(k + 1) % 4]) for k in range(4)]
    radials = [geo.addLine(p_hole[k], p_out[k]) for k in range(4)]
    sectors = [geo.addPlaneSurface([geo.addCurveLoop([radials[k], arcs_out[k], -radials[(k + 1) % 4], -arcs_hole[k]])])
               for k in range(4)]
    for arc in arcs_hole + arcs_out:
        geo.mesh.setTransfiniteCurve(arc, spec.elements_around_hole // 4 + 1)
    for line in radials:
        geo.mesh.setTransfiniteCurve(line, sizes.radial_layers + 1, "Progression", sizes.grading)
    _transfinite_patches(geo, spec, sectors)
    return sectors, arcs_out, p_out


def _transfinite_patches(geo, spec: MeshSpec, surfaces) -> None:
    """Mesh ``surfaces`` as transfinite patches: quadrilaterals (recombined) for hexahedra, else
    triangles ("Alternate" diagonals)."""
    hexes = spec.structured_cell == "hexahedron"
    for surface in surfaces:
        geo.mesh.setTransfiniteSurface(surface, "Left" if hexes else "Alternate")
        if hexes:
            geo.mesh.setRecombine(2, surface)


def add_surface_section_model(sizes: ResolvedSizes, spec: MeshSpec) -> None:
    """Several rods (``sizes.rod_centres``): the same O-grid annulus around each rod
    (:func:`_annulus`), the rest of the section triangulated with size ``min(h_0 + (grading - 1) d,
    h_far)`` (d: distance to the nearest annulus), all extruded along x in ``axial_layers`` uniform
    layers, each prism split into three tetrahedra. The extrusion lists, per section surface, its top,
    its volume and one lateral surface per boundary curve: a sector's fourth is the hole, the outer
    region's first four are the outer surface."""
    geo = gmsh.model.geo
    hexes = spec.structured_cell == "hexahedron"
    annuli = [_annulus(geo, sizes, spec, y, z) for y, z in sizes.rod_centres]
    sectors = [s for sectors, _, _ in annuli for s in sectors]
    # hexahedra: every boundary loop of the region in an even number of edges, so that the Blossom
    # recombination can make it quadrilaterals only
    outer_edges = spec.elements_around_hole // 4 if hexes else 0
    region = geo.addPlaneSurface([_outer_loop(geo, sizes, outer_edges)] + [geo.addCurveLoop(arcs) for _, arcs, _ in annuli])
    if hexes:
        geo.mesh.setRecombine(2, region)
    extruded = geo.extrude([(2, s) for s in sectors + [region]], 1, 0, 0, numElements=[sizes.axial_layers],
                           recombine=hexes)
    geo.synchronize()
    n = len(sectors)
    tops = [extruded[6 * k][1] for k in range(n)] + [extruded[6 * n][1]]
    volumes = [extruded[6 * k + 1][1] for k in range(n)] + [extruded[6 * n + 1][1]]
    holes = [extruded[6 * k + 5][1] for k in range(n)]
    outer = [tag for _, tag in extruded[6 * n + 2:6 * n + 6]]
    assert len(extruded) == 6 * n + 2 + 4 + 4 * len(annuli)
    _add_groups(volumes, {Group.END_X0: sectors + [region], Group.END_XL: tops, Group.OUTER: outer,
                          Group.ROD_SURFACE: holes})
    _size_field_options()
    g, r0 = sizes.grading - 1.0, sizes.near_field_radius
    nearest = _distance_expression(*sizes.rod_centres[0])
    for y, z in sizes.rod_centres[1:]:  # MathEval's Min takes two arguments
        nearest = f"Min({nearest}, {_distance_expression(y, z)})"
    _set_background_size(f"Min({sizes.size_at_rod!r} + {g!r} * Max({nearest} - {r0!r}, 0), {sizes.far_size!r})")
    _generate_section(region, spec)


def _generate_section(region: int, spec: MeshSpec) -> None:
    """Mesh the model whose section ``region`` is triangulated: for hexahedra with the first of
    :data:`SECTION_ALGORITHMS` whose recombination leaves no triangle (prisms, which dolfinx cannot
    read among hexahedra), else refuse; split prisms with gmsh's default (Frontal-Delaunay)."""
    hexes = spec.structured_cell == "hexahedron"
    try:
        for algorithm, size_factor in SECTION_ALGORITHMS if hexes else ((None, 1.0),):
            if algorithm is not None:
                gmsh.model.mesh.setAlgorithm(2, region, algorithm)
            gmsh.option.setNumber("Mesh.MeshSizeFactor", size_factor)
            _generate(3, spec)
            if len(gmsh.model.mesh.getElementTypes(3)) == 1:
                return
            gmsh.model.mesh.clear()
    finally:
        gmsh.option.setNumber("Mesh.MeshSizeFactor", 1.0)
    raise RuntimeError("the section's recombination left triangles (prisms among the hexahedra, which dolfinx "
                       "cannot read): use structured_cell tetrahedron for this arrangement of rods")


def add_surface_ring_model(sizes: ResolvedSizes, spec: MeshSpec, count: int) -> None:
    """A ring of ``count`` rods (:func:`ring_order`): the sector |theta - theta_0| <= pi / N about the
    first rod at angle theta_0, meshed in transfinite patches (:func:`_ring_sector`), extruded along
    x, then replaced by its N turned copies (:func:`_turn_current_mesh`). The mesh is C_N-symmetric
    to round-off, so the modes that symmetry makes degenerate are degenerate to round-off, not to a
    mesh asymmetry."""
    geo = gmsh.model.geo
    annulus, patches, outer = _ring_sector(geo, sizes, spec, count)
    surfaces = annulus + patches
    extruded = geo.extrude([(2, s) for s in surfaces], 1, 0, 0, numElements=[sizes.axial_layers],
                           recombine=spec.structured_cell == "hexahedron")
    geo.synchronize()
    # per surface: top, volume, then the lateral surfaces of its loop (an annulus sector's fourth is
    # the hole; ``outer``: (surface, loop position) of the curves on r = R)
    k_all = range(len(surfaces))
    _add_groups([extruded[6 * k + 1][1] for k in k_all],
                {Group.END_X0: surfaces, Group.END_XL: [extruded[6 * k][1] for k in k_all],
                 Group.OUTER: [extruded[6 * (len(annulus) + k) + 2 + j][1] for k, j in outer],
                 Group.ROD_SURFACE: [extruded[6 * k + 5][1] for k in range(len(annulus))]})
    _generate(3, spec)
    _turn_current_mesh(count)


def _ring_sector(geo, sizes: ResolvedSizes, spec: MeshSpec, count: int) -> tuple[list, list, list]:
    """(annulus sectors, patches, (patch, loop position) of each curve on r = R) of the ring's sector
    about its first rod (at distance rho from the axis, angle theta_0).

    Inner zone r <= rho_b = min(rho + s / 2, R) (s: the spacing of neighbours): the rod's O-grid
    annulus (:func:`_annulus`) with rays towards the zone's corners (rho_b at theta_0 and at
    theta_0 +- pi / N, the axis), each continued by a connector line to its corner; patch k between
    connectors k and k + 1, the annulus and one boundary piece (arc, side, side, arc) with the annulus
    arc's ``elements_around_hole / 4`` edges. Outer zone rho_b <= r <= R (when rho_b < R): two
    patches between radial lines at theta_0 and theta_0 +- pi / N. Radial lines (connectors, outer
    lines): layers in geometric progression from the tangential size there (ratio <= grading,
    thickness <= the far-field size); the inner sides are uniform, so a side and its turned image
    have the same nodes."""
    (y0, z0), R, half = sizes.rod_centres[0], sizes.outer_radius, math.pi / count
    theta0, rho = math.atan2(z0, y0), math.hypot(y0, z0)
    rho_b = min(rho + rho * math.sin(half), R)
    has_outer = rho_b < R * (1 - 1e-9)
    per_arc = spec.elements_around_hole // 4
    sectors, arcs, ray_points = _annulus(geo, sizes, spec, y0, z0, turn=theta0)
    centre = geo.addPoint(0, 0, 0)
    corners_yz = [_polar(rho_b, theta0), _polar(rho_b, theta0 + half), (0.0, 0.0), _polar(rho_b, theta0 - half)]
    corners = [geo.addPoint(0, *corners_yz[0]), geo.addPoint(0, *corners_yz[1]), centre,
               geo.addPoint(0, *corners_yz[3])]
    connectors = [geo.addLine(p, c) for p, c in zip(ray_points, corners)]
    pieces = [geo.addCircleArc(corners[0], centre, corners[1]), geo.addLine(corners[1], corners[2]),
              geo.addLine(corners[2], corners[3]), geo.addCircleArc(corners[3], centre, corners[0])]
    r0 = sizes.near_field_radius
    ends = [_polar(r0, theta0 + k * math.pi / 2) for k in range(4)]
    longest = max(math.dist((y0 + e[0], z0 + e[1]), c) for e, c in zip(ends, corners_yz))
    _progression(geo, connectors, longest, sizes.size_at_rod, sizes)
    for piece in pieces:
        geo.mesh.setTransfiniteCurve(piece, per_arc + 1)
    patches = [geo.addPlaneSurface([geo.addCurveLoop([connectors[k], pieces[k], -connectors[(k + 1) % 4], -arcs[k]])])
               for k in range(4)]
    outer = [(0, 1), (3, 1)]
    if has_outer:
        patches += _ring_outer_zone(geo, sizes, (corners[3], corners[0], corners[1]), (pieces[3], pieces[0]),
                                    rho_b, theta0, half, per_arc)
        outer = [(4, 1), (5, 1)]
    _transfinite_patches(geo, spec, patches)
    return sectors, patches, outer


def _polar(r: float, t: float) -> tuple[float, float]:
    return r * math.cos(t), r * math.sin(t)


def _ring_outer_zone(geo, sizes: ResolvedSizes, inner_points: tuple, inner_arcs: tuple, rho_b: float,
                     theta0: float, half: float, per_arc: int) -> list:
    """The two patches rho_b <= r <= R of the ring's sector (:func:`_ring_sector`): radial lines from
    ``inner_points`` (at theta_0 - pi / N, theta_0, theta_0 + pi / N) to r = R, arcs there with
    ``per_arc`` edges each; patch j: [radial j, outer arc j, -radial j + 1, -inner arc j]."""
    R = sizes.outer_radius
    centre = geo.addPoint(0, 0, 0)
    rims = [geo.addPoint(0, R * math.cos(t), R * math.sin(t)) for t in (theta0 - half, theta0, theta0 + half)]
    radials = [geo.addLine(p, q) for p, q in zip(inner_points, rims)]
    arcs = [geo.addCircleArc(rims[0], centre, rims[1]), geo.addCircleArc(rims[1], centre, rims[2])]
    _progression(geo, radials, R - rho_b, rho_b * half / per_arc, sizes)
    for arc in arcs:
        geo.mesh.setTransfiniteCurve(arc, per_arc + 1)
    return [geo.addPlaneSurface([geo.addCurveLoop([radials[j], arcs[j], -radials[j + 1], -inner_arcs[j]])])
            for j in range(2)]


def _progression(geo, lines, length: float, first: float, sizes: ResolvedSizes) -> None:
    """Make ``lines`` transfinite with the layers of a geometric progression over ``length`` from
    ``first`` (ratio <= sizes.grading, thickness <= sizes.far_size), from each line's start."""
    n, q = structured_radial_layers(0.0, length, first, sizes.grading, sizes.far_size)
    for line in lines:
        geo.mesh.setTransfiniteCurve(line, n + 1, "Progression", q)


def _turn_matrix(angle: float) -> np.ndarray:
    """The turn by ``angle`` about the x axis, acting on (x, y, z) column vectors."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def _turn_current_mesh(count: int) -> None:
    """Replace the current (meshed) sector model by a discrete model of its ``count`` turned copies
    (turns by 2 pi k / N about the axis), the nodes the copies share (the sector's sides, the axis)
    merged where they coincide to 1e-9 of the section's size, the same physical groups."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.spatial import cKDTree

    points, groups = _current_groups()
    images = np.vstack([points @ _turn_matrix(2 * math.pi * k / count).T for k in range(count)])
    pairs = cKDTree(images).query_pairs(1e-9 * np.abs(images).max(), output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(len(images),) * 2)
    _, label = connected_components(graph, directed=False)
    first = np.full(label.max() + 1, len(images))
    np.minimum.at(first, label, np.arange(len(images)))
    kept = np.sort(first)
    position = np.empty(label.max() + 1, dtype=np.int64)
    position[label[kept]] = np.arange(len(kept))
    inverse = position[label].reshape(count, -1)
    _write_images("ring", images[kept], inverse, groups, [False] * count)


def _generate(dim: int, spec: MeshSpec) -> None:
    gmsh.model.mesh.generate(dim)
    if spec.geometry_order > 1:
        gmsh.model.mesh.setOrder(spec.geometry_order)
    gmsh.model.mesh.renumberNodes()
    gmsh.model.mesh.renumberElements()


def add_model(sizes: ResolvedSizes, spec: MeshSpec, section: str = "full") -> None:
    """Build and mesh the variant that ``spec`` asks for in the current gmsh model (``section``
    other than ``full``: :func:`add_surface_mirror_model`)."""
    if section != "full":
        add_surface_mirror_model(sizes, spec, section)
    elif spec.coupling == "line":
        add_line_model(sizes, spec)
    elif sizes.rod_centres and ring_order(sizes, spec):
        add_surface_ring_model(sizes, spec, ring_order(sizes, spec))
    elif sizes.rod_centres:
        add_surface_section_model(sizes, spec)
    elif spec.surface_mesh == "structured":
        add_surface_structured_model(sizes, spec)
    else:
        add_surface_tet_model(sizes, spec)


def rod_line_vertices() -> tuple[np.ndarray, np.ndarray]:
    """(zero-based gmsh node indices, x) of the corner nodes of the ROD_LINE edges, sorted by x.

    Zero-based indices are what dolfinx's ``input_global_indices`` holds for a mesh read by gmshio
    (gmsh tag - 1). Edge midpoints (geometry_order 2) are left out: they are not mesh vertices.
    """
    corner = set()
    for entity in gmsh.model.getEntitiesForPhysicalGroup(1, Group.ROD_LINE):
        types, _, nodes = gmsh.model.mesh.getElements(1, entity)
        for etype, enodes in zip(types, nodes):
            n_per = gmsh.model.mesh.getElementProperties(etype)[3]
            corner.update(np.asarray(enodes).reshape(-1, n_per)[:, :2].ravel().tolist())
    tags = np.array(sorted(corner), dtype=np.int64)
    x = np.array([gmsh.model.mesh.getNode(int(t))[0][0] for t in tags])
    order = np.argsort(x, kind="stable")
    return tags[order] - 1, x[order]


def volume_cells() -> tuple[int, np.ndarray, np.ndarray]:
    """(gmsh element type, corner-node connectivity (n, k), node coordinates (N, 3) by zero-based tag)."""
    types, _, nodes = gmsh.model.mesh.getElements(3)
    if len(types) != 1:
        raise RuntimeError(f"expected one volume element type, found {list(types)}")
    etype = int(types[0])
    _, _, _, n_per, _, n_corner = gmsh.model.mesh.getElementProperties(etype)
    conn = np.asarray(nodes[0], dtype=np.int64).reshape(-1, n_per)[:, :n_corner] - 1
    tags, xyz, _ = gmsh.model.mesh.getNodes()
    points = np.empty((int(tags.max()), 3))
    points[np.asarray(tags, dtype=np.int64) - 1] = np.asarray(xyz).reshape(-1, 3)
    return etype, conn, points


def node_count() -> int:
    return len(gmsh.model.mesh.getNodes()[0])
