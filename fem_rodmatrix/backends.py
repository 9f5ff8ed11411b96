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

import copy
import json
from dataclasses import dataclass, replace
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


def case_options(case: CaseSpec, choice=None) -> models.ModelOptions:
    """Registry options of a case (mesh level, coupling, rod element size, Winkler foundation, rod
    theory); with an ``accuracy`` choice (:func:`case_accuracy_choice`) the mesh it picked, passed as
    ``buckle --accuracy`` passes it (harmonic: n_x, n_r and the rod theory; 3D: the whole MeshSpec)."""
    options = models.ModelOptions(level=case.mesh, coupling=case.coupling, rod_element_size_m=case.rod_element_size_m,
                                  foundation=case.foundation, rod_theory=case.rod_theory)
    if choice is None:
        return options
    if choice.model == "3d":
        return choice.model_options(options)
    return replace(options, n_x=choice.n_x, n_r=choice.n_r, rod_theory=choice.rod_theory)


#: at most this many eta values of a case are given to the accuracy chooser (~10 ms each and rod
#: end): all of them up to it, else this many evenly spread over the sorted values, both ends included
CHOICE_POINTS = 64
_CHOICES: dict = {}  # memo of case_accuracy_choice: the sweep checks before preparing, then prepares


@dataclass(frozen=True)
class CaseChoice:
    """``accuracy`` for a whole case: the choice (:func:`fem_rodmatrix.solve.accuracy3d_choice.choose_model`)
    at the case's worst point, ``eta`` and ``ends``, of the ``points`` evaluated; ``covers``: whether
    its mesh is at least as fine in every knob as every other point's choice (harmonic: raised to the
    envelope when not, ``envelope``)."""

    choice: object
    rel: float
    eta: float
    ends: str
    points: int
    covers: bool
    envelope: bool = False

    def mesh_items(self) -> tuple:
        """The mesh-description items ``buckle --accuracy`` adds, with where the choice was made."""
        where = {"chosen_at": {"eta": self.eta, "ends": self.ends}, "points_evaluated": self.points,
                 "covers_every_point": self.covers, "envelope": self.envelope}
        return ("accuracy", self.rel), ("accuracy_choice", self.choice.as_dict() | where)

    def summary(self) -> str:
        """buckle's line on stderr, and where it was chosen."""
        from .solve.accuracy3d_choice import choice_summary

        how = "raised to the envelope of" if self.envelope else "the worst of"
        return (f"{choice_summary(self.choice, self.rel)}; chosen at eta = {self.eta:g}, {self.ends} ends ({how} "
                f"{self.points} points)")

    def warnings(self) -> tuple:
        from .solve.accuracy3d_choice import choice_warnings

        out = choice_warnings(self.choice, self.rel)
        if not self.covers:
            out += (f"accuracy {self.rel:g}: the 3D mesh chosen at eta = {self.eta:g} ({self.ends}) is coarser in one "
                    "knob than another point's choice: that point's estimate may exceed the request",)
        return out


def choice_etas(etas) -> list:
    """The eta values the chooser sees (:data:`CHOICE_POINTS`)."""
    etas = sorted(float(x) for x in etas)
    if len(etas) <= CHOICE_POINTS:
        return etas
    return [etas[i] for i in sorted({round(k * (len(etas) - 1) / (CHOICE_POINTS - 1)) for k in range(CHOICE_POINTS)})]


def _cost(choice) -> tuple:
    """The order of the worst point: the estimated cost, then (for equal meshes) the estimate."""
    if choice.model == "3d":
        return (choice.dofs_estimate, choice.n_axial, choice.estimate)
    return (choice.n_x * choice.n_r, choice.rod_theory == "timoshenko", choice.n_x, choice.estimate)


def _covers(choice, other) -> bool:
    if choice.model == "3d":
        return (choice.n_axial >= other.n_axial and choice.elements_around_hole >= other.elements_around_hole
                and choice.grading <= other.grading
                and (choice.rod_theory == "timoshenko" or other.rod_theory == "euler-bernoulli"))
    return (choice.n_x >= other.n_x and choice.n_r >= other.n_r
            and (choice.rod_theory == "timoshenko" or other.rod_theory == "euler-bernoulli"))


