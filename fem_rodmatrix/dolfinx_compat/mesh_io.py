"""Every dolfinx-version-specific mesh call of the package (written for dolfinx 0.5.2).

Porting notes for dolfinx >= 0.9 (the only places to change):

- ``gmsh_model_to_mesh``: 0.5 ``dolfinx.io.gmshio.model_to_mesh(model, comm, rank, gdim)`` returns
  (mesh, cell_tags, facet_tags); 0.9 returns a ``MeshData``-like tuple with more fields, and takes
  ``partitioner=``. 0.5's ``gmshio.read_from_msh`` is broken (returns an undefined name), so the
  mesh builder merges cached .msh files into gmsh itself and calls ``gmsh_model_to_mesh``.
- ``_cpp_mesh``: 0.5's Python ``Mesh`` wraps the C++ mesh as ``mesh._mesh``; 0.9 uses
  ``mesh._cpp_object``.
- ``entities_to_geometry`` lives in ``dolfinx.cpp.mesh`` in 0.5 (``dolfinx.mesh`` in 0.9, with the
  C++ mesh argument).
- ``MeshTags.find``, ``mesh.geometry.input_global_indices``, ``topology.connectivity`` and
  ``index_map(d).size_local`` / ``num_ghosts`` are unchanged in spirit but check signatures.
- ``write_xdmf``: ``XDMFFile.write_mesh`` / ``write_meshtags(tags)`` in 0.5; 0.9 wants
  ``write_meshtags(tags, mesh.geometry)``.
"""

from __future__ import annotations

import numpy as np

import dolfinx
import dolfinx.cpp
import dolfinx.io
import dolfinx.mesh

DOLFINX_VERSION = dolfinx.__version__


def _cpp_mesh(mesh):
    return mesh._cpp_object if hasattr(mesh, "_cpp_object") else mesh._mesh


def gmsh_model_to_mesh(comm, rank: int = 0, gdim: int = 3):
    """Distributed dolfinx mesh from the current gmsh model on ``rank`` (the others pass nothing).

    Every rank must call this collectively; gmsh need only be initialised on ``rank``. Only the
    physical groups of the cell and facet dimensions are imported (dolfinx 0.5 ignores the others).

    Returns
    -------
    (mesh, cell_tags, facet_tags)
    """
    from dolfinx.io import gmshio

    import gmsh

    return gmshio.model_to_mesh(gmsh.model, comm, rank, gdim=gdim)


def input_global_indices(mesh) -> np.ndarray:
    """Original (input, zero-based gmsh) index of each local geometry node."""
    return np.asarray(mesh.geometry.input_global_indices, dtype=np.int64)


def geometry_coordinates(mesh) -> np.ndarray:
    """Local geometry node coordinates, shape (num_nodes, 3)."""
    return mesh.geometry.x


def num_local_entities(mesh, dim: int) -> int:
    """Owned + ghost entities of dimension ``dim`` on this rank (creates them if needed)."""
    mesh.topology.create_entities(dim)
    imap = mesh.topology.index_map(dim)
    return imap.size_local + imap.num_ghosts


def num_owned_entities(mesh, dim: int) -> int:
    mesh.topology.create_entities(dim)
    return mesh.topology.index_map(dim).size_local


def global_entity_count(mesh, dim: int) -> int:
    mesh.topology.create_entities(dim)
    return mesh.topology.index_map(dim).size_global


def vertex_to_geometry_node(mesh) -> np.ndarray:
    """For each local vertex (owned and ghost), the index of its geometry node in ``geometry.x``."""
    n = num_local_entities(mesh, 0)
    vertices = np.arange(n, dtype=np.int32)
    return np.asarray(dolfinx.cpp.mesh.entities_to_geometry(_cpp_mesh(mesh), 0, vertices, False)).reshape(-1)


def edge_vertices(mesh) -> np.ndarray:
    """Vertices of every local edge, shape (num_edges, 2)."""
    num_local_entities(mesh, 1)
    mesh.topology.create_connectivity(1, 0)
    return np.asarray(mesh.topology.connectivity(1, 0).array, dtype=np.int32).reshape(-1, 2)


def owned_vertex_mask(mesh) -> np.ndarray:
    """True for the vertices this rank owns (ghosts False)."""
    n = num_local_entities(mesh, 0)
    mask = np.zeros(n, dtype=bool)
    mask[:num_owned_entities(mesh, 0)] = True
    return mask


