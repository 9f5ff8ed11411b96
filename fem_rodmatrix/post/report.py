"""Comparison report of a sweep directory, rebuilt from stored results only (never recomputes).

Writes ``delta_f_vs_eta.png`` (paper Figs 6A / 7B: each case against Winkler eq 7 and the exact
sliding-end reference), ``f_vs_eta.png``, ``k_eff.png`` (foundation stiffness felt per mode against
eq 7 and the exact finite-R stiffness) and ``report.md``.
"""

from __future__ import annotations

import json
from dataclasses import fields
from itertools import groupby
from pathlib import Path

import numpy as np

from ..config import MatrixSpec, RodSpec
from ..errors import ParameterError, require_writable_directory

SPARSE_POINTS = 8  # fewer points per case are drawn as markers only
REFERENCES = (("winkler_eq7", "Winkler eq 7 (per mode)", "k--"), ("exact_sliding", "exact, sliding ends", "k:"))
ROW_KEYS = ("label", "ends", "eta", "f_cr", "modes", "winkler_eq7_f_cr")  # read from every row
_RERUN = "rerun the sweep: finished points in results.jsonl are kept"


def _read_json(path: Path, refuse):
    if not path.is_file():
        raise refuse(f"containing {path.name}")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise refuse(f"whose {path.name} is complete JSON (this one is damaged; {_RERUN})") from None


def _spec(cls, table):
    """``cls`` from a stored table that names every field, else None."""
    if not isinstance(table, dict) or set(table) != {f.name for f in fields(cls)}:
        return None
    try:
        return cls(**table)
    except ParameterError:
        return None


def load_run(run_dir) -> tuple[list[dict], dict]:
    """The rows and the resolved study (``rod``, ``matrix`` as specs) of a sweep directory, refused
    unless they hold everything the report reads."""
    run_dir = Path(run_dir)

    def refuse(allowed):
        return ParameterError("run directory", str(run_dir), f"a sweep directory {allowed}")

    data = _read_json(run_dir / "results.json", refuse)
    rows = data.get("rows") if isinstance(data, dict) else None
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise refuse(f"whose results.json holds a list of rows ({_RERUN})")
    if not rows:
        raise refuse("with at least one result row")
    study = _read_json(run_dir / "study.json", refuse)
    specs = [_spec(cls, study.get(key)) if isinstance(study, dict) else None
             for key, cls in (("rod", RodSpec), ("matrix", MatrixSpec))]
    if None in specs or not isinstance(study.get("name"), str) or not isinstance(study.get("description", ""), str):
        raise refuse("whose study.json is a resolved study (name, description, every rod and matrix value)")
    for i, row in enumerate(rows):
        missing = [k for k in ROW_KEYS if k not in row]
        if missing:
            raise refuse(f"whose result rows have {', '.join(ROW_KEYS)} (row {i} lacks {', '.join(missing)})")
    return rows, {**study, "rod": specs[0], "matrix": specs[1]}


def _series(rows, label, ends, key):
    sel = sorted((r for r in rows if r["label"] == label and r["ends"] == ends), key=lambda r: r["eta"])
    return np.array([r["eta"] for r in sel]), np.array([r.get(key, np.nan) for r in sel], dtype=float)


def local_minima(eta, values) -> list[float]:
    """eta at the interior local minima of a sampled Delta f/f_cr curve (the near-degenerate,
    coiling points). Near a crossing of two modes the curve is V-shaped, so each grid minimum is
    refined by intersecting the straight lines through its two neighbours on either side (kept
    only if the intersection falls between those neighbours)."""
    eta, values = np.asarray(eta, float), np.asarray(values, float)
    out = []
    for i in range(1, len(values) - 1):
        if not (values[i] < values[i - 1] and values[i] <= values[i + 1]):
            continue
        refined = eta[i]
        if 2 <= i <= len(values) - 3:
            s_left = (values[i - 1] - values[i - 2]) / (eta[i - 1] - eta[i - 2])
            s_right = (values[i + 2] - values[i + 1]) / (eta[i + 2] - eta[i + 1])
            if s_left < 0 < s_right:
                x = (values[i + 1] - values[i - 1] + s_left * eta[i - 1] - s_right * eta[i + 1]) / (s_left - s_right)
                if eta[i - 1] <= x <= eta[i + 1]:
                    refined = x
        out.append(float(refined))
    return out


def critical_n_ranges(eta, n) -> list[tuple]:
    """(n, eta_first, eta_last) for each run of equal critical half-wave count along eta; n is
    ``"-"`` where a point has no local mode (critical_n null: every computed mode was global)."""
    labels = ["-" if x is None or not np.isfinite(x) else int(x) for x in np.asarray(n, dtype=float)]
    out = []
    for value, group in groupby(range(len(labels)), key=lambda j: labels[j]):
        g = list(group)
        out.append((value, float(eta[g[0]]), float(eta[g[-1]])))
    return out


