"""Every dolfinx-version-specific FE call of the harmonic model (written for dolfinx 0.5.2).

Function spaces, meshes built from arrays, facet tags, form compilation and assembly to scipy,
Dirichlet/tie dof location, dof coordinates, and function vector access live here and only here.

Porting notes for dolfinx >= 0.9 (the only places to change):

- elements: 0.5 uses ``ufl.VectorElement`` / ``ufl.MixedElement`` and
  ``dolfinx.fem.FunctionSpace(mesh, element)``; 0.9 uses ``basix.ufl.element(..., shape=(3,))``,
  ``basix.ufl.mixed_element`` and ``dolfinx.fem.functionspace(mesh, element)``.
- ``create_mesh_from_arrays``: 0.5 ``dolfinx.mesh.create_mesh(comm, cells, x, ufl.Mesh(...))``; 0.9
  takes a basix coordinate element (``ufl.Mesh(basix.ufl.element("Lagrange", cell, 1, shape=(2,)))``).
- ``collapse`` returns ``(space, map)`` in both; ``locate_dofs_topological`` with a pair of spaces
  is unchanged.
- ``assemble_csr``: 0.5 ``dolfinx.fem.petsc.assemble_matrix(form)``; 0.9 also offers
  ``dolfinx.fem.assemble_matrix(form).to_scipy()``.
- quadrature degree through ``ufl.dx(metadata=...)`` is unchanged; ``form_compiler_params`` was
  renamed ``form_compiler_options`` in 0.6.
- ``function_values``: ``Function.x.array`` in 0.5 and 0.9.
- ``write_vtk``: ``dolfinx.io.VTKFile`` in 0.5 and 0.9 (``VTXWriter`` is the alternative).
"""

from __future__ import annotations

import logging

import numpy as np

import dolfinx
import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.mesh
import ufl

DOLFINX_VERSION = dolfinx.__version__


class _JitChatter(logging.Filter):
    """Drops the ``INFO:root: running build_ext`` lines of a form's first JIT compilation: ffcx 0.5
    calls ``logging.basicConfig()`` and cffi compiles through distutils, which logs on the root
    logger and lowers its level while it does; shown with ``-v`` instead (console.debug)."""

    def filter(self, record: logging.LogRecord) -> bool:
        if record.name == "root" and record.levelno < logging.WARNING:
            from .. import console

            console.debug(f"JIT: {record.getMessage()}"[:200])
            return False
        return True


def quiet_jit_logging() -> None:
    """Keep form-compiler chatter off stderr (idempotent)."""
    root = logging.getLogger()
    if not any(isinstance(f, _JitChatter) for f in root.filters):
        root.addFilter(_JitChatter())
    logging.getLogger("ffcx").setLevel(logging.WARNING)
    logging.getLogger("UFL").setLevel(logging.WARNING)


quiet_jit_logging()


def constant(mesh, value: float):
    """A real constant of a form on ``mesh``: its value is data, not code, so changing it needs no
    new JIT compilation (0.5: ``dolfinx.fem.Constant(mesh, PETSc.ScalarType(v))``; unchanged in 0.9)."""
    from petsc4py import PETSc

    return dolfinx.fem.Constant(mesh, PETSc.ScalarType(float(value)))

def create_mesh_from_arrays(comm, cells: np.ndarray, points: np.ndarray, cell: str):
    """2D mesh of straight-sided (degree-1) ``cell`` ("triangle" or "quadrilateral") from arrays.

    ``cells`` (num_cells, 3 or 4) vertex indices (quadrilaterals in dolfinx's tensor order
    (0,0), (1,0), (0,1), (1,1)); ``points`` (num_points, 2). Every rank passes the full arrays when
    ``comm`` is COMM_SELF.
    """
    domain = ufl.Mesh(ufl.VectorElement("Lagrange", cell, 1, dim=2))
    return dolfinx.mesh.create_mesh(comm, np.asarray(cells, dtype=np.int64),
                                    np.asarray(points, dtype=np.float64), domain)


def tag_boundary_facets(mesh, markers: dict):
    """Facet MeshTags from ``{tag: callable(x) -> bool array}`` on boundary facets (x shape (3, n))."""
    fdim = mesh.topology.dim - 1
    mesh.topology.create_connectivity(fdim, mesh.topology.dim)
    idx, val = [], []
    for tag, marker in markers.items():
        facets = dolfinx.mesh.locate_entities_boundary(mesh, fdim, marker)
        idx.append(facets)
        val.append(np.full(facets.size, int(tag), dtype=np.int32))
    idx = np.concatenate(idx)
    val = np.concatenate(val)
    order = np.argsort(idx, kind="stable")
    idx, val = idx[order], val[order]
    keep = np.r_[True, idx[1:] != idx[:-1]]  # a facet belongs to one group (first wins)
    return dolfinx.mesh.meshtags(mesh, fdim, idx[keep].astype(np.int32), val[keep])


