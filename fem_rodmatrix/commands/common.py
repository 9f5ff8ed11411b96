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


#: largest 3D mesh accepted, in P2 displacement dofs. Measured peak memory (docs/benchmarks.md): the
#: default surface mesh (8.8e4 dofs) 1.9 GB, the fine one (2.9e5) 7.1 GB, growing slightly faster than
#: the dofs: ~1e6 would need ~25-30 GB, more than this tool's 24 GB machines have
MAX_3D_DOFS = 1_000_000
#: largest mesh the ``mesh`` command builds (no solve; the tet fine level has ~2.6e6)
MAX_MESH_DOFS = 15_000_000


def check_3d_mesh_budget(rod, matrix, spec, parameter: str = "rod_element_size_m",
                         max_dofs: float = MAX_3D_DOFS) -> None:
    """Refuse a 3D mesh whose estimated size is far beyond what a direct solver can factorise here,
    before gmsh runs (an element size of 1e-6 m would otherwise mesh for hours)."""
    from ..errors import ParameterError
    from ..mesh.spec import estimate_tet_count, resolve_sizes

    sizes = resolve_sizes(rod, matrix, spec, warn=False)
    if spec.variant in ("surface-hex", "surface-prismtet"):
        dofs = 25.5 * sizes.axial_layers * sizes.radial_layers * spec.elements_around_hole
    else:  # tetrahedra: ~4.6 P2 dofs per cell (meshes/README.md)
        dofs = 4.6 * estimate_tet_count(sizes.hole_radius, sizes.outer_radius, sizes.size_at_rod, sizes.grading,
                                        sizes.far_size)
    if dofs > max_dofs:
        raise ParameterError(parameter, getattr(spec, parameter, None),
                             f"a 3D mesh of <= {max_dofs:.2g} P2 dofs (this one: ~{dofs:.2g}, "
                             f"{sizes.axial_layers} axial layers; raise the element sizes)")


def print_json(obj) -> None:
    from ..result import json_safe  # JSON has no NaN/Infinity: null (BucklingResult.to_json names them)

    json.dump(json_safe(obj)[0], sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")
