"""FE back ends of the sweep (imports dolfinx): the harmonic (``axisym``) and the ``3d`` model.

Each wraps a prepared model (mesh, assembly, one factorisation, condensation S_1) whose
``solve(eta, ends)`` gives a ``BucklingResult``. Importing this module registers both with ``backends``.
"""

from __future__ import annotations

import time

from .backends import register_backend
from .solve.case import BucklingCase
from .study import CaseSpec, StudySpec


class _PreparedFE:
    """Common part: build the model once, ``solve(eta, ends)`` = dense eigensolve on rod dofs."""

    def __init__(self, study: StudySpec, case: CaseSpec):
        t0 = time.perf_counter()
        self.case = case
        bc = BucklingCase(eta=0.0, ends=study.ends[0], outer=case.outer, matrix_ends=case.matrix_ends,
                          rod=study.rod, matrix=study.matrix_for(case))
        self.model = self._build(bc, case)
        self.dofs = self.model.dofs
        self.prepare_time_s = time.perf_counter() - t0

    def solve(self, eta: float, ends: str):
        """The model's :class:`~fem_rodmatrix.result.BucklingResult` at (eta, ends)."""
        return self.model.solve(eta, ends, n_modes=self.case.modes)

    def write_vtk(self, directory, eta: float, ends: str, n_modes: int = 2) -> list:
        """Solve at (eta, ends) and write the lowest modes as VTK (matrix field + rod polyline)."""
        result = self.model.solve(eta, ends, n_modes=self.case.modes)
        self._write(directory, result, n_modes)
        return [f"f = {m.f:.6g}, n = {m.n}, {m.kind}" for m in result.modes[:n_modes]]


class AxisymPrepared(_PreparedFE):
    def _write(self, directory, result, n_modes):
        from .post.vtk_axisym import write_axisym_modes

        write_axisym_modes(directory, self.model, result, n_modes=n_modes)

    @staticmethod
    def _build(bc, case):
        from .fem.axisym import AxisymModel
        from .mesh.meridian import MeridianMeshSpec

        return AxisymModel(bc, MeridianMeshSpec(level=case.mesh, rod_element_size_m=case.rod_element_size_m))


class Solid3DPrepared(_PreparedFE):
    def _write(self, directory, result, n_modes):
        self.model.write_vtk(directory, result, n_modes=n_modes)

    @staticmethod
    def _build(bc, case):
        from .fem.solid3d import Solid3DModel, mesh_spec_3d

        overrides = {} if case.rod_element_size_m is None else {"rod_element_size_m": case.rod_element_size_m}
        return Solid3DModel(bc, mesh_spec_3d(case.mesh, case.coupling, bc.matrix, **overrides))


register_backend("axisym", AxisymPrepared)
register_backend("3d", Solid3DPrepared)
