"""Every dolfinx-version-specific call of the 3D solid model (written for dolfinx 0.5.2).

Kept apart from :mod:`fem_rodmatrix.dolfinx_compat.fem` (the harmonic model's calls, 2D and serial):
the 3D model is distributed, so it needs owned/ghost dof ranges, global PETSc indices and the
assembled PETSc matrix itself, not a scipy copy.

Porting notes for dolfinx >= 0.9 (the only places to change):

- elements: 0.5 ``ufl.VectorElement`` / ``ufl.FiniteElement`` / ``ufl.MixedElement`` with
  ``dolfinx.fem.FunctionSpace(mesh, element)``; 0.9 ``basix.ufl.element(..., shape=(3,))``,
  ``basix.ufl.mixed_element`` and ``dolfinx.fem.functionspace``.
- ``locate_dofs_topological((sub, collapsed), dim, entities)`` returns ``[parent, collapsed]`` dofs
  in both; the parent dofs of a blocked space are unrolled (``block * bs + component``).
- ``assemble_petsc``: ``dolfinx.fem.petsc.assemble_matrix(dolfinx.fem.form(a))`` in 0.5 and 0.9.
- ``index_map.local_range`` / ``size_local`` / ``num_ghosts``: unchanged.
- ``write_vtk_functions``: ``dolfinx.io.VTKFile(comm, path, "w").write_function(fs, t)``; 0.9 keeps
  VTKFile (``VTXWriter`` is the faster alternative for P2).
- mesh entities: ``topology.create_connectivity`` unchanged.
"""

from __future__ import annotations

import numpy as np

import dolfinx
import dolfinx.fem
import dolfinx.fem.petsc
import dolfinx.io
import ufl

from .fem import vector_space as solid_space  # noqa: F401  (one Taylor-Hood builder for both models)

DOLFINX_VERSION = dolfinx.__version__


def displacement_subspace(space, mixed: bool, component: int | None = None):
    """The displacement (vector) subspace, or one scalar component of it (0 = x, 1 = y, 2 = z)."""
    sub = space.sub(0) if mixed else space
    return sub if component is None else sub.sub(component)


def owned_dof_count(space) -> int:
    """Scalar dofs owned by this rank (= local rows of the assembled PETSc matrix)."""
    im = space.dofmap.index_map
    return im.size_local * space.dofmap.index_map_bs


def owned_global_offset(space) -> int:
    """Global (PETSc) index of this rank's first owned scalar dof."""
    im = space.dofmap.index_map
    return im.local_range[0] * space.dofmap.index_map_bs


def global_dof_count(space) -> int:
    im = space.dofmap.index_map
    return im.size_global * space.dofmap.index_map_bs


def component_dofs(space, mixed: bool, component: int, dim: int | None = None, entities=None):
    """Owned dofs of one displacement component, with their coordinates.

    Parameters
    ----------
    dim, entities
        Mesh entities (dimension and local indices) whose closure dofs are wanted (e.g. facets of a
        tag, the axis edges); ``None``: every dof of the component.

    Returns
    -------
    (local, coords) : ndarray of int64 (owned local scalar dofs of the full space, i.e. local rows),
    ndarray (n, 3) of their coordinates (x / L).
    """
    sub = displacement_subspace(space, mixed, component)
    collapsed, parent_map = sub.collapse()
    coords_all = collapsed.tabulate_dof_coordinates()
    if entities is None:
        parent = np.asarray(parent_map, dtype=np.int64)
        local = np.arange(parent.size)
    else:
        mesh = space.mesh
        mesh.topology.create_connectivity(dim, mesh.topology.dim)
        pairs = dolfinx.fem.locate_dofs_topological((sub, collapsed), dim,
                                                     np.asarray(entities, dtype=np.int32))
        parent, local = (np.asarray(p, dtype=np.int64) for p in pairs)
    owned = parent < owned_dof_count(space)
    parent, local = parent[owned], local[owned]
    order = np.argsort(parent)
    return parent[order], np.asarray(coords_all[local[order]], dtype=float)


def pressure_dofs(space):
    """Owned dofs of the mixed space's pressure (local rows of the assembled matrix) with their
    coordinates (x / L), as :func:`component_dofs` gives them for a displacement component."""
    sub = space.sub(1)
    collapsed, parent_map = sub.collapse()
    parent = np.asarray(parent_map, dtype=np.int64)
    coords = collapsed.tabulate_dof_coordinates()
    owned = parent < owned_dof_count(space)
    order = np.argsort(parent[owned])
    return parent[owned][order], np.asarray(coords[np.flatnonzero(owned)[order]], dtype=float)


def elasticity_form(space, nu: float, mixed: bool, quadrature_degree: int):
    r"""Bilinear form of the matrix at unit Young's modulus (dimensionless, E_m = eta factored out).

    Displacement: ``int 2 mu eps(u):eps(v) + lam div u div v``; mixed (Taylor--Hood):
    ``int 2 mu eps(u):eps(v) + p div v + q div u - p q / lam`` (eliminating p = lam div u gives the
    displacement form back), with ``mu = 1 / (2 (1 + nu))``, ``lam = nu / ((1 + nu)(1 - 2 nu))`` as
    constants of the form (one JIT-compiled form for every nu).
    """
    from .fem import constant

    mesh = space.mesh
    mu = constant(mesh, 1.0 / (2.0 * (1.0 + nu)))
    lam = constant(mesh, nu / ((1.0 + nu) * (1.0 - 2.0 * nu)))
    dx = ufl.Measure("dx", domain=mesh, metadata={"quadrature_degree": int(quadrature_degree)})
    trial, test = ufl.TrialFunction(space), ufl.TestFunction(space)
    if mixed:
        u, p = ufl.split(trial)
        v, q = ufl.split(test)
    else:
        u, v = trial, test

    def eps(w):
        return ufl.sym(ufl.grad(w))

    if mixed:
        density = 2 * mu * ufl.inner(eps(u), eps(v)) + p * ufl.div(v) + q * ufl.div(u) - p * q / lam
    else:
        density = 2 * mu * ufl.inner(eps(u), eps(v)) + lam * ufl.div(u) * ufl.div(v)
    return density * dx


def assemble_petsc(bilinear_form):
    """Assemble a UFL bilinear form (no boundary conditions) to a distributed PETSc AIJ matrix."""
    a = dolfinx.fem.petsc.assemble_matrix(dolfinx.fem.form(bilinear_form))
    a.assemble()
    return a


def displacement_function(space, mixed: bool, values_owned: np.ndarray, name: str = "u"):
    """A displacement Function (collapsed from the mixed space if needed) from the owned dof values of
    ``space`` (local ordering), ghosts updated. Returns a Function on the displacement space."""
    from petsc4py import PETSc

    full = dolfinx.fem.Function(space)
    n = owned_dof_count(space)
    full.x.array[:n] = values_owned
    full.x.scatter_forward()
    if not mixed:
        full.name = name
        return full
    u = full.sub(0).collapse()
    u.name = name
    del PETSc
    return u


def write_vtk_functions(path, comm, functions) -> None:
    """Write Functions (P2/Q2 displacement, full resolution) to one VTK (.pvd) series, one step each."""
    with dolfinx.io.VTKFile(comm, str(path), "w") as vtk:
        for i, f in enumerate(functions):
            vtk.write_function(f, float(i))
