"""Delta f / f_cr against k for pinned and clamped rods on a constant Winkler foundation
(Su et al. 2014, Figs 4A and 7A), with the degeneracies marked."""

from __future__ import annotations

import numpy as np

from ..analytic import winkler
from ..errors import ParameterError, require_positive

#: largest k_max: every clamped crossing k = (m^2 - 1)^2 up to k_max is found by a Brent search of
#: Galerkin solves (30 at 1e6: ~15 s here; 99 at 1e8: ~70 s)
K_MAX_PLOT = 1e6


def require_k_max(k_max) -> float:
    """0 < k_max <= K_MAX_PLOT."""
    x = require_positive("k_max", k_max)
    if x > K_MAX_PLOT:
        raise ParameterError("k_max", k_max, f"<= {K_MAX_PLOT:g} (each clamped degeneracy below k_max is searched)")
    return x


def _degeneracy_counts(k_max: float) -> np.ndarray:
    """m = 1..m_max, m_max = floor(k_max^(1/4)) + 1: covers pinned m^2 (m+1)^2 and clamped (m^2 - 1)^2 <= k_max."""
    return np.arange(1, int(k_max**0.25) + 2)


def winkler_curves(k_max: float = 1e4, points: int = 3000):
    """Logarithmic k grid on [1, k_max] with every degeneracy on it (eq 6 and (m^2 - 1)^2), and
    Delta f / f_cr there."""
    k_max = require_k_max(k_max)
    m = _degeneracy_counts(k_max)
    k = np.geomspace(1.0, k_max, points)
    k = np.union1d(k, winkler.pinned_degeneracy_k(m))
    k = np.union1d(k, (m[1:] ** 2 - 1.0) ** 2)
    k = k[k <= k_max]
    return k, winkler.pinned_delta_f_over_f_cr(k), winkler.clamped_delta_f_over_f_cr(k)


def plot_winkler(path, k_max: float = 1e4, points: int = 3000) -> None:
    """Write the two-panel PNG to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    k, pinned, clamped = winkler_curves(k_max, points)
    m = _degeneracy_counts(k_max)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    pinned_zeros = winkler.pinned_degeneracy_k(m).astype(float)
    clamped_zeros = winkler.clamped_degeneracy_k(max(1, int(np.sum((m[1:] ** 2 - 1.0) ** 2 <= k_max))))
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
