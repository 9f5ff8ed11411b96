"""CLI options shared by the subcommands: rod and matrix parameters with SI names, JSON output."""

from __future__ import annotations

import json
import sys

from ..config import MatrixSpec, RodSpec

_ROD_DEFAULTS = RodSpec()
_MATRIX_DEFAULTS = MatrixSpec()


def add_rod_matrix_options(parser) -> None:
    """--rod-youngs-modulus-pa, --rod-radius-m, --length-m, --matrix-radius-m, --matrix-poisson."""
    group = parser.add_argument_group("rod and matrix (defaults: the paper's FE case)")
    group.add_argument("--rod-youngs-modulus-pa", type=float, default=_ROD_DEFAULTS.youngs_modulus_pa)
    group.add_argument("--rod-radius-m", type=float, default=_ROD_DEFAULTS.radius_m)
    group.add_argument("--length-m", type=float, default=_ROD_DEFAULTS.length_m)
    group.add_argument("--matrix-radius-m", type=float, default=_MATRIX_DEFAULTS.radius_m)
    group.add_argument("--matrix-poisson", type=float, default=_MATRIX_DEFAULTS.poisson)


def rod_matrix_from_args(args) -> tuple[RodSpec, MatrixSpec]:
    """Validated specs from the parsed options (raises ParameterError naming the bad one)."""
    rod = RodSpec(args.rod_youngs_modulus_pa, args.rod_radius_m, args.length_m)
    matrix = MatrixSpec(args.matrix_radius_m, args.matrix_poisson)
    matrix.check_contains(rod)
    return rod, matrix


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2)
    sys.stdout.write("\n")
