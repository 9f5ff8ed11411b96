"""Comparison report of a sweep directory, rebuilt from stored results only (never recomputes).

Everything read is checked first (:mod:`fem_rodmatrix.post.report_input`) and the text composed;
only then are the figures (:mod:`fem_rodmatrix.post.report_plots`) and ``report.md`` written, each
atomically. The report says when the run is incomplete (fewer rows than the study's points) and lists
every distinct warning of the rows per case.
"""

from __future__ import annotations

from collections import Counter
from itertools import groupby
from pathlib import Path

import numpy as np

from ..errors import require_writable_directory
from . import report_plots as plots
from ..atomic import write_text
from .case_labels import describe_cases, scene_text
from .report_input import expected_points, load_run
from .report_scenes import scene_section

MAX_WARNINGS_PER_CASE = 20
_fmt = lambda xs: ", ".join(f"{x:.4g}" for x in xs) or "none in range"  # noqa: E731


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


def _completeness(rows, expected) -> list[str]:
    if expected is None:
        return []
    total, done = sum(expected.values()), len(rows)
    if done >= total:
        return []
    return [f"**Incomplete run: {done} of {total} points** (rerun the same sweep command to resume; "
            "the figures and tables below show the finished points only).", ""]


def _header(study, rows, expected) -> list[str]:
    rod, matrix = study["rod"], study["matrix"]
    scene = scene_text(vars(matrix))
    return [f"# Sweep report: {study['name']}", "", study.get("description", "").strip(), "",
            f"{len(rows)} points; rod E_r = {rod.youngs_modulus_pa:g} Pa, a = {rod.radius_m:g} m, L = "
            f"{rod.length_m:g} m; matrix R = {matrix.radius_m:g} m, nu = {matrix.poisson:g}"
            + (f"; scene: {scene}." if scene else "."), "", *_completeness(rows, expected)]


def _cases(labels, full, rows, expected) -> list[str]:
    lines = ["## Cases", "", "| case | settings | points |", "|---|---|---|"]
    for label in labels:
        done = sum(r["label"] == label for r in rows)
        want = expected.get(label) if expected else None
        count = f"{done}" if want is None else (f"{done} of {want}" + (" (incomplete)" if done < want else ""))
        lines.append(f"| {label} | {full[label]} | {count} |")
    return lines + [""]


def _figures(has_fe_k) -> list[str]:
    return ["![Delta f / f_cr vs eta](delta_f_vs_eta.png)", "", "![f_n vs eta](f_vs_eta.png)", "",
            "![K_eff](k_eff.png)" + ("" if has_fe_k else " (no FE K_eff stored: analytic curves only)"), ""]


def _minima(rows, labels, ends_list) -> list[str]:
    lines = ["## Minima of Delta f / f_cr (eta where two modes nearly coincide: coiling expected)", "",
             "The exact sliding-end reference (outer free or sleeve only) is a spectrum of all modes: with a",
             "free outer surface its lowest ones are column modes, so its Delta f is not the local one.", "",
             "| case | ends | eta of minima | Winkler eq 7 minima | exact sliding minima |", "|---|---|---|---|---|"]
    for label in labels:
        for ends in ends_list:
            eta, d = plots.series(rows, label, ends, "delta_f_over_f_cr")
            if eta.size < 3:
                continue
            refs = []
            for key, _, _ in plots.REFERENCES:
                e_ref, d_ref = plots.series(rows, label, ends, f"{key}_delta_f_over_f_cr")
                refs.append(_fmt(local_minima(e_ref, d_ref)) if np.isfinite(d_ref).any() else "n/a")
            lines.append(f"| {label} | {ends} | {_fmt(local_minima(eta, d))} | {refs[0]} | {refs[1]} |")
    return lines


def _critical_n(rows, labels, ends_list) -> list[str]:
    def show(e, m):
        return "; ".join(f"{a}: {b:.3g}–{c:.3g}" for a, b, c in critical_n_ranges(e, m))

    lines = ["", "## Critical half-wave count by eta range", "", "| case | ends | n: eta range | Winkler eq 7 |",
             "|---|---|---|---|"]
    for label in labels:
        for ends in ends_list:
            eta, n = plots.series(rows, label, ends, "critical_n")
            if eta.size:
                _, n_w = plots.series(rows, label, ends, "winkler_eq7_critical_n")
                lines.append(f"| {label} | {ends} | {show(eta, n)} | {show(eta, n_w)} |")
    return lines