def tagged_facets(tags, value: int) -> np.ndarray:
    return tags.indices[tags.values == int(value)]


def vector_space(mesh, degree: int = 2, mixed: bool = False, components: int = 3):
    """Vector Lagrange space of ``degree`` with 3 components (the harmonic amplitudes (U, V, W) on
    the 2D meridian mesh, or the displacement on the 3D mesh; Q``degree`` on quadrilaterals and
    hexahedra; ``components = 2``: the axisymmetric (U, V)); with ``mixed`` also a scalar pressure of
    degree - 1 (Taylor--Hood)."""
    cell = mesh.ufl_cell()
    ve = ufl.VectorElement("Lagrange", cell, degree, dim=components)
    if not mixed:
        return dolfinx.fem.FunctionSpace(mesh, ve)
    pe = ufl.FiniteElement("Lagrange", cell, degree - 1)
    return dolfinx.fem.FunctionSpace(mesh, ufl.MixedElement([ve, pe]))


def displacement_subspace(space, mixed: bool, component: int):
    """The scalar subspace of displacement ``component`` (0 = U, 1 = V, 2 = W)."""
    return space.sub(0).sub(component) if mixed else space.sub(component)


def component_dofs(space, mixed: bool, component: int, facets, fdim: int = 1):
    """Dofs of one displacement component on ``facets`` and their (x, r) coordinates.

    Returns
    -------
    (dofs, coords) : ndarray of int (indices into the full space's dof vector), ndarray (n, 2)
    """
    sub = displacement_subspace(space, mixed, component)
    collapsed, _ = sub.collapse()
    pairs = dolfinx.fem.locate_dofs_topological((sub, collapsed), fdim, np.asarray(facets, dtype=np.int32))
    parent, local = (np.asarray(p, dtype=np.int64) for p in pairs)  # 0.5: [parent dofs, collapsed dofs]
    coords = collapsed.tabulate_dof_coordinates()[local, :2]
    return parent, coords


def all_component_dofs(space, mixed: bool, component: int):
    """Every dof of one displacement component and its (x, r) coordinates."""
    sub = displacement_subspace(space, mixed, component)
    collapsed, parent = sub.collapse()
    coords = collapsed.tabulate_dof_coordinates()[:, :2]
    return np.asarray(parent, dtype=np.int64), coords


def trial_test(space):
    return ufl.TrialFunction(space), ufl.TestFunction(space)


def split_mixed(u, mixed: bool):
    """``(displacement, pressure)`` of a trial/test function (pressure None without ``mixed``)."""
    if mixed:
        return ufl.split(u)
    return u, None


def spatial_coordinate(mesh):
    return ufl.SpatialCoordinate(mesh)


def measure_dx(mesh, quadrature_degree: int):
    return ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": int(quadrature_degree)})


def assemble_csr(bilinear_form):
    """Assemble a UFL bilinear form (no boundary conditions) to a scipy CSR matrix (serial)."""
    import scipy.sparse as sp

    a = dolfinx.fem.petsc.assemble_matrix(dolfinx.fem.form(bilinear_form))
    a.assemble()
    indptr, indices, data = a.getValuesCSR()
    out = sp.csr_matrix((data, indices, indptr), shape=a.getSize())
    a.destroy()
    return out


def interpolate_displacement(space, mixed: bool, fn) -> np.ndarray:
    """Dof vector of ``space`` with the displacement interpolated from ``fn(x) -> (3, n)`` (x: (3, n)
    points) and zero pressure."""
    f = dolfinx.fem.Function(space)
    if mixed:
        f.sub(0).interpolate(fn)
    else:
        f.interpolate(fn)
    return f.x.array.copy()


def tag_cells(mesh, marker, value: int = 1, other: int = 0):
    """Cell MeshTags: ``value`` where ``marker(midpoints)`` (midpoints shape (3, n)) holds, else
    ``other`` (0.5: ``dolfinx.mesh.compute_midpoints`` + ``meshtags``; unchanged in 0.9)."""
    tdim = mesh.topology.dim
    n_cells = mesh.topology.index_map(tdim).size_local
    cells = np.arange(n_cells, dtype=np.int32)
    midpoints = dolfinx.mesh.compute_midpoints(mesh, tdim, cells)
    values = np.where(marker(midpoints.T), int(value), int(other)).astype(np.int32)
    return dolfinx.mesh.meshtags(mesh, tdim, cells, values)


def measure_dx_tagged(mesh, quadrature_degree: int, cell_tags):
    """``dx`` whose ``dx(tag)`` integrates over the cells of one tag."""
    return ufl.Measure("dx", domain=mesh, subdomain_data=cell_tags,
                       metadata={"quadrature_degree": int(quadrature_degree)})
