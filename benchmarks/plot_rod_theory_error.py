"""Figure docs/figures/rod_theory_error.png: the Euler--Bernoulli rod's error in f_cr against L/a.

For the paper's eta range (1e3 .. 1e6) and both rod end conditions: the exact error
``f_cr(EB) / f_cr(Timoshenko) - 1`` of the two analytic exact-finite references
(:func:`fem_rodmatrix.analytic.reference.winkler_spectrum`, ``rod_theory`` euler-bernoulli and
timoshenko: the matrix tied through the section rotation, sliding matrix ends, where the sines are
exact 3D modes), and the a-priori estimate of :mod:`fem_rodmatrix.analytic.rod_theory_error` from
the Euler--Bernoulli critical mode alone. Geometry: the paper's (L = 97 mm, nu_r = 0.3, nu_m = 0.495,
sleeve) with the matrix radius in proportion to the rod (R / a = 98.5, the paper's wire) while a
varies. Points where the Timoshenko reference refuses (the lowest modes near the shear-buckling
limit: the half-wavelength is a few rod radii, no beam theory holds) are left out. Also shown:
issue 14's solid-rod peer (clamped, L/a = 100, eta = 12732, R/a = 10, nu_m = 0.45), 1.48 %, and
the Euler--Bernoulli error against the solid-rod harmonic model of ``benchmarks/bench_solid_rod.py``
(its JSON; eta = 12732, R = 10 mm, L/a = 50, 100, 200).

Usage::

    .venv/bin/python benchmarks/plot_rod_theory_error.py               # writes the PNG, prints a table
    .venv/bin/python benchmarks/plot_rod_theory_error.py --out /tmp/x.png --points 12
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
ETAS = (1e3, 1e4, 1e5, 1e6)
LENGTH_M = 0.097
R_OVER_A = 98.5
#: issue 14's solid-rod peer: f_1 1.46 % below the Euler-Bernoulli rod, i.e. EB 1.48 % too high
PEER = (100.0, 1.0 / (1.0 - 0.0146) - 1.0)
WARN = 1e-3  # fem_rodmatrix.solve.resolution.WARN_ERROR, where the EB rod warns


def error_curve(eta: float, ends: str, l_over_a) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(L/a, exact error, estimate)`` over ``l_over_a`` (refused points dropped)."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.analytic.rod_theory_error import estimate_from_modes
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.errors import ParameterError

    rows = []
    for s in l_over_a:
        rod = RodSpec(59e9, LENGTH_M / s, LENGTH_M, 0.3)
        matrix = MatrixSpec(R_OVER_A * rod.radius_m, 0.495)
        try:
            eb, _ = winkler_spectrum(eta, ends, rod, matrix, n_modes=4)
            t, _ = winkler_spectrum(eta, ends, rod, matrix, n_modes=4, rod_theory="timoshenko")
        except ParameterError:
            continue
        est = estimate_from_modes(list(zip(eb.n, eb.forces)), 1.0 / s, 0.3, ends).f_cr
        rows.append((s, eb.f_cr / t.f_cr - 1.0, est))
    return tuple(np.array(c) for c in zip(*rows)) if rows else (np.zeros(0),) * 3


def issue_case_error() -> float:
    """EB error of issue 14's clamped case (L = 0.1 m, a = 1 mm, R = 10 mm, E_r = 1 GPa, nu_m = 0.45,
    E_m = 1e5 Pa) by the two analytic exact-finite references (measured 1.546 %)."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import MatrixSpec, RodSpec, eta_from_matrix_modulus

    rod, matrix = RodSpec(1e9, 1e-3, 0.1, 0.3), MatrixSpec(0.01, 0.45)
    eta = eta_from_matrix_modulus(1e5, rod)
    eb, _ = winkler_spectrum(eta, "clamped", rod, matrix, n_modes=4)
    t, _ = winkler_spectrum(eta, "clamped", rod, matrix, n_modes=4, rod_theory="timoshenko")
    return eb.f_cr / t.f_cr - 1.0


