"""``fem-rodmatrix sweep``: run (or resume) the eta sweep of a study and write its report.

Progress, warnings and the ``interrupted: ...`` line go to stderr (and ``OUT/sweep.log``); the only
stdout line is ``report: PATH``. Ctrl-C saves the tables and exits with status 130; running the same
command resumes. A directory holding another study is refused unless ``--force``, which moves its
outputs into ``OUT/superseded/TIME/`` and starts afresh (see :mod:`fem_rodmatrix.sweep`).
"""

from __future__ import annotations

import os
import sys

from ..errors import ParameterError
from .common import add_linear_solver_options


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="run or resume a study's eta sweep", description=__doc__)
    p.add_argument("--study", default="paper_fe", help="study name in studies/ or a path to a TOML file")
    p.add_argument("--out", default=None, help="output directory (default runs/STUDY)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a study value by dotted key, e.g. eta.points=5 or case.mesh=coarse")
    p.add_argument("--no-report", action="store_true", help="skip the report at the end")
    p.add_argument("--force", action="store_true",
                   help="start afresh: move the directory's previous results into OUT/superseded/TIME/ (needed "
                        "when OUT holds another study)")
    add_linear_solver_options(p)
    p.set_defaults(func=run)


def preflight(study) -> None:
    """Refuse, before anything is written, a study whose FE cases cannot resolve their largest eta:
    per FE case the mesh sizes are validated (meridian caps, 3D mesh budget) and
    :func:`~fem_rodmatrix.commands.common.precheck_resolution` (the check ``buckle`` makes before
    meshing) runs for each rod end at the case's largest eta, so a sweep is not stopped half-way by a
    point its mesh cannot resolve. An ``accuracy`` case is checked on the mesh its choice picked
    (:func:`fem_rodmatrix.backends.case_accuracy_choice`), not on its level's."""
    from ..backends import case_accuracy_choice, case_geometry, case_options
    from .common import mesh_counts, precheck_resolution

    for index, case in enumerate(study.cases):
        eta = float(max(study.eta_values(case)))
        if case.model == "winkler" or eta <= 0:
            continue
        if case.model == "3d" and case.coupling == "solid":
            _check_solid_3d_case(study, case, index)
            continue
        matrix = study.matrix_for(case)
        choice = case_accuracy_choice(study, case) if case.accuracy is not None else None
        n_axial, n_radial = mesh_counts(case.model, case_geometry(study, case),
                                        case_options(case, choice.choice if choice else None),
                                        parameter=f"case.{index}.rod_element_size_m")
        key, value = ("accuracy", case.accuracy) if choice else ("mesh", case.mesh)
        for ends in study.ends:
            try:
                precheck_resolution(study.rod, matrix, eta, ends, case.matrix_ends, n_axial, n_radial)
            except ParameterError as exc:
                raise ParameterError(f"case.{index}.{key}", value,
                                     f"a mesh that resolves eta = {eta:.4g} ({case.label}, {ends} rod): {exc.allowed}"
                                     ) from None


def _check_solid_3d_case(study, case, index: int) -> None:
    """A 3D solid-rod case's mesh against the dof and memory budget (as buckle's), before anything is
    written (ParameterError naming ``case.N.mesh``)."""
    from ..backends import case_geometry, solid_rod_3d_size, solid_rod_options
    from .common import check_solid_3d_size

    try:
        _, dofs, memory_gb = solid_rod_3d_size(case_geometry(study, case), case, solid_rod_options(case))
        check_solid_3d_size(dofs, memory_gb, f"3D solid-rod ({case.label})", case.mesh)
    except ParameterError as exc:
        name = "mesh" if exc.parameter == "level" else exc.parameter
        raise ParameterError(f"case.{index}.{name}", exc.value, exc.allowed) from None


def run(args) -> int:
    from ..errors import require_writable_directory
    from ..post.report import build_report
    from ..study import load_study
    from ..sweep import run_sweep

    from ..atomic import OutputError
    from ..sweep import SweepInterrupted
    from ..sweep_ranks import FollowerExit, Ranks

    study = load_study(args.study, args.set)
    out = args.out or f"runs/{study.name}"
    require_writable_directory("--out", out)
    preflight(study)
    try:
        run_sweep(study, out, force=args.force)
    except SweepInterrupted:  # the message is on stderr already
        return 130
    except FollowerExit as exc:  # mpirun: rank 0 said why
        return int(exc.code)
    if not args.no_report and Ranks().root:
        report = build_report(out)
        try:
            print(f"report: {report}", flush=True)
        except BrokenPipeError:
            raise
        except OSError as exc:  # stdout on a full device (/dev/full): say so once, no second error at exit
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
            raise OutputError("standard output", exc) from None
    return 0
