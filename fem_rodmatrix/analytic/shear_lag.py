r"""Shear lag: the axial force in a rod embedded in a matrix cylinder that is compressed by its
platens (issue 16's short rod; the FE reference is :mod:`fem_rodmatrix.fem.axisym_short`).

Both forms below solve ``N'' = beta^2 (N - N_inf)`` on the rod ``x0 <= x <= x0 + l`` with stress-free
rod ends ``N(x0) = N(x0 + l) = 0``:

.. math:: N(x) = N_\infty \left(1 - \frac{\cosh \beta (x - x_c)}{\cosh (\beta l / 2)}\right),
          \qquad x_c = x_0 + l / 2.

**Cox (1952)** (H. L. Cox, Br. J. Appl. Phys. 3, 72-79): the matrix moves with the applied strain
at r = R and shears between r = a and R with ``tau(r) = tau_a a / r``, so the force transferred per
unit length is ``N' = H (u_m - u_r)`` with ``H = 2 pi G_m / ln(R / a)``, the rod is the only
compliant part, ``beta^2 = H / (E_r A)``, and far from the ends the rod takes the applied strain,
``N_inf = E_r A eps``. Its assumptions: the matrix around the rod is a displacement driver
(``E_m A_m >> E_r A``; it carries the load past the rod) and the shear field lives inside r = R.

**Two-phase (Nairn 1997)** (J. A. Nairn, Mech. Mater. 26, 63-80, eq. for beta with the axial-shear
term of the fibre): a finite cylinder whose outer surface carries no shear (``sleeve`` or ``free``),
the platen force P shared by the rod and the matrix annulus (``N + N_m = P``). Axial equilibrium of
the annulus with a uniform stress gradient gives ``tau(r) = tau_a (a / r)(R^2 - r^2) / (R^2 - a^2)``;
relative to the annulus's mean displacement,

.. math:: \frac{1}{\beta^2} = \frac{a^2 E_r E_x v_m}{2 (E_r v_f + E_x v_m)}
          \left[\frac{v_m}{4 G_r} + \frac{1}{2 G_m}\left(\frac{\ln(1 / v_f)}{v_m} - 1 - \frac{v_m}{2}\right)\right],

``v_f = a^2 / R^2``, ``v_m = 1 - v_f``, ``E_x`` the matrix's axial modulus (E_m for a free outer
surface, the confined ``E_m (1 - nu)/((1 + nu)(1 - 2 nu))`` in a sleeve), and
``N_inf = P E_r A / (E_r A + E_x A_m)``. P follows from the platens' shortening ``eps L_m``: the matrix
beyond the rod ends (length ``L_m - l``, area ``pi R^2``) and the annulus along the rod, strained by
``(P - N) / (E_x A_m)``, in series:

.. math:: \varepsilon L_m = \frac{P (L_m - l)}{E_x \pi R^2} + \frac{P l - \int N dx}{E_x A_m},\quad
          \int N dx = N_\infty \left(l - \frac{2}{\beta}\tanh\frac{\beta l}{2}\right).

As ``E_x A_m / (E_r A) -> infinity`` with ``R`` fixed it becomes Cox's form with Cox's
``H -> 2 pi G_m / (ln(R / a) - 3/4)`` (dilute): the two models differ in what "the matrix
displacement" is (at r = R, or the annulus's mean).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError, require_choice, require_positive


@dataclass(frozen=True)
class ShearLag:
    """One shear-lag solution: ``beta`` (1/length), ``n_inf`` (force per unit applied strain), the rod
    ``x0``, ``length``; lengths and moduli in any consistent units."""

    beta: float
    n_inf: float
    x0: float
    length: float

    def force(self, x) -> np.ndarray:
        """N(x) per unit applied strain (compressive positive), zero outside the rod."""
        x = np.asarray(x, dtype=float)
        xc = self.x0 + 0.5 * self.length
        arg = self.beta * (x - xc)
        half = 0.5 * self.beta * self.length
        shape = 1.0 - np.exp(np.abs(arg) - half) * (1.0 + np.exp(-2.0 * np.abs(arg))) / (1.0 + np.exp(-2.0 * half))
        inside = (x >= self.x0) & (x <= self.x0 + self.length)
        return np.where(inside, self.n_inf * shape, 0.0)

    @property
    def peak(self) -> float:
        """N at the rod's middle: ``N_inf (1 - 1 / cosh(beta l / 2))``."""
        return self.n_inf * (1.0 - 1.0 / math.cosh(min(0.5 * self.beta * self.length, 700.0)))