def tagged_entities(tags, value: int) -> np.ndarray:
    """Local indices of the entities of ``tags`` marked ``value`` (sorted)."""
    return np.sort(np.asarray(tags.find(int(value)), dtype=np.int32))


def tag_values(tags) -> np.ndarray:
    return np.asarray(tags.values)


def cell_type_name(mesh) -> str:
    """'tetrahedron' or 'hexahedron'."""
    return dolfinx.mesh.to_string(mesh.topology.cell_type)


def _write_xdmf_now(path, mesh, cell_tags, facet_tags, scale: float) -> None:
    x = mesh.geometry.x
    original = x.copy()
    x *= scale
    try:
        mesh.topology.create_connectivity(mesh.topology.dim - 1, mesh.topology.dim)
        with dolfinx.io.XDMFFile(mesh.comm, str(path), "w") as xdmf:
            xdmf.write_mesh(mesh)
            for tags in (cell_tags, facet_tags):
                if tags is not None:
                    xdmf.write_meshtags(tags)
    finally:
        x[:] = original


def require_xdmf_space(path, mesh) -> None:
    """Refuse (collectively) when the .h5 will not fit: dolfinx 0.5 segfaults when HDF5 fails."""
    from mpi4py import MPI

    from ..atomic import OutputError, require_space

    local = mesh.geometry.x.nbytes + 8 * mesh.geometry.dofmap.array.size
    nbytes = int(2 * mesh.comm.allreduce(local, op=MPI.SUM)) + 65536  # tags and HDF5 metadata: twice over
    reason = None
    if mesh.comm.rank == 0:
        try:
            require_space(path, nbytes, "xdmf")
        except OutputError as exc:
            reason = exc.reason
    reason = mesh.comm.bcast(reason, root=0)
    if reason is not None:
        raise OutputError(path, reason, "xdmf")


def write_xdmf(path, mesh, cell_tags=None, facet_tags=None, scale: float = 1.0) -> list:
    """Mesh (curved geometry, coordinates times ``scale``) and tags to ``path`` (.xdmf) and its .h5
    for ParaView (collective). Both are written in a temporary directory beside ``path`` and moved
    into place (.h5 first; the .xdmf names the .h5 by its file name), so a failure (full disk) leaves
    neither half-written and raises :class:`~fem_rodmatrix.atomic.OutputError` (one line)."""
    import shutil
    from pathlib import Path

    from ..atomic import OutputError

    path = Path(path)
    require_xdmf_space(path, mesh)
    tmp_dir = path.with_name(f".{path.name}.part")
    error = None
    try:
        if mesh.comm.rank == 0:
            tmp_dir.mkdir(exist_ok=True)
        mesh.comm.barrier()
        _write_xdmf_now(tmp_dir / path.name, mesh, cell_tags, facet_tags, scale)
        mesh.comm.barrier()
        if mesh.comm.rank == 0:
            for name in (path.with_suffix(".h5").name, path.name):
                (tmp_dir / name).replace(path.with_name(name))
    except (OSError, RuntimeError) as exc:  # dolfinx reports HDF5 write failures as RuntimeError
        error = OutputError(path, exc if isinstance(exc, OSError) else str(exc).strip().splitlines()[0], "xdmf")
    finally:
        if mesh.comm.rank == 0:
            shutil.rmtree(tmp_dir, ignore_errors=True)
    if error is not None:
        raise error
    return [path, path.with_suffix(".h5")]


def integrate_one(mesh, facet_tags=None, value=None) -> float:
    """Global volume of the mesh, or the global area of the facets of ``facet_tags`` marked ``value``
    (collective; exact up to quadrature on the curved geometry)."""
    import dolfinx.fem
    import ufl
    from mpi4py import MPI

    one = dolfinx.fem.Constant(mesh, 1.0)
    if facet_tags is None:
        measure = ufl.dx(domain=mesh)
    else:
        measure = ufl.ds(domain=mesh, subdomain_data=facet_tags)(int(value))
    local = dolfinx.fem.assemble_scalar(dolfinx.fem.form(one * measure))
    return mesh.comm.allreduce(local, op=MPI.SUM)


def entity_dof_coordinates(mesh, dim: int, entities, degree: int = 2) -> np.ndarray:
    """Coordinates of the degree-``degree`` Lagrange nodes on the closure of ``entities`` (local,
    owned and ghost), shape (n, 3). With ``degree`` equal to the geometry degree these are the mesh's
    geometry nodes on those entities (vertices, edge and face midpoints)."""
    import dolfinx.fem

    V = dolfinx.fem.FunctionSpace(mesh, ("Lagrange", degree))
    mesh.topology.create_connectivity(dim, mesh.topology.dim)
    dofs = dolfinx.fem.locate_dofs_topological(V, dim, np.asarray(entities, dtype=np.int32))
    return V.tabulate_dof_coordinates()[dofs]


