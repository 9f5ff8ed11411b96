"""The figures of the sweep report (matplotlib, Agg), each written atomically.

``delta_f_vs_eta.png`` (paper Figs 6A / 7B: each case against Winkler eq 7 and the exact sliding-end
reference), ``f_vs_eta.png`` (the two lowest local modes) and ``k_eff.png`` (foundation stiffness
felt per mode against eq 7 and the exact finite-R stiffness). Legends use the readable case names
of :mod:`fem_rodmatrix.post.case_labels`.
"""

from __future__ import annotations

import numpy as np

from ..atomic import atomic_path

SPARSE_POINTS = 8  # fewer points per case are drawn as markers only
REFERENCES = (("winkler_eq7", "Winkler eq 7 (per mode)", "k--"), ("exact_sliding", "exact, sliding ends", "k:"))
ETA_LABEL = "η = E_m L⁴ / (E_r I_r)"


def series(rows, label, ends, key):
    """(eta, values of ``key``) of one case and rod end condition, sorted by eta (NaN for null)."""
    sel = sorted((r for r in rows if r["label"] == label and r["ends"] == ends), key=lambda r: r["eta"])
    values = [np.nan if r.get(key) is None else r[key] for r in sel]
    return np.array([r["eta"] for r in sel], dtype=float), np.array(values, dtype=float)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _panels(ends_list, title):
    """One panel per rod end condition, stacked, sharing the eta axis."""
    plt = _pyplot()
    fig, axes = plt.subplots(len(ends_list), 1, figsize=(8.5, 1.0 + 3.4 * len(ends_list)), sharex=True,
                             squeeze=False, constrained_layout=True)
    fig.suptitle(title, fontsize=11)
    return fig, axes[:, 0]


def save(fig, path) -> None:
    """``fig`` to ``path`` (PNG, atomic), then closed."""
    try:
        with atomic_path(path, "report") as tmp:
            fig.savefig(tmp, dpi=130, format="png")
    finally:
        _pyplot().close(fig)


def _finish(fig, axes, path):
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    axes[-1].set_xlabel(ETA_LABEL)
    save(fig, path)


def plot_delta(rows, labels, names, ends_list, path, subtitle=""):
    fig, axes = _panels(ends_list, "Δf / f_cr: gap between the two lowest local modes" + subtitle)
    for ax, ends in zip(axes, ends_list):
        for i, label in enumerate(labels):
            eta, d = series(rows, label, ends, "delta_f_over_f_cr")
            if eta.size:  # a few check points are markers, a curve is a line
                dense = eta.size >= SPARSE_POINTS
                ax.plot(eta, d, "-o" if dense else "D", ms=2.5 if dense else 6, color=f"C{i}", label=names[label])
        for key, name, style in REFERENCES:
            eta, d = series(rows, labels[0], ends, f"{key}_delta_f_over_f_cr")
            if eta.size and np.isfinite(d).any():
                ax.plot(eta, d, style, lw=1.2, label=name)
        ax.set_ylabel("Δf / f_cr")
        ax.set_title(f"{ends} rod ends", fontsize=10)
        ax.set_ylim(bottom=0)
    _finish(fig, axes, path)


def _mode_force(row, j):
    """f of the row's j-th local mode (``modes`` lists local and global ones, each with its kind)."""
    local = [m for m in row["modes"] if m.get("kind", "local") == "local"]
    return local[j]["f"] if len(local) > j else np.nan


def plot_forces(rows, labels, names, ends_list, path, subtitle=""):
    fig, axes = _panels(ends_list, "Buckling force of the two lowest local modes" + subtitle)
    for ax, ends in zip(axes, ends_list):
        for i, label in enumerate(labels):
            sel = sorted((r for r in rows if r["label"] == label and r["ends"] == ends), key=lambda r: r["eta"])
            if not sel:
                continue
            eta, marker = [r["eta"] for r in sel], "" if len(sel) >= SPARSE_POINTS else "D"
            for j, (style, what) in enumerate((("-", "f_cr"), ("--", "f_2"))):
                ax.plot(eta, [_mode_force(r, j) for r in sel], style + marker, color=f"C{i}", lw=1.1, ms=5,
                        label=f"{names[label]}: {what}")
            glob = [(r["eta"], m["f"]) for r in sel for m in r.get("global_modes", [])]
            if glob:
                ax.plot(*zip(*glob), "x", color=f"C{i}", ms=4, label=f"{names[label]}: global (column) modes")
        eta, f = series(rows, labels[0], ends, "exact_sliding_f_cr")
        if eta.size and np.isfinite(f).any():
            ax.plot(eta, f, "k:", label="exact f_cr, sliding ends")
        ax.set_ylabel("f = F L² / (π² E_r I_r)")
        ax.set_title(f"{ends} rod ends", fontsize=10)
    _finish(fig, axes, path)


def plot_k_eff(rows, labels, names, rod, matrix, path, subtitle="") -> bool:
    """K_eff(n)/G from FE rows that carry ``k_eff`` against eq 7 and exact finite-R."""
    from ..analytic.foundation import stiffness_over_shear

    n = np.arange(1, 13)
    fig, ax = _pyplot().subplots(figsize=(7, 4.4), constrained_layout=True)
    ax.plot(n, stiffness_over_shear(n, rod, matrix, "eq7"), "k--", label="Winkler eq 7")
    for outer, style in (("free", "C7-"), ("sleeve", "k-")):
        ax.plot(n, stiffness_over_shear(n, rod, matrix, "exact-finite", outer), style, lw=1,
                label=f"exact, R = {matrix.radius_m * 1e3:g} mm, outer {outer}")
    seen = {}
    for r in rows:
        if r.get("k_eff") and r["label"] not in seen:
            seen[r["label"]] = sorted((k["n"], k["K_over_G"]) for k in r["k_eff"])
    for label, values in seen.items():  # the colour of the case in the other figures
        ax.plot(*zip(*values), "o", color=f"C{labels.index(label)}", label=names[label])
    ax.set_title(f"Foundation stiffness felt by an n-half-wave rod deflection (a = {rod.radius_m * 1e3:.4g} mm, "
                 f"ν = {matrix.poisson:g})" + subtitle, fontsize=9)
    ax.set_xlabel("half-wave count n (q = n π / L)")
    ax.set_ylabel("K_n / G_m")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    save(fig, path)
    return bool(seen)
