"""``fem-rodmatrix run-default``: the built-in default study (what ``make run`` runs)."""

from __future__ import annotations

from pathlib import Path


def register(subparsers) -> None:
    p = subparsers.add_parser("run-default", help="run the built-in default study", description=__doc__)
    p.add_argument("--out", default="runs/default", help="output directory")
    p.set_defaults(func=run)


def run(args) -> int:
    import numpy as np

    from ..config import MatrixSpec, RodSpec
    from ..post.analytic_curves import PAPER_ETA_RANGE, analytic_rows, plot_rows, write_csv
    from ..post.winkler_plot import plot_winkler

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = analytic_rows(np.linspace(*PAPER_ETA_RANGE), RodSpec(), MatrixSpec())
    write_csv(rows, out / "analytic_paper_case.csv")
    plot_rows(rows, out / "analytic_delta_f_vs_eta.png")
    tmp = out / "winkler_delta_f_vs_k.part.png"
    plot_winkler(tmp)
    tmp.replace(out / "winkler_delta_f_vs_k.png")
    print(f"wrote {out}/analytic_paper_case.csv, analytic_delta_f_vs_eta.png, winkler_delta_f_vs_k.png")
    return 0
