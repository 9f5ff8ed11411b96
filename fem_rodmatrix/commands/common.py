"""CLI options shared by the subcommands: rod and matrix parameters with SI names, JSON output."""

from __future__ import annotations

import json
import math
import sys

from ..config import MatrixSpec, RodSpec
from ..errors import ParameterError

_ROD_DEFAULTS = RodSpec()
_MATRIX_DEFAULTS = MatrixSpec()


def add_rod_matrix_options(parser) -> None:
    """--rod-youngs-modulus-pa, --rod-radius-m, --length-m, --rod-poisson, --matrix-radius-m, --matrix-poisson."""
    group = parser.add_argument_group("rod and matrix (defaults: the paper's FE case, a Nitinol wire in "
                                      "an elastomer cylinder)")
    group.add_argument("--rod-youngs-modulus-pa", type=float, default=_ROD_DEFAULTS.youngs_modulus_pa,
                       metavar="PA", help="Young's modulus E_r of the rod, in Pa")
    group.add_argument("--rod-radius-m", type=float, default=_ROD_DEFAULTS.radius_m, metavar="M",
                       help="rod radius a, in m (a < matrix radius R, L/a <= 1e6)")
    group.add_argument("--length-m", type=float, default=_ROD_DEFAULTS.length_m, metavar="M",
                       help="rod (and matrix) length L, in m")
    group.add_argument("--rod-poisson", type=float, default=_ROD_DEFAULTS.poisson, metavar="NU",
                       help=f"Poisson ratio nu_r of the rod, -1 < nu_r <= 0.5 (default {_ROD_DEFAULTS.poisson:g}); "
                       "only the Timoshenko rod reads it (G_r = E_r / (2 (1 + nu_r)))")
    group.add_argument("--matrix-radius-m", type=float, default=_MATRIX_DEFAULTS.radius_m, metavar="M",
                       help="outer radius R of the matrix cylinder, in m")
    group.add_argument("--matrix-poisson", type=float, default=_MATRIX_DEFAULTS.poisson, metavar="NU",
                       help="Poisson ratio nu of the matrix, -1 < nu < 0.5 (its Young's modulus E_m follows "
                       "from eta, or is given directly where a command offers --matrix-youngs-modulus-pa)")


def add_linear_solver_options(parser) -> None:
    """--linear-solver, --threads: the factorisation of the matrix block (fem_rodmatrix.solve.factorize;
    applied by the CLI before the command runs; unset: the environment's FEM_RODMATRIX_LINEAR_SOLVER /
    FEM_RODMATRIX_THREADS, else auto)."""
    group = parser.add_argument_group("linear solver (docs/benchmarks.md, 'Factorisation of K_ff')")
    choice_option(group, "--linear-solver", ("auto", "mumps", "pardiso"), "factorisation of the matrix block: "
                  "auto (= MUMPS), mumps, or pardiso (MKL, one rank, where installed)", default=None)
    group.add_argument("--threads", type=int, metavar="N", help="threads of the factorisation (PARDISO's, or "
                       "MUMPS's BLAS); default: FEM_RODMATRIX_THREADS, else OMP_NUM_THREADS, else the cores")


def choice_option(parser, flag: str, choices, text: str, **kwargs):
    """An option whose value is one of ``choices``, shown in ``--help`` (metavar and text). The value
    is checked by the command with :func:`fem_rodmatrix.errors.require_choice`, whose one-line message
    names the parameter (argparse's own ``choices=`` would word it differently)."""
    choices = tuple(choices)
    return parser.add_argument(flag, metavar="{" + ",".join(choices) + "}", help=text, **kwargs)


def require_count(parameter: str, value, low: int, high: int, why: str = "") -> int:
    """``value`` as an int in ``low..high`` (one message for both bounds)."""
    from ..errors import ParameterError

    allowed = f"an integer in {low}..{high}" + (f" ({why})" if why else "")
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(parameter, value, allowed)
    if not low <= value <= high:
        raise ParameterError(parameter, value, allowed)
    return value


