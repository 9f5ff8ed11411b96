"""``MeshSpec``: the frozen, validated mesh parameters, the named refinement levels, and the sizes they
resolve to for a given rod and matrix (pure Python: no gmsh, no dolfinx).

Units: every size in ``MeshSpec`` is in metres (SI names); ``resolve_sizes`` turns them into the
dimensionless sizes of the mesh, whose coordinates are lengths divided by the rod length L
(x in [0, 1], hole radius a/L, outer radius R/L). See ``fem_rodmatrix.mesh.build`` for the variants.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
from dataclasses import asdict, dataclass, replace

from ..config import COUPLINGS, MatrixSpec, RodSpec
from ..errors import ParameterError, require_choice, require_integer_at_least, require_positive

SURFACE_MESHES = ("structured", "tet")
STRUCTURED_CELLS = ("hexahedron", "tetrahedron")
GEOMETRY_ORDERS = (1, 2)
REFINEMENT_LEVELS = ("coarse", "default", "fine")

#: allowed range of the size ratio between neighbouring elements going away from the rod
GRADING_RANGE = (1.0, 3.0)
#: slenderness L/a outside this range draws a warning (the geometry is then unusual for this tool)
SLENDERNESS_RANGE = (10.0, 1e5)
#: a tet mesh whose estimated cell count exceeds this raises (gmsh would run for very long)
MAX_ESTIMATED_TETS = 4_000_000


@dataclass(frozen=True)
class MeshSpec:
    """How to mesh the matrix cylinder (length L, radius R) around the rod (radius a) on its axis.

    Parameters
    ----------
    coupling
        ``"line"``: the axis x in [0, L] is embedded in a full cylinder as a chain of mesh edges (the
        rod nodes are mesh vertices, Abaqus *EMBEDDED style). ``"surface"``: the matrix has a hole of
        radius a whose surface (group ``ROD_SURFACE``) is bonded to the rod.
    surface_mesh
        ``surface`` only. ``"structured"``: an O-grid of the annulus a <= r <= R (elements_around_hole
        sectors, radial layers growing geometrically by ``grading``), extruded in uniform axial layers:
        long, thin cells at the hole, where the field varies along x on the wavelength scale only.
        ``"tet"``: an unstructured, graded tetrahedral mesh with isotropic size at the hole.
    structured_cell
        ``structured`` only: ``"hexahedron"`` (extruded quadrilaterals) or ``"tetrahedron"``
        (extruded triangles, each prism split into three tets by gmsh).
    rod_element_size_m
        Element length along the rod: the edge length on the axis (``line``), the axial layer
        thickness (``structured``), an upper bound on the size at the hole (``tet``, where the hole
        circumference also bounds it). Always reduced to L / (n_max * elements_per_half_wavelength).
    far_field_size_m
        Largest element size (reached towards r = R): caps the isotropic size of the tet meshes and the
        radial layer thickness of the structured mesh (whose tangential size at R is 2 pi R / sectors).
    grading
        Size ratio between neighbouring elements going away from the rod, in [1, 3]: the radial
        progression ratio of the structured layers; the tet size grows like h_rod + (grading - 1) d
        with the distance d from the rod. ~1 + 2 pi / elements_around_hole gives square sections.
    n_max, elements_per_half_wavelength
        Highest half-wave count the study resolves, and the minimum number of elements along the rod
        per half-wavelength L / n_max.
    elements_around_hole
        Elements around the hole circumference (``surface``), >= 12; a multiple of 4 for
        ``structured`` (the O-grid has four quarter sectors).
    geometry_order
        2 (default): quadratic cells whose edge midpoints gmsh places on the true circles, so the
        volume and the hole are exact to O(h^4); 1: straight-sided cells (polygonal hole).
    """

    coupling: str = "surface"
    surface_mesh: str = "structured"
    structured_cell: str = "hexahedron"
    rod_element_size_m: float = 4e-3
    far_field_size_m: float = 4e-3
    grading: float = 1.5
    n_max: int = 8
    elements_per_half_wavelength: int = 3
    elements_around_hole: int = 12
    geometry_order: int = 2

    def __post_init__(self):
        require_choice("coupling", self.coupling, COUPLINGS)
        require_choice("surface_mesh", self.surface_mesh, SURFACE_MESHES)
        require_choice("structured_cell", self.structured_cell, STRUCTURED_CELLS)
        rod = require_positive("rod_element_size_m", self.rod_element_size_m)
        far = require_positive("far_field_size_m", self.far_field_size_m)
        if far < rod:
            raise ParameterError("far_field_size_m", self.far_field_size_m,
                                 f">= rod_element_size_m = {self.rod_element_size_m}")
        g = require_positive("grading", self.grading)
        if not GRADING_RANGE[0] <= g <= GRADING_RANGE[1]:
            raise ParameterError("grading", self.grading, f"in [{GRADING_RANGE[0]}, {GRADING_RANGE[1]}]")
        require_integer_at_least("n_max", self.n_max, 1)
        require_integer_at_least("elements_per_half_wavelength", self.elements_per_half_wavelength, 1)
        n_around = require_integer_at_least("elements_around_hole", self.elements_around_hole, 12)
        if self.coupling == "surface" and self.surface_mesh == "structured" and n_around % 4:
            raise ParameterError("elements_around_hole", self.elements_around_hole,
                                 "a multiple of 4 (>= 12) for surface_mesh = structured")
        if self.geometry_order not in GEOMETRY_ORDERS or isinstance(self.geometry_order, bool):
            raise ParameterError("geometry_order", self.geometry_order, "1 or 2")

    @property
    def variant(self) -> str:
        """Short name of the mesh kind: ``line``, ``surface-hex``, ``surface-prismtet`` or ``surface-tet``."""
        if self.coupling == "line":
            return "line"
        if self.surface_mesh == "tet":
            return "surface-tet"
        return "surface-hex" if self.structured_cell == "hexahedron" else "surface-prismtet"

    def as_dict(self) -> dict:
        return asdict(self)

    def with_changes(self, **changes) -> "MeshSpec":
        """``dataclasses.replace`` (validates again); unknown names raise ParameterError."""
        unknown = sorted(set(changes) - set(asdict(self)))
        if unknown:
            raise ParameterError("mesh option", unknown[0], "one of " + ", ".join(asdict(self)))
        return replace(self, **changes)


# Named refinement levels, per mesh kind (``MeshSpec.variant`` with the two structured cells sharing
# one row). ``MeshSpec()`` itself is ("surface-structured", "default"). Sizes in metres, for the paper's
# geometry (a = 101.5 um, L = 9.7 cm, R = 1 cm); cell counts are in meshes/README.md.
_LEVELS = {
    "line": {
        "coarse": dict(rod_element_size_m=4e-3, far_field_size_m=8e-3, grading=1.5, n_max=4,
                       elements_per_half_wavelength=3),
        "default": dict(rod_element_size_m=2e-3, far_field_size_m=4e-3, grading=1.5, n_max=8,
                        elements_per_half_wavelength=4),
        "fine": dict(rod_element_size_m=1e-3, far_field_size_m=2.5e-3, grading=1.3, n_max=12,
                     elements_per_half_wavelength=6),
    },
    "surface-structured": {
        "coarse": dict(rod_element_size_m=8e-3, far_field_size_m=8e-3, grading=2.0, n_max=4,
                       elements_per_half_wavelength=3, elements_around_hole=12),
        "default": dict(rod_element_size_m=4e-3, far_field_size_m=4e-3, grading=1.5, n_max=8,
                        elements_per_half_wavelength=3, elements_around_hole=12),
        "fine": dict(rod_element_size_m=2e-3, far_field_size_m=3e-3, grading=1.35, n_max=12,
                     elements_per_half_wavelength=4, elements_around_hole=16),
    },
    "surface-tet": {
        "coarse": dict(rod_element_size_m=8e-3, far_field_size_m=8e-3, grading=2.0, n_max=4,
                       elements_per_half_wavelength=3, elements_around_hole=12),
        "default": dict(rod_element_size_m=4e-3, far_field_size_m=4e-3, grading=1.6, n_max=8,
                        elements_per_half_wavelength=3, elements_around_hole=12),
        "fine": dict(rod_element_size_m=2e-3, far_field_size_m=3e-3, grading=1.4, n_max=12,
                     elements_per_half_wavelength=4, elements_around_hole=16),
    },
}


def mesh_spec_for_level(level: str = "default", coupling: str = "surface", surface_mesh: str = "structured",
                        structured_cell: str = "hexahedron", **overrides) -> MeshSpec:
    """The named refinement level ``coarse``/``default``/``fine`` of one mesh kind, with overrides.

    The three levels of a kind roughly halve the element length along the rod from one to the next,
    so an FE convergence study can run over them. Keyword ``overrides`` are MeshSpec field names.
    """
    require_choice("level", level, REFINEMENT_LEVELS)
    require_choice("coupling", coupling, COUPLINGS)
    require_choice("surface_mesh", surface_mesh, SURFACE_MESHES)
    kind = "line" if coupling == "line" else f"surface-{surface_mesh}"
    spec = MeshSpec(coupling=coupling, surface_mesh=surface_mesh, structured_cell=structured_cell,
                    **_LEVELS[kind][level])
    return spec.with_changes(**overrides) if overrides else spec


def mirror_sector_elements(elements_around_hole: int, block: bool) -> tuple[int, int]:
    """(sectors, elements per sector) around the hole of the mirror-built O-grid of the
    symmetry-reduced model (``fem_rodmatrix.mesh.geometry.add_surface_mirror_model``): the cylinder's
    four 90-degree sectors of ``elements_around_hole / 4``; a block's eight 45-degree sectors (rays on
    the mirror planes and to the corners) of ``ceil(elements_around_hole / 8)``, so 16 around the hole
    for 12 asked (3 per quadrant cannot be split evenly by its diagonal)."""
    per_quadrant = elements_around_hole // 4
    return (8, math.ceil(per_quadrant / 2)) if block else (4, per_quadrant)


@dataclass(frozen=True)
class ResolvedSizes:
    """Dimensionless sizes (lengths / L) that the builders use; see ``resolve_sizes``."""

    hole_radius: float  # a / L (0 for line: no hole)
    outer_radius: float  # R / L
    axial_size: float  # element length along the rod
    axial_layers: int  # number of elements along the rod (structured: exact; others: ~1 / axial_size)
    size_at_rod: float  # isotropic size at the axis (line) or at the hole (tet); axial_size (structured)
    far_size: float
    grading: float  # the size ratio actually used (structured: may be lowered to honour far_size)
    radial_layers: int  # structured only (else 0)
    first_layer: float  # structured only: radial thickness of the layer at the hole (else 0)
    hole_centre_y: float = 0.0  # e / L: the rod's centre is (y, z) = (e / L, 0) (MatrixSpec.rod_offset_m)
    block_half_widths: tuple | None = None  # (W_y / L, W_z / L) of a block matrix; None: the cylinder
    rod_centres: tuple | None = None  # ((y, z) / L, ...) of MatrixSpec.rod_positions_m; None: one rod at (e, 0)
    near_field_radius: float = 0.0  # several rods: radius / L of the O-grid annulus around each rod

    def cache_fields(self) -> dict:
        """``asdict`` without the scene fields at their concentric-cylinder default (the cache keys
        of the meshes made before those fields existed stay the same)."""
        out = asdict(self)
        for name, default in (("hole_centre_y", 0.0), ("block_half_widths", None), ("rod_centres", None),
                              ("near_field_radius", 0.0)):
            if out[name] == default:
                del out[name]
        return out


def ring_order(sizes: ResolvedSizes, spec: MeshSpec) -> int:
    """N if the section is meshed by turns (:func:`.geometry.add_surface_ring_model`): the rods (three
    or more; surface coupling, hexahedra) are a ring about the axis of the cylinder, i.e. the turn by
    2 pi / N maps the set of rod centres onto itself (to 1e-9 of their radius), so the section has the
    rotation symmetry C_N; else 0 (a block, split prisms: the whole section is meshed at once)."""
    if spec.coupling != "surface" or spec.structured_cell != "hexahedron":
        return 0
    centres = np.asarray(sizes.rod_centres or (), dtype=float).reshape(-1, 2)
    n = len(centres)
    radius = np.hypot(centres[:, 0], centres[:, 1]) if n else np.empty(0)
    if n < 3 or sizes.block_half_widths or radius.min() <= 0 or np.ptp(radius) > 1e-9 * radius.max():
        return 0
    c, s = math.cos(2 * math.pi / n), math.sin(2 * math.pi / n)
    turned = centres @ np.array([[c, s], [-s, c]])
    gaps = np.linalg.norm(turned[:, None] - centres[None], axis=2).min(axis=1)
    return n if gaps.max() <= 1e-9 * radius.max() else 0


def structured_radial_layers(a: float, R: float, t0: float, q: float, far: float) -> tuple[int, float]:
    """(layers, ratio) of a geometric progression from r = a (first thickness <= ~t0, ratio <= q) to R.

    The ratio is lowered until the outermost layer, span (q - 1) q^(n-1) / (q^n - 1), is not thicker
    than ``far`` (for many layers that is (R - a)(q - 1)/q, so q ends near 1 / (1 - far / (R - a))).
    """
    span = R - a
    if far < span:
        q = min(q, 1.0 / (1.0 - far / span))
    while True:
        if q <= 1.0 + 1e-9:
            return max(1, math.ceil(span / min(t0, far))), 1.0
        n = max(1, math.ceil(math.log1p(span * (q - 1.0) / t0) / math.log(q)))
        if span * (q - 1.0) * q ** (n - 1) / (q**n - 1.0) <= far * (1.0 + 1e-12):
            return n, q
        q = 1.0 + 0.98 * (q - 1.0)


def resolve_sizes(rod: RodSpec, matrix: MatrixSpec, spec: MeshSpec, warn: bool = True) -> ResolvedSizes:
    """Turn ``spec`` into the dimensionless sizes of the mesh of this rod and matrix.

    Raises ParameterError if a >= R or if a tet mesh would be unreasonably large; warns (with the
    reason) if L/a is outside [10, 1e5], or if a ``surface`` tet mesh is asked for a rod element size
    larger than a (the size at the hole is then set by the circumference, not by that option).
    """
    matrix.check_contains(rod)
    if spec.coupling == "line" and not matrix.axisymmetric:
        raise ParameterError("coupling", spec.coupling, "surface for an off-axis rod, several rods or a block (the line "
                             "coupling's mesh is the concentric cylinder)")
    L = rod.length_m
    a = rod.radius_m / L
    R = matrix.radius_m / L  # a block's inscribed half-width
    e = matrix.rod_offset_m / L
    block = tuple(w / L for w in matrix.half_widths_m) if matrix.shape == "block" else None
    if matrix.rod_positions_m is not None:
        return _section_sizes(rod, matrix, spec, block)
    slenderness = rod.length_m / rod.radius_m
    if warn and not SLENDERNESS_RANGE[0] <= slenderness <= SLENDERNESS_RANGE[1]:
        warnings.warn(
            f"rod slenderness L/a = {slenderness:.3g} is outside [{SLENDERNESS_RANGE[0]:g}, "
            f"{SLENDERNESS_RANGE[1]:g}]: below it the rod is not slender (beam theory and the line "
            "coupling lose meaning), above it the hole is so thin relative to L that the surface mesh "
            "needs extreme aspect ratios or very many cells", stacklevel=2)
    h_axial_m = min(spec.rod_element_size_m, L / (spec.n_max * spec.elements_per_half_wavelength))
    n_axial = max(1, math.ceil(L / h_axial_m - 1e-9))
    axial = 1.0 / n_axial
    far = spec.far_field_size_m / L
    g = spec.grading
    if spec.coupling == "line":
        return ResolvedSizes(0.0, R, axial, n_axial, axial, max(far, axial), g, 0, 0.0)
    tangential = 2.0 * math.pi * a / spec.elements_around_hole
    if spec.surface_mesh == "structured":
        # layers and ratio of the concentric annulus whatever the offset e: the meshes of every e are one
        # smooth family (each radial line's layers scale with its length, R - e - a .. R + e - a), so
        # f(e) is smooth and even in e; first_layer is the concentric one
        n_r, q = structured_radial_layers(a, R, tangential, g, far)
        t0 = (R - a) / n_r if q == 1.0 else (R - a) * (q - 1.0) / (q**n_r - 1.0)
        return ResolvedSizes(a, R, axial, n_axial, axial, far, q, n_r, t0, e, block)
    # graded tet mesh: isotropic size at the hole, bounded by the circumference resolution
    h_hole = min(axial, tangential)
    if warn and spec.rod_element_size_m > rod.radius_m:
        warnings.warn(
            f"rod_element_size_m = {spec.rod_element_size_m:g} m exceeds the rod radius "
            f"{rod.radius_m:g} m: a tet mesh is isotropic at the hole, so its size there is set by "
            f"the circumference (2 pi a / {spec.elements_around_hole} = {tangential * L:.3g} m) over the "
            f"whole rod length; the structured surface mesh avoids that cost", stacklevel=2)
    est = estimate_tet_count(a, R, h_hole, g, max(far, h_hole))
    if est > MAX_ESTIMATED_TETS:
        raise ParameterError(
            "surface_mesh", spec.surface_mesh,
            f"'structured' for these sizes (a tet mesh would have ~{est:.2g} cells, limit "
            f"{MAX_ESTIMATED_TETS:g}: raise grading or lower elements_around_hole)")
    return ResolvedSizes(a, R, axial, n_axial, h_hole, max(far, h_hole), g, 0, 0.0, e, block)


def _section_sizes(rod: RodSpec, matrix: MatrixSpec, spec: MeshSpec, block) -> ResolvedSizes:
    """Sizes of the mesh around several rods (``rod_positions_m``): the structured variant's axial
    layers; around each rod the same O-grid annulus a <= r <= r_0 (radial layers as the concentric
    structured mesh's, from the hole to r_0), r_0 = min(0.4 x the nearest centre distance, 0.5 x the
    nearest wall distance, L / 20), identical for every rod so their near fields are discretised
    alike; beyond, triangles of size ``min(h_0 + (grading - 1) d, far)`` (d: distance to the nearest
    annulus), h_0 the annulus' outer arc length."""
    if spec.surface_mesh != "structured":
        raise ParameterError("surface_mesh", spec.surface_mesh, "structured with rod_positions_m (the section around "
                             "the rods is meshed and extruded in uniform axial layers)")
    L = rod.length_m
    a, R = rod.radius_m / L, matrix.radius_m / L
    centres = np.array(matrix.rod_positions_m) / L
    gaps = [np.linalg.norm(centres - c, axis=1) for c in centres]
    nearest = min((np.sort(g)[1] for g in gaps), default=np.inf) if len(centres) > 1 else np.inf
    w_y, w_z = (block or (R, R))
    walls = [min(w_y - abs(y), w_z - abs(z)) if block else R - math.hypot(y, z) for y, z in centres]
    r0 = min(0.4 * nearest, 0.5 * min(walls), 0.05)
    h_axial_m = min(spec.rod_element_size_m, L / (spec.n_max * spec.elements_per_half_wavelength))
    n_axial = max(1, math.ceil(L / h_axial_m - 1e-9))
    far = spec.far_field_size_m / L
    tangential = 2.0 * math.pi * a / spec.elements_around_hole
    n_r, q = structured_radial_layers(a, r0, tangential, spec.grading, far)
    t0 = (r0 - a) / n_r if q == 1.0 else (r0 - a) * (q - 1.0) / (q**n_r - 1.0)
    h0 = 2.0 * math.pi * r0 / spec.elements_around_hole
    return ResolvedSizes(a, R, 1.0 / n_axial, n_axial, h0, max(far, h0), q, n_r, t0, 0.0, block,
                         tuple(map(tuple, centres.tolist())), r0)


def estimate_tet_count(a: float, R: float, h0: float, grading: float, far: float) -> float:
    """Rough tet count of a unit-length cylinder a < r < R meshed with size min(h0 + (g-1)(r-a), far).

    Integral of 2 pi r / V(h(r)) dr with V(h) = h^3 / (6 sqrt 2) (regular tet), times 1.5 for gmsh's
    typical cells per regular-tet volume; good to a factor ~2, used only to refuse absurd requests.
    """
    n = 400
    total = 0.0
    # log-spaced quadrature in the distance from the rod
    d0 = max(1e-3 * h0, 1e-12)
    span = R - a
    ds = [d0 * (span / d0) ** (i / n) for i in range(n + 1)]
    for i in range(n):
        d = 0.5 * (ds[i] + ds[i + 1])
        h = min(h0 + (grading - 1.0) * d, far)
        total += 2.0 * math.pi * (a + d) * (ds[i + 1] - ds[i]) / (h**3 / (6.0 * math.sqrt(2.0)))
    return 1.5 * total
