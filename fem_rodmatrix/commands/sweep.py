"""``fem-rodmatrix sweep``: run (or resume) the eta sweep of a study and write its report."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="run or resume a study's eta sweep", description=__doc__)
    p.add_argument("--study", default="paper_fe", help="study name in studies/ or a path to a TOML file")
    p.add_argument("--out", default=None, help="output directory (default runs/STUDY)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a study value by dotted key, e.g. eta.points=5 or case.mesh=coarse")
    p.add_argument("--no-report", action="store_true", help="skip the report at the end")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..post.report import build_report
    from ..study import load_study
    from ..sweep import run_sweep

    study = load_study(args.study, args.set)
    out = args.out or f"runs/{study.name}"
    run_sweep(study, out)
    if not args.no_report:
        print(f"report: {build_report(out)}")
    return 0
