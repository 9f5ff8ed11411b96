"""The sweep's view of a model: ``prepare(study, case)`` pays the one-off cost (mesh, assembly,
factorisation, condensation) through the registry (:mod:`fem_rodmatrix.models`) and returns a
:class:`SweepModel` whose ``solve(eta, ends)`` gives one :class:`~fem_rodmatrix.result.BucklingResult`
(the sweep makes it a row). The condensed matrix does not depend on the rod end conditions (they act
on rod dofs only), so one preparation serves both end conditions and every eta.

Importing gmsh (4.8) resets SIGINT to the default action, which kills the process on Ctrl-C without
letting the sweep save its tables: the registry loads the FE models with gmsh imported first and
Python's handler put back, and every ``prepare`` restores it again
(:func:`fem_rodmatrix.models.restore_sigint`).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from . import models
from .solve.case import Geometry
from .study import CaseSpec, StudySpec

if TYPE_CHECKING:
    from .analytic.spectrum import Spectrum
    from .result import BucklingResult


def case_geometry(study: StudySpec, case: CaseSpec) -> Geometry:
    """The geometry a case is prepared for (the study's rod, the case's matrix and conditions)."""
    return Geometry(outer=case.outer, matrix_ends=case.matrix_ends, rod=study.rod, matrix=study.matrix_for(case))


def case_options(case: CaseSpec) -> models.ModelOptions:
    """Registry options of a case (mesh level, coupling, rod element size, Winkler foundation, rod theory)."""
    return models.ModelOptions(level=case.mesh, coupling=case.coupling, rod_element_size_m=case.rod_element_size_m,
                               foundation=case.foundation, rod_theory=case.rod_theory)


def winkler_case_spectrum(study: StudySpec, case: CaseSpec, eta: float, ends: str) -> Spectrum:
    """The spectrum of a ``winkler`` case (``case.foundation``, each sine mode its own K_n)."""
    from .analytic.winkler_model import spectrum

    return spectrum(case_geometry(study, case), case.foundation, eta, ends, case.modes, case.rod_theory)


class SweepModel:
    """One case of a study, prepared: ``solve(eta, ends)`` with the case's mode count."""

    def __init__(self, study: StudySpec, case: CaseSpec):
        self.study, self.case = study, case
        self.prepared = models.prepare(case.model, case_geometry(study, case), case_options(case))
        self.dofs = int(self.prepared.dofs)

    def solve(self, eta: float, ends: str) -> BucklingResult:
        """The model's :class:`~fem_rodmatrix.result.BucklingResult` at (eta, ends)."""
        return self.prepared.solve(eta, ends, n_modes=self.case.modes)

    def write_vtk(self, directory: str | Path, eta: float, ends: str, n_modes: int = 2) -> list:
        """Solve at (eta, ends) and write the lowest modes as VTK (matrix field + rod polyline); the
        modes' one-line descriptions."""
        solution = self.prepared.solve_with_vectors(eta, ends, n_modes=self.case.modes)
        self.prepared.write_modes(directory, solution, n_modes)
        return [f"f = {m.f:.6g}, n = {m.n}, {m.kind}" for m in solution.result.modes[:n_modes]]


def prepare(study: StudySpec, case: CaseSpec) -> SweepModel:
    """The case prepared for its sweep points (SIGINT restored afterwards)."""
    try:
        return SweepModel(study, case)
    finally:
        models.restore_sigint()


#: models whose prepared case lives on one rank (COMM_SELF: the harmonic meridian problem, the
#: analytic Winkler spectra), so under mpirun a sweep gives each rank cases of its own; a 3D case
#: needs the whole communicator
ONE_RANK_MODELS = ("axisym", "winkler")


def runs_on_one_rank(model: str) -> bool:
    """Whether a case of ``model`` is prepared and solved by one rank alone (see ``ONE_RANK_MODELS``)."""
    return model in ONE_RANK_MODELS


def writes_mode_shapes(model: str) -> bool:
    """Whether prepared cases of ``model`` write VTK mode shapes (``write_vtk``)."""
    return models.model_entry(model, "case.model").writes_mode_shapes
