"""``fem-rodmatrix postbuckle``: the shape after buckling (planar wave or coil) of a geometrically
exact rod on a lateral foundation, followed in the end shortening (fem_rodmatrix.postbuckle)."""

from __future__ import annotations

from .. import console
from ..config import ETA_MAX, OUTER_SURFACE, eta_from_matrix_modulus
from ..errors import ParameterError, require_choice, require_integer_at_least, require_nonnegative
from .common import (add_linear_solver_options, add_rod_matrix_options, choice_option, print_json,
                     rod_matrix_from_args)

MAX_SEEDS = 1000


def register(subparsers) -> None:
    from ..postbuckle.case import AXIAL, ENDS, POSTBUCKLE_FOUNDATIONS

    p = subparsers.add_parser(
        "postbuckle",
        help="post-buckling of the rod: planar or coiled, b/a, wavelength, twist (geometrically exact rod)",
        description="Follow the stable equilibria of a geometrically exact (Kirchhoff) rod with twist on a "
        "lateral foundation under end shortening (displacement control), from a small seeded imperfection "
        "to --strain, and report at each report strain the paper's minimum-area ellipse ratio b/a "
        "(planar if b/a < 0.2), wavelength, half-wave counts, twist, writhe and end torque, beside the linear "
        "f_cr and Delta f/f_cr of the same case. Results on stdout, progress on stderr.",
    )
    stiffness = p.add_mutually_exclusive_group(required=True)
    stiffness.add_argument("--study", metavar="TOML", help="run a post-buckling study: a file, or the name of one in studies/postbuckle/ "
                           "(table_s2, seeds_ensemble, paper_fe_postbuckle, tolerance_example): "
                           "every point x ends x seed, resumable, into --out, with a table, a b/a figure and "
                           "report.md (the other case options then come from the file)")
    stiffness.add_argument("--k", type=float, help="spring constant k of --foundation radial-springs (Su et "
                           "al. 2014 units: K L^4 / (pi^4 E_r I_r), the paper's k_dim)")
    stiffness.add_argument("--eta", type=float, help=f"matrix stiffness E_m L^4/(E_r I_r), 0 to {ETA_MAX:.0e}, "
                           "for the matrix foundations".replace("e+", "e"))
    stiffness.add_argument("--matrix-youngs-modulus-pa", type=float, metavar="PA", help="E_m in Pa instead of eta")
    choice_option(p, "--ends", ENDS, "pinned (ends held on the axis, free to turn and twist) or clamped "
                  "(end tangents along the axis, end frames fixed: twist builds up as the rod coils)",
                  default="pinned")
    choice_option(p, "--foundation", POSTBUCKLE_FOUNDATIONS, "radial-springs (with --k; the paper's rod "
                  "simulations), an analytic matrix foundation (one k_n per half-wave count; exact-finite is "
                  "exact for sliding matrix ends), axisym or 3d (the condensed harmonic or 3D FE model, meshed with the rod's "
                  "elements); default "
                  "radial-springs with --k, exact-finite with --eta", default=None)
    choice_option(p, "--axial", AXIAL, "the matrix's resistance to the axial slip of the rod's material points: "
                  "auto (matrix for every matrix foundation, free for radial-springs), matrix, free", default="auto")
    choice_option(p, "--torsion", AXIAL, "the matrix's resistance to the rotation of the rod's section about its "
                  "axis (k_t = 4 pi G_m a^2, times R^2/(R^2 - a^2) in a held cylinder): auto (matrix for every matrix "
                  "foundation, free for radial-springs), matrix, free", default="auto")
    p.add_argument("--axial-k", type=float, default=0.0, metavar="K_A", help="axial springs of --foundation "
                   "radial-springs, in the units of --k (pi^4 k_a E_r I_r / L^4 per unit length; default 0: axially free "
                   "as in the paper)")
    p.add_argument("--strain", type=float, default=0.05, help="final end shortening / L (0 < strain <= 0.3)")
    p.add_argument("--report-strains", default="0.03,0.05", metavar="S1,S2", help="strains at which the shape "
                   "is measured (comma-separated, each <= --strain)")
    p.add_argument("--seeds", type=int, default=1, help=f"imperfection seeds to run (1..{MAX_SEEDS}): an "
                   "ensemble reports the spread of b/a and the coiled fraction")
    p.add_argument("--seed", type=int, default=0, help="first seed")
    p.add_argument("--imperfection-amplitude", type=float, default=1e-3, metavar="A", help="largest equivalent "
                   "initial deflection, in rod radii (a random mix of the lowest linear modes in both planes)")
    p.add_argument("--elements", type=int, default=200, help="rod elements (8..1000)")
    p.add_argument("--max-step", type=float, default=2e-3, help="largest strain step of the path-following")
    choice_option(p, "--outer", OUTER_SURFACE, "outer matrix surface for the matrix foundations", default="sleeve")
    p.add_argument("--level", default="default", help="mesh level of --foundation axisym or 3d (coarse, default, "
                   "fine; the axial element count is the rod's)")
    p.add_argument("--json", action="store_true", help="print the results as one JSON object")
    p.add_argument("--out", metavar="DIR", help="run directory of --study (default runs/STUDY)")
    p.add_argument("--force", action="store_true", help="with --study: move a previous study's outputs in --out "
                   "to superseded/ and start afresh")
    p.add_argument("--vtk", metavar="DIR", help="write the path as a VTK time series (.pvd) and the report "
                   "states into DIR, with pictures of each state and of the force curve")
    add_rod_matrix_options(p)
    add_linear_solver_options(p)
    p.set_defaults(func=run)