def issue_case_table(l_over_a=(25.0, 50.0, 100.0, 200.0, 500.0, 955.7)) -> list[str]:
    """Markdown rows: issue 14's clamped case (eta = 12732, R/a = 10, nu_m = 0.45, sleeve, sliding
    ends) at several L/a (the dimensionless problem depends on L/a, R/a, eta and the Poisson ratios
    only), both rods by the analytic exact-finite references, and the estimate."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.analytic.rod_theory_error import estimate_from_modes
    from fem_rodmatrix.config import MatrixSpec, RodSpec

    rows = ["| L/a | EB f_1..f_4 | Timoshenko f_1..f_4 | T / EB - 1 (f_1..f_4) | Delta f/f_cr EB, T | "
            "EB error f_cr: exact, estimate |", "|---|---|---|---|---|---|"]
    for s in l_over_a:
        rod = RodSpec(1e9, 0.1 / s, 0.1, 0.3)
        matrix = MatrixSpec(10 * rod.radius_m, 0.45)
        eb, _ = winkler_spectrum(12732.4, "clamped", rod, matrix, n_modes=4)
        t, _ = winkler_spectrum(12732.4, "clamped", rod, matrix, n_modes=4, rod_theory="timoshenko")
        est = estimate_from_modes(list(zip(eb.n, eb.forces)), 1.0 / s, 0.3, "clamped").f_cr
        fmt = " ".join
        rows.append(f"| {s:g} | {fmt(f'{f:.3f}' for f in eb.forces)} | {fmt(f'{f:.3f}' for f in t.forces)} | "
                    f"{fmt(f'{100 * x:+.2f}' for x in t.forces / eb.forces - 1)} % | "
                    f"{eb.delta_f_over_f_cr:.4f}, {t.delta_f_over_f_cr:.4f} | "
                    f"{100 * (eb.f_cr / t.f_cr - 1):.3f} %, {100 * est:.3f} % |")
    return rows


def solid_rod_table(path: Path = REPO / "benchmarks" / "results" / "solid_rod.json") -> list[str]:
    """Markdown rows: the analytic references against the solid-rod harmonic model of
    ``benchmarks/bench_solid_rod.py`` (its finest mesh; issue 14's case with R = 10 mm held, so R/a
    varies), read from its JSON; empty when that file is absent."""
    import json

    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import MatrixSpec, RodSpec

    if not path.exists():
        return []
    rows = ["| L/a | ends | Timoshenko / solid - 1, f_1..f_4 | EB / solid - 1, f_1..f_4 | Delta f/f_cr solid, T, EB |",
            "|---|---|---|---|---|"]
    for case in json.loads(path.read_text())["rows"]:
        s = case["slenderness"]
        rod, matrix = RodSpec(1e9, 0.1 / s, 0.1, 0.3), MatrixSpec(0.01, 0.45)
        for ends in ("pinned", "clamped"):
            solid = np.array(case["solid"][-1][ends])
            eb, _ = winkler_spectrum(case["eta"], ends, rod, matrix, n_modes=4)
            t, _ = winkler_spectrum(case["eta"], ends, rod, matrix, n_modes=4, rod_theory="timoshenko")
            cells = [" ".join(f"{100 * x:+.2f}" for x in spec.forces / solid - 1) + " %" for spec in (t, eb)]
            rows.append(f"| {s:g} | {ends} | {cells[0]} | {cells[1]} | {solid[1] / solid[0] - 1:.4f}, "
                        f"{t.delta_f_over_f_cr:.4f}, {eb.delta_f_over_f_cr:.4f} |")
    return rows


def solid_rod_errors(ends: str, path: Path = REPO / "benchmarks" / "results" / "solid_rod.json") -> list:
    """``(L/a, f_cr(EB) / f_cr(solid) - 1)`` of ``benchmarks/bench_solid_rod.py`` (EB: the analytic
    reference; the solid's finest mesh); empty when its JSON is absent."""
    import json

    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import MatrixSpec, RodSpec

    if not path.exists():
        return []
    points = []
    for case in json.loads(path.read_text())["rows"]:
        s = case["slenderness"]
        eb, _ = winkler_spectrum(case["eta"], ends, RodSpec(1e9, 0.1 / s, 0.1, 0.3), MatrixSpec(0.01, 0.45), n_modes=4)
        points.append((s, eb.f_cr / case["solid"][-1][ends][0] - 1.0))
    return points


def plot(curves: dict, out: Path) -> None:
    """Two log-log panels (pinned, clamped): exact error (markers, lines) and estimate (dashed)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 5.2), sharey=True)
    fig.subplots_adjust(left=0.08, right=0.98, top=0.88, bottom=0.33, wspace=0.06)
    colours = plt.cm.viridis(np.linspace(0.0, 0.85, len(ETAS)))
    for ax, ends in zip(axes, ("pinned", "clamped")):
        for eta, colour in zip(ETAS, colours):
            s, exact, est = curves[ends, eta]
            ax.plot(s, exact, "o-", ms=3.5, lw=1.2, color=colour, label=rf"$\eta = 10^{{{int(np.log10(eta))}}}$: $f^{{EB}}/f^{{T}} - 1$")
            ax.plot(s, est, "--", lw=1.0, color=colour, label="a-priori estimate (dashed, same colour)" if eta == ETAS[0] else None)
        ax.axhline(WARN, color="0.4", lw=0.8, ls=":")
        ax.text(20, WARN * 1.15, "warning threshold 0.1 %", ha="left", va="bottom", fontsize=7.5, color="0.3")
        ax.axvline(955.7, color="0.6", lw=0.8, ls="-.")
        ax.text(955.7 * 0.93, 0.3, "paper's wire", rotation=90, ha="right", va="top", fontsize=7.5, color="0.4")
        solid = solid_rod_errors(ends)
        if solid:
            ax.plot(*zip(*solid), "kD", mfc="none", ms=5,
                    label=r"$f^{EB}/f^{solid} - 1$, solid-rod harmonic model" + "\n"
                    + r"($\eta = 1.27\times10^4$, $R$ = 10 mm)")
        if ends == "clamped":
            ax.plot(*PEER, "k*", ms=9, label=r"$f^{EB}/f^{peer} - 1$, issue 14's solid-rod peer" + "\n"
                    + r"($\eta = 1.27\times10^4$, $R/a = 10$)")
            ax.plot(PEER[0], issue_case_error(), "ks", mfc="none", ms=6, label=r"same case, $f^{EB}/f^{T} - 1$")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlim(18, 1.6e3)
        ax.set_ylim(1e-5, 0.5)
        ax.set_xlabel("rod slenderness $L/a$ (–)")
        ax.set_title(f"{ends} rod ends")
        ax.grid(True, which="major", lw=0.4, alpha=0.5)
    axes[0].set_ylabel(r"Euler–Bernoulli error of $f_{cr}$ (–)")
    handles, labels = (sum(x, []) for x in zip(*(ax.get_legend_handles_labels() for ax in axes)))
    unique = dict(zip(labels, handles))  # both panels label the same curves; the peer is clamped only
    unique = dict(sorted(unique.items(), key=lambda item: not item[0].startswith(r"$\eta")))  # curves first
    fig.legend(unique.values(), unique.keys(), fontsize=7.5, loc="lower center", ncol=3, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Error of the Euler–Bernoulli rod (rod shear + tilting-section load); curves: sleeve, sliding "
                 r"matrix ends, $R/a = 98.5$, $\nu_r = 0.3$, $\nu_m = 0.495$", fontsize=8.5)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=160)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default=str(REPO / "docs" / "figures" / "rod_theory_error.png"))
    p.add_argument("--points", type=int, default=16, help="L/a values per curve (log-spaced, 20 .. 1500)")
    args = p.parse_args(argv)
    l_over_a = np.geomspace(20.0, 1500.0, args.points)
    curves = {(ends, eta): error_curve(eta, ends, l_over_a) for ends in ("pinned", "clamped") for eta in ETAS}
    plot(curves, Path(args.out))
    print("| ends | eta | L/a | exact EB error | estimate | est/exact |\n|---|---|---|---|---|---|")
    for (ends, eta), (s, exact, est) in curves.items():
        for row in zip(s, exact, est):
            print(f"| {ends} | {eta:.0e} | {row[0]:.4g} | {row[1]:.3e} | {row[2]:.3e} | {row[2] / row[1]:.3f} |")
    print("\n".join(issue_case_table() + [""] + solid_rod_table()))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