def function_vtk_piece(function):
    """The local VTK piece of a vector Lagrange ``function`` on the mesh geometry nodes (VTK Lagrange
    cells, node order of ``dolfinx.plot.create_vtk_mesh(mesh)``; 0.9: ``dolfinx.plot.vtk_mesh``).

    As dolfinx's own VTKFile: when the function's degree equals the geometry's (P2 on curved P2
    cells), local dof i of a cell is its geometry node i, so the values are exact at every node;
    otherwise the function is interpolated onto the geometry's degree first. dolfinx 0.5's
    ``create_vtk_mesh`` swaps the nodes on the edges (3, 7) and (2, 6) of a 27-node hexahedron
    (VTK_LAGRANGE_HEXAHEDRON orders them 18, 19; the swapped cells came out 25 % too small against
    pi (R^2 - a^2) L, dolfinx's VTKFile 1 %): they are swapped back here.

    Returns (points (n, 3), connectivity, offsets, cell types, values (n, block size)), indices local
    to this rank.
    """
    import dolfinx.fem
    import dolfinx.plot

    mesh = function.function_space.mesh
    topology, cell_types, points = dolfinx.plot.create_vtk_mesh(mesh)
    degree = mesh.geometry.cmap.degree
    if function.function_space.ufl_element().degree() != degree:
        target = dolfinx.fem.VectorFunctionSpace(mesh, ("Lagrange", degree))
        interpolated = dolfinx.fem.Function(target)
        interpolated.interpolate(function)
        function = interpolated
    V = function.function_space
    n_cells = len(cell_types)  # owned cells; the dofmaps also list the ghost cells after them
    per_cell = V.dofmap.dof_layout.num_dofs
    nodes = np.asarray(mesh.geometry.dofmap.array).reshape(-1, per_cell)[:n_cells]
    dofs = np.asarray(V.dofmap.list.array).reshape(-1, per_cell)[:n_cells]
    bs = V.dofmap.index_map_bs
    values = np.zeros((points.shape[0], bs))
    values[nodes] = np.asarray(function.x.array).reshape(-1, bs)[dofs]
    topology = np.asarray(topology, dtype=np.int64).reshape(n_cells, -1)  # [k, node_1..node_k] per cell
    k = topology.shape[1] - 1 if n_cells else 0
    if k == 27 and cell_types[0] == 72:
        topology[:, [19, 20]] = topology[:, [20, 19]]  # columns shifted by the leading count
    return (np.asarray(points, dtype=float), topology[:, 1:].ravel(), k * np.arange(1, n_cells + 1, dtype=np.int64),
            np.asarray(cell_types), values)


#: node permutations of a VTK hexahedron's cell that reflect it in its first parametric coordinate
#: (r -> 1 - r): VTK_HEXAHEDRON (12) and VTK_LAGRANGE_HEXAHEDRON of degree 2 (72, 27 nodes: vertices,
#: edges (0,1) (1,2) (3,2) (0,3) (4,5) (5,6) (7,6) (4,7) (0,4) (1,5) (3,7) (2,6), faces r = 0, 1,
#: s = 0, 1, t = 0, 1, centre)
_REFLECT_R = {8: [1, 0, 3, 2, 5, 4, 7, 6],
              27: [1, 0, 3, 2, 5, 4, 7, 6, 8, 11, 10, 9, 12, 15, 14, 13, 17, 16, 19, 18, 21, 20, 22, 23, 24, 25, 26]}


def reflected_cells(connectivity: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """The connectivity of :func:`function_vtk_piece`'s hexahedra with each cell's nodes reordered by
    a parametric reflection: the cells of a mirror image of the piece (whose points are mirrored)
    keep a positive orientation (signed volumes, ParaView's normals)."""
    connectivity = np.asarray(connectivity, dtype=np.int64)
    if not connectivity.size:
        return connectivity
    k = int(offsets[0])
    if k not in _REFLECT_R or connectivity.size != k * len(offsets):
        raise ValueError(f"reflected_cells: hexahedra of 8 or 27 nodes only, not {k}")
    return connectivity.reshape(-1, k)[:, _REFLECT_R[k]].ravel()
