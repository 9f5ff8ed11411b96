r"""The static pre-stress of a short rod (issue 16): the axisymmetric (n = 0) problem of the matrix
compressed by its platens, the rod's axial stress ``sigma_xx(r, x)`` and force ``N(x)``.

Meridian ``0 <= r <= R``, ``0 <= x <= L_m`` (lengths / L, L the rod's length), displacement
``u_x = U(x, r)``, ``u_r = V(x, r)``, strains of :func:`fem_rodmatrix.fem.axisym_axial.axial_strain`,
energy ``a(u, u) / 2``, ``a(u, v) = 2 pi int [2 mu eps(u):eps(v) + lam tr eps(u) tr eps(v)] r dr dx``
with the rod's ``(E_r, nu_r)`` on its cells (``r < a``, ``x0 < x < x1``) and the matrix's ``(eta, nu_m)``
elsewhere (also ``r < a`` beyond the rod's ends). One field from the axis out: the rod is bonded, its
end faces included.

Load: a unit applied compressive strain, displacement-controlled by the platens: ``U = 0`` at x = 0
and ``U = -L_m`` at x = L_m (over the whole end face, rod included when it reaches it). The platens
are the ``matrix_ends`` of :mod:`fem_rodmatrix.fem.axisym_axial`: ``sliding`` (frictionless: V free)
or ``glued`` (V = 0); the outer surface ``sleeve`` (V = 0), ``free``, or ``fixed``: bonded to a rigid
tube that shortens with the platens, ``U = -x``, ``V = 0`` at r = R (the matrix there moves with the
applied strain: Cox's boundary condition, :mod:`fem_rodmatrix.analytic.shear_lag`; for the buckling
perturbation it is the ``fixed`` of the other models, all held). On the axis V = 0 (regular).
Everything is linear in the applied strain eps: the fields here are per unit eps.

The rod's axial force ``N(x) = 2 pi int_0^a sigma_xx r dr`` is the L2 projection of the stress
resultant on the 1D Lagrange space of the axial dofs of the rod (the Q_k basis is a tensor product, so
the sum of ``int sigma_xx phi_ij r`` over the radial index j is ``int N(x) l_i(x) dx``): solved with
the 1D mass matrix of the same degree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .axisym_solid import MATRIX_CELLS, ROD_CELLS

_AXIS, _X0, _XL, _OUTER = 1, 2, 3, 4
U_, V_ = 0, 1
#: platens the compression is defined for (free matrix ends compress nothing); every outer surface
STATIC_MATRIX_ENDS = ("sliding", "glued")
STATIC_OUTER = ("sleeve", "free", "fixed")


@dataclass(frozen=True)
class StaticPrestress:
    """The n = 0 solution per unit applied strain at one eta: the dof vector ``u`` (U, V), the rod's
    axial stations ``x`` (lengths / L) and ``N(x)`` there (units E_r I_r / L^2 per unit strain,
    compressive positive), the platen force (same units) and the relative residual of the solve."""

    u: np.ndarray
    x: np.ndarray
    force: np.ndarray
    platen_force: float
    residual: float
    slip: float = float("nan")

    def surface_shear_strain(self, a_over_l: float, r_over_l: float, strain: float) -> float:
        """Cox's estimate of the matrix shear strain at the rod's surface at applied strain ``strain``:
        ``gamma(a) = slip / (a ln(R / a))`` with the largest axial displacement of the axis relative to
        the outer surface (the linear model needs it << 1; docs/short_rods.md)."""
        return abs(strain) * self.slip / (a_over_l * np.log(r_over_l / a_over_l))


def rod_stress_xx(w, r, youngs: float, nu: float):
    """``sigma_xx = 2 mu eps_xx + lam tr eps`` of the axisymmetric displacement w = (U, V), UFL."""
    from .axisym import lame_parameters

    mu, lam = lame_parameters(nu, youngs)
    return 2.0 * mu * w[0].dx(0) + lam * (w[0].dx(0) + w[1].dx(1) + w[1] / r)


class StaticProblem:
    """The n = 0 problem of a short-rod scene, assembled once (``solve(eta)`` per matrix modulus).

    ``disc``: the :class:`~fem_rodmatrix.fem.axisym_short.ShortRodHarmonic` being built (its mesh,
    cell tags, degree, rod modulus, matrix length and rod span)."""

    def __init__(self, disc, matrix_ends: str, outer: str):
        from ..dolfinx_compat import fem as fem_compat
        from ..errors import require_choice
        from .axisym import meridian_energy_form
        from .axisym_axial import axial_strain

        require_choice("matrix_ends", matrix_ends, STATIC_MATRIX_ENDS)
        require_choice("outer", outer, STATIC_OUTER)
        self.disc, g, deg = disc, disc.geometry, disc.mesh_spec.degree
        self.space = fem_compat.vector_space(disc.mesh, deg, False, components=2)
        self.dx = fem_compat.measure_dx_tagged(disc.mesh, 2 * deg + 2, disc.cell_tags)

        def energy(nu: float, tag: int):
            return fem_compat.assemble_csr(meridian_energy_form(self.space, nu, False, self.dx(tag), axial_strain,
                                                                2 * np.pi))

        self.k_rod = disc.rod_modulus * energy(g.rod.poisson, ROD_CELLS)
        self.k_matrix = energy(g.matrix.poisson, MATRIX_CELLS)
        self.held, self.values = self._platen_conditions(fem_compat, matrix_ends, outer)
        self.stations, self.moments = self._force_moments(fem_compat)

    def _platen_conditions(self, fem_compat, matrix_ends: str, outer: str):
        """Held dofs and their values: U = 0 / -L_m on the platens, V = 0 on the axis, on glued
        platens and on a sleeve or fixed outer surface, U = -x on a fixed one."""
        disc = self.disc
        tol, length, r_out = 1e-10, disc.matrix_length, disc.geometry.r_over_l
        markers = {_AXIS: lambda p: np.abs(p[1]) < tol, _X0: lambda p: np.abs(p[0]) < tol,
                   _XL: lambda p: np.abs(p[0] - length) < tol * max(1.0, length),
                   _OUTER: lambda p: np.abs(p[1] - r_out) < tol * r_out}
        facets = fem_compat.tag_boundary_facets(disc.mesh, markers)

        def dofs(group, c):
            return fem_compat.component_dofs(self.space, False, c, fem_compat.tagged_facets(facets, group))

        held = {int(d): 0.0 for d in dofs(_AXIS, V_)[0]}
        if outer in ("sleeve", "fixed"):
            held.update({int(d): 0.0 for d in dofs(_OUTER, V_)[0]})
        if outer == "fixed":  # bonded to a rigid tube that the platens shorten with them: U = -x
            d, xy = dofs(_OUTER, U_)
            held.update({int(k): -float(x) for k, x in zip(d, xy[:, 0])})
        for group, value in ((_X0, 0.0), (_XL, -length)):
            if matrix_ends == "glued":
                held.update({int(d): 0.0 for d in dofs(group, V_)[0]})
            held.update({int(d): value for d in dofs(group, U_)[0]})
        self.platen_dofs = np.setdiff1d(dofs(_XL, U_)[0], dofs(_OUTER, U_)[0] if outer == "fixed" else [])
        self.slip_pairs = _paired_by_x(dofs(_AXIS, U_), dofs(_OUTER, U_))
        keys = np.array(sorted(held), dtype=np.int64)
        return keys, np.array([held[int(d)] for d in keys])

    def _force_moments(self, fem_compat) -> tuple[np.ndarray, sp.csr_matrix]:
        """(stations x in the rod, C) with ``C u = int N(x) l_i(x) dx`` per station (module
        docstring; compressive positive)."""
        disc = self.disc
        scalar = fem_compat.vector_space(disc.mesh, disc.mesh_spec.degree, False, components=1)
        w = fem_compat.trial_test(self.space)[0]
        z = fem_compat.trial_test(scalar)[1]
        r = fem_compat.spatial_coordinate(disc.mesh)[1]
        sigma = rod_stress_xx(w, r, disc.rod_modulus, disc.geometry.rod.poisson)
        b = fem_compat.assemble_csr(-2 * np.pi * sigma * z[0] * r * self.dx(ROD_CELLS))
        dofs, xy = fem_compat.all_component_dofs(scalar, False, 0)
        keys = np.round(xy[:, 0] * 1e10).astype(np.int64)
        stations, inverse = np.unique(keys, return_inverse=True)
        x = np.array([xy[np.flatnonzero(inverse == k)[0], 0] for k in range(stations.size)])
        x0, x1 = disc.rod_span
        inside = np.flatnonzero((x >= x0 - 1e-9) & (x <= x1 + 1e-9))
        pick = sp.csr_matrix((np.ones(dofs.size), (inverse, dofs)), shape=(stations.size, b.shape[0]))
        return x[inside], (pick @ b).tocsr()[inside]

    def solve(self, eta: float) -> StaticPrestress:
        """The compression at matrix modulus ``eta`` (units E_r I_r / L^4) per unit applied strain."""
        from scipy.sparse.linalg import norm as sparse_norm

        k = (self.k_rod + float(eta) * self.k_matrix).tocsr()
        u = _solve_dirichlet(k, self.held, self.values)
        ku = k @ u
        platen = float(-np.sum(ku[self.platen_dofs]))
        ku[self.held] = 0.0
        residual = float(np.linalg.norm(ku) / (sparse_norm(k, 1) * np.linalg.norm(u)))
        force = _solve_1d_mass(self.stations, self.moments @ u, self.disc.mesh_spec.degree)
        axis, outer = self.slip_pairs
        slip = float(np.max(np.abs(u[axis] - u[outer])))
        return StaticPrestress(u, self.stations, force, platen, residual, slip)


def _paired_by_x(first, second) -> tuple[np.ndarray, np.ndarray]:
    """The dofs of two boundary lines (dofs, coordinates) paired by their x (the tensor mesh gives both
    the same axial stations)."""
    (d1, x1), (d2, x2) = first, second
    o1, o2 = np.argsort(x1[:, 0], kind="stable"), np.argsort(x2[:, 0], kind="stable")
    if d1.size != d2.size or not np.allclose(x1[o1, 0], x2[o2, 0], atol=1e-12):
        raise RuntimeError("axis and outer-surface dofs do not pair up")
    return d1[o1], d2[o2]


def _solve_dirichlet(k: sp.csr_matrix, held: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``u`` with ``u[held] = values`` and ``(K u)_free = 0`` (sparse LU; K_ff is SPD)."""
    from scipy.sparse.linalg import splu

    free = np.setdiff1d(np.arange(k.shape[0]), held)
    u = np.zeros(k.shape[0])
    u[held] = values
    rhs = -(k[free][:, held] @ values)
    u[free] = splu(k[free][:, free].tocsc()).solve(rhs)
    return u


def _solve_1d_mass(x: np.ndarray, moments: np.ndarray, degree: int) -> np.ndarray:
    """Nodal values n of the 1D Lagrange interpolant of ``degree`` on the stations ``x`` (elements of
    ``degree + 1`` consecutive stations) with ``M n = moments``, M its mass matrix (Gauss, exact)."""
    n_el = (x.size - 1) // degree
    if n_el * degree + 1 != x.size:
        raise RuntimeError(f"{x.size} axial stations do not make degree-{degree} elements")
    gauss, weights = np.polynomial.legendre.leggauss(degree + 2)
    m = np.zeros((x.size, x.size))
    for e in range(n_el):
        idx = np.arange(e * degree, e * degree + degree + 1)
        xe = x[idx]
        xq = 0.5 * (xe[0] + xe[-1]) + 0.5 * (xe[-1] - xe[0]) * gauss
        wq = 0.5 * (xe[-1] - xe[0]) * weights
        basis = np.array([np.prod([(xq - xe[k]) / (xe[j] - xe[k]) for k in range(degree + 1) if k != j], axis=0)
                          for j in range(degree + 1)])
        m[np.ix_(idx, idx)] += (basis * wq) @ basis.T
    return np.linalg.solve(m, moments)