def _strains(text: str) -> tuple:
    try:
        return tuple(float(s) for s in str(text).split(",") if s.strip())
    except ValueError:
        raise ParameterError("report_strains", text, "comma-separated numbers, e.g. 0.03,0.05") from None


def spec_from_args(args):
    """A validated PostbuckleSpec (ParameterError names the bad option)."""
    from ..postbuckle.case import PostbuckleSpec

    rod, matrix = rod_matrix_from_args(args)
    eta = args.eta
    if args.matrix_youngs_modulus_pa is not None:
        eta = eta_from_matrix_modulus(require_nonnegative("matrix_youngs_modulus_pa", args.matrix_youngs_modulus_pa),
                                      rod)
    foundation = args.foundation or ("radial-springs" if args.k is not None else "exact-finite")
    return PostbuckleSpec(ends=args.ends, foundation=foundation, k=args.k, eta=eta, rod=rod, matrix=matrix,
                          outer=args.outer, n_elements=args.elements, max_strain=args.strain,
                          report_strains=_strains(args.report_strains),
                          imperfection_amplitude=args.imperfection_amplitude, seed=args.seed,
                          max_step=args.max_step, fe_level=args.level, axial=args.axial, axial_k=args.axial_k,
                          torsion=args.torsion)


def run(args) -> int:
    from ..postbuckle.equilibrium import NotConverged

    if args.study:
        return run_study_from_args(args)
    if args.out or args.force:
        raise ParameterError("out" if args.out else "force", args.out or True, "only with --study")
    try:
        return run_single(args)
    except NotConverged as exc:
        console.error(f"{exc}; try a smaller --max-step or more --elements")
        return 1


def run_study_from_args(args) -> int:
    """``--study FILE``: the study's runs into ``--out`` (resumable), its table on stdout."""
    from ..postbuckle import campaign
    from ..postbuckle.study import load_study

    study = load_study(args.study)
    out = args.out or f"runs/{study.name}"
    rows = campaign.run_study(study, out, force=args.force)
    table = campaign.point_table(study, rows)
    if args.json:
        print_json(table)
    else:
        print(campaign.report_text(study, table, rows))
        print(f"outputs in {out}")
    return 0


