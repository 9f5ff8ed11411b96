"""Meshes: gmsh geometry of the matrix cylinder with the rod, physical groups, cache.

Main entry points (import gmsh/dolfinx lazily, so ``MeshSpec`` is usable without them)::

    from fem_rodmatrix.mesh import MeshSpec, mesh_spec_for_level, build_mesh, Group
    data = build_mesh(RodSpec(), MatrixSpec(), mesh_spec_for_level("coarse"), MPI.COMM_WORLD)
    data.mesh, data.cell_tags, data.facet_tags     # dolfinx objects, coordinates x / L
    data.hole_facets                               # surface: facets of r = a/L
    data.rod_vertices, data.rod_edges, data.rod_node_x   # line: the embedded axis

See ``build.build_mesh`` and ``build.MeshData``.
"""

from .groups import Group
from .spec import (COUPLINGS, REFINEMENT_LEVELS, STRUCTURED_CELLS, SURFACE_MESHES, MeshSpec, ResolvedSizes,
                   mesh_spec_for_level, resolve_sizes)

__all__ = ["Group", "MeshSpec", "ResolvedSizes", "COUPLINGS", "SURFACE_MESHES", "STRUCTURED_CELLS",
           "REFINEMENT_LEVELS", "mesh_spec_for_level", "resolve_sizes", "build_mesh", "MeshData", "MeshStats"]


def __getattr__(name):  # lazy: build imports mpi4py/dolfinx/gmsh only when used
    if name in ("build_mesh", "MeshData", "MeshStats"):
        from . import build

        return getattr(build, name)
    raise AttributeError(name)