def case_accuracy_choice(study: StudySpec, case: CaseSpec) -> CaseChoice | None:
    """The mesh of an ``accuracy`` case (None without): ``buckle --accuracy``'s choice at every
    (eta, ends) of the case (:func:`choice_etas`), the one of the largest estimated cost kept (the
    worst point: in practice the largest eta, clamped ends); a harmonic choice that does not cover
    every point's (n_x, n_r, rod theory) is raised to their envelope. A request the chooser refuses
    is a ParameterError naming ``case.N.accuracy``."""
    if case.accuracy is None:
        return None
    key = json.dumps([study.resolved(), study.cases.index(case)], sort_keys=True, default=str)
    if key not in _CHOICES:
        _CHOICES[key] = _choose_for_case(study, case)
    return _CHOICES[key]


def _choose_for_case(study: StudySpec, case: CaseSpec) -> CaseChoice:
    from .errors import ParameterError
    from .solve.accuracy3d_choice import choose_model

    geometry, index = case_geometry(study, case), study.cases.index(case)
    points = []
    for ends in study.ends:
        for eta in choice_etas(study.eta_values(case)):
            try:
                points.append((eta, ends, choose_model(geometry, eta, ends, case.accuracy, model=case.model)))
            except ParameterError as exc:
                raise ParameterError(f"case.{index}.{exc.parameter}", exc.value, f"{exc.allowed} (at eta = {eta:g}, "
                                     f"{ends})") from None
    eta, ends, worst = max(points, key=lambda p: _cost(p[2]))
    theory = "timoshenko" if any(p[2].rod_theory == "timoshenko" for p in points) else "euler-bernoulli"
    if worst.model == "3d" and theory != worst.rod_theory:  # as the harmonic envelope: one point's need is the case's
        worst = replace(worst, rod_theory=theory)
    covers = all(_covers(worst, p[2]) for p in points)
    if covers or worst.model == "3d":
        return CaseChoice(worst, case.accuracy, eta, ends, len(points), covers)
    envelope = replace(worst, n_x=max(p[2].n_x for p in points), n_r=max(p[2].n_r for p in points), rod_theory=theory)
    return CaseChoice(envelope, case.accuracy, eta, ends, len(points), True, envelope=True)


def winkler_case_spectrum(study: StudySpec, case: CaseSpec, eta: float, ends: str) -> Spectrum:
    """The spectrum of a ``winkler`` case (``case.foundation``, each sine mode its own K_n)."""
    from .analytic.winkler_model import spectrum

    return spectrum(case_geometry(study, case), case.foundation, eta, ends, case.modes, case.rod_theory)


class SweepModel:
    """One case of a study, prepared: ``solve(eta, ends)`` with the case's mode count; with
    ``accuracy`` on the mesh :func:`case_accuracy_choice` picked, each result carrying the choice as
    ``buckle --accuracy`` does (mesh items ``accuracy``, ``accuracy_choice``; its warnings)."""

    def __init__(self, study: StudySpec, case: CaseSpec):
        self.study, self.case = study, case
        self.choice = case_accuracy_choice(study, case)
        options = case_options(case, self.choice.choice if self.choice else None)
        self.prepared = models.prepare(case.model, case_geometry(study, case), options)
        self.dofs = int(self.prepared.dofs)

    def solve(self, eta: float, ends: str) -> BucklingResult:
        """The model's :class:`~fem_rodmatrix.result.BucklingResult` at (eta, ends)."""
        result = self.prepared.solve(eta, ends, n_modes=self.case.modes)
        if self.choice is None:
            return result
        return replace(result, warnings=tuple(result.warnings) + self.choice.warnings(),
                       mesh=tuple(result.mesh) + self.choice.mesh_items())

    def point_fields(self, eta: float, ends: str) -> dict:
        """The per-point fields of a sweep row (``BucklingResult.point_fields``)."""
        return self.solve(eta, ends).point_fields()

    def write_vtk(self, directory: str | Path, eta: float, ends: str, n_modes: int = 2) -> list:
        """Solve at (eta, ends) and write the lowest modes as VTK (matrix field + rod polyline); the
        modes' one-line descriptions."""
        solution = self.prepared.solve_with_vectors(eta, ends, n_modes=self.case.modes)
        self.prepared.write_modes(directory, solution, n_modes)
        return [f"f = {m.f:.6g}, n = {m.n}, {m.kind}" for m in solution.result.modes[:n_modes]]


