"""Model back ends for sweeps: ``prepare(study, case)`` pays the one-off cost (mesh, assembly,
factorisation, condensation) and returns an object whose ``solve(eta, ends)`` gives one
:class:`~fem_rodmatrix.result.BucklingResult` (the sweep makes it a row).
The condensed matrix does not depend on the rod end conditions (they act on rod dofs only), so one
preparation serves both end conditions and every eta.

The ``winkler`` model is the analytic one (``fem_rodmatrix.analytic``); the FE models plug in here.

Importing gmsh (4.8) resets SIGINT to the default action, which kills the process on Ctrl-C without
letting the sweep save its tables: the FE back ends are loaded with gmsh imported first and Python's
handler put back (:func:`restore_sigint`), and every ``prepare`` restores it again.
"""

from __future__ import annotations

import signal
import threading
import time

from .analytic.reference import winkler_spectrum
from .errors import ParameterError
from .study import CaseSpec, StudySpec


def winkler_case_spectrum(study: StudySpec, case: CaseSpec, eta: float, ends: str):
    """The spectrum of a ``winkler`` case (``case.foundation``, each sine mode its own K_n)."""
    spectrum, _ = winkler_spectrum(eta, ends, study.rod, study.matrix_for(case), case.foundation,
                                   case.outer if case.outer != "fixed" else "sleeve", "per-mode", case.modes)
    return spectrum


class WinklerPrepared:
    """Rod on the foundation ``case.foundation`` (each sine mode its own K_n)."""

    dofs = 0
    plane_labels = False

    def __init__(self, study: StudySpec, case: CaseSpec):
        self.study, self.case = study, case
        self.prepare_time_s = 0.0

    def solve(self, eta: float, ends: str):
        """The analytic spectrum as a :class:`~fem_rodmatrix.result.BucklingResult` (every mode
        local, in any lateral plane; no dofs, exact to round-off)."""
        from .result import BucklingResult, ModeRecord

        t0 = time.perf_counter()
        spectrum = winkler_case_spectrum(self.study, self.case, eta, ends)
        exact = self.case.foundation == "exact-finite"
        return BucklingResult(
            model="winkler", coupling=None, eta=eta, ends=ends,
            outer=self.case.outer if exact else None, matrix_ends=self.case.matrix_ends if exact else None,
            modes=tuple(ModeRecord(float(m["f"]), int(m["n"]), "any", "local") for m in spectrum.modes()),
            dofs=0, wall_time_s=time.perf_counter() - t0, residual_max=0.0, solver="analytic",
            rod=self.study.rod, matrix=self.study.matrix_for(self.case),
            mesh=(("foundation", self.case.foundation),))


_BACKENDS = {"winkler": WinklerPrepared}


def register_backend(model: str, factory) -> None:
    """Make ``factory(study, case)`` the back end of ``model``."""
    _BACKENDS[model] = factory


def _factory(model: str):
    if model not in _BACKENDS:
        _load_fe_backends()
    try:
        return _BACKENDS[model]
    except KeyError:
        raise ParameterError("case.model", model, "one of " + ", ".join(sorted(_BACKENDS))) from None


def prepare(study: StudySpec, case: CaseSpec):
    factory = _factory(case.model)
    try:
        return factory(study, case)
    finally:
        restore_sigint()


def writes_mode_shapes(model: str) -> bool:
    """Whether prepared cases of ``model`` write VTK mode shapes (``write_vtk``)."""
    return hasattr(_factory(model), "write_vtk")


def restore_sigint() -> None:
    """Ctrl-C raises KeyboardInterrupt again (gmsh's import sets SIGINT to SIG_DFL)."""
    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.SIG_DFL:
        signal.signal(signal.SIGINT, signal.default_int_handler)


def _load_fe_backends() -> None:
    """Import the FE back ends (dolfinx) only when a study needs one; gmsh first (see module doc)."""
    before = signal.getsignal(signal.SIGINT)
    try:
        import gmsh  # noqa: F401
    except ImportError:  # the FE back ends say so when they need it
        pass
    if threading.current_thread() is threading.main_thread() and before is not None:
        signal.signal(signal.SIGINT, before)
    from . import fe_backends  # noqa: F401  (registers axisym / 3d)
