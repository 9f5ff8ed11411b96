"""``fem-rodmatrix buckle``: linear buckling of the rod in the matrix by an FE model.

The FE models come from the registry (:mod:`fem_rodmatrix.models`, imported only when used: dolfinx
stays out of ``--help``). The parsed options become a BucklingCase, a SolverSpec and registry
:class:`~fem_rodmatrix.models.ModelOptions` here (nothing outside ``commands/`` reads argparse); every
model shares the case, solver, output and JSON code below.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .. import console, lifecycle, models
from ..config import (COUPLINGS, ETA_MAX, MATRIX_ENDS, OUTER_SURFACE, ROD_ENDS, eta_from_matrix_modulus,
                      matrix_youngs_modulus_pa)
from ..errors import (ParameterError, require_choice, require_integer_at_least, require_nonnegative,
                      require_open_interval)
from ..fem.symmetry import SYMMETRY_CHOICES  # imports no dolfinx
from .common import (add_linear_solver_options, add_rod_matrix_options, add_scene_options, choice_option, print_json,
                     rod_matrix_from_args)
from .short_rod import add_short_rod_options, check_short_rod_args, format_short_rod, wants_short_rod

if TYPE_CHECKING:
    from ..result import BucklingResult
    from ..solve.case import BucklingCase, SolverSpec

#: the FE models of the registry (``winkler`` has its own command)
FE_MODELS = models.model_names(finite_element=True)
#: distinct modes written by --vtk at most
VTK_MODES = 4


SOLVERS = ("condensed", "full")
#: couplings of ``buckle``: the registry's plus the harmonic model's solid-rod reference
BUCKLE_COUPLINGS = (*COUPLINGS, "solid")
LEVELS = ("coarse", "default", "fine")
CELLS = ("triangle", "quadrilateral")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "buckle",
        help="FE linear buckling: f_n, f_cr, Delta f/f_cr, K_eff(n) (axisym or 3d model)",
        description="Linear buckling of the rod embedded in the matrix cylinder. f is in units of "
        "pi^2 E_r I_r / L^2 (1 = Euler load of the pinned bare rod); eta = E_m L^4 / (E_r I_r) "
        "(0 = bare rod). Defaults: the paper's FE case, pinned rod, sliding matrix ends, outer "
        "surface held laterally (sleeve). Stage times go to stderr, results to stdout.",
    )
    choice_option(p, "--model", FE_MODELS, "axisym: harmonic meridian model (fast; exact 3D physics for "
                  "this axisymmetric geometry); 3d: gmsh cylinder or block, 3D elasticity (default axisym; with "
                  "--accuracy: axisym for the concentric cylinder, 3d for other scenes)", default=None)
    stiffness = p.add_mutually_exclusive_group(required=True)
    stiffness.add_argument("--eta", type=float, help="dimensionless matrix stiffness E_m L^4/(E_r I_r), "
                           f"0 to {ETA_MAX:.0e}".replace("e+", "e"))
    stiffness.add_argument("--matrix-youngs-modulus-pa", type=float, metavar="PA", help="the matrix "
                           "Young's modulus E_m in Pa instead of eta (eta follows from the rod options)")
    choice_option(p, "--ends", ROD_ENDS, "rod ends: pinned (w = 0) or clamped (w = w' = 0)", default="pinned")
    choice_option(p, "--outer", OUTER_SURFACE, "outer surface r = R: free, sleeve (lateral displacement "
                  "held, axially free) or fixed", default="sleeve")
    choice_option(p, "--matrix-ends", MATRIX_ENDS, "matrix end faces: sliding (lateral held, axially free; "
                  "the exact-reference case), glued or free", default="sliding")
    choice_option(p, "--coupling", BUCKLE_COUPLINGS, "rod-matrix coupling: surface (resolved rod radius), line "
                  "(3d only; Abaqus *EMBEDDED style, drifts with the mesh) or solid (the rod meshed "
                  "as an elastic solid, no beam theory, the reference of docs/rod_theory.md; slower)", default="surface")
    p.add_argument("--accuracy", type=float, metavar="REL", help="pick the model (harmonic for the concentric "
                   "cylinder, 3d otherwise) and the mesh (and harmonic rod theory) whose a-priori error estimate on "
                   "f_1, f_2 is <= REL (1e-5..0.05; docs/resolution.md), instead of --level")
    p.add_argument("--modes", type=int, default=6, help="number of distinct modes to compute (>= 2, at most "
                   "the rod's free dofs per plane: 96 for the default pinned mesh)")
    choice_option(p, "--solver", SOLVERS, "condensed (Schur complement on the rod dofs + dense eigensolve) or "
                  "full (SLEPc shift-and-invert on the whole system)", default="condensed")
    p.add_argument("--global-threshold", type=float, default=0.5, help="participation (outer-surface "
                   "over rod lateral displacement) from which a mode counts as global")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object on stdout")
    p.add_argument("--vtk", metavar="DIR", help="write the lowest modes for ParaView into DIR")
    add_rod_matrix_options(p)
    add_scene_options(p)
    add_linear_solver_options(p)
    add_short_rod_options(p)
    choice_option(p, "--rod-theory", models.ROD_THEORIES, "rod theory: euler-bernoulli, or "
                  "timoshenko (shear-deformable, Cowper shear factor of a solid circle kappa = 6 (1 + nu_r) / "
                  "(7 + 6 nu_r), 0.886 at nu_r = 0.3; tied to the matrix through the section rotation; with the "
                  "geometric stiffness of the tilting section; see docs/rod_theory.md)", default="euler-bernoulli")
    _add_discretisation_options(p)
    p.set_defaults(func=run)


def _add_discretisation_options(p) -> None:
    """The mesh, formulation and symmetry options of both FE models and the harmonic meridian's."""
    from ..fem.axisym import FORMULATIONS

    mesh = p.add_argument_group("discretisation (both models)")
    choice_option(mesh, "--formulation", FORMULATIONS, "mixed (P2/P1 or Q2/Q1 displacement-pressure) or "
                  "displacement (P2/Q2 only; locks as nu -> 0.5)", default="mixed")
    choice_option(mesh, "--level", LEVELS, "refinement level", default="default")
    choice_option(mesh, "--symmetry", SYMMETRY_CHOICES, "3d: auto solves a scene with mirror planes through the rod "
                  "axis on a quarter or half of its section (the full model's spectrum to round-off, several times "
                  "faster; docs/symmetry.md), off the whole section", default="auto")
    mesh.add_argument("--rod-element-size-m", type=float, metavar="M", help="element length along the rod in "
                      "m (overrides the level's axial count)")
    ax = p.add_argument_group("axisym options")
    ax.add_argument("--refine", type=int, default=0, help="uniform refinements of the meridian mesh (each "
                    "halves both element sizes)")
    ax.add_argument("--n-x", type=int, help="axial elements (overrides the level)")
    ax.add_argument("--n-r", type=int, help="radial elements, geometric in r (overrides the level)")
    choice_option(ax, "--cell", CELLS, "meridian cell type", default="triangle")