class SolidRodSweepModel:
    """A ``coupling = "solid"`` case prepared: the harmonic solid-rod reference
    (:class:`~fem_rodmatrix.fem.axisym_solid.SolidRodHarmonic`, ``buckle --coupling solid``) or, with
    the short-rod keys, the rod shorter than the matrix
    (:class:`~fem_rodmatrix.fem.axisym_short.ShortRodHarmonic`, ``buckle --coupling solid
    --matrix-length-m ...``), on the meshes those options build from the case's ``mesh`` and
    ``rod_element_size_m`` (:func:`fem_rodmatrix.commands.solid_rod.solid_rod_counts`). One assembly
    (and for the short rod one static operator) serves every eta and both rod ends; an embedded rod
    (neither end on a platen) does not see the end condition, so its solve at an eta serves both."""

    def __init__(self, study: StudySpec, case: CaseSpec):
        from .commands.solid_rod import solid_rod_counts

        self.study, self.case = study, case
        geometry = case_geometry(study, case)
        options = solid_rod_options(case)
        self.short = bool(case.short_rod_keys())
        if case.model == "3d":
            self.model = _solid_rod_3d_model(geometry, case, options)
        else:
            n_x, n_rod, n_r = solid_rod_counts(options, study.rod)
            self.model = _short_rod_model(geometry, case, n_x, n_rod, n_r) if self.short else _solid_rod_model(
                geometry, n_x, n_rod, n_r)
        self.dofs = int(self.model.n_all)
        self._fields = {}  # (eta, rod ends applied) -> a short rod's row fields (embedded: both rod ends)

    def short_result(self, eta: float, ends: str):
        """The :class:`~fem_rodmatrix.fem.axisym_short.ShortRodResult` at (eta, ends)."""
        return self.model.result(eta, ends, self.case.modes)

    def solve(self, eta: float, ends: str) -> BucklingResult:
        """The BucklingResult at (eta, ends) (the short rod's: f = the rod's peak force)."""
        if self.short:
            return self.short_result(eta, ends).buckling
        return self.model.result(eta, ends, self.case.modes)

    def point_fields(self, eta: float, ends: str) -> dict:
        """A row's per-point fields; the short rod's ``short_rod_*`` columns
        (:func:`short_rod_columns`) beside them, its ``ends`` the study's (the rod ends it applied,
        ``embedded`` for none, in ``short_rod_ends``; an embedded rod's second rod end is the first's
        row, its ``wall_time_s`` included)."""
        if not self.short:
            return self.solve(eta, ends).point_fields()
        from .study import eta_key

        key = (eta_key(eta), self.model.ends_label(ends))
        if key not in self._fields:
            short = self.short_result(eta, ends)
            self._fields[key] = {**short.buckling.point_fields(), **short_rod_columns(short)}
        return {**copy.deepcopy(self._fields[key]), "ends": ends}

    def write_vtk(self, directory, eta: float, ends: str, n_modes: int = 2) -> list:
        from .errors import ParameterError

        raise ParameterError("vtk", str(directory), "not for coupling solid (the solid-rod models write no fields)")


#: the ShortRodResult fields a sweep row carries, as ``short_rod_<name>`` (its ``force_profile``,
#: a list of a few hundred stations per point, is left out of the rows)
SHORT_ROD_COLUMNS = ("matrix_length_m", "rod_start_m", "critical_strain", "peak_force_n", "f_peak",
                     "f_applied_strain", "lambda_peak", "transfer_efficiency", "platen_force_n", "static_residual",
                     "surface_shear_strain", "strains")


def short_rod_columns(short) -> dict:
    """The ``short_rod_*`` columns of a row (``ShortRodResult.short_rod_fields``, as buckle --json's
    ``short_rod`` section, less the force profile), and ``short_rod_ends``: the rod ends applied
    (``embedded`` where no rod end lies on a platen)."""
    fields = short.short_rod_fields()
    return {"short_rod_ends": short.buckling.ends, **{f"short_rod_{k}": fields[k] for k in SHORT_ROD_COLUMNS}}


