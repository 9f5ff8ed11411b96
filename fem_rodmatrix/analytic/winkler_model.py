"""The ``winkler`` model of the registry (:mod:`fem_rodmatrix.models`): the rod on the foundation
``options.foundation``, each sine mode with its own K_n (exact to round-off, no dofs), with the rod
theory ``options.rod_theory`` (Euler--Bernoulli, or the Timoshenko rod tied through its section
rotation on the exact foundations: :mod:`fem_rodmatrix.analytic.reference`)."""

from __future__ import annotations

import time
from dataclasses import replace
from typing import TYPE_CHECKING

from ..errors import require_choice
from ..models import ROD_THEORIES
from ..result import BucklingResult, ModeRecord
from .reference import winkler_spectrum

if TYPE_CHECKING:
    from ..models import ModelOptions
    from ..solve.case import Geometry
    from .spectrum import Spectrum


def spectrum(geometry: Geometry, foundation: str, eta: float, ends: str, n_modes: int,
             rod_theory: str = "euler-bernoulli") -> Spectrum:
    """The analytic spectrum (an ``outer = fixed`` surface is held laterally like ``sleeve``)."""
    outer = geometry.outer if geometry.outer != "fixed" else "sleeve"
    result, _ = winkler_spectrum(eta, ends, geometry.rod, geometry.matrix, foundation, outer, "per-mode", n_modes,
                                 rod_theory=rod_theory)
    return result


class WinklerPrepared:
    """Rod on a Winkler foundation: nothing to prepare; ``solve`` evaluates the spectrum."""

    dofs = 0

    def __init__(self, geometry: Geometry, foundation: str, rod_theory: str = "euler-bernoulli"):
        self.geometry, self.foundation = geometry, foundation
        self.rod_theory = require_choice("rod_theory", rod_theory, ROD_THEORIES)

    def solve(self, eta: float, ends: str = "pinned", n_modes: int = 6, global_threshold: float = 0.5,
              method: str | None = None) -> BucklingResult:
        """The analytic spectrum as a BucklingResult (every mode local, in any lateral plane); the
        rod theory in ``mesh``, and the Euler--Bernoulli rod-error warning where it applies."""
        from ..solve.resolution import result_rod_theory_warnings

        t0 = time.perf_counter()
        modes = spectrum(self.geometry, self.foundation, eta, ends, n_modes, self.rod_theory).modes()
        exact = self.foundation == "exact-finite"
        g = self.geometry
        result = BucklingResult(
            model="winkler", coupling=None, eta=eta, ends=ends,
            outer=g.outer if exact else None, matrix_ends=g.matrix_ends if exact else None,
            modes=tuple(ModeRecord(float(m["f"]), int(m["n"]), "any", "local") for m in modes),
            dofs=0, wall_time_s=time.perf_counter() - t0, residual_max=0.0, solver="analytic",
            rod=g.rod, matrix=g.matrix, mesh=(("foundation", self.foundation), ("rod_theory", self.rod_theory)))
        extra = result_rod_theory_warnings(result)
        return replace(result, warnings=tuple(result.warnings) + tuple(extra)) if extra else result


def prepare(geometry: Geometry, options: ModelOptions, defaults: object = None) -> WinklerPrepared:
    """Registry entry: the Winkler model of ``geometry`` on ``options.foundation`` with
    ``options.rod_theory``."""
    return WinklerPrepared(geometry, options.foundation, options.rod_theory)
