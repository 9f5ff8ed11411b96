"""Frozen, validated specifications of the rod and the matrix (SI units in the field names).

Defaults are the paper's FE case (Su et al. 2014, section 4.2): E_r = 59 GPa, a = 101.5 um, L = 9.7 cm,
matrix diameter 2 cm, nu_m = 0.495. The matrix Young's modulus is not stored: it follows from the
dimensionless stiffness ``eta = E_m L^4 / (E_r I_r)`` (Su et al. 2014, eq 1).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass

import numpy as np

from .errors import ParameterError, require_nonnegative, require_open_interval, require_positive

ROD_ENDS = ("pinned", "clamped")
OUTER_SURFACE = ("free", "sleeve", "fixed")
MATRIX_ENDS = ("sliding", "glued", "free")
#: how the rod is tied to the matrix: over its real radius (converges) or along its axis line (Abaqus)
COUPLINGS = ("surface", "line")


#: every length (rod radius and length, matrix radius) lies in this range, in metres
LENGTH_RANGE_M = (1e-30, 1e30)
#: the SI scales the results are converted with, E_r I_r (N m^2), the Euler load pi^2 E_r I_r / L^2 (N)
#: and the modulus unit E_r I_r / L^4 (Pa; E_m = eta times it), lie in this range: far inside the
#: normal floats (1e-308..1e308), so the dimensionless results (f <= ~1e7, k <= ~1e14) times them
#: neither overflow nor underflow (issue 11: 1e308 Pa gave Infinity in the JSON, 1e-310 Pa "E_m = 0 Pa")
SI_SCALE_RANGE = (1e-100, 1e100)


def require_length_m(parameter: str, value) -> float:
    """A length in metres: finite, > 0 and within :data:`LENGTH_RANGE_M`."""
    x = require_positive(parameter, value)
    lo, hi = LENGTH_RANGE_M
    if not lo <= x <= hi:
        raise ParameterError(parameter, value, f"a length in [{lo:g}, {hi:g}] m")
    return x


def _require_scale(parameter: str, value, quantity: str, scale: float, unit: str) -> None:
    """Refuse a derived SI scale outside :data:`SI_SCALE_RANGE` (overflow, underflow, subnormal)."""
    lo, hi = SI_SCALE_RANGE
    if not (math.isfinite(scale) and lo <= scale <= hi):
        raise ParameterError(parameter, value, f"a value giving {quantity} in [{lo:g}, {hi:g}] {unit} "
                             f"(this one gives {scale:.3g}: the SI results would overflow or underflow)")


#: largest rod slenderness L / a accepted (the paper's rod: 956; verified against the exact reference
#: down to a/L = 1e-6 with the harmonic model; far beyond, the exact foundation overflows)
MAX_SLENDERNESS = 1e6


@dataclass(frozen=True)
class RodSpec:
    """Rod on the axis: Young's modulus, radius, length and Poisson ratio (``poisson``: only the
    Timoshenko rod reads it, for ``G_r = E_r / (2 (1 + nu_r))``; -1 < nu_r <= 0.5)."""

    youngs_modulus_pa: float = 59e9
    radius_m: float = 101.5e-6
    length_m: float = 0.097
    poisson: float = 0.3

    def __post_init__(self):
        require_positive("rod_youngs_modulus_pa", self.youngs_modulus_pa)
        nu = require_open_interval("rod_poisson", self.poisson, -1.0, float("inf"))
        if nu > 0.5:
            raise ParameterError("rod_poisson", self.poisson, "in (-1, 0.5]")
        require_length_m("rod_radius_m", self.radius_m)
        require_length_m("length_m", self.length_m)
        if self.radius_m >= self.length_m:
            raise ParameterError("rod_radius_m", self.radius_m, f"< length_m = {self.length_m}")
        if self.length_m > MAX_SLENDERNESS * self.radius_m * (1 + 1e-12):  # L/a = 1e6 itself is accepted
            raise ParameterError("rod_radius_m", self.radius_m, f">= length_m / {MAX_SLENDERNESS:g} = "
                                 f"{self.length_m / MAX_SLENDERNESS:.3g} m (slenderness L/a <= {MAX_SLENDERNESS:g}; "
                                 "the harmonic model is verified down to a/L = 1e-6)")
        self._check_scales()

    def _check_scales(self) -> None:
        """E_r I_r, the Euler load and E_r I_r / L^4 within :data:`SI_SCALE_RANGE` (lengths are
        already in range, so an out-of-range scale is the modulus's doing)."""
        e = self.youngs_modulus_pa
        _require_scale("rod_youngs_modulus_pa", e, "E_r I_r = E_r pi a^4 / 4", self.bending_stiffness_nm2, "N m^2")
        _require_scale("rod_youngs_modulus_pa", e, "the Euler load pi^2 E_r I_r / L^2", self.euler_load_n, "N")
        _require_scale("rod_youngs_modulus_pa", e, "the modulus unit E_r I_r / L^4 (E_m = eta times it)",
                       self.modulus_unit_pa, "Pa")

    @property
    def modulus_unit_pa(self) -> float:
        """E_r I_r / L^4: E_m of eta = 1 (Su et al. 2014, eq 1)."""
        return self.bending_stiffness_nm2 / self.length_m**4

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


#: cross-sections of the matrix: the cylinder r <= R, or the block |y| <= W_y, |z| <= W_z
MATRIX_SHAPES = ("cylinder", "block")


@dataclass(frozen=True)
class MatrixSpec:
    """Matrix around the rod: its cross-section, Poisson ratio (E_m comes from eta) and where the rod
    lies in it (docs/scenes.md).

    ``shape``: ``cylinder`` (radius ``radius_m``) or ``block`` (half-widths ``block_half_width_m``
    along y and ``block_half_width_z_m`` along z; the first defaults to ``radius_m``, the second to
    the first: a square). For a block, ``radius_m`` is set to the inscribed half-width min(W_y, W_z)
    (what the a-priori estimates read as R). ``rod_offset_m``: eccentricity e of the rod's centre
    from the matrix axis, along +y (0 <= e < W_y - a, the cylinder's W_y being R). The concentric
    cylinder is the axisymmetric scene of the harmonic and Winkler models; every other needs model 3d.
    ``rod_positions_m``: the centres ((y, z), ...) in m of 1..MAX_RODS parallel rods instead of one rod
    at (e, 0) (all alike, each with its own ends; meshed by an extruded triangulated section)."""

    radius_m: float = 0.01
    poisson: float = 0.495
    rod_offset_m: float = 0.0
    shape: str = "cylinder"
    block_half_width_m: float | None = None
    block_half_width_z_m: float | None = None
    rod_positions_m: tuple | None = None

    def __post_init__(self):
        require_length_m("matrix_radius_m", self.radius_m)
        require_open_interval("matrix_poisson", self.poisson, -1.0, 0.5)
        try:
            require_nonnegative("rod_offset_m", self.rod_offset_m)
        except ParameterError:
            raise ParameterError("rod_offset_m", self.rod_offset_m, "a length in [0, matrix_radius_m - rod_radius_m) "
                                 "m (the eccentricity of the rod's centre from the matrix axis)") from None
        if self.rod_positions_m is not None:
            object.__setattr__(self, "rod_positions_m", _rod_positions(self.rod_positions_m))
            if self.rod_offset_m != 0.0:
                raise ParameterError("rod_offset_m", self.rod_offset_m, "0 with rod_positions_m (give every rod's "
                                     "centre there)")
        if self.shape not in MATRIX_SHAPES:
            raise ParameterError("matrix_shape", self.shape, "one of " + ", ".join(MATRIX_SHAPES))
        if self.shape == "cylinder":
            for name in ("block_half_width_m", "block_half_width_z_m"):
                if getattr(self, name) is not None:
                    raise ParameterError(name, getattr(self, name), "unset for matrix_shape cylinder (a block's "
                                         "half-width; set matrix_shape block)")
            return
        w_y = self.radius_m if self.block_half_width_m is None else require_length_m("block_half_width_m",
                                                                                     self.block_half_width_m)
        w_z = w_y if self.block_half_width_z_m is None else require_length_m("block_half_width_z_m",
                                                                             self.block_half_width_z_m)
        for name, value in (("block_half_width_m", w_y), ("block_half_width_z_m", w_z), ("radius_m", min(w_y, w_z))):
            object.__setattr__(self, name, value)

    @property
    def half_widths_m(self) -> tuple[float, float]:
        """(W_y, W_z): the block's half-widths, (R, R) for the cylinder."""
        if self.shape == "block":
            return self.block_half_width_m, self.block_half_width_z_m
        return self.radius_m, self.radius_m

    @property
    def rod_centres_m(self) -> tuple:
        """((y, z), ...) of every rod: ``rod_positions_m``, else the one rod at (e, 0)."""
        return self.rod_positions_m if self.rod_positions_m is not None else ((self.rod_offset_m, 0.0),)

    @property
    def axisymmetric(self) -> bool:
        """True for the concentric cylinder (the scene the harmonic and Winkler models solve)."""
        return self.shape == "cylinder" and self.rod_offset_m == 0.0 and self.rod_positions_m is None

    @property
    def quarter_turn_symmetric(self) -> bool:
        """True when a 90-degree turn about the rod maps the scene onto itself (concentric cylinder,
        centred square block): every lateral mode then comes as a degenerate y/z pair."""
        w_y, w_z = self.half_widths_m
        return self.rod_offset_m == 0.0 and w_y == w_z and self.rod_positions_m is None

    def wall_gap_m(self, rod: RodSpec) -> float:
        """The thinnest matrix wall between a rod's surface and the outer surface."""
        w_y, w_z = self.half_widths_m
        if self.shape == "cylinder":
            return min(self.radius_m - math.hypot(y, z) for y, z in self.rod_centres_m) - rod.radius_m
        return min(min(w_y - abs(y), w_z - abs(z)) for y, z in self.rod_centres_m) - rod.radius_m

    def check_contains(self, rod: RodSpec) -> None:
        """The rod must fit inside the matrix: a < R (a < W_z for a block), and e + a < W_y; several
        rods each inside and apart (centre distance > 2 a)."""
        if rod.radius_m >= self.radius_m:
            raise ParameterError("rod_radius_m", rod.radius_m, f"< matrix_radius_m = {self.radius_m}")
        if self.rod_positions_m is not None:
            self._check_positions(rod)
            return
        w_y = self.half_widths_m[0]
        if self.rod_offset_m + rod.radius_m >= w_y:
            what, symbol = ("radius", "R") if self.shape == "cylinder" else ("half-width", "W_y")
            raise ParameterError("rod_offset_m", self.rod_offset_m, f"in [0, {w_y - rod.radius_m:.6g}) m "
                                 f"(e + a < {symbol}: the rod of radius a = {rod.radius_m:g} m must lie inside "
                                 f"the matrix of {what} {symbol} = {w_y:g} m)")


    def _check_positions(self, rod: RodSpec) -> None:
        """Every rod of ``rod_positions_m`` inside the matrix, no two touching."""
        a, centres = rod.radius_m, self.rod_centres_m
        for k, (y, z) in enumerate(centres):
            if self.shape == "cylinder":
                inside, where = math.hypot(y, z) + a < self.radius_m, f"|(y, z)| + a < R = {self.radius_m:g} m"
            else:
                w_y, w_z = self.half_widths_m
                inside, where = abs(y) + a < w_y and abs(z) + a < w_z, f"|y| + a < {w_y:g} m, |z| + a < {w_z:g} m"
            if not inside:
                raise ParameterError("rod_positions_m", [list(c) for c in centres], f"rod centres inside the matrix "
                                     f"({where}, a = {a:g} m; rod {k} is not)")
            for j, (y2, z2) in enumerate(centres[:k]):
                if math.hypot(y - y2, z - z2) <= 2 * a:
                    raise ParameterError("rod_positions_m", [list(c) for c in centres], f"rods apart (centre "
                                         f"distance > 2 a = {2 * a:g} m; rods {j} and {k} touch or overlap)")


#: a short rod's end elements over the rod radius unless told (``--rod-end-size-over-a``; 0 =
#: uniform rod elements): they resolve the shear-lag zone and the end faces' stress concentration
DEFAULT_END_SIZE_OVER_A = 0.5


@dataclass(frozen=True)
class RodPlacement:
    """Where the rod lies along a matrix cylinder that may be longer than it (issue 16's short rod,
    docs/short_rods.md): the matrix length ``matrix_length_m`` (None: the rod's length, the rod spans
    the matrix as in every other model) and the rod's start ``rod_start_m`` from the matrix end x = 0
    (None: centred). A rod with both ends inside the matrix is loaded by the compression of the matrix
    (the platens push the matrix ends), not at its own ends.

    Kept apart from :class:`RodSpec` and :class:`MatrixSpec` so that their JSON, study files and point
    ids stay as they are (a new field there would change every point id unless listed in
    ``later_fields.py``); only :mod:`fem_rodmatrix.fem.axisym_short` reads it."""

    matrix_length_m: float | None = None
    rod_start_m: float | None = None

    def __post_init__(self):
        if self.matrix_length_m is not None:
            require_length_m("matrix_length_m", self.matrix_length_m)
        if self.rod_start_m is not None:
            require_nonnegative("rod_start_m", self.rod_start_m)

    def resolve(self, rod: RodSpec) -> tuple[float, float]:
        """(matrix length, rod start) in m for ``rod``; ParameterError when the rod is longer than the
        matrix or one of its ends lies outside it (a relative slack of 1e-12 for round-off)."""
        length = rod.length_m if self.matrix_length_m is None else float(self.matrix_length_m)
        slack = 1e-12 * length
        if length < rod.length_m - slack:
            raise ParameterError("matrix_length_m", self.matrix_length_m, f">= the rod's length_m = "
                                 f"{rod.length_m:g} m (the rod must fit inside the matrix)")
        room = max(length - rod.length_m, 0.0)
        start = 0.5 * room if self.rod_start_m is None else float(self.rod_start_m)
        if start > room + slack:
            raise ParameterError("rod_start_m", self.rod_start_m, f"in [0, {room:.6g}] m (matrix_length_m - "
                                 f"length_m: both rod ends inside the matrix of length {length:g} m)")
        return length, min(start, room)


#: most rods of one scene (the condensed foundation is dense on 4 n_rod_elements dofs per rod)
MAX_RODS = 8


def ring_positions(rods: int, radius_m: float, angle_deg: float = 0.0) -> list:
    """Centres [[y, z], ...] of ``rods`` rods equally spaced on the circle of ``radius_m`` about the
    matrix axis, the first at ``angle_deg`` from +y: (r cos t_k, r sin t_k), t_k = angle + 2 pi k / rods
    (neighbours 2 r sin(pi / rods) apart)."""
    t = np.radians(angle_deg) + 2 * np.pi * np.arange(rods) / rods
    centres = radius_m * np.column_stack([np.cos(t), np.sin(t)])
    centres[np.abs(centres) < 1e-12 * radius_m] = 0.0  # cos(pi / 2) = 6e-17: on the axes exactly
    return centres.tolist()


def _rod_positions(value) -> tuple:
    """``value`` as ((y, z), ...) of 1..MAX_RODS finite pairs (ParameterError otherwise)."""
    allowed = f"a list of 1..{MAX_RODS} rod centres [y, z] in m, e.g. [[-0.02, 0], [0.02, 0]]"
    try:
        pairs = tuple((float(y), float(z)) for y, z in value)
    except (TypeError, ValueError):
        raise ParameterError("rod_positions_m", value, allowed) from None
    flat = [v for p in value for v in p]
    if not 1 <= len(pairs) <= MAX_RODS or any(isinstance(v, (str, bytes, bool)) for v in flat) or not all(
            math.isfinite(v) for p in pairs for v in p):
        raise ParameterError("rod_positions_m", value, allowed)
    return pairs


def matrix_youngs_modulus_pa(eta, rod: RodSpec):
    """E_m = eta E_r I_r / L^4 (inverse of Su et al. 2014, eq 1). Refuses (naming eta) an E_m that is not
    finite, or that underflows to zero or a subnormal number while eta > 0 (arrays: checked as a whole)."""
    e_m = eta * rod.modulus_unit_pa
    values = np.atleast_1d(np.asarray(e_m, dtype=float))
    etas = np.broadcast_to(np.asarray(eta, dtype=float), values.shape)
    bad = ~np.isfinite(values) | ((etas > 0) & (np.abs(values) < sys.float_info.min))
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        raise ParameterError("eta", float(etas.flat[i]), f"a value giving a representable E_m = eta E_r I_r / L^4 "
                             f"(this one gives {float(values.flat[i]):.3g} Pa with E_r I_r / L^4 = "
                             f"{rod.modulus_unit_pa:.3g} Pa)")
    return e_m


def eta_from_matrix_modulus(matrix_youngs_modulus_pa, rod: RodSpec):
    """eta = E_m L^4 / (E_r I_r) (Su et al. 2014, eq 1). Refuses (naming matrix_youngs_modulus_pa) an E_m
    that is subnormal, or whose eta overflows, underflows to zero or a subnormal number, or exceeds
    :data:`ETA_MAX`."""
    e_m = float(matrix_youngs_modulus_pa)
    eta = e_m / rod.modulus_unit_pa
    tiny = sys.float_info.min
    if not math.isfinite(eta) or (e_m > 0 and (e_m < tiny or eta < tiny)):
        raise ParameterError("matrix_youngs_modulus_pa", matrix_youngs_modulus_pa,
                             f"a modulus giving a representable eta = E_m L^4 / (E_r I_r) (E_r I_r / L^4 = "
                             f"{rod.modulus_unit_pa:.3g} Pa; this gives eta = {eta:.3g})")
    if eta > ETA_MAX:
        raise ParameterError("matrix_youngs_modulus_pa", matrix_youngs_modulus_pa,
                             f"<= {ETA_MAX * rod.modulus_unit_pa:.4g} Pa (eta = E_m L^4 / (E_r I_r) <= {ETA_MAX:g}; "
                             f"this gives eta = {eta:.3g})")
    return eta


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
