r"""3D mesh of the solid-rod reference (issue 14): the matrix O-grid of the structured surface mesh
(:func:`fem_rodmatrix.mesh.geometry.add_surface_structured_model`) with its hole FILLED by the rod,
meshed as a "butterfly", all extruded along x into hexahedra that share the nodes of the rod's
surface (rod and matrix bonded: one continuous displacement field).

Section (plane x = 0, lengths / L), about the rod's centre (e, 0):

* matrix: the four O-grid sectors of :func:`fem_rodmatrix.mesh.geometry._section_curves` (the
  cylinder or the block), ``n_around / 4`` elements along each hole arc, ``n_r`` radial layers in
  geometric progression of ratio ``(R / a)^(1 / n_r)`` (for the concentric cylinder the layer radii
  are ``a (R / a)^(j / n_r)``: the nodes of the harmonic solid-rod mesh,
  :meth:`fem_rodmatrix.fem.axisym_solid.SolidRodMesh.radii`);
* rod: a square core whose corners lie at ``core_fraction a`` on the O-grid's rays (0, 90, 180,
  270 degrees for the cylinder: a "diamond"), ``n_around / 4`` elements per side, and four
  transfinite patches between the core's sides and the hole arcs, ``n_rod`` uniform layers.

``section = "quarter"`` (the concentric cylinder only): the quadrant y >= 0, z >= 0, each 45
degrees of it a sector of ``n_around / 8`` elements (rays at 0, 45, 90 degrees), the rod's core an
axis-aligned square of half-width ``core_fraction a`` (its quarter) and two patches; the faces on
the mirror planes y = 0 and z = 0 are tagged :data:`MIRROR_Y0` and :data:`MIRROR_Z0`
(:func:`add_solid_rod_quarter_model`).

Extruded in ``n_x`` uniform layers (0 <= x <= 1), or along the layers of an :class:`AxialLayout`
(a matrix longer than the rod: the butterfly is rod only on the rod's span, matrix beyond it; the
section is extruded segment by segment, so the rod's ends are cell faces). Physical groups: cells
:data:`MATRIX_CELLS` (= ``Group.MATRIX``) and :data:`ROD_CELLS`; facets ``Group.END_X0`` /
``END_XL`` / ``OUTER`` (the matrix's) and :data:`ROD_END_X0` / :data:`ROD_END_XL` (the butterfly's
faces on the end planes x = 0 and x = x_max: the rod's end faces when it spans the matrix, matrix
beyond a short rod). ``geometry_order 2``
puts the edge, face and cell midpoints on the true circles (the rod's area exact to O(h^4)).

The mesh is built in gmsh on one rank and distributed by dolfinx (no cache: a few seconds at the
sizes the tests use). :func:`build_solid_rod_mesh` is the entry point.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

from ..errors import ParameterError, require_integer_at_least
from .groups import Group

MATRIX_CELLS = int(Group.MATRIX)
#: cell and facet tags of the rod (beyond :class:`~fem_rodmatrix.mesh.groups.Group`'s)
ROD_CELLS, ROD_END_X0, ROD_END_XL = 7, 8, 9
#: facet tags of the quarter section's mirror planes y = 0 and z = 0
MIRROR_Y0, MIRROR_Z0 = 10, 11
SECTIONS = ("full", "quarter")
_FLAT_TOL = 1e-7


@dataclass(frozen=True)
class SolidRod3DMesh:
    """Counts of the butterfly-in-O-grid mesh (module docstring): ``n_x`` axial layers, ``n_around``
    elements around the rod (a multiple of 4, >= 8; of 8 for the quarter), ``n_rod`` layers from
    the rod's core to its surface, ``n_r`` radial layers in the matrix, the core's corner radius
    (full) or half-width (quarter) ``core_fraction`` (of a), ``geometry_order`` 1 or 2, the
    ``section`` meshed (``full`` or ``quarter``)."""

    n_x: int = 24
    n_around: int = 16
    n_rod: int = 2
    n_r: int = 8
    core_fraction: float = 0.5
    geometry_order: int = 2
    section: str = "full"

    def __post_init__(self):
        from ..errors import require_choice

        require_choice("section", self.section, SECTIONS)
        if self.section == "quarter" and self.n_around % 8:
            raise ParameterError("n_around", self.n_around, "a multiple of 8 for section quarter")
        require_integer_at_least("n_x", self.n_x, 2)
        if require_integer_at_least("n_around", self.n_around, 8) % 4:
            raise ParameterError("n_around", self.n_around, "a multiple of 4 (>= 8)")
        require_integer_at_least("n_rod", self.n_rod, 1)
        require_integer_at_least("n_r", self.n_r, 1)
        if not 0.2 <= float(self.core_fraction) <= 0.8:
            raise ParameterError("core_fraction", self.core_fraction, "in [0.2, 0.8]")
        if self.geometry_order not in (1, 2) or isinstance(self.geometry_order, bool):
            raise ParameterError("geometry_order", self.geometry_order, "1 or 2")

    def refined(self, k: int) -> "SolidRod3DMesh":
        """Every count times ``k`` (same core fraction and geometry order)."""
        return SolidRod3DMesh(k * self.n_x, k * self.n_around, k * self.n_rod, k * self.n_r, self.core_fraction,
                              self.geometry_order, self.section)

    def as_dict(self) -> dict:
        return asdict(self)

    def section_counts(self) -> tuple[int, int, int]:
        """(vertices, edges, cells) of the section's quadrilateral mesh: full, cells ``n_around (n_r +
        n_rod) + (n_around / 4)^2`` and ``n_around`` boundary edges; quarter, a quarter of the cells
        and ``n_around / 4 + 2 (n_around / 8 + n_rod + n_r)`` boundary edges; a disc either way, so
        ``V - E + F = 1`` and ``4 F = 2 E - (boundary edges)``."""
        n, m = self.n_around, self.n_around // 8
        if self.section == "quarter":
            cells, boundary = 2 * m * (self.n_r + self.n_rod) + m * m, 2 * m + 2 * (m + self.n_rod + self.n_r)
        else:
            cells, boundary = n * (self.n_r + self.n_rod) + (n // 4) ** 2, n
        edges = (4 * cells + boundary) // 2
        return 1 + edges - cells, edges, cells

    def estimated_dofs(self, mixed: bool = True) -> int:
        """The FE space's size: 3 x (the section's Q2 nodes) x (2 n_x + 1) node planes, plus (mixed)
        one Q1 pressure per vertex of every one of the n_x + 1 vertex planes (exact for this mesh:
        42,867 / 44,771 dofs at 16 x 12 x 2 x 6)."""
        v, e, f = self.section_counts()
        return 3 * (v + e + f) * (2 * self.n_x + 1) + (v * (self.n_x + 1) if mixed else 0)

    def estimated_memory_gb(self, mixed: bool = True) -> float:
        """Peak memory of one serial solve, ``0.4 GB + 2.4 GB (dofs / 1e5)^1.7`` (the process's
        baseline plus MUMPS's factor): fitted to the runs of docs/solid_rod3d.md (0.53 GB at 15k
        dofs, 0.97 at 43k, 1.46 at 59k, 2.07 at 84k, 2.87 at 102k, all within 0.13 GB; 0.38 GB above
        the mixed form's 1.96 GB at 88k)."""
        return 0.4 + 2.4 * (self.estimated_dofs(mixed) / 1e5) ** 1.7


@dataclass(frozen=True)
class SolidRod3DMeshData:
    """The distributed mesh and its tags (cells: :data:`ROD_CELLS` / :data:`MATRIX_CELLS`)."""

    mesh: object
    cell_tags: object
    facet_tags: object
    spec: SolidRod3DMesh
    hole_radius: float  # a / L
    hole_centre: tuple  # (y, z) / L of the rod's centre
    num_cells: int
    build_seconds: float


@dataclass(frozen=True)
class AxialLayout:
    """The mesh along x (lengths / L): the layer boundaries ``nodes`` (0 = nodes[0] < ... <
    nodes[-1], the matrix length) and the rod's span ``rod_span = (x0, x1)`` (both nodes): the
    butterfly holds rod cells for x0 <= x <= x1 only, matrix cells beyond (the short rod of issue 16,
    :mod:`fem_rodmatrix.fem.solid3d_short`). Default of every solid-rod mesh: ``n_x`` uniform layers
    on [0, 1], the rod spanning the matrix."""

    nodes: tuple
    rod_span: tuple

    def __post_init__(self):
        x, (x0, x1) = self.nodes, self.rod_span
        if len(x) < 2 or x[0] != 0.0 or any(b <= a for a, b in zip(x, x[1:])):
            raise ParameterError("axial_nodes", x, "increasing from 0 (at least one layer)")
        if x0 not in x or x1 not in x or not x1 > x0:
            raise ParameterError("rod_span", self.rod_span, "two of the axial nodes, x0 < x1")

    @classmethod
    def uniform(cls, n_x: int) -> "AxialLayout":
        return cls(tuple(i / n_x for i in range(n_x)) + (1.0,), (0.0, 1.0))

    @property
    def length(self) -> float:
        return float(self.nodes[-1])

    def segments(self) -> list[tuple[tuple, bool]]:
        """(the nodes of each non-empty segment [0, x0], [x0, x1], [x1, length], whether it is the
        rod's)."""
        x, (x0, x1) = self.nodes, self.rod_span
        parts = [(tuple(v for v in x if v <= x0), False), (tuple(v for v in x if x0 <= v <= x1), True),
                 (tuple(v for v in x if v >= x1), False)]
        return [(nodes, rod) for nodes, rod in parts if len(nodes) > 1]


def _extrude_segments(geo, surfaces: list, axial: AxialLayout) -> list[tuple[bool, list]]:
    """Extrude the section ``surfaces`` (plane x = 0) along x segment by segment of ``axial`` (one
    hexahedron layer per axial element, each segment from the previous one's top surfaces: shared
    nodes); returns (is the rod's segment, gmsh's extrude output) per segment."""
    out, bottom = [], [(2, s) for s in surfaces]
    for nodes, rod in axial.segments():
        height = nodes[-1] - nodes[0]
        heights = [(v - nodes[0]) / height for v in nodes[1:]]
        heights[-1] = 1.0
        extruded = geo.extrude(bottom, height, 0, 0, numElements=[1] * len(heights), heights=heights,
                               recombine=True)
        out.append((rod, extruded))
        bottom = [extruded[6 * k] for k in range(len(surfaces))]
    return out


def _volume_groups(segments: list, n_matrix: int, n_all: int) -> dict:
    """Cell groups: the first ``n_matrix`` surfaces' volumes (the matrix's sectors) everywhere and the
    rest (the butterfly) outside the rod's segment are :data:`MATRIX_CELLS`, the butterfly in it
    :data:`ROD_CELLS`."""
    matrix, rod = [], []
    for is_rod, extruded in segments:
        vol = [extruded[6 * k + 1][1] for k in range(n_all)]
        matrix += vol[:n_matrix]
        (rod if is_rod else matrix).extend(vol[n_matrix:])
    return {(3, MATRIX_CELLS): matrix, (3, ROD_CELLS): rod}


def _section_sizes(rod, matrix):
    """The :class:`~fem_rodmatrix.mesh.spec.ResolvedSizes` fields that
    :func:`~fem_rodmatrix.mesh.geometry._section_curves` reads (the rest are unused here)."""
    from .spec import ResolvedSizes

    length = rod.length_m
    block = tuple(w / length for w in matrix.half_widths_m) if matrix.shape == "block" else None
    if matrix.rod_positions_m is not None:
        raise ParameterError("rod_positions_m", matrix.rod_positions_m, "unset for the solid-rod 3D mesh (one rod)")
    return ResolvedSizes(rod.radius_m / length, matrix.radius_m / length, 0.0, 1, 0.0, 0.0, 1.0, 0, 0.0,
                         matrix.rod_offset_m / length, block)


def _start_point(line: int) -> int:
    import gmsh

    return abs(gmsh.model.getBoundary([(1, line)], oriented=True)[0][1])


def _butterfly(geo, sizes, spec: SolidRod3DMesh, hole_arcs: list, rays: list) -> list:
    """The rod's section: the core (first) and four patches (patch k between core side k and hole
    arc k), transfinite quadrilaterals; returns the five surfaces."""
    import gmsh

    gmsh.model.geo.synchronize()
    p_hole = [_start_point(r) for r in rays]
    yc, a = sizes.hole_centre_y, sizes.hole_radius
    yz = [gmsh.model.getValue(0, p, [])[1:] for p in p_hole]
    angles = [math.atan2(z, y - yc) for y, z in yz]
    c = spec.core_fraction * a
    p_core = [geo.addPoint(0, yc + c * math.cos(t), c * math.sin(t)) for t in angles]
    sides = [geo.addLine(p_core[k], p_core[(k + 1) % 4]) for k in range(4)]
    spokes = [geo.addLine(p_core[k], p_hole[k]) for k in range(4)]  # oriented outwards
    core = geo.addPlaneSurface([geo.addCurveLoop(sides)])
    patches = [geo.addPlaneSurface([geo.addCurveLoop([spokes[k], hole_arcs[k], -spokes[(k + 1) % 4], -sides[k]])])
               for k in range(4)]
    for side in sides:
        geo.mesh.setTransfiniteCurve(side, spec.n_around // 4 + 1)
    for spoke in spokes:
        geo.mesh.setTransfiniteCurve(spoke, spec.n_rod + 1)
    for surface in [core] + patches:
        geo.mesh.setTransfiniteSurface(surface, "Left")
        geo.mesh.setRecombine(2, surface)
    return [core] + patches


def add_solid_rod_model(rod, matrix, spec: SolidRod3DMesh, axial: "AxialLayout | None" = None) -> None:
    """Build and mesh the model of the module docstring in the current gmsh model (along x:
    ``axial``, default :meth:`AxialLayout.uniform` of ``spec.n_x``)."""
    import gmsh

    from .geometry import _generate, _section_curves
    from .spec import MeshSpec

    geo = gmsh.model.geo
    sizes = _section_sizes(rod, matrix)
    arcs_hole, arcs_out, radials = _section_curves(geo, sizes)
    sectors = [geo.addPlaneSurface([geo.addCurveLoop([radials[k], arcs_out[k], -radials[(k + 1) % 4], -arcs_hole[k]])])
               for k in range(4)]
    for arc in arcs_hole + arcs_out:
        geo.mesh.setTransfiniteCurve(arc, spec.n_around // 4 + 1)
    ratio = (sizes.outer_radius / sizes.hole_radius) ** (1.0 / spec.n_r)
    for line in radials:
        geo.mesh.setTransfiniteCurve(line, spec.n_r + 1, "Progression", ratio)
    for sector in sectors:
        geo.mesh.setTransfiniteSurface(sector, "Left")
        geo.mesh.setRecombine(2, sector)
    rod_faces = _butterfly(geo, sizes, spec, arcs_hole, radials)
    segments = _extrude_segments(geo, sectors + rod_faces, axial or AxialLayout.uniform(spec.n_x))
    geo.synchronize()
    # per surface: top, volume, then one lateral surface per loop curve (a sector's second: the outer)
    top = [segments[-1][1][6 * k][1] for k in range(9)]
    groups = _volume_groups(segments, 4, 9)
    groups |= {(2, int(Group.END_X0)): sectors, (2, int(Group.END_XL)): top[:4],
               (2, int(Group.OUTER)): [ex[6 * k + 3][1] for _, ex in segments for k in range(4)],
               (2, ROD_END_X0): rod_faces, (2, ROD_END_XL): top[4:]}
    for (dim, tag), entities in groups.items():
        gmsh.model.addPhysicalGroup(dim, entities, tag)
    _generate(3, MeshSpec(geometry_order=spec.geometry_order))


def _quarter_section(geo, a: float, r_out: float, spec: SolidRod3DMesh) -> tuple[list, list]:
    """(matrix sectors, rod surfaces) of the quadrant y, z >= 0 in the plane x = 0 (module docstring),
    transfinite quadrilaterals; every 45-degree piece has ``n_around / 8`` elements."""
    m, c = spec.n_around // 8, spec.core_fraction * a
    point = lambda y, z: geo.addPoint(0, y, z)  # noqa: E731
    s2 = math.sqrt(0.5)
    o, core = point(0.0, 0.0), [point(c, 0.0), point(c, c), point(0.0, c)]
    hole = [point(a, 0.0), point(a * s2, a * s2), point(0.0, a)]
    outer = [point(r_out, 0.0), point(r_out * s2, r_out * s2), point(0.0, r_out)]
    sides = [geo.addLine(o, core[0]), geo.addLine(core[0], core[1]), geo.addLine(core[1], core[2]),
             geo.addLine(core[2], o)]
    spokes = [geo.addLine(p, q) for p, q in zip(core, hole)]
    rays = [geo.addLine(p, q) for p, q in zip(hole, outer)]
    arcs_hole = [geo.addCircleArc(hole[k], o, hole[k + 1]) for k in range(2)]
    arcs_out = [geo.addCircleArc(outer[k], o, outer[k + 1]) for k in range(2)]
    loop = lambda curves: geo.addPlaneSurface([geo.addCurveLoop(curves)])  # noqa: E731
    sectors = [loop([rays[k], arcs_out[k], -rays[k + 1], -arcs_hole[k]]) for k in range(2)]
    rod = [loop(sides)] + [loop([spokes[k], arcs_hole[k], -spokes[k + 1], -sides[k + 1]]) for k in range(2)]
    for curve in sides + arcs_hole + arcs_out:
        geo.mesh.setTransfiniteCurve(curve, m + 1)
    for spoke in spokes:
        geo.mesh.setTransfiniteCurve(spoke, spec.n_rod + 1)
    for ray in rays:
        geo.mesh.setTransfiniteCurve(ray, spec.n_r + 1, "Progression", (r_out / a) ** (1.0 / spec.n_r))
    for surface in sectors + rod:
        geo.mesh.setTransfiniteSurface(surface, "Left")
        geo.mesh.setRecombine(2, surface)
    return sectors, rod


def add_solid_rod_quarter_model(rod, matrix, spec: SolidRod3DMesh, axial: "AxialLayout | None" = None) -> None:
    """The quadrant y, z >= 0 of the concentric scene (:func:`_quarter_section`) extruded along x
    (``axial`` as :func:`add_solid_rod_model`); the mirror faces and the outer surface found by their
    bounding boxes."""
    import gmsh

    from .geometry import _generate
    from .spec import MeshSpec

    geo = gmsh.model.geo
    a, r_out = rod.radius_m / rod.length_m, matrix.radius_m / rod.length_m
    sectors, rod_faces = _quarter_section(geo, a, r_out, spec)
    segments = _extrude_segments(geo, sectors + rod_faces, axial or AxialLayout.uniform(spec.n_x))
    geo.synchronize()
    top = [segments[-1][1][6 * k][1] for k in range(5)]
    lateral = {MIRROR_Y0: [], MIRROR_Z0: [], int(Group.OUTER): []}
    for dim, tag in gmsh.model.getEntities(2):
        x0, y0, z0, x1, y1, z1 = gmsh.model.getBoundingBox(dim, tag)
        if x1 - x0 < _FLAT_TOL:
            continue  # an end face or a section between two extruded segments
        if max(abs(y0), abs(y1)) < _FLAT_TOL or max(abs(z0), abs(z1)) < _FLAT_TOL:  # on y = 0 or on z = 0
            lateral[MIRROR_Y0 if max(abs(y0), abs(y1)) < _FLAT_TOL else MIRROR_Z0].append(tag)
        elif max(y1, z1) > r_out * (1 - 1e-6):  # the other lateral faces end at r = a or R / sqrt 2
            lateral[int(Group.OUTER)].append(tag)
    groups = _volume_groups(segments, 2, 5)
    groups |= {(2, int(Group.END_X0)): sectors, (2, int(Group.END_XL)): top[:2], (2, ROD_END_X0): rod_faces,
               (2, ROD_END_XL): top[2:]}
    groups |= {(2, tag): faces for tag, faces in lateral.items()}
    for (dim, tag), entities in groups.items():
        gmsh.model.addPhysicalGroup(dim, entities, tag)
    _generate(3, MeshSpec(geometry_order=spec.geometry_order))


def build_solid_rod_mesh(rod, matrix, spec: SolidRod3DMesh | None = None, comm=None,
                         axial: AxialLayout | None = None) -> SolidRod3DMeshData:
    """The distributed mesh of the solid rod bonded in its matrix (collective; gmsh on rank 0, which
    initialises and finalises it: do not call while holding a gmsh session); along x the layers of
    ``axial`` (default: ``spec.n_x`` uniform ones on the rod spanning the matrix)."""
    import gmsh
    from mpi4py import MPI

    from ..dolfinx_compat import mesh_io
    from .geometry import _quiet_options

    comm = MPI.COMM_WORLD if comm is None else comm
    spec = spec or SolidRod3DMesh()
    axial = axial or AxialLayout.uniform(spec.n_x)
    sizes = _section_sizes(rod, matrix)  # refusals before any collective call
    if spec.section == "quarter" and not matrix.axisymmetric:
        raise ParameterError("section", spec.section, "full for an offset rod or a block (the quarter needs the "
                             "concentric cylinder's mirror planes)")
    t0 = time.perf_counter()
    if comm.rank == 0:
        gmsh.initialize(readConfigFiles=False)
    try:
        if comm.rank == 0:
            _quiet_options()
            gmsh.model.add("solid-rod-3d")
            (add_solid_rod_quarter_model if spec.section == "quarter" else add_solid_rod_model)(rod, matrix, spec,
                                                                                               axial)
        mesh, cell_tags, facet_tags = mesh_io.gmsh_model_to_mesh(comm, 0)
    finally:
        if comm.rank == 0:
            gmsh.finalize()
    build = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    cells = mesh_io.global_entity_count(mesh, 3)
    return SolidRod3DMeshData(mesh, cell_tags, facet_tags, spec, sizes.hole_radius, (sizes.hole_centre_y, 0.0),
                              int(cells), build)