def _check(rod_modulus: float, a: float, matrix_modulus: float, nu_m: float, r_out: float) -> None:
    require_positive("rod_youngs_modulus", rod_modulus)
    require_positive("matrix_youngs_modulus", matrix_modulus)
    require_positive("rod_radius", a)
    if not -1.0 < nu_m < 0.5:
        raise ParameterError("matrix_poisson", nu_m, "in (-1, 0.5)")
    if not r_out > a:
        raise ParameterError("matrix_radius", r_out, f"> rod radius {a:g}")


def cox(rod_modulus: float, a: float, matrix_modulus: float, nu_m: float, r_out: float, x0: float,
        length: float) -> ShearLag:
    """Cox's shear lag: ``beta^2 = H / (E_r pi a^2)``, ``H = 2 pi G_m / ln(R / a)``, ``N_inf = E_r pi a^2``."""
    _check(rod_modulus, a, matrix_modulus, nu_m, r_out)
    g_m = matrix_modulus / (2.0 * (1.0 + nu_m))
    area = math.pi * a * a
    h = 2.0 * math.pi * g_m / math.log(r_out / a)
    return ShearLag(math.sqrt(h / (rod_modulus * area)), rod_modulus * area, x0, length)


def matrix_axial_modulus(matrix_modulus: float, nu_m: float, outer: str) -> float:
    """E_x: E_m (free outer surface: uniaxial stress) or the confined modulus (sleeve)."""
    require_choice("outer", outer, ("free", "sleeve"))
    if outer == "free":
        return matrix_modulus
    return matrix_modulus * (1.0 - nu_m) / ((1.0 + nu_m) * (1.0 - 2.0 * nu_m))


def two_phase(rod_modulus: float, nu_r: float, a: float, matrix_modulus: float, nu_m: float, r_out: float,
              x0: float, length: float, matrix_length: float, outer: str = "free") -> ShearLag:
    """Nairn's two-phase shear lag in the platen-compressed cylinder (module docstring)."""
    _check(rod_modulus, a, matrix_modulus, nu_m, r_out)
    v_f = (a / r_out) ** 2
    v_m = 1.0 - v_f
    e_x = matrix_axial_modulus(matrix_modulus, nu_m, outer)
    g_m, g_r = matrix_modulus / (2 * (1 + nu_m)), rod_modulus / (2 * (1 + nu_r))
    bracket = v_m / (4 * g_r) + (math.log(1 / v_f) / v_m - 1 - v_m / 2) / (2 * g_m)
    beta = math.sqrt(2 * (rod_modulus * v_f + e_x * v_m) / (a * a * rod_modulus * e_x * v_m * bracket))
    k_r, k_m = rod_modulus * math.pi * a * a, e_x * math.pi * (r_out ** 2 - a * a)
    share = k_r / (k_r + k_m)  # N_inf / P
    mean = length - 2.0 / beta * math.tanh(0.5 * beta * length)  # int N dx / N_inf
    per_p = (matrix_length - length) / (e_x * math.pi * r_out ** 2) + (length - share * mean) / k_m
    return ShearLag(beta, share * matrix_length / per_p, x0, length)


def winkler_modulus(q: float, a: float, r_out: float, matrix_modulus: float, nu_m: float,
                    outer: str = "sleeve") -> float:
    """The exact-finite lateral foundation modulus ``K(q) = (K / G_m) G_m`` of a bonded rod section
    at wavenumber q (:func:`fem_rodmatrix.analytic.foundation_exact.stiffness_over_shear_exact_finite`),
    per unit length, in the units of the arguments."""
    from .foundation_exact import stiffness_over_shear_exact_finite

    k_over_g = stiffness_over_shear_exact_finite(q * a, q * r_out, nu_m, outer)
    return float(np.asarray(k_over_g).ravel()[0]) * matrix_modulus / (2.0 * (1.0 + nu_m))


def galerkin_buckling_strain(force_per_strain, bending_stiffness: float, foundation: float,
                             n_elements: int = 200, n_modes: int = 1) -> np.ndarray:
    r"""Critical applied strains of a rod of unit length with free ends (embedded) on a Winkler
    foundation under a variable axial force ``eps N(x)``: the Galerkin (Hermite cubic) form of
    ``EI w'''' + (eps N w')' + k w = 0``, ``(EI K_b + k M) q = eps K_G[N] q``, ``K_G[N] = int N w' v'``.
    ``force_per_strain(x)`` on [0, 1] (vectorised), compressive positive. The lowest ``n_modes``."""
    from scipy.linalg import eigh

    from ..rod.beam import HermiteBeam

    beam = HermiteBeam.uniform(n_elements)
    k = (bending_stiffness * beam.stiffness() + foundation * beam.mass()).toarray()
    g = beam._assemble(1, force_per_strain).toarray()
    mu = eigh(g, k, eigvals_only=True)[::-1]
    return 1.0 / mu[:n_modes]