def case_from_args(args) -> tuple[BucklingCase, SolverSpec]:
    """BucklingCase and SolverSpec from the parsed options (ParameterError on bad input)."""
    from ..solve.case import BucklingCase, SolverSpec

    require_choice("ends", args.ends, ROD_ENDS)
    require_choice("outer", args.outer, OUTER_SURFACE)
    require_choice("matrix_ends", args.matrix_ends, MATRIX_ENDS)
    require_choice("coupling", args.coupling, BUCKLE_COUPLINGS)
    require_choice("solver", args.solver, SOLVERS)
    require_choice("rod_theory", args.rod_theory, models.ROD_THEORIES)
    require_choice("symmetry", args.symmetry, SYMMETRY_CHOICES)
    require_integer_at_least("modes", args.modes, 2)
    require_open_interval("global_threshold", args.global_threshold, 0.0, float("inf"))
    rod, matrix = rod_matrix_from_args(args)
    eta = args.eta
    if eta is None:
        eta = eta_from_matrix_modulus(require_nonnegative("matrix_youngs_modulus_pa", args.matrix_youngs_modulus_pa),
                                      rod)
    case = BucklingCase(eta=eta, ends=args.ends, outer=args.outer, matrix_ends=args.matrix_ends,
                        rod=rod, matrix=matrix)
    solver = SolverSpec(method=args.solver, n_modes=args.modes, global_threshold=args.global_threshold)
    return case, solver


def model_options_from_args(args, solver) -> models.ModelOptions:
    """Registry options (mesh level and overrides, formulation, solver) from the parsed options."""
    return models.ModelOptions(level=args.level, coupling=args.coupling, rod_element_size_m=args.rod_element_size_m,
                               n_x=args.n_x, n_r=args.n_r, refine=args.refine, cell=args.cell,
                               formulation=args.formulation or "mixed", method=solver.method,
                               rod_theory=args.rod_theory, symmetry=args.symmetry,
                               mesh_spec=getattr(args, "accuracy_mesh_spec", None))