def study_keys_help() -> str:
    """The keys ``sweep --set`` accepts, from the study dataclasses (fields, defaults and choices)."""
    from dataclasses import MISSING, fields

    from .. import study
    from ..models import ROD_THEORIES
    from ..config import COUPLINGS, MATRIX_ENDS, MATRIX_SHAPES, OUTER_SURFACE, MatrixSpec, RodSpec

    choices = {"model": study.MODELS, "coupling": COUPLINGS, "outer": OUTER_SURFACE, "matrix_ends": MATRIX_ENDS,
               "shape": MATRIX_SHAPES, "rod_theory": ROD_THEORIES,
               "mesh": study.MESH_LEVELS, "foundation": study.WINKLER_FOUNDATIONS, "spacing": ("linear", "log")}

    def keys(section: str, cls) -> str:
        items = []
        for f in fields(cls):
            default = f.default if f.default is not MISSING else None
            text = f.name if default in (None, "") else f"{f.name}={default:g}" if isinstance(
                default, float) else f"{f.name}={default}"
            items.append(text + (" {" + ",".join(choices[f.name]) + "}" if f.name in choices else ""))
        return f"  {section}.KEY: " + ", ".join(items)

    lines = ["--set SECTION.KEY=VALUE accepts these keys (TOML values; the built-in defaults shown, a study "
             "file sets its own):",
             "  study.KEY: name, description, ends (a list, e.g. [\"pinned\", \"clamped\"])",
             keys("rod", RodSpec), keys("matrix", MatrixSpec), keys("eta", study.EtaGrid),
             keys("case", study.CaseSpec) + "; case.KEY=V sets every [[case]], case.N.KEY=V case N only"]
    return "\n".join(lines)


def rod_matrix_from_args(args) -> tuple[RodSpec, MatrixSpec]:
    """Validated specs from the parsed options (raises ParameterError naming the bad one)."""
    rod = RodSpec(args.rod_youngs_modulus_pa, args.rod_radius_m, args.length_m,
                  getattr(args, "rod_poisson", _ROD_DEFAULTS.poisson))
    scene = {name: getattr(args, name) for name in _SCENE_FIELDS if hasattr(args, name)}
    if scene.get("rod_positions_m") is not None:
        scene["rod_positions_m"] = [_position_pair(text) for text in scene["rod_positions_m"].split(";")]
    if getattr(args, "rod_ring_m", None) is not None:
        if scene.get("rod_positions_m") is not None:
            raise ParameterError("rod_ring_m", args.rod_ring_m, "not with --rod-positions-m (a ring is its rod positions)")
        scene["rod_positions_m"] = _ring_positions(args.rod_ring_m)
    matrix = MatrixSpec(args.matrix_radius_m, args.matrix_poisson, **scene)
    matrix.check_contains(rod)
    return rod, matrix


#: MatrixSpec fields set by :func:`add_scene_options` (the option ``--matrix-shape`` sets ``shape``)
_SCENE_FIELDS = ("rod_offset_m", "shape", "block_half_width_m", "block_half_width_z_m", "rod_positions_m")


def _position_pair(text: str) -> tuple[float, float]:
    """``"Y,Z"`` (one entry of ``--rod-positions-m``) as a pair of floats."""
    from ..errors import ParameterError

    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        return float(parts[0]), float(parts[1])
    except ValueError:
        raise ParameterError("rod_positions_m", text, "rod centres Y,Z in m separated by ';', e.g. "
                             "--rod-positions-m='-0.02,0;0.02,0'") from None


def _ring_positions(text: str) -> list:
    """``"N,RADIUS[,ANGLE_DEG]"`` (``--rod-ring-m``) as the centres of N rods on that circle about
    the matrix axis (:func:`fem_rodmatrix.config.ring_positions`)."""
    from ..config import MAX_RODS, ring_positions

    allowed = f"N,RADIUS[,ANGLE_DEG]: 2..{MAX_RODS} rods on a circle of RADIUS m > 0 about the axis, e.g. 3,0.002"
    try:
        parts = [float(p) for p in text.split(",")]
    except ValueError:
        raise ParameterError("rod_ring_m", text, allowed) from None
    if not 2 <= len(parts) <= 3 or parts[0] != int(parts[0]) or not 2 <= parts[0] <= MAX_RODS or not parts[1] > 0 \
            or not all(math.isfinite(p) for p in parts):
        raise ParameterError("rod_ring_m", text, allowed)
    return ring_positions(int(parts[0]), parts[1], parts[2] if len(parts) == 3 else 0.0)