def _global(rows) -> list[str]:
    warned = [r for r in rows if r.get("global_critical")]
    lines = ["", "## Global (column) modes", ""]
    if not warned:
        return lines + ["No global mode is critical at any point."]
    lines.append(f"**Warning**: at {len(warned)} points a global mode (the matrix column bending with the "
                 "rod) is below the lowest local mode; f_cr and Delta f/f_cr above are over local modes.")
    for r in warned[:20]:
        local = "none found" if r["f_cr"] is None else f"{r['f_cr']:.5g}"
        glob = f"{r['global_modes'][0]['f']:.5g}" if r.get("global_modes") else "n/a"
        lines.append(f"- {r['label']} {r['ends']} eta = {r['eta']:.4g}: global f = {glob} < local f_cr = {local}")
    return lines


def _relative_gap(sel, key):
    gaps = [abs(r["f_cr"] / r[key] - 1) for r in sel if r.get(key) is not None]
    return f"{max(gaps):.3%}" if gaps else "n/a"


def _agreement(rows, labels, ends_list) -> list[str]:
    lines = ["", "## Where FE and Winkler agree and differ", "",
             "| case | ends | max abs(f_cr/f_cr,eq7 - 1) | max abs(f_cr/f_cr,exact - 1) |", "|---|---|---|---|"]
    for label in labels:
        for ends in ends_list:
            sel = [r for r in rows if r["label"] == label and r["ends"] == ends and r["f_cr"] is not None]
            if not sel:
                lines.append(f"| {label} | {ends} | no local mode found | n/a |")
            else:
                lines.append(f"| {label} | {ends} | {_relative_gap(sel, 'winkler_eq7_f_cr')} | "
                             f"{_relative_gap(sel, 'exact_sliding_f_cr')} |")
    return lines


def warnings_section(rows, labels) -> list[str]:
    """Every distinct warning of the rows, per case, with its number of points and eta range."""
    lines = ["", "## Warnings", ""]
    for label in labels:
        mine = [r for r in rows if r["label"] == label]
        counts = Counter(w for r in mine for w in dict.fromkeys(r.get("warnings", [])))
        for text, count in list(counts.items())[:MAX_WARNINGS_PER_CASE]:
            etas = [r["eta"] for r in mine if text in r.get("warnings", [])]
            span = f"{min(etas):.4g}" + (f"–{max(etas):.4g}" if max(etas) > min(etas) else "")
            lines.append(f"- **{label}** ({count} of {len(mine)} points, eta {span}): {text}")
        if len(counts) > MAX_WARNINGS_PER_CASE:
            lines.append(f"- **{label}**: {len(counts) - MAX_WARNINGS_PER_CASE} more distinct warnings "
                         "(results.json, column warnings)")
    return lines if len(lines) > 3 else lines + ["No point carries a warning."]


def _mode_shapes(run_dir: Path) -> list[str]:
    renders = sorted(run_dir.glob("vtk/*/*/render_*.png"))
    lines = ["", "## Mode shapes (VTK for ParaView beside each picture: open modes.pvd)", ""]
    if not renders:
        return lines + ["No mode shapes were written (analytic cases only, or the sweep ran with vtk off)."]
    lines.append("The two lowest modes of each FE case at the eta of its smallest Delta f/f_cr (rod axis; matrix "
                 "on the axial section in the plane of the deflection and on the cross-section at the peak; a "
                 "scene without axial symmetry in 3D: the rods in the translucent matrix, the cross-section and "
                 "each rod's deflection, one colour per rod).")
    for png in renders:
        rel = png.relative_to(run_dir)
        lines += ["", f"`{rel.parent}`", "", f"![{rel}]({rel})"]
    return lines


def build_report(run_dir) -> Path:
    """Rebuild plots and ``report.md`` of ``run_dir`` from its stored rows; an incomplete, damaged or
    unwritable directory is refused before any output."""
    run_dir = Path(run_dir)
    rows, study = load_run(run_dir)
    require_writable_directory("run directory", run_dir)
    labels = list(dict.fromkeys(r["label"] for r in rows))
    ends_list = [e for e in ("pinned", "clamped") if any(r["ends"] == e for r in rows)]
    expected = expected_points(study)
    short, full, shared = describe_cases(study, labels)
    has_fe_k = any(r.get("k_eff") for r in rows)
    lines = [*_header(study, rows, expected), *_cases(labels, full, rows, expected), *_figures(has_fe_k),
             *_minima(rows, labels, ends_list), *_critical_n(rows, labels, ends_list), *_global(rows),
             *_agreement(rows, labels, ends_list), *scene_section(rows, labels, ends_list),
             *warnings_section(rows, labels), *_mode_shapes(run_dir)]
    subtitle = f"\n{study['name']}" + (f": {shared}" if shared else "")
    plots.plot_delta(rows, labels, short, ends_list, run_dir / "delta_f_vs_eta.png", subtitle)
    plots.plot_forces(rows, labels, short, ends_list, run_dir / "f_vs_eta.png", subtitle)
    plots.plot_k_eff(rows, labels, short, study["rod"], study["matrix"], run_dir / "k_eff.png", subtitle)
    return write_text(run_dir / "report.md", "\n".join(lines) + "\n", "report")