def apply_accuracy(args, case: BucklingCase) -> tuple[tuple, tuple]:
    """``--accuracy``: the model, mesh and rod theory it picks (solve/accuracy3d_choice.py) written into
    ``args`` (model; harmonic: n_x, n_r, rod_theory; 3D: ``accuracy_mesh_spec``), the choice reported on
    stderr; returns (its warnings, the mesh-description items ``accuracy`` and ``accuracy_choice``),
    both empty without --accuracy."""
    if args.accuracy is None:
        return (), ()
    from ..solve.accuracy import check_accuracy
    from ..solve.accuracy3d_choice import choice_summary, choice_warnings, choose_model

    rel = check_accuracy(args.accuracy)
    given = [name for name in ("n_x", "n_r", "rod_element_size_m") if getattr(args, name) is not None]
    if args.coupling != "surface" or given or args.refine:
        raise ParameterError("accuracy", rel, "the surface coupling without --n-x, --n-r, --rod-element-size-m, "
                             "--refine (it picks the mesh)")
    choice = choose_model(case.geometry, case.eta, case.ends, rel, model=args.model)
    args.model = choice.model
    if choice.model == "3d":
        args.accuracy_mesh_spec, args.rod_theory = choice.mesh_spec, choice.rod_theory
    else:
        args.n_x, args.n_r, args.rod_theory = choice.n_x, choice.n_r, choice.rod_theory
    console.info(choice_summary(choice, rel))
    return choice_warnings(choice, rel), (("accuracy", rel), ("accuracy_choice", choice.as_dict()))


def solve_from_args(args, case: BucklingCase, solver: SolverSpec) -> BucklingResult:
    """Prepare the ``--model`` for the case's geometry, solve at its eta and ends, write ``--vtk``."""
    if args.coupling == "solid":
        from .solid_rod import solve_solid_rod

        return solve_solid_rod(args, case, solver)
    options = model_options_from_args(args, solver)  # each model checks its formulations
    prepared = models.prepare(args.model, case.geometry, options, defaults=case)
    solution = prepared.solve_with_vectors(case.eta, case.ends, solver.n_modes, solver.global_threshold)
    if args.vtk:
        prepared.write_modes(args.vtk, solution, n_modes=VTK_MODES)
    return solution.result


def run(args) -> int:
    case, solver = case_from_args(args)
    if args.model is None:  # the harmonic model, unless --accuracy is asked for a scene it cannot solve
        args.model = "3d" if args.accuracy is not None and not case.geometry.matrix.axisymmetric else "axisym"
    require_choice("model", args.model, FE_MODELS)
    if args.model != "3d" and args.symmetry != "auto":
        raise ParameterError("symmetry", args.symmetry, "auto for --model axisym (the harmonic model is already one "
                             "Fourier harmonic; --symmetry is the 3D model's)")
    if args.model == "axisym" and args.coupling == "line":
        raise ParameterError("coupling", args.coupling, "surface or solid for --model axisym (the harmonic model "
                             "resolves the rod radius)")
    if wants_short_rod(args):
        check_short_rod_args(args)
        return _run_short_rod(args, case, solver)
    extra_warnings, extra_mesh = apply_accuracy(args, case)
    if args.vtk:  # refuse before the solve, and without creating anything
        from ..errors import require_writable_directory

        require_writable_directory("vtk", args.vtk)
    n_axial, n_r = _axial_and_radial_counts(args, case)
    _check_mode_count(args.modes, n_axial, case.ends)
    from .common import precheck_resolution

    precheck_resolution(case.rod, case.matrix, case.eta, case.ends, case.matrix_ends, n_axial, n_r)
    result = solve_from_args(args, case, solver)
    console.info(f"eigensolve: {dict(result.timings_s).get('eigen', 0.0):.2f} s")
    if lifecycle.launched_rank() != 0:  # under mpirun only rank 0 prints
        return 0
    if extra_mesh:
        from dataclasses import replace

        result = replace(result, warnings=tuple(result.warnings) + extra_warnings, mesh=tuple(result.mesh) + extra_mesh)
    for w in result.warnings:
        console.warn(w)
    if args.json:
        print_json(result.to_json())
    else:
        print(format_result(result))
    return 0


def _run_short_rod(args, case: BucklingCase, solver: SolverSpec) -> int:
    """``buckle`` with a rod shorter than the matrix (commands/short_rod.py): the same checks of the
    mode count, then the ShortRodResult on stdout (JSON with its ``short_rod`` section, or text)."""
    from .short_rod import solve_short_rod_from_args

    n_axial, _ = _axial_and_radial_counts(args, case)
    _check_mode_count(args.modes, n_axial, case.ends)
    short = solve_short_rod_from_args(args, case, solver)
    if lifecycle.launched_rank() != 0:
        return 0
    for w in short.buckling.warnings:
        console.warn(w)
    if args.json:
        print_json(short.to_json())
    else:
        print(format_short_rod(short, format_result(short.buckling)))
    return 0


