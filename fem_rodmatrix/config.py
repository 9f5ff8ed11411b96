"""Frozen, validated specifications of the rod and the matrix (SI units in the field names).

Defaults are the paper's FE case (paper 001, section 4.2): E_r = 59 GPa, a = 101.5 um, L = 9.7 cm,
matrix diameter 2 cm, nu_m = 0.495. The matrix Young's modulus is not stored: it follows from the
dimensionless stiffness ``eta = E_m L^4 / (E_r I_r)`` (paper 001, eq 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import ParameterError, require_nonnegative, require_open_interval, require_positive

ROD_ENDS = ("pinned", "clamped")
OUTER_SURFACE = ("free", "sleeve", "fixed")
MATRIX_ENDS = ("sliding", "glued", "free")
#: how the rod is tied to the matrix: over its real radius (converges) or along its axis line (Abaqus)
COUPLINGS = ("surface", "line")


#: largest rod slenderness L / a accepted (the paper's rod: 956; verified against the exact reference
#: down to a/L = 1e-6 with the harmonic model; far beyond, the exact foundation overflows)
MAX_SLENDERNESS = 1e6


@dataclass(frozen=True)
class RodSpec:
    """Rod on the axis: Young's modulus, radius and length."""

    youngs_modulus_pa: float = 59e9
    radius_m: float = 101.5e-6
    length_m: float = 0.097

    def __post_init__(self):
        require_positive("rod_youngs_modulus_pa", self.youngs_modulus_pa)
        require_positive("rod_radius_m", self.radius_m)
        require_positive("length_m", self.length_m)
        if self.radius_m >= self.length_m:
            raise ParameterError("rod_radius_m", self.radius_m, f"< length_m = {self.length_m}")
        if self.length_m > MAX_SLENDERNESS * self.radius_m * (1 + 1e-12):  # L/a = 1e6 itself is accepted
            raise ParameterError("rod_radius_m", self.radius_m, f">= length_m / {MAX_SLENDERNESS:g} = "
                                 f"{self.length_m / MAX_SLENDERNESS:.3g} m (slenderness L/a <= {MAX_SLENDERNESS:g}; "
                                 "the harmonic model is verified down to a/L = 1e-6)")

    @property
    def second_moment_m4(self) -> float:
        """I_r = pi a^4 / 4."""
        return math.pi * self.radius_m**4 / 4.0

    @property
    def bending_stiffness_nm2(self) -> float:
        """E_r I_r."""
        return self.youngs_modulus_pa * self.second_moment_m4

    @property
    def euler_load_n(self) -> float:
        """pi^2 E_r I_r / L^2: the force unit of the dimensionless f."""
        return math.pi**2 * self.bending_stiffness_nm2 / self.length_m**2


@dataclass(frozen=True)
class MatrixSpec:
    """Matrix cylinder around the rod: outer radius and Poisson ratio (E_m comes from eta)."""

    radius_m: float = 0.01
    poisson: float = 0.495

    def __post_init__(self):
        require_positive("matrix_radius_m", self.radius_m)
        require_open_interval("matrix_poisson", self.poisson, -1.0, 0.5)

    def check_contains(self, rod: RodSpec) -> None:
        """The rod must fit inside the matrix: a < R."""
        if rod.radius_m >= self.radius_m:
            raise ParameterError("rod_radius_m", rod.radius_m, f"< matrix_radius_m = {self.radius_m}")


def matrix_youngs_modulus_pa(eta, rod: RodSpec):
    """E_m = eta E_r I_r / L^4 (inverse of paper 001, eq 1)."""
    return eta * rod.bending_stiffness_nm2 / rod.length_m**4


def eta_from_matrix_modulus(matrix_youngs_modulus_pa, rod: RodSpec):
    """eta = E_m L^4 / (E_r I_r) (paper 001, eq 1)."""
    return matrix_youngs_modulus_pa * rod.length_m**4 / rod.bending_stiffness_nm2


#: largest eta the FE models accept: the critical half-wave count grows like ~eta^(1/4) / 3 (~330 at
#: 1e12, which needs ~800 rod elements); beyond, the meshes of this tool cannot resolve the mode
ETA_MAX = 1e12


def require_eta(eta) -> float:
    """eta must be finite, >= 0 (0 is the bare rod) and <= ETA_MAX."""
    x = require_nonnegative("eta", eta)
    if x > ETA_MAX:
        raise ParameterError("eta", eta, f"<= {ETA_MAX:g} (the critical mode would have ~{x ** 0.25 / 3:.3g} "
                             "half-waves: beyond the meshes of this tool)")
    return x