def run_single(args) -> int:
    from dataclasses import replace

    spec = spec_from_args(args)
    require_choice("outer", args.outer, OUTER_SURFACE)
    seeds = require_integer_at_least("seeds", args.seeds, 1)
    if seeds > MAX_SEEDS:
        raise ParameterError("seeds", args.seeds, f"an integer in 1..{MAX_SEEDS}")
    if args.vtk:
        from ..errors import require_writable_directory

        require_writable_directory("vtk", args.vtk)
    from ..postbuckle.case import build_foundation
    from ..postbuckle.run import run_case, summarise

    with console.stage("foundation"):
        prepared = build_foundation(spec)
    progress = console.Progress(seeds)
    runs = []
    for i in range(seeds):
        run_spec = replace(spec, seed=spec.seed + i)
        result = run_case(run_spec, prepared, progress=_step_logger(run_spec), keep_series=bool(args.vtk))
        runs.append(result)
        last = result["states"][-1]
        progress.step(f"seed {run_spec.seed}: b/a = {last['b_over_a']:.3f} ({last['shape']}) at "
                      f"{100 * last['strain']:g} %, {result['steps']} steps")
        for switch in result["switches"]:
            console.info(f"seed {run_spec.seed}: {switch['kind']} at strain {switch['strain']:.6g}")
    if args.vtk:
        _write_outputs(args.vtk, spec, runs)
    output = {"case": _case_record(spec), "runs": _strip_series(runs), "summary": summarise(runs)}
    if args.json:
        print_json(output)
    else:
        print(format_output(output))
    return 0


def _step_logger(spec):
    def log(strain, state):
        console.debug(f"seed {spec.seed}: strain {strain:.6g}, force {state.force:.6g} E I / L^2, "
                      f"{state.iterations} Newton iterations")
    return log


def _strip_series(runs: list[dict]) -> list[dict]:
    return [{k: v for k, v in r.items() if k != "series"} for r in runs]


def _case_record(spec) -> dict:
    from dataclasses import asdict

    record = asdict(spec)
    record["report_strains"] = list(spec.report_strains)
    record["euler_load_n"] = spec.rod.euler_load_n
    return record


def _write_outputs(directory, spec, runs) -> None:
    from pathlib import Path

    from ..postbuckle import figures, vtk_series

    for result in runs:
        seed_dir = Path(directory) / f"seed_{result['seed']}"
        vtk_series.write_series(result, seed_dir)
        figures.force_figure(result, seed_dir / "force.png", euler_load_n=spec.rod.euler_load_n)
        for state in result["states"]:
            figures.shape_figure(state, seed_dir / f"shape_{100 * state['strain']:g}pct.png")
    console.info(f"VTK series and pictures written to {directory}")


def format_output(output: dict) -> str:
    """Human-readable summary: the case, the linear proxy, then one line per seed and report strain."""
    case, runs = output["case"], output["runs"]
    lin = runs[0]["linear"]
    lines = [f"post-buckling, {case['ends']} ends, {runs[0]['foundation']}, {case['n_elements']} rod elements",
             f"linear: f_cr = {lin['f_cr']:.6g} ({lin['f_cr'] * case['euler_load_n']:.4g} N), Delta f/f_cr = "
             f"{lin['delta_f_over_f_cr']:.4g}, critical n = {lin['critical_n']} ({lin['source']})", "",
             f"{'seed':>4} {'strain':>7} {'b/a':>6} {'shape':>7} {'n':>7} {'lambda mm':>9} {'force N':>10} "
             f"{'twist':>7} {'writhe':>7} {'torque N m':>11}"]
    for r in runs:
        for s in r["states"]:
            n = f"{s['half_waves'][0]}/{s['half_waves'][1]}"
            lines.append(f"{r['seed']:>4} {100 * s['strain']:6.2f}% {s['b_over_a']:6.3f} {s['shape']:>7} {n:>7} "
                         f"{1e3 * s['wavelength_m']:9.2f} {s['end_force_n']:10.4g} {s['twist_turns']:7.3f} "
                         f"{s['writhe']:7.3f} {s['end_torque_nm']:11.3e}")
    if len(runs) > 1:
        lines.append("")
        for s in output["summary"]:
            lines.append(f"at {100 * s['strain']:g} %: b/a {s['b_over_a_mean']:.3f} +- {s['b_over_a_std']:.3f} "
                         f"(range {s['b_over_a_min']:.3f}..{s['b_over_a_max']:.3f}), coiled in "
                         f"{100 * s['coiled_fraction']:.0f} % of {s['seeds']} seeds")
    return "\n".join(lines)
