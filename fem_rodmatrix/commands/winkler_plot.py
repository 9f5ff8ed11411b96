"""``fem-rodmatrix winkler-plot``: Delta f / f_cr vs k, pinned and clamped (paper Figs 4A, 7A)."""

from __future__ import annotations

from pathlib import Path

from ..atomic import atomic_path, make_directory
from ..errors import ParameterError, require_writable_directory


def register(subparsers) -> None:
    p = subparsers.add_parser("winkler-plot", help="plot Delta f/f_cr vs k (Winkler, pinned and clamped)",
                              description="Plot the separation Delta f/f_cr of the two lowest critical forces "
                              "against the constant Winkler stiffness k = K L^4/(pi^4 E_r I_r), for pinned and "
                              "clamped rods (paper Figs 4A and 7A). Needs no FE.")
    p.add_argument("--out", required=True, metavar="FILE.png", help="output PNG file (written atomically)")
    p.add_argument("--k-max", type=float, default=1e4, help="largest k on the axis (at most 1e6)")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..post.winkler_plot import require_k_max, plot_winkler

    k_max = require_k_max(args.k_max)
    out = Path(args.out)
    if out.suffix.lower() != ".png":
        raise ParameterError("out", args.out, "a path ending in .png")
    if out.is_dir():
        raise ParameterError("out", args.out, "a file path (this is a directory)")
    require_writable_directory("out", out.parent)
    make_directory(out.parent, "plot")
    with atomic_path(out, "plot", keep_suffix=True) as tmp:  # never a half-written plot
        plot_winkler(tmp, k_max=k_max)
    print(f"wrote {out}")
    return 0
