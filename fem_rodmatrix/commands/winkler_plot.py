"""``fem-rodmatrix winkler-plot``: Delta f / f_cr vs k, pinned and clamped (paper Figs 4A, 7A)."""

from __future__ import annotations

from pathlib import Path

from ..errors import ParameterError, require_writable_directory


def register(subparsers) -> None:
    p = subparsers.add_parser("winkler-plot", help="plot Delta f/f_cr vs k (Winkler, pinned and clamped)",
                              description=__doc__)
    p.add_argument("--out", required=True, help="output PNG file")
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
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".part.png")
    plot_winkler(tmp, k_max=k_max)
    tmp.replace(out)  # never leave a half-written plot behind
    print(f"wrote {out}")
    return 0
