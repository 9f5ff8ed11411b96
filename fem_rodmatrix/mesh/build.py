"""``build_mesh``: the distributed dolfinx mesh of the matrix around the rod, with its groups and rod
entities, built (or read from the cache) on one rank with gmsh and distributed by dolfinx.

Coordinates are DIMENSIONLESS: every length is divided by the rod length L, so the rod is the segment
x in [0, 1] of the x axis, the hole (``surface``) has radius a/L and the matrix radius R/L.
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..config import MatrixSpec, RodSpec
from ..atomic import atomic_path
from .cache import MESH_FORMAT_VERSION, cache_key, default_cache_dir, entry_paths, load_entry, write_json_atomic
from .groups import Group
from .spec import MeshSpec, ResolvedSizes, resolve_sizes, ring_order


@dataclass(frozen=True)
class MeshStats:
    """Counts and quality of one mesh (global, the same on every rank)."""

    variant: str  # MeshSpec.variant
    cell_type: str  # "tetrahedron" or "hexahedron"
    geometry_order: int
    num_cells: int
    num_vertices: int
    num_nodes: int  # geometry nodes (with geometry_order 2: also the P2/Q2 Lagrange nodes)
    p2_vector_dofs: int  # 3 x (number of degree-2 Lagrange nodes): the size of a P2 (Q2) displacement
    quality_measure: str  # see fem_rodmatrix.mesh.quality
    quality_min: float
    quality_mean: float
    max_edge_ratio: float
    build_seconds: float  # gmsh geometry + meshing when the mesh was made (also for a cache hit)
    load_seconds: float  # reading the .msh and distributing it with dolfinx, this time

    def as_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class MeshData:
    """What ``build_mesh`` returns. Local arrays index this rank's entities (owned and ghosts).

    Attributes
    ----------
    mesh, cell_tags, facet_tags
        dolfinx mesh (dimensionless coordinates x / L) and its MeshTags: cells ``Group.MATRIX``;
        facets ``Group.END_X0`` (x = 0), ``END_XL`` (x = 1), ``OUTER`` (r = R/L) and, for ``surface``,
        ``ROD_SURFACE`` (r = a/L).
    rod_vertices, rod_vertex_x, rod_vertex_owned
        ``line``: local vertex indices (dim 0) of the embedded axis, sorted by x, their x and whether
        this rank owns them (recovered through the gmsh node numbers, since dolfinx 0.5 does not
        read edge groups). Empty for ``surface``.
    rod_edges
        ``line``: local edge indices (dim 1) along the axis, sorted by midpoint x (for
        ``locate_dofs_topological(V, 1, rod_edges)`` the P2 edge dofs come too). Empty for ``surface``.
    rod_node_x
        ``line``: x of every axis vertex on all ranks, sorted, the same array everywhere (0 ... 1,
        uniform spacing 1 / axial_layers): the beam's nodes. ``surface``: the axial layer positions
        (structured) or empty (tet).
    hole_facets
        ``surface``: local facet indices tagged ``ROD_SURFACE`` (sorted). Empty for ``line``.
    """

    mesh: object
    cell_tags: object
    facet_tags: object
    rod: RodSpec
    matrix: MatrixSpec
    spec: MeshSpec
    sizes: ResolvedSizes
    stats: MeshStats
    rod_vertices: np.ndarray
    rod_vertex_x: np.ndarray
    rod_vertex_owned: np.ndarray
    rod_edges: np.ndarray
    rod_node_x: np.ndarray
    hole_facets: np.ndarray
    key: str
    path: Path | None  # the cached .msh (None with use_cache=False)
    cache_hit: bool
    #: the part of the section meshed (``geometry.SECTIONS``): ``full`` (the variant's own mesh), or the
    #: mirror-built O-grid's ``quarter`` (y, z >= 0), ``half`` (z >= 0) or ``mirrored`` (all of it)
    section: str = "full"

    @property
    def length_scale_m(self) -> float:
        """L: a mesh coordinate times this is metres."""
        return self.rod.length_m

    @property
    def hole_radius(self) -> float:
        """a / L (the rod radius, dimensionless; for ``line`` there is no hole but a is still a/L)."""
        return self.rod.radius_m / self.rod.length_m

    @property
    def outer_radius(self) -> float:
        """R / L."""
        return self.matrix.radius_m / self.rod.length_m


def cache_parameters(rod: RodSpec, matrix: MatrixSpec, spec: MeshSpec, sizes: ResolvedSizes,
                     section: str = "full") -> dict:
    """Everything the mesh depends on (dimensionless: a mesh for a scaled geometry is the same); the
    ``section`` only when it is not the full mesh (the keys of the full meshes stay as they were), the
    ring's order when it is meshed by turns (:func:`.spec.ring_order`), and for other several-rod
    hexahedral sections that they are meshed by :data:`.geometry.SECTION_ALGORITHMS`."""
    import gmsh

    params = {"variant": spec.variant, "sizes": sizes.cache_fields(), "geometry_order": spec.geometry_order,
              "gmsh": gmsh.__version__}
    if spec.coupling == "surface":
        params["elements_around_hole"] = spec.elements_around_hole
    if section != "full":
        params["section"] = section
    if section == "full" and ring_order(sizes, spec):
        params["ring"] = ring_order(sizes, spec)  # turned copies of one sector (not the older whole section)
    elif sizes.rod_centres and spec.structured_cell == "hexahedron":
        params["section_algorithms"] = "reproducible-first"  # not the older BAMG-only section (geometry.py)
    return params


def check_section(spec: MeshSpec, matrix: MatrixSpec, section: str) -> None:
    """Refuse (ValueError: an internal choice, never a user's) a section the mesh kind cannot have:
    the mirror-built O-grid is the one-rod surface mesh in hexahedra; ``quarter`` needs the rod on
    the axis (both mirror planes)."""
    from .geometry import SECTIONS

    if section not in SECTIONS:
        raise ValueError(f"section {section!r}: one of {SECTIONS}")
    if section == "full":
        return
    if spec.variant != "surface-hex" or matrix.rod_positions_m is not None:
        raise ValueError(f"section {section!r} needs the one-rod surface-hex mesh, not {spec.variant}")
    if section == "quarter" and matrix.rod_offset_m != 0.0:
        raise ValueError("section 'quarter' needs the rod on the axis (the offset breaks the mirror y -> -y)")


def build_mesh(rod: RodSpec | None = None, matrix: MatrixSpec | None = None, spec: MeshSpec | None = None,
               comm=None, *, cache_dir=None, use_cache: bool = True, rank: int = 0, section: str = "full") -> MeshData:
    """Mesh of the matrix cylinder with the rod on its axis, distributed over ``comm`` (collective).

    gmsh runs on ``rank`` only: it reads the cached mesh for these parameters from ``cache_dir``
    (default ``meshes/``, see ``fem_rodmatrix.mesh.cache``) or builds and caches it; dolfinx then
    distributes it. Lengths are divided by ``rod.length_m``. gmsh is initialised and finalised
    here, so do not call this while holding a gmsh session of your own.

    Parameters
    ----------
    rod, matrix, spec
        Geometry and mesh parameters (defaults: the paper's case, ``MeshSpec()``).
    comm
        MPI communicator (default ``MPI.COMM_WORLD``).
    use_cache
        False: build in a temporary directory and leave the cache alone.
    section
        ``full`` (default): the mesh of ``spec``'s variant. ``quarter`` / ``half`` / ``mirrored``: the
        mirror-built O-grid of the symmetry-reduced model (:func:`.geometry.add_surface_mirror_model`,
        docs/symmetry.md), surface-hex and one rod only.

    Returns
    -------
    MeshData
        The mesh, its tags, the rod entities (``line``) or hole facets (``surface``) and the stats.

    Raises
    ------
    ParameterError
        Bad geometry or sizes (raised on every rank, before any collective call).
    RuntimeError
        On every rank if gmsh failed on ``rank`` (which re-raises the original error).

    Warns
    -----
    UserWarning
        From ``resolve_sizes`` (unusual slenderness, tet hole size set by the circumference).
    """
    from mpi4py import MPI

    comm = MPI.COMM_WORLD if comm is None else comm
    rod = RodSpec() if rod is None else rod
    matrix = MatrixSpec() if matrix is None else matrix
    spec = MeshSpec() if spec is None else spec
    sizes = resolve_sizes(rod, matrix, spec, warn=comm.rank == rank)  # warnings from one rank only
    check_section(spec, matrix, section)

    mesh, cell_tags, facet_tags, info, load_seconds = _distribute_from_rank(
        rod, matrix, spec, sizes, comm, rank, cache_dir, use_cache, section)
    record = info["record"]
    stats = _mesh_stats(mesh, record, load_seconds)
    rod_vertices, rod_x, rod_owned, rod_edges, rod_node_x, hole_facets = _rod_entities(
        mesh, facet_tags, spec, sizes, info, comm)
    path = Path(info["path"]) if info["path"] else None
    return MeshData(mesh, cell_tags, facet_tags, rod, matrix, spec, sizes, stats, rod_vertices, rod_x,
                    rod_owned, rod_edges, rod_node_x, hole_facets, record["key"], path, info["cache_hit"], section)


def _distribute_from_rank(rod, matrix, spec, sizes, comm, rank: int, cache_dir, use_cache: bool,
                          section: str = "full"):
    """gmsh session on ``rank`` (load or build), then dolfinx distribution (collective).

    Returns ``(mesh, cell_tags, facet_tags, info, load_seconds)``: ``info`` from
    :func:`_load_or_build_on_this_rank` (broadcast), ``load_seconds`` = max over ranks of the
    distribution time + the gmsh merge time. A gmsh failure on ``rank`` is a RuntimeError elsewhere.
    """
    from mpi4py import MPI

    from ..dolfinx_compat import mesh_io

    status, info = None, None
    if comm.rank == rank:
        import gmsh

        gmsh.initialize(readConfigFiles=False)
    try:
        if comm.rank == rank:
            try:
                info = _load_or_build_on_this_rank(rod, matrix, spec, sizes, cache_dir, use_cache, section)
                status = "ok"
            except BaseException as exc:  # noqa: BLE001 - re-raised below after telling the others
                status = f"{type(exc).__name__}: {exc}"
                raise
            finally:
                comm.bcast(status, root=rank)
        else:
            status = comm.bcast(None, root=rank)
            if status != "ok":
                raise RuntimeError(f"mesh build failed on rank {rank}: {status}")
        t0 = time.perf_counter()
        mesh, cell_tags, facet_tags = mesh_io.gmsh_model_to_mesh(comm, rank)
    finally:
        if comm.rank == rank:
            gmsh.finalize()
    info = comm.bcast(info, root=rank)
    load_seconds = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX) + info["merge_seconds"]
    return mesh, cell_tags, facet_tags, info, load_seconds


def _mesh_stats(mesh, record: dict, load_seconds: float) -> MeshStats:
    """The cached stats plus ``p2_vector_dofs = 3 x`` (vertices + edges, + faces + cells for hexes)."""
    from ..dolfinx_compat import mesh_io

    p2_nodes = mesh_io.global_entity_count(mesh, 0) + mesh_io.global_entity_count(mesh, 1)
    if mesh_io.cell_type_name(mesh) == "hexahedron":
        p2_nodes += mesh_io.global_entity_count(mesh, 2) + mesh_io.global_entity_count(mesh, 3)
    return MeshStats(**record["stats"], p2_vector_dofs=3 * p2_nodes, load_seconds=load_seconds)


def _rod_entities(mesh, facet_tags, spec: MeshSpec, sizes: ResolvedSizes, info: dict, comm):
    """``(rod_vertices, rod_vertex_x, rod_vertex_owned, rod_edges, rod_node_x, hole_facets)`` of
    :class:`MeshData`: the axis entities for ``line``, the hole facets for ``surface``."""
    from ..dolfinx_compat import mesh_io

    empty_i = np.empty(0, dtype=np.int32)
    rod_vertices, rod_x, rod_owned, rod_edges = empty_i, np.empty(0), np.empty(0, dtype=bool), empty_i
    hole_facets = empty_i
    if spec.coupling == "line":
        rod_vertices, rod_x, rod_owned, rod_edges = _recover_rod(mesh, info["rod_indices"], comm)
        rod_node_x = np.asarray(info["rod_x"])
    else:
        hole_facets = mesh_io.tagged_entities(facet_tags, Group.ROD_SURFACE)
        rod_node_x = (np.linspace(0.0, 1.0, sizes.axial_layers + 1) if spec.surface_mesh == "structured"
                      else np.empty(0))
    return rod_vertices, rod_x, rod_owned, rod_edges, rod_node_x, hole_facets


def _load_or_build_on_this_rank(rod, matrix, spec, sizes, cache_dir, use_cache, section: str = "full") -> dict:
    """gmsh part (one rank): leaves the mesh loaded in the current gmsh model, returns its record."""
    import gmsh

    from . import geometry

    params = cache_parameters(rod, matrix, spec, sizes, section)
    key = cache_key(params)
    tmpdir = None
    if use_cache:
        directory = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    else:
        tmpdir = tempfile.TemporaryDirectory(prefix="fem_rodmatrix-mesh-")
        directory = Path(tmpdir.name)
    msh_path, json_path = entry_paths(directory, spec.variant, key)
    try:
        geometry._quiet_options()
        record = load_entry(directory, spec.variant, key) if use_cache else None
        cache_hit = record is not None
        if not cache_hit:
            directory.mkdir(parents=True, exist_ok=True)
            t0 = time.perf_counter()
            gmsh.model.add(f"{spec.variant}-{key}")
            geometry.add_model(sizes, spec, section)
            build_seconds = time.perf_counter() - t0
            gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
            gmsh.option.setNumber("Mesh.Binary", 1)
            with atomic_path(msh_path, "mesh cache", keep_suffix=True, unique=True) as tmp:
                gmsh.write(str(tmp))
            gmsh.clear()
        # fresh or cached, the mesh is always read back from the file, so both paths are identical
        t0 = time.perf_counter()
        gmsh.merge(str(msh_path))
        merge_seconds = time.perf_counter() - t0
        if not cache_hit:
            record = _new_record(rod, matrix, spec, key, params, build_seconds)
            write_json_atomic(json_path, record)
        rod_indices, rod_x = (geometry.rod_line_vertices() if spec.coupling == "line"
                              else (np.empty(0, dtype=np.int64), np.empty(0)))
    finally:
        if tmpdir is not None:
            tmpdir.cleanup()
    return {"record": record, "cache_hit": cache_hit, "path": str(msh_path) if use_cache else None,
            "merge_seconds": merge_seconds, "rod_indices": rod_indices, "rod_x": rod_x}


def _new_record(rod, matrix, spec, key: str, params: dict, build_seconds: float) -> dict:
    """Cache record of the mesh just merged into gmsh: parameters, geometry and cell stats/quality."""
    from . import geometry
    from .quality import cell_quality

    _, conn, points = geometry.volume_cells()
    quality = cell_quality(conn, points)
    cell_type = {4: "tetrahedron", 8: "hexahedron"}[conn.shape[1]]
    stats = dict(variant=spec.variant, cell_type=cell_type, geometry_order=spec.geometry_order,
                 num_cells=int(conn.shape[0]), num_vertices=int(np.unique(conn).size),
                 num_nodes=geometry.node_count(), quality_measure=quality.measure,
                 quality_min=quality.min, quality_mean=quality.mean,
                 max_edge_ratio=quality.max_edge_ratio, build_seconds=build_seconds)
    return {"key": key, "format": MESH_FORMAT_VERSION, "parameters": params,
            "spec": spec.as_dict(), "rod_radius_m": rod.radius_m, "length_m": rod.length_m,
            "matrix_radius_m": matrix.radius_m, "stats": stats,
            "created": time.strftime("%Y-%m-%dT%H:%M:%S%z")}


def _recover_rod(mesh, rod_indices: np.ndarray, comm):
    """Axis vertices and edges on this rank, from the gmsh node numbers of the ROD_LINE curve."""
    from mpi4py import MPI

    from ..dolfinx_compat import mesh_io

    v2g = mesh_io.vertex_to_geometry_node(mesh)
    original = mesh_io.input_global_indices(mesh)[v2g]
    on_rod = np.isin(original, rod_indices)
    vertices = np.flatnonzero(on_rod).astype(np.int32)
    x = mesh_io.geometry_coordinates(mesh)[v2g[vertices], 0]
    order = np.argsort(x, kind="stable")
    vertices, x = vertices[order], x[order]
    owned = mesh_io.owned_vertex_mask(mesh)[vertices]

    ev = mesh_io.edge_vertices(mesh)
    edges = np.flatnonzero(on_rod[ev].all(axis=1)).astype(np.int32)
    xg = mesh_io.geometry_coordinates(mesh)[:, 0]
    mid = 0.5 * (xg[v2g[ev[edges, 0]]] + xg[v2g[ev[edges, 1]]])
    edges = edges[np.argsort(mid, kind="stable")]

    n_owned_vertices = comm.allreduce(int(owned.sum()), op=MPI.SUM)
    n_owned_edges = comm.allreduce(int(np.count_nonzero(edges < mesh_io.num_owned_entities(mesh, 1))),
                                   op=MPI.SUM)
    if n_owned_vertices != len(rod_indices) or n_owned_edges != len(rod_indices) - 1:
        raise RuntimeError(f"rod recovery found {n_owned_vertices} vertices and {n_owned_edges} edges "
                           f"on the axis, expected {len(rod_indices)} and {len(rod_indices) - 1}")
    return vertices, x, owned, edges