def add_scene_options(parser) -> None:
    """--rod-offset-m, --matrix-shape, --block-half-width-m, --block-half-width-z-m: the scene options
    of the 3D model (docs/scenes.md)."""
    from ..config import MATRIX_SHAPES

    group = parser.add_argument_group("scene (3d model only; docs/scenes.md)")
    group.add_argument("--rod-offset-m", type=float, default=_MATRIX_DEFAULTS.rod_offset_m, metavar="E",
                       help="eccentricity e of the rod's centre from the matrix axis, along +y, in m (0 <= e < R - a; "
                       "default 0: the concentric rod). Modes then come apart in the two lateral planes: the result "
                       "gives each mode's plane as the angle of its deflection to +y")
    choice_option(group, "--matrix-shape", MATRIX_SHAPES, "matrix cross-section: cylinder (radius --matrix-radius-m) "
                  "or block (half-widths --block-half-width-m along y, --block-half-width-z-m along z)",
                  default=_MATRIX_DEFAULTS.shape, dest="shape")
    group.add_argument("--block-half-width-m", type=float, metavar="M", help="block: half-width W_y along y, in m "
                       "(default: --matrix-radius-m)")
    group.add_argument("--block-half-width-z-m", type=float, metavar="M", help="block: half-width W_z along z, in m "
                       "(default: W_y, a square block)")
    group.add_argument("--rod-positions-m", metavar="Y,Z;...", help="several parallel rods (1..8, alike, each with "
                       "its own ends) centred at these (y, z) in m, e.g. --rod-positions-m='-0.02,0;0.02,0' (the = keeps a "
                       "leading minus from reading as an option); the modes say which rods move and whether in phase "
                       "(mesh: an O-grid around each rod in a triangulated section)")
    group.add_argument("--rod-ring-m", metavar="N,RADIUS[,ANGLE_DEG]", help="N rods equally spaced on a circle of "
                       "RADIUS m about the matrix axis, the first at ANGLE_DEG from +y (the same as their "
                       "--rod-positions-m); e.g. --rod-ring-m 3,0.002")


#: largest 3D mesh accepted, in P2 displacement dofs. Measured peak memory (docs/benchmarks.md): the
#: default surface mesh (8.8e4 dofs) 1.9 GB, the fine one (2.9e5) 7.1 GB, growing slightly faster than
#: the dofs: ~1e6 would need ~25-30 GB, more than this tool's 24 GB machines have
MAX_3D_DOFS = 1_000_000
#: largest mesh the ``mesh`` command builds (no solve; the tet fine level has ~2.6e6)
MAX_MESH_DOFS = 15_000_000


#: share of this machine's physical memory a solid-rod 3D run may be estimated to need
MEMORY_SHARE = 0.8


def check_solid_3d_size(dofs: int, memory_gb: float, what: str, level: str) -> None:
    """Refuse (ParameterError naming ``level``) a 3D solid-rod mesh over :data:`MAX_3D_DOFS` dofs or
    whose estimated peak memory exceeds :data:`MEMORY_SHARE` of this machine's physical memory,
    before it is meshed."""
    import os

    from ..errors import ParameterError

    total_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    if dofs > MAX_3D_DOFS or memory_gb > MEMORY_SHARE * total_gb:
        raise ParameterError("level", level, f"a {what} mesh of <= {MAX_3D_DOFS:.2g} dofs and <= "
                             f"{MEMORY_SHARE * total_gb:.3g} GB estimated ({MEMORY_SHARE:g} of this machine's memory; "
                             f"this one: {dofs:.3g} dofs, ~{memory_gb:.3g} GB; a coarser level, fewer --n-x or --n-r)")


