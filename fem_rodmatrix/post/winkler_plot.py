"""Delta f / f_cr against k for pinned and clamped rods on a constant Winkler foundation
(paper 001, Figs 4A and 7A), with the degeneracies marked."""

from __future__ import annotations

import numpy as np

from ..analytic import winkler


def winkler_curves(k_max: float = 1e4, points: int = 3000):
    """Logarithmic k grid on [1, k_max] with every degeneracy on it, and Delta f / f_cr there."""
    k = np.geomspace(1.0, k_max, points)
    k = np.union1d(k, winkler.pinned_degeneracy_k(np.arange(1, 12)))
    k = np.union1d(k, (np.arange(2, 12) ** 2 - 1.0) ** 2)
    k = k[k <= k_max]
    return k, winkler.pinned_delta_f_over_f_cr(k), winkler.clamped_delta_f_over_f_cr(k)


def plot_winkler(path, k_max: float = 1e4, points: int = 3000) -> None:
    """Write the two-panel PNG to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k, pinned, clamped = winkler_curves(k_max, points)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    pinned_zeros = winkler.pinned_degeneracy_k(np.arange(1, 10)).astype(float)
    clamped_zeros = winkler.clamped_degeneracy_k(int(np.sqrt(np.sqrt(k_max)) + 1) + 1)
    for ax, curve, zeros, label, rule in (
        (axes[0], pinned, pinned_zeros, "pinned (free to rotate)", "k = m²(m+1)²"),
        (axes[1], clamped, clamped_zeros, "clamped (fixed)", "k = (m²−1)²"),
    ):
        floor = 1e-4
        ax.semilogy(k, np.maximum(curve, floor), color="C0", lw=1.2)
        zeros = zeros[(zeros >= 1.0) & (zeros <= k_max)]
        ax.plot(zeros, np.full_like(zeros, floor), "^", color="C3", label=f"Δf = 0 at {rule}")
        for z in zeros:
            ax.annotate(f"{z:.0f}", (z, floor), textcoords="offset points", xytext=(0, 9),
                        ha="center", fontsize=7, color="C3")
        ax.set_xscale("log")
        ax.set_ylabel("Δf / f_cr")
        ax.set_title(label, fontsize=10)
        ax.set_ylim(floor * 0.8, 3.0)
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[1].set_xlabel("k = K L⁴ / (π⁴ E_r I_r)")
    axes[1].set_xlim(1.0, k_max)
    fig.suptitle("Winkler foundation: separation of the two lowest critical forces")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
