"""``fem-rodmatrix buckle --coupling solid --matrix-length-m M``: a rod shorter than the matrix.

The options of issue 16's short rod (docs/short_rods.md): the matrix length, the rod's start, the
grading of the rod's end elements. They select :func:`fem_rodmatrix.fem.axisym_short.solve_short_rod`
(the solid-rod harmonic model loaded by the platens: shear-lag pre-stress, then the critical applied
strain). Checked here before any mesh is built; the output is the ShortRodResult's.
"""

from __future__ import annotations

from .. import console
from ..config import DEFAULT_END_SIZE_OVER_A
from ..errors import ParameterError


def add_short_rod_options(parser) -> None:
    g = parser.add_argument_group("rod shorter than the matrix (--model axisym --coupling solid; docs/short_rods.md)")
    g.add_argument("--matrix-length-m", type=float, metavar="M", help="matrix length in m (>= --length-m; default "
                   "the rod's length: the rod spans the matrix); a longer matrix embeds the rod, which is then "
                   "loaded by the matrix's compression (shear lag)")
    g.add_argument("--rod-start-m", type=float, metavar="M", help="the rod's start from the matrix end x = 0 in m "
                   "(0 .. matrix length - rod length; default centred)")
    g.add_argument("--rod-end-size-over-a", type=float, metavar="X", help="rod element length at an embedded rod "
                   f"end over the rod radius (default {DEFAULT_END_SIZE_OVER_A:g}; 0 = uniform rod elements)")


def wants_short_rod(args) -> bool:
    """Whether any short-rod option was given."""
    return any(getattr(args, name) is not None for name in ("matrix_length_m", "rod_start_m", "rod_end_size_over_a"))


def check_short_rod_args(args) -> None:
    """The combinations the short rod supports, before anything is built (one ParameterError)."""
    name = next(n for n in ("matrix_length_m", "rod_start_m", "rod_end_size_over_a") if getattr(args, n) is not None)
    value = getattr(args, name)
    if args.coupling != "solid":
        raise ParameterError(name, value, "only with --coupling solid (the short rod is the solid-rod model, "
                             "harmonic or --model 3d)")
    if args.rod_theory != "euler-bernoulli":
        raise ParameterError("rod_theory", args.rod_theory, "left out with a short rod (the rod is an elastic solid: "
                             "no beam theory)")
    for other, why in (("vtk", "writes no fields"), ("accuracy", "has no a-priori estimate")):
        if getattr(args, other) is not None:
            raise ParameterError(other, getattr(args, other), f"not with a short rod (--{name.replace('_', '-')}: "
                                 f"the short-rod model {why})")


def solve_short_rod_from_args(args, case, solver):
    """The ShortRodResult of the options (mesh: the level's axial count on the rod, radial layers in
    the rod ~ a quarter of the axial element size, as ``--coupling solid``; ``--model 3d``: the 3D
    solid rod's mesh, :func:`_solve_3d`)."""
    from ..config import RodPlacement
    from ..fem.axisym_short import ShortRodMesh, solve_short_rod

    placement = RodPlacement(matrix_length_m=args.matrix_length_m, rod_start_m=args.rod_start_m)
    if args.model == "3d":
        return _solve_3d(args, case, solver, placement)
    from .solid_rod import solid_rod_counts

    n_x, n_rod, n_r = solid_rod_counts(args, case.rod)
    mesh = ShortRodMesh.for_placement(case.geometry, placement, n_x, n_rod, n_r, args.rod_end_size_over_a)
    return solve_short_rod(case.geometry, placement, case.eta, case.ends, mesh, solver.n_modes)


def _solve_3d(args, case, solver, placement):
    """The short rod in the 3D solid-rod model (fem/solid3d_short.py) on the mesh of
    :func:`~fem_rodmatrix.commands.solid_rod.solid_rod_3d_mesh`, refused above the 3D dof and memory
    budget before meshing (its size from ``short_rod_mesh_size``: the matrix beyond the rod adds layers)."""
    from ..fem.solid3d_short import short_rod_mesh_size, solve_short_rod_3d
    from .common import check_solid_3d_size
    from .solid_rod import solid_rod_3d_mesh

    mesh = solid_rod_3d_mesh(args, case.geometry)
    mixed = (args.formulation or "mixed") == "mixed"
    dofs, memory_gb = short_rod_mesh_size(case.geometry, placement, mesh, args.rod_end_size_over_a, mixed)
    check_solid_3d_size(dofs, memory_gb, "3D short-rod", args.level)
    console.info(f"3D short rod: {dofs} dofs, ~{memory_gb:.2g} GB estimated")
    return solve_short_rod_3d(case.geometry, placement, case.eta, case.ends, mesh, solver.n_modes,
                              formulation=args.formulation or "mixed", end_size_over_a=args.rod_end_size_over_a)


def format_short_rod(short, buckling_text: str) -> str:
    """The short rod's figures above the buckling table (whose f are the rod's peak force)."""
    fields = short.short_rod_fields()
    lines = [
        f"short rod: matrix length {fields['matrix_length_m']:g} m, rod from x = {fields['rod_start_m']:g} m",
        f"critical applied strain eps_cr = {fields['critical_strain']:.6g}; rod's peak force "
        f"{fields['peak_force_n']:.6g} N (f_peak = {fields['f_peak']:.6g}); as an applied-strain force "
        f"f_eps = {fields['f_applied_strain']:.6g}; transfer efficiency N_max/(E_r A eps) = "
        f"{fields['transfer_efficiency']:.4g}",
        "(below: f = the rod's peak force at each mode's critical strain)",
        "",
    ]
    return "\n".join(lines) + buckling_text
