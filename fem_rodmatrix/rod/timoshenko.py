r"""Shear-deformable (Timoshenko) rod, interdependent interpolation element, dimensionless.

Units as :mod:`.beam` (docs/theory.md section 4.1): ``x = X / L`` in [0, 1], ``w = W / L``, bending
stiffness 1 (stiffness in units of ``E_r I_r / L^3``), eigenvalue ``lambda = pi^2 f``. The section
rotation ``psi`` is an angle; the shear strain is ``gamma = w' - psi`` (``psi = w'`` without shear).
The shear flexibility is the one number

.. math:: \varphi = \frac{E_r I_r}{\kappa G_r A L^2} = \frac{1 + \nu_r}{2 \kappa} \Big(\frac{a}{L}\Big)^2
          \quad \text{(solid circle, } E_r / G_r = 2 (1 + \nu_r),\ I_r / A = a^2 / 4),

``phi_total`` below (the whole rod's; an element of length ``h`` has ``mu = phi_total / h^2``). The
shear correction factor is Cowper's (1966, J. Appl. Mech. 33, 335, table 1) for a solid circle,
``kappa = 6 (1 + nu) / (7 + 6 nu)`` (0.886 at nu = 0.3), so ``phi_total = (7 + 6 nu) / 12 (a / L)^2``.
Cowper's factor comes from the static 3D (Saint-Venant) solution of a bar bent by a shear force,
which is the loading of buckling; Timoshenko's/Hutchinson's ``6 (1 + nu)^2 / (7 + 12 nu + 4 nu^2)``
(0.925 at nu = 0.3) is fitted to dynamics. The 4 % difference in ``phi`` moves a shear shift of
``f`` by 4 % of itself (1.2e-4 of ``f`` at L / a = 100, bare clamped; 4e-4 on issue 14's
foundation case, docs/rod_theory.md section 3).

Energy (one lateral plane): ``U = 1/2 int psi'^2 + 1/(2 phi) int (w' - psi)^2 - lambda/2 K_G``.

Element (Reddy 1997, CMAME 149, 113; Friedman & Kosmatka 1993, Comput. Struct. 47, 473): ``w``
cubic and ``psi`` quadratic, tied so that they solve the homogeneous static Timoshenko equations
exactly (constant shear force ``Q = gamma / phi = -psi''``, ``psi = w' + phi w'''``). Its stiffness
is the exact Timoshenko stiffness (Przemieniecki 1968, eq 5.121), free of shear locking, and at
``phi_total = 0`` it is the Hermite cubic Euler--Bernoulli element of :mod:`.beam` exactly. Inside
this space ``gamma = -phi w'''``, so the shear energy is evaluated as ``phi int w''' v'''``: no
division by ``phi``.

Dofs: two per node, ``[w_0, psi_0, w_1, psi_1, ...]``, the layout of :class:`.beam.HermiteBeam`
with the slope replaced by the section rotation. End conditions: ``pinned`` fixes ``w`` (``psi`` is
free; ``psi' = 0`` natural), ``clamped`` fixes ``w = psi = 0`` (the section, not the axis tangent,
is held; the axis may still tilt by the shear strain).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..errors import (ParameterError, require_integer_at_least, require_nonnegative,
                      require_open_interval, require_positive)
from .beam import _GAUSS_POINTS, _GAUSS_WEIGHTS, HermiteBeam


def cowper_shear_factor_circle(poisson_ratio) -> float:
    """Shear correction factor of a solid circle, Cowper (1966): ``6 (1 + nu) / (7 + 6 nu)``."""
    nu = require_open_interval("rod Poisson ratio", poisson_ratio, -1.0, 0.5 + 1e-12)
    return 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)


def phi_total_solid_circle(length_m, radius_m, poisson_ratio, shear_factor=None) -> float:
    """``E_r I_r / (kappa G_r A L^2) = (1 + nu) a^2 / (2 kappa L^2)`` for a solid circular rod.

    ``shear_factor`` defaults to :func:`cowper_shear_factor_circle`. Independent of ``E_r``.
    """
    length = require_positive("rod length_m", length_m)
    radius = require_positive("rod radius_m", radius_m)
    nu = require_open_interval("rod Poisson ratio", poisson_ratio, -1.0, 0.5 + 1e-12)
    kappa = cowper_shear_factor_circle(nu) if shear_factor is None else require_positive(
        "shear factor", shear_factor)
    return (1.0 + nu) / (2.0 * kappa) * (radius / length) ** 2


def iie_coefficients(mu) -> tuple[np.ndarray, np.ndarray]:
    """Monomial coefficients of the element's ``w(xi)`` and ``h psi(xi)``, xi in [0, 1].

    For the scaled element dofs ``d = [w_l, h psi_l, w_r, h psi_r]`` (h the element length,
    ``mu = phi / h^2``): ``w = sum_i (C_w d)_i xi^i`` (cubic), ``h psi = sum_i (C_p d)_i xi^i``
    (quadratic); ``h psi = dw/dxi + 6 mu c_3`` (derivation in docs/rod_theory.md section 1).
    """
    c3 = np.array([2.0, 1.0, -2.0, 1.0]) / (1.0 + 12.0 * mu)
    c2 = np.array([-1.0, -1.0, 1.0, 0.0]) + (6.0 * mu - 1.0) * c3
    c1 = np.array([0.0, 1.0, 0.0, 0.0]) - 6.0 * mu * c3
    c0 = np.array([1.0, 0.0, 0.0, 0.0])
    cw = np.stack([c0, c1, c2, c3])
    cp = np.stack([c1 + 6.0 * mu * c3, 2.0 * c2, 3.0 * c3, np.zeros(4)])
    return cw, cp


def iie_basis(xi, h, phi, field: str = "w", derivative: int = 0) -> np.ndarray:
    """Shape functions (n_points, 4) of ``w`` or ``psi`` (or their x derivatives) on one element.

    Columns: element dofs ``[w_l, psi_l, w_r, psi_r]``; ``w`` derivatives 0..3, ``psi`` 0..2.
    """
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    cw, cp = iie_coefficients(phi / h**2)
    if field == "w":
        coef, top = cw, 3
    elif field == "psi":
        coef, top = cp / h, 2
    else:
        raise ParameterError("field", field, "'w' or 'psi'")
    if derivative not in range(top + 1):
        raise ParameterError("derivative", derivative, f"0 to {top} for {field}")
    poly = np.polynomial.polynomial
    rows = [poly.polyval(xi, poly.polyder(coef[:, j], derivative)) for j in range(4)]
    n = np.stack(rows, axis=-1) / h**derivative
    return n * np.array([1.0, h, 1.0, h])  # back from h psi to psi dofs


class TimoshenkoBeam(HermiteBeam):
    r"""Timoshenko rod on ``0 = x_0 < ... < x_N = 1``, shear flexibility ``phi_total``.

    Parameters
    ----------
    nodes : array_like
        As :class:`.beam.HermiteBeam`.
    phi_total : float
        ``E_r I_r / (kappa G_r A L^2)`` >= 0 (:func:`phi_total_solid_circle`); 0 is Euler--Bernoulli.
    radius : float, optional
        ``a / L``; needed only for the section term of :meth:`geometric_stiffness`.

    Inherited unchanged (they only use the ``w`` field, through :meth:`_assemble` and
    :meth:`interpolation_matrix`): ``mass``, ``foundation``, ``point_springs``,
    ``gauss_spring_layout`` (4 Gauss points are exact: ``w`` is cubic), ``constrained_dofs``,
    ``free_dofs``, ``locate``, ``evaluate``, ``quadrature``. NB: an instance is a ``HermiteBeam``, but
    its second nodal dof is ``psi``, not ``w'``: a caller that ties ``-a w'`` must use
    :meth:`section_rotation_matrix` instead.
    """

    #: no K_G on psi without the section term, only semi-definite with it: eigensolves take the
    #: inverted pencil (:func:`fem_rodmatrix.solve.eigen.inverted_buckling_modes`)
    kg_singular = True

    def __init__(self, nodes, phi_total, radius=None):
        super().__init__(nodes)
        self.phi_total = require_nonnegative("phi_total", phi_total)
        self.radius = None if radius is None else require_positive("rod radius / length", radius)

    @classmethod
    def uniform(cls, n_elements: int, phi_total=0.0, radius=None) -> "TimoshenkoBeam":
        n = require_integer_at_least("rod elements", n_elements, 1)
        return cls(np.linspace(0.0, 1.0, n + 1), phi_total, radius)

    @classmethod
    def solid_circle(cls, nodes, length_m, radius_m, poisson_ratio, shear_factor=None):
        """Rod of a solid circular section: ``phi_total`` and ``radius = a / L`` from SI values."""
        phi = phi_total_solid_circle(length_m, radius_m, poisson_ratio, shear_factor)
        return cls(nodes, phi, radius_m / length_m)

    # -- assembly ----------------------------------------------------------------------------
    def _assemble_field(self, field: str, derivative: int, coefficient=None) -> sp.csr_matrix:
        rows, cols, vals = [], [], []
        for e in range(self.n_elements):
            x0, h = self.nodes[e], self.nodes[e + 1] - self.nodes[e]
            n = iie_basis(_GAUSS_POINTS, h, self.phi_total, field, derivative)
            wq = _GAUSS_WEIGHTS * h
            if coefficient is not None:
                wq = wq * np.broadcast_to(coefficient(x0 + h * _GAUSS_POINTS), wq.shape)
            d = self.element_dofs(e)
            rows.append(np.repeat(d, 4))
            cols.append(np.tile(d, 4))
            vals.append((n.T @ (wq[:, None] * n)).ravel())
        m = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                          shape=(self.ndofs, self.ndofs))
        return m.tocsr()

    def _assemble(self, derivative: int, coefficient=None) -> sp.csr_matrix:
        """``int c N_i^(d) N_j^(d)`` of the ``w`` field (used by the inherited mass/foundation)."""
        return self._assemble_field("w", derivative, coefficient)

    def stiffness(self) -> sp.csr_matrix:
        """Bending + shear: ``int psi'_i psi'_j + phi int w'''_i w'''_j`` (= ``(1/phi) int gamma gamma``)."""
        def build():
            k = self._assemble_field("psi", 1)
            return k + self.phi_total * self._assemble_field("w", 3) if self.phi_total else k
        return self.cached("K_rod", build).copy()

    def geometric_stiffness(self, section_term: bool = False) -> sp.csr_matrix:
        r"""Unit compressive force: ``int w'_i w'_j`` (Engesser), plus ``(a^2/4) int psi'_i psi'_j``
        if ``section_term`` (the axial stress acting on the tilting section: with ``u_x = -y psi``
        the stress ``-P / A`` works on ``1/2 (u_x,x^2 + u_y,x^2)``, ``int y^2 dA / A = a^2 / 4``).
        """
        kg = self.cached("K_G", lambda: self._assemble_field("w", 1)).copy()
        if not section_term:
            return kg
        if self.radius is None:
            raise ParameterError("rod radius / length", None, "> 0 (needed by the section term)")
        kp = self.cached("K_G_psi", lambda: self._assemble_field("psi", 1))
        return kg + (self.radius**2 / 4.0) * kp

    # -- evaluation --------------------------------------------------------------------------
    def _field_matrix(self, x, field: str, derivative: int) -> sp.csr_matrix:
        return self.basis_matrix(x, lambda xi, h: iie_basis(xi, h, self.phi_total, field, derivative))

    def interpolation_matrix(self, x, derivative: int = 0) -> sp.csr_matrix:
        """``(P q)_i = w^(derivative)(x_i)``, derivative 0..3 (w only; see section_rotation_matrix)."""
        return self._field_matrix(x, "w", derivative)

    def section_rotation_matrix(self, x, derivative: int = 0) -> sp.csr_matrix:
        """``(P q)_i = psi^(derivative)(x_i)``: the surface tie uses ``U = -a psi`` (not ``-a w'``)."""
        return self._field_matrix(x, "psi", derivative)

    def interpolate(self, w, psi) -> np.ndarray:
        """Nodal dofs of a deflection ``w(x)`` and section rotation ``psi(x)`` (callables of x / L)."""
        return super().interpolate(w, psi)

    def sine_dofs(self, n: int, rotation_factor=None) -> np.ndarray:
        """``w = sin(n pi x)``, ``psi = c n pi cos(n pi x)``: the pinned mode of n half-waves.

        ``c`` defaults to ``1 / (1 + phi n^2 pi^2)``, the exact rotation of the bare rod and of the
        rod on a Winkler bed acting on ``w`` with the Engesser K_G (docs/rod_theory.md section 2).
        """
        n = require_integer_at_least("n", n, 1)
        q = n * np.pi
        c = 1.0 / (1.0 + self.phi_total * q**2) if rotation_factor is None else float(rotation_factor)
        return self.interpolate(lambda x: np.sin(q * x), lambda x: c * q * np.cos(q * x))


def dense_forces(stiffness, geometric, n_modes: int) -> tuple[np.ndarray, np.ndarray]:
    """Lowest ``n_modes`` forces ``f = lambda / pi^2`` and vectors of ``K q = lambda K_G q``.

    The Timoshenko ``K_G`` is singular (no entry on ``psi`` without the section term), so this solves
    the inverted pencil ``K_G q = (1 / lambda) K q`` (``K`` SPD on the free dofs) and keeps the
    largest ``1 / lambda``. Dense; for the bare rod and Winkler checks.
    """
    n_modes = require_integer_at_least("modes", n_modes, 1)
    k = np.asarray(stiffness.toarray() if sp.issparse(stiffness) else stiffness, dtype=float)
    g = np.asarray(geometric.toarray() if sp.issparse(geometric) else geometric, dtype=float)
    m = min(n_modes, k.shape[0])
    mu, vec = sla.eigh(0.5 * (g + g.T), 0.5 * (k + k.T), subset_by_index=[k.shape[0] - m, k.shape[0] - 1])
    order = np.argsort(-mu)
    return 1.0 / (np.pi**2 * mu[order]), vec[:, order]
