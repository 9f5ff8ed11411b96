"""Model back ends for sweeps: ``prepare(study, case)`` pays the one-off cost (mesh, assembly,
factorisation, condensation) and returns an object whose ``solve(eta, ends)`` gives one result row.
The condensed matrix does not depend on the rod end conditions (they act on rod dofs only), so one
preparation serves both end conditions and every eta.

Rows are flat dicts with the columns of ``results.csv`` (see ``sweep.ROW_DOC``). The ``winkler``
model is the analytic one (``fem_rodmatrix.analytic``); the FE models plug in here.
"""

from __future__ import annotations

import time

from .analytic.reference import winkler_spectrum
from .errors import ParameterError
from .study import CaseSpec, StudySpec


class WinklerPrepared:
    """Rod on the foundation ``case.foundation`` (each sine mode its own K_n)."""

    dofs = 0
    plane_labels = False

    def __init__(self, study: StudySpec, case: CaseSpec):
        self.study, self.case = study, case
        self.prepare_time_s = 0.0

    def solve(self, eta: float, ends: str) -> dict:
        t0 = time.perf_counter()
        spectrum, _ = winkler_spectrum(eta, ends, self.study.rod, self.study.matrix_for(self.case), self.case.foundation,
                                       self.case.outer if self.case.outer != "fixed" else "sleeve",
                                       "per-mode", self.case.modes)
        modes = [{"n": m["n"], "f": m["f"], "plane": "any", "kind": "local"} for m in spectrum.modes()]
        return {
            "f_cr": spectrum.f_cr, "delta_f_over_f_cr": spectrum.delta_f_over_f_cr,
            "critical_n": spectrum.critical_n, "modes": modes, "global_modes": [],
            "dofs": 0, "residual_max": 0.0, "solve_time_s": time.perf_counter() - t0,
        }


_BACKENDS = {"winkler": WinklerPrepared}


def register_backend(model: str, factory) -> None:
    """Make ``factory(study, case)`` the back end of ``model``."""
    _BACKENDS[model] = factory


def prepare(study: StudySpec, case: CaseSpec):
    if case.model not in _BACKENDS:
        _load_fe_backends()
    try:
        factory = _BACKENDS[case.model]
    except KeyError:
        raise ParameterError("case.model", case.model, "one of " + ", ".join(sorted(_BACKENDS))) from None
    return factory(study, case)


def _load_fe_backends() -> None:
    """Import the FE back ends (dolfinx) only when a study needs one."""
    from . import fe_backends  # noqa: F401  (registers axisym / 3d)
