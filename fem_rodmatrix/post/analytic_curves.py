"""Analytic Delta f / f_cr against eta for the paper's case: Winkler with eq 7 (per mode and with the
paper's single critical k) and the exact reference (exact-finite foundation, sliding matrix ends)."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from ..analytic.reference import winkler_spectrum
from ..config import MatrixSpec, RodSpec

PAPER_ETA_RANGE = (0.54e5, 2.69e5, 50)  # paper 001 section 4.2: 50 values in (0.54 .. 2.69) 1e5

VARIANTS = (
    # (label, foundation, k_mode)
    ("eq7_per_mode", "eq7", "per-mode"),
    ("eq7_critical_k", "eq7", "critical"),
    ("exact_sleeve", "exact-finite", "per-mode"),
)


def analytic_rows(eta_values, rod: RodSpec, matrix: MatrixSpec, outer: str = "sleeve"):
    """One dict per (eta, ends, variant) with k, f_cr, Delta f/f_cr, critical_n, f_2."""
    rows = []
    for eta in eta_values:
        for ends in ("pinned", "clamped"):
            for label, foundation, k_mode in VARIANTS:
                spec, k_cr = winkler_spectrum(eta, ends, rod, matrix, foundation, outer, k_mode, n_modes=4)
                rows.append({
                    "eta": float(eta), "ends": ends, "variant": label, "k_critical": k_cr,
                    "f_cr": spec.f_cr, "f_2": float(spec.forces[1]),
                    "delta_f_over_f_cr": spec.delta_f_over_f_cr, "critical_n": spec.critical_n,
                })
    return rows


def write_csv(rows, path: Path) -> None:
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(path)


def plot_rows(rows, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for ax, ends in zip(axes, ("pinned", "clamped")):
        for i, (label, _, _) in enumerate(VARIANTS):
            sel = [r for r in rows if r["ends"] == ends and r["variant"] == label]
            ax.plot([r["eta"] for r in sel], [r["delta_f_over_f_cr"] for r in sel], "-o", ms=2.5,
                    color=f"C{i}", label=label.replace("_", " "))
        ax.set_ylabel("Δf / f_cr")
        ax.set_title(f"{ends} rod ends", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[1].set_xlabel("η = E_m L⁴ / (E_r I_r)")
    fig.suptitle("Analytic Δf/f_cr over the paper's η range (R = 1 cm, ν = 0.495)")
    fig.tight_layout()
    tmp = path.with_name(path.name + ".part.png")
    fig.savefig(tmp, dpi=130)
    plt.close(fig)
    tmp.replace(path)
