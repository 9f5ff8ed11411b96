"""A sorted buckling spectrum of one lateral plane and the quantities derived from its eigenvalues."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Spectrum:
    """Eigenvalues f (units of pi^2 E_r I_r / L^2) of one lateral plane, ascending, with labels.

    ``n`` is the half-wave count: the sine sin(n pi s) carrying the largest share of int y'^2 (exact
    for the pinned sine modes; for clamped ones the same rule as the FE models, which gives the bare
    clamped rod, f = 4, 8.18, 16, 24.19, the labels 1, 2, 3, 4), and ``family`` is ``symmetric`` or
    ``antisymmetric`` about mid-span. Labels are for reporting only: ``f_cr`` and
    ``delta_f_over_f_cr`` are computed from the eigenvalues alone.
    """

    forces: np.ndarray
    n: np.ndarray
    family: tuple

    @property
    def f_cr(self) -> float:
        return float(self.forces[0])

    @property
    def delta_f_over_f_cr(self) -> float:
        """(f_2 - f_1) / f_1 of the two lowest eigenvalues of one plane (Su et al. 2014, Fig 4A)."""
        return float((self.forces[1] - self.forces[0]) / self.forces[0])

    @property
    def critical_n(self) -> int:
        return int(self.n[0])

    def modes(self) -> list[dict]:
        return [
            {"n": int(n), "f": float(f), "family": fam}
            for f, n, fam in zip(self.forces, self.n, self.family)
        ]


def family_of_half_waves(n) -> str:
    """Odd half-wave counts are symmetric about mid-span, even ones antisymmetric."""
    return "symmetric" if int(n) % 2 == 1 else "antisymmetric"


def sorted_spectrum(forces, n) -> Spectrum:
    order = np.argsort(forces, kind="stable")
    forces = np.asarray(forces, dtype=float)[order]
    n = np.asarray(n, dtype=int)[order]
    return Spectrum(forces, n, tuple(family_of_half_waves(m) for m in n))
