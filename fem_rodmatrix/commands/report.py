"""``fem-rodmatrix report DIR``: rebuild a sweep's plots and report.md from its stored results."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="rebuild the report of a sweep directory", description=__doc__)
    p.add_argument("run_dir", help="sweep output directory (contains results.json and study.json)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..post.report import build_report

    print(f"report: {build_report(args.run_dir)}")  # an incomplete directory is refused before any output
    return 0