def _axial_and_radial_counts(args, case) -> tuple[int, int | None]:
    """Rod elements and (axisym) radial layers of the mesh the options select, before any mesh is
    built (:func:`~fem_rodmatrix.commands.common.mesh_counts`; the solid rod's:
    :func:`~fem_rodmatrix.commands.solid_rod.solid_rod_counts`)."""
    from .common import mesh_counts

    if args.coupling == "solid":
        from .solid_rod import solid_rod_counts

        require_choice("level", args.level, LEVELS)
        n_x, _, n_r = solid_rod_counts(args, case.rod)
        return n_x, (n_r if args.model == "axisym" else None)
    options = models.ModelOptions(level=args.level, coupling=args.coupling, rod_element_size_m=args.rod_element_size_m,
                                  n_x=args.n_x, n_r=args.n_r, refine=args.refine, cell=args.cell,
                                  mesh_spec=getattr(args, "accuracy_mesh_spec", None))
    if args.model != "axisym":  # MeridianMeshSpec checks the harmonic level itself ("mesh level")
        require_choice("level", args.level, LEVELS)
    return mesh_counts(args.model, case.geometry, options)


def _check_mode_count(modes: int, n_axial: int, ends: str) -> None:
    """At most as many distinct modes as the rod has free dofs in one plane (the eigenproblem's size)."""
    from ..rod.beam import HermiteBeam

    cap = int(HermiteBeam.uniform(n_axial).free_dofs(ends).size)
    if modes > cap:
        raise ParameterError("modes", modes, f"an integer in 2..{cap} (the free rod dofs of one plane with "
                             f"{n_axial} rod elements and {ends} ends; smaller rod elements allow more)")


def format_result(result) -> str:
    """Human-readable table of a BucklingResult (an off-axis scene adds each mode's plane angle to the
    offset direction, 0 = along it)."""
    mesh = dict(result.mesh)
    angles = mesh.get("mode_plane_angles_deg")
    lines = [
        f"model {result.model} ({result.coupling}), eta = {result.eta:g}, ends {result.ends}, outer "
        f"{result.outer}, matrix ends {result.matrix_ends}, solver {result.solver}",
        f"dofs {result.dofs}, preparation {result.prepare_time_s:.2f} s, solve {result.wall_time_s:.2f} s, "
        f"max residual {result.residual_max:.1e}",
        f"E_m = {matrix_youngs_modulus_pa(result.eta, result.rod):.6g} Pa; f in units of pi^2 E_r I_r / L^2 = "
        f"{result.rod.euler_load_n:.6g} N",
        f"f_cr = {_fmt(result.f_cr)} ({_fmt(result.f_cr * result.rod.euler_load_n)} N)   "
        f"Delta f/f_cr = {_fmt(result.delta_f_over_f_cr)}   critical n = {result.critical_n}",
        "",
        f"{'f':>12} {'n':>3} {'plane':>5} {'kind':>6} {'symmetry':>13} {'participation':>13}"
        + (f" {'angle_deg':>9}" if angles else ""),
    ]
    if angles:
        widths, centres = mesh.get("block_half_widths_m"), result.matrix.rod_positions_m
        shape = f"block {2 * widths[0]:g} x {2 * widths[1]:g} m (y x z)" if widths else "cylinder"
        where = (f"rods at (y, z) = {'; '.join(f'({y:g}, {z:g})' for y, z in centres)} m" if centres
                 else f"rod offset e = {mesh['rod_offset_m']:g} m along +y")
        lines.insert(1, f"scene: {shape}, {where}; angle_deg = angle of the mode's deflection to +y (0 along it, 90 "
                     "across it)")
    rods = _rod_columns(mesh)
    if rods:
        lines[-1] += "  rods (amplitude, - in opposition)"
    for k, m in enumerate(result.modes):
        lines.append(f"{m.f:12.6f} {m.n:3d} {m.plane:>5} {m.kind:>6} {m.symmetry:>13} {m.participation:13.3e}"
                     + (f" {angles[k]:9.2f}" if angles else "") + (f"  {rods[k]}" if rods else ""))
    if result.k_eff:
        lines += ["", f"{'n':>3} {'k_eff':>12} {'K_eff/G_m':>10}"]
        lines += [f"{k.n:3d} {k.k:12.4f} {k.K_over_G:10.5f}" for k in result.k_eff[:10]]
    return "\n".join(lines)


def _rod_columns(mesh: dict) -> list[str]:
    """Several rods: per mode, each rod's amplitude (over the largest) signed by its phase with the
    most deflected rod (``+1.00 -0.98``: the two move alike in opposition); [] for one rod."""
    amplitudes, correlations = mesh.get("mode_rod_amplitudes"), mesh.get("mode_rod_correlations")
    if not amplitudes:
        return []
    return [" ".join(f"{a if c >= 0 else -a:+.2f}" for a, c in zip(amp, cor))
            for amp, cor in zip(amplitudes, correlations)]


def _fmt(x) -> str:
    return "n/a" if x != x else f"{x:.6g}"  # NaN check
