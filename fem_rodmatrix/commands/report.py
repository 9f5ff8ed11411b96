"""``fem-rodmatrix report DIR``: rebuild a sweep's plots and report.md from its stored results."""

from __future__ import annotations


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="rebuild the report of a sweep directory", description=__doc__)
    p.add_argument("run_dir", help="sweep output directory (contains results.json)")
    p.set_defaults(func=run)


def run(args) -> int:
    import json
    from pathlib import Path

    from ..errors import ParameterError, require_writable_directory
    from ..post.report import build_report

    path = Path(args.run_dir) / "results.json"
    if path.is_file():  # a missing file is refused by build_report; a damaged one here, before any output
        try:
            rows = json.loads(path.read_text())["rows"]
            if not isinstance(rows, list):
                raise TypeError
        except (json.JSONDecodeError, KeyError, TypeError, UnicodeDecodeError):
            raise ParameterError("run directory", str(args.run_dir),
                                 "a sweep directory whose results.json is a complete sweep table (this one is "
                                 "damaged; rerun the sweep: finished points in results.jsonl are kept)") from None
        require_writable_directory("run directory", args.run_dir)
    print(f"report: {build_report(args.run_dir)}")
    return 0