def _solid_rod_model(geometry: Geometry, n_x: int, n_rod: int, n_r: int):
    from .fem.axisym_solid import SolidRodHarmonic, SolidRodMesh

    return SolidRodHarmonic(geometry, SolidRodMesh(n_x=n_x, n_rod=n_rod, n_r=n_r))


def solid_rod_options(case: CaseSpec):
    """The ``buckle`` options a solid-rod case stands for (its level and rod element size, the
    symmetry auto): what :func:`~fem_rodmatrix.commands.solid_rod.solid_rod_counts` and
    :func:`~fem_rodmatrix.commands.solid_rod.solid_rod_3d_mesh` read."""
    from types import SimpleNamespace

    return SimpleNamespace(level=case.mesh, n_x=None, n_r=None, refine=0, rod_element_size_m=case.rod_element_size_m,
                           symmetry="auto")


def solid_rod_3d_size(geometry: Geometry, case: CaseSpec, options) -> tuple:
    """(mesh, dofs, estimated GB) of a 3D solid-rod case: ``buckle --model 3d --coupling solid``'s mesh
    (:func:`fem_rodmatrix.commands.solid_rod.solid_rod_3d_mesh`) and its size (the short rod's with
    the matrix beyond the rod)."""
    from .commands.solid_rod import solid_rod_3d_mesh
    from .config import RodPlacement
    from .fem.solid3d_short import short_rod_mesh_size

    mesh = solid_rod_3d_mesh(options, geometry)
    if not case.short_rod_keys():
        return mesh, mesh.estimated_dofs(), mesh.estimated_memory_gb()
    placement = RodPlacement(matrix_length_m=case.matrix_length_m, rod_start_m=case.rod_start_m)
    return (mesh, *short_rod_mesh_size(geometry, placement, mesh, case.rod_end_size_over_a))


def _solid_rod_3d_model(geometry: Geometry, case: CaseSpec, options):
    """The 3D solid-rod model of a case (fem/solid3d_solidrod.py, or fem/solid3d_short.py with the
    short-rod keys) on :func:`solid_rod_3d_size`'s mesh."""
    from .commands.solid_rod import solid_rod_3d_mesh
    from .config import RodPlacement
    from .fem.solid3d_short import ShortRod3D
    from .fem.solid3d_solidrod import SolidRod3D

    mesh = solid_rod_3d_mesh(options, geometry)
    if not case.short_rod_keys():
        return SolidRod3D(geometry, mesh)
    placement = RodPlacement(matrix_length_m=case.matrix_length_m, rod_start_m=case.rod_start_m)
    return ShortRod3D(geometry, placement, mesh, end_size_over_a=case.rod_end_size_over_a)


def _short_rod_model(geometry: Geometry, case: CaseSpec, n_x: int, n_rod: int, n_r: int):
    """The short-rod scene of the case's placement, meshed as ``buckle`` meshes it
    (:meth:`fem_rodmatrix.fem.axisym_short.ShortRodMesh.for_placement`)."""
    from .config import RodPlacement
    from .fem.axisym_short import ShortRodHarmonic, ShortRodMesh

    placement = RodPlacement(matrix_length_m=case.matrix_length_m, rod_start_m=case.rod_start_m)
    mesh = ShortRodMesh.for_placement(geometry, placement, n_x, n_rod, n_r, case.rod_end_size_over_a)
    return ShortRodHarmonic(geometry, placement, mesh)


def prepare(study: StudySpec, case: CaseSpec):
    """The case prepared for its sweep points (SIGINT restored afterwards): a :class:`SweepModel`, or
    a :class:`SolidRodSweepModel` for ``coupling = "solid"`` (the solid-rod reference, the short rod)."""
    try:
        return SolidRodSweepModel(study, case) if case.coupling == "solid" else SweepModel(study, case)
    finally:
        models.restore_sigint()


def case_writes_mode_shapes(case: CaseSpec) -> bool:
    """Whether the prepared case writes VTK mode shapes (the solid-rod models write no fields, as
    ``buckle --coupling solid`` refuses --vtk)."""
    return case.coupling != "solid" and writes_mode_shapes(case.model)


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