def check_3d_mesh_budget(rod, matrix, spec, parameter: str = "rod_element_size_m",
                         max_dofs: float = MAX_3D_DOFS) -> None:
    """Refuse a 3D mesh whose estimated size is far beyond what a direct solver can factorise here,
    before gmsh runs (an element size of 1e-6 m would otherwise mesh for hours)."""
    from ..errors import ParameterError
    from ..mesh.spec import estimate_tet_count, resolve_sizes

    sizes = resolve_sizes(rod, matrix, spec, warn=False)
    if sizes.rod_centres:  # one O-grid annulus per rod, about as many dofs again in the triangulated rest
        dofs = 2 * len(sizes.rod_centres) * 25.5 * sizes.axial_layers * sizes.radial_layers * spec.elements_around_hole
    elif spec.variant in ("surface-hex", "surface-prismtet"):
        dofs = 25.5 * sizes.axial_layers * sizes.radial_layers * spec.elements_around_hole
    else:  # tetrahedra: ~4.6 P2 dofs per cell (meshes/README.md)
        dofs = 4.6 * estimate_tet_count(sizes.hole_radius, sizes.outer_radius, sizes.size_at_rod, sizes.grading,
                                        sizes.far_size)
    if dofs > max_dofs:
        raise ParameterError(parameter, getattr(spec, parameter, None),
                             f"a 3D mesh of <= {max_dofs:.2g} P2 dofs (this one: ~{dofs:.2g}, "
                             f"{sizes.axial_layers} axial layers; raise the element sizes)")


def mesh_counts(model: str, geometry, options, parameter: str = "rod_element_size_m") -> tuple[int, int | None]:
    """Rod elements along the axis and (harmonic model) radial layers of the mesh ``options`` select
    for ``model`` (the registry's mesh spec, nothing meshed); the 3D mesh budget is checked on the
    way, a refusal naming ``parameter``."""
    from .. import models

    spec = models.mesh_spec(model, geometry, options)
    if model == "axisym":
        n_axial, n_radial = spec.counts(geometry.rod.length_m)[:2]
        return int(n_axial), int(n_radial)
    from ..mesh.spec import resolve_sizes

    check_3d_mesh_budget(geometry.rod, geometry.matrix, spec, parameter=parameter)
    return int(resolve_sizes(geometry.rod, geometry.matrix, spec, warn=False).axial_layers), None


def precheck_resolution(rod, matrix, eta: float, ends: str, matrix_ends: str, n_axial: int,
                        n_r: int | None = None) -> None:
    """Refuse, before any mesh is built, rod elements (and harmonic radial layers ``n_r``) that cannot
    resolve the critical half-wave count predicted for ``eta``
    (:func:`fem_rodmatrix.solve.resolution.critical_n_estimate`; for clamped rods or non-sliding
    matrix ends also the end boundary layer). The a-priori half of the check every FE solve repeats
    with the computed modes (the same test as ``sweep``'s preflight)."""
    from ..solve.resolution import check_radial_resolution, check_resolution, critical_n_estimate, winkler_balance_n

    if eta <= 0:
        return
    n_cr = critical_n_estimate(eta, rod, matrix)
    boundary = winkler_balance_n(eta, rod, matrix) if (ends != "pinned" or matrix_ends != "sliding") else None
    gap_m = matrix.wall_gap_m(rod)  # the thinnest matrix wall beside a rod
    check_resolution([1.0 / n_axial], [n_cr], boundary_n=boundary, poisson=matrix.poisson, length_m=rod.length_m,
                     gap_over_l=gap_m / rod.length_m)
    if n_r is not None:
        check_radial_resolution(n_r, matrix.radius_m / rod.radius_m, half_wave_count=n_cr,
                                a_over_l=rod.radius_m / rod.length_m)


def print_json(obj) -> None:
    from ..result import json_safe  # JSON has no NaN/Infinity: null (BucklingResult.to_json names them)

    json.dump(json_safe(obj)[0], sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
