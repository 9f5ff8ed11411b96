r"""The matrix's response to the rod's axial slip: the axisymmetric (n = 0) harmonic on the meridian
mesh of the harmonic model, condensed onto the rod's nodal axial displacements.

Matrix displacement ``u_x = U(x, r)``, ``u_r = V(x, r)`` (no twist), strains ``e_xx = U_x``,
``e_rr = V_r``, ``e_tt = V / r``, ``2 e_xr = U_r + V_x``; energy ``a(u, u) / 2`` with
``a(u, v) = 2 pi int [2 mu eps(u):eps(v) + lam tr eps(u) tr eps(v)] r dr dx`` at unit Young's
modulus (mixed: the Taylor--Hood u-p form of :mod:`fem_rodmatrix.fem.axisym`). The rod's section
moves axially by the slip ``d(x)`` of its material point against the uniformly compressed matrix,
linear between the rod nodes, and not radially: on r = a, ``U = d``, ``V = 0``.

Boundary conditions of this perturbation (the compression itself is displacement-controlled):
matrix ends ``sliding``: held axially by the platens, free radially (``U = 0``; a slip
``sin(n pi x)`` is then an exact mode, :mod:`fem_rodmatrix.analytic.foundation_axial`); ``glued``:
``U = V = 0``; ``free``: none. Outer surface ``sleeve``: ``V = 0``; ``fixed``: ``U = V = 0``; ``free``:
none.

``S_a = K_rr - K_rf K_ff^{-1} K_fr`` (per unit eta, units E_r I_r / L^3 on slips in units of L):
the axial foundation energy of nodal slips d is ``eta d^T S_a d / 2``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ..mesh.groups import Group

U_, V_ = 0, 1
END_COMPONENTS = {"sliding": (U_,), "glued": (U_, V_), "free": ()}
OUTER_COMPONENTS = {"sleeve": (V_,), "fixed": (U_, V_), "free": ()}


def axial_strain(w, r):
    """Strain tensor (rows/cols x, r, theta) of the axisymmetric displacement (U, V), UFL."""
    import ufl

    exr = 0.5 * (w[0].dx(1) + w[1].dx(0))
    return ufl.as_matrix([[w[0].dx(0), exr, 0], [exr, w[1].dx(1), 0], [0, 0, w[1] / r]])


def axial_energy_form(space, nu: float, mixed: bool, quadrature_degree: int):
    """UFL bilinear form of the n = 0 harmonic at unit Young's modulus (theta integrated: 2 pi)."""
    from ..dolfinx_compat import fem as fem_compat
    from .axisym import meridian_energy_form

    dx = fem_compat.measure_dx(space.mesh, quadrature_degree)
    return meridian_energy_form(space, nu, mixed, dx, axial_strain, 2 * np.pi)


def hat_matrix(nodes: np.ndarray, x: np.ndarray) -> sp.csr_matrix:
    """``(len(x), len(nodes))``: linear interpolation of nodal values at the points x."""
    e = np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, nodes.size - 2)
    t = (x - nodes[e]) / (nodes[e + 1] - nodes[e])
    rows = np.repeat(np.arange(x.size), 2)
    cols = np.stack([e, e + 1], axis=1).ravel()
    vals = np.stack([1.0 - t, t], axis=1).ravel()
    return sp.csr_matrix((vals, (rows, cols)), shape=(x.size, nodes.size))


def axial_blocks(disc) -> tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray]:
    """``(K_ff, K_fr, K_rr)`` of the n = 0 problem on the mesh of a harmonic discretisation ``disc``
    (:class:`~fem_rodmatrix.fem.axisym.AxisymDiscretisation`), rod dofs = its beam's nodal slips."""
    from ..dolfinx_compat import fem as fem_compat

    g = disc.geometry
    space = fem_compat.vector_space(disc.mesh, disc.degree, disc.mixed, components=2)
    k1 = fem_compat.assemble_csr(axial_energy_form(space, g.matrix.poisson, disc.mixed, 2 * disc.degree + 2)).tocsr()
    dofs_on = {}
    for group in (Group.END_X0, Group.END_XL, Group.OUTER, Group.ROD_SURFACE):
        facets = fem_compat.tagged_facets(disc.facets, group)
        for c in (U_, V_):
            dofs_on[group, c] = fem_compat.component_dofs(space, disc.mixed, c, facets)
    tied, xy = dofs_on[Group.ROD_SURFACE, U_]
    tie = hat_matrix(np.asarray(disc.beam.nodes, dtype=float), xy[:, 0])
    held = [dofs_on[Group.ROD_SURFACE, V_][0]]
    for group, components in ((Group.END_X0, END_COMPONENTS[g.matrix_ends]),
                              (Group.END_XL, END_COMPONENTS[g.matrix_ends]), (Group.OUTER, OUTER_COMPONENTS[g.outer])):
        held += [dofs_on[group, c][0] for c in components]
    dirichlet = np.setdiff1d(np.unique(np.concatenate(held)), tied)
    mask = np.ones(k1.shape[0], dtype=bool)
    mask[tied] = False
    mask[dirichlet] = False
    free = np.flatnonzero(mask)
    k_f = k1[free]
    k_rr = (tie.T @ (k1[tied][:, tied] @ tie)).toarray()
    return k_f[:, free].tocsr(), (k_f[:, tied] @ tie).tocsr(), 0.5 * (k_rr + k_rr.T)


def axial_s1(prepared) -> np.ndarray:
    """``S_a`` per unit eta on the rod's N + 1 nodal slips, from a prepared harmonic model (its mesh,
    formulation and boundary conditions); one more factorisation of a meridian matrix of the same size."""
    from ..solve.condensation import Condensation

    k_ff, k_fr, k_rr = axial_blocks(prepared.discretisation)
    return Condensation(k_ff, k_fr, k_rr, factor="cholesky").S1