def _panels(ends_list):
    """One panel per rod end condition, stacked, sharing the eta axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(ends_list), 1, figsize=(8.5, 3.4 * len(ends_list)), sharex=True, squeeze=False)
    return fig, axes[:, 0]


def _finish(fig, axes, path, xlabel="η = E_m L⁴ / (E_r I_r)"):
    import matplotlib.pyplot as plt

    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel(xlabel)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _plot_delta(rows, labels, ends_list, path):
    fig, axes = _panels(ends_list)
    for ax, ends in zip(axes, ends_list):
        for i, label in enumerate(labels):
            eta, d = _series(rows, label, ends, "delta_f_over_f_cr")
            if eta.size:  # a few check points are markers, a curve is a line
                style = "-o" if eta.size >= SPARSE_POINTS else "D"
                ax.plot(eta, d, style, ms=2.5 if eta.size >= SPARSE_POINTS else 6, color=f"C{i}", label=label)
        ref_label = labels[0]
        for key, name, style in REFERENCES:
            eta, d = _series(rows, ref_label, ends, f"{key}_delta_f_over_f_cr")
            if eta.size and np.isfinite(d).any():
                ax.plot(eta, d, style, lw=1.2, label=name)
        ax.set_ylabel("Δf / f_cr")
        ax.set_title(f"{ends} rod ends", fontsize=10)
        ax.set_ylim(bottom=0)
    _finish(fig, axes, path)


def _plot_forces(rows, labels, ends_list, path):
    fig, axes = _panels(ends_list)
    for ax, ends in zip(axes, ends_list):
        for i, label in enumerate(labels):
            sel = sorted((r for r in rows if r["label"] == label and r["ends"] == ends), key=lambda r: r["eta"])
            if not sel:
                continue
            eta = [r["eta"] for r in sel]
            marker = "" if len(sel) >= SPARSE_POINTS else "D"
            for j, (style, what) in enumerate((("-", "f_cr"), ("--", "f_2"))):
                values = [r["modes"][j]["f"] if len(r["modes"]) > j else np.nan for r in sel]
                ax.plot(eta, values, style + marker, color=f"C{i}", lw=1.1, ms=5, label=f"{label}: {what}")
            glob = [(r["eta"], m["f"]) for r in sel for m in r.get("global_modes", [])]
            if glob:
                ax.plot(*zip(*glob), "x", color=f"C{i}", ms=4, label=f"{label}: global modes")
        eta, f = _series(rows, labels[0], ends, "exact_sliding_f_cr")
        if eta.size and np.isfinite(f).any():
            ax.plot(eta, f, "k:", label="exact f_cr, sliding ends")
        ax.set_ylabel("f = F L² / (π² E_r I_r)")
        ax.set_title(f"{ends} rod ends: the two lowest local modes", fontsize=10)
    _finish(fig, axes, path)


def _plot_k_eff(rows, rod, matrix, path) -> bool:
    """K_eff(n)/G from FE rows that carry ``k_eff_over_shear`` against eq 7 and exact finite-R."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..analytic.foundation import stiffness_over_shear

    n = np.arange(1, 13)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(n, stiffness_over_shear(n, rod, matrix, "eq7"), "k--", label="eq 7")
    for outer, style in (("free", "C7-"), ("sleeve", "k-")):
        ax.plot(n, stiffness_over_shear(n, rod, matrix, "exact-finite", outer), style, lw=1,
                label=f"exact, R = {matrix.radius_m:g} m, outer {outer}")
    seen = {}
    for r in rows:
        if r.get("k_eff_over_shear") and r["label"] not in seen:
            seen[r["label"]] = r["k_eff_over_shear"]
    for i, (label, values) in enumerate(seen.items()):
        ax.plot(np.arange(1, len(values) + 1), values, "o", color=f"C{i}", label=f"FE {label}")
    ax.set_xlabel("half-wave count n (q = n π / L)")
    ax.set_ylabel("K_n / G_m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return bool(seen)


def build_report(run_dir) -> Path:
    """Rebuild plots and ``report.md`` of ``run_dir`` from its stored rows; an incomplete or unwritable
    directory is refused before any output."""
    run_dir = Path(run_dir)
    rows, study = load_run(run_dir)
    require_writable_directory("run directory", run_dir)
    rod, matrix = study["rod"], study["matrix"]
    labels = list(dict.fromkeys(r["label"] for r in rows))
    ends_list = [e for e in ("pinned", "clamped") if any(r["ends"] == e for r in rows)]
    _plot_delta(rows, labels, ends_list, run_dir / "delta_f_vs_eta.png")
    _plot_forces(rows, labels, ends_list, run_dir / "f_vs_eta.png")
    has_fe_k = _plot_k_eff(rows, rod, matrix, run_dir / "k_eff.png")

    lines = [f"# Sweep report: {study['name']}", "", study.get("description", "").strip(), "",
             f"{len(rows)} points; rod E_r = {rod.youngs_modulus_pa:g} Pa, a = {rod.radius_m:g} m, L = "
             f"{rod.length_m:g} m; matrix R = {matrix.radius_m:g} m, nu = {matrix.poisson:g}.", "",
             "![Delta f / f_cr vs eta](delta_f_vs_eta.png)", "", "![f_n vs eta](f_vs_eta.png)", "",
             "![K_eff](k_eff.png)" + ("" if has_fe_k else " (no FE K_eff stored: analytic curves only)"), "",
             "## Minima of Delta f / f_cr (eta where two modes nearly coincide: coiling expected)", "",
             "The exact sliding-end reference (outer free or sleeve only) is a spectrum of all modes: with a",
             "free outer surface its lowest ones are column modes, so its Delta f is not the local one.", "",
             "| case | ends | eta of minima | Winkler eq 7 minima | exact sliding minima |", "|---|---|---|---|---|"]
    fmt = lambda xs: ", ".join(f"{x:.4g}" for x in xs) or "none in range"  # noqa: E731
    for label in labels:
        for ends in ends_list:
            eta, d = _series(rows, label, ends, "delta_f_over_f_cr")
            if eta.size < 3:
                continue
            refs = []
            for key, _, _ in REFERENCES:
                e_ref, d_ref = _series(rows, label, ends, f"{key}_delta_f_over_f_cr")
                refs.append(fmt(local_minima(e_ref, d_ref)) if np.isfinite(d_ref).any() else "n/a")
            lines.append(f"| {label} | {ends} | {fmt(local_minima(eta, d))} | {refs[0]} | {refs[1]} |")
    lines += ["", "## Critical half-wave count by eta range", "", "| case | ends | n: eta range | Winkler eq 7 |",
              "|---|---|---|---|"]
    for label in labels:
        for ends in ends_list:
            eta, n = _series(rows, label, ends, "critical_n")
            if not eta.size:
                continue
            _, n_w = _series(rows, label, ends, "winkler_eq7_critical_n")
            show = lambda e, m: "; ".join(f"{a}: {b:.3g}–{c:.3g}" for a, b, c in critical_n_ranges(e, m))  # noqa: E731
            lines.append(f"| {label} | {ends} | {show(eta, n)} | {show(eta, n_w)} |")
    warned = [r for r in rows if r.get("global_critical")]
    lines += ["", "## Global (column) modes", ""]
    if warned:
        lines.append(f"**Warning**: at {len(warned)} points a global mode (the matrix column bending with the "
                     "rod) is below the lowest local mode; f_cr and Delta f/f_cr above are over local modes.")
        for r in warned[:20]:
            local = "none found" if r["f_cr"] is None else f"{r['f_cr']:.5g}"
            lines.append(f"- {r['label']} {r['ends']} eta = {r['eta']:.4g}: global f = "
                         f"{r['global_modes'][0]['f']:.5g} < local f_cr = {local}")
    else:
        lines.append("No global mode is critical at any point.")
    lines += ["", "## Where FE and Winkler agree and differ", "",
              "| case | ends | max abs(f_cr/f_cr,eq7 - 1) | max abs(f_cr/f_cr,exact - 1) |", "|---|---|---|---|"]
    for label in labels:
        for ends in ends_list:
            sel = [r for r in rows if r["label"] == label and r["ends"] == ends and r["f_cr"] is not None]
            if not sel:
                lines.append(f"| {label} | {ends} | no local mode found | n/a |")
                continue
            dw = max(abs(r["f_cr"] / r["winkler_eq7_f_cr"] - 1) for r in sel)
            de = [abs(r["f_cr"] / r["exact_sliding_f_cr"] - 1) for r in sel if "exact_sliding_f_cr" in r]
            lines.append(f"| {label} | {ends} | {dw:.3%} | {max(de):.3%} |" if de else f"| {label} | {ends} | {dw:.3%} | n/a |")
    renders = sorted(run_dir.glob("vtk/*/*/render_*.png"))
    lines += ["", "## Mode shapes (VTK for ParaView beside each picture)", ""]
    if renders:
        lines.append("The two lowest modes of each FE case at the eta of its smallest Delta f/f_cr "
                     "(matrix field on the axial section in the plane of the deflection; rod above).")
        for png in renders:
            rel = png.relative_to(run_dir)
            lines += ["", f"`{rel.parent}`", "", f"![{rel}]({rel})"]
    else:
        lines.append("No mode shapes were written (analytic cases only, or the sweep ran with vtk off).")
    path = run_dir / "report.md"
    tmp = path.with_name("report.md.part")
    tmp.write_text("\n".join(lines) + "\n")
    tmp.replace(path)
    return path
