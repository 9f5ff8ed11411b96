"""What a discretisation (the harmonic model, the 3D model, a future one) supplies to the core.

The core (:class:`~fem_rodmatrix.core.prepared.PreparedModel`) needs, at eta = 1 and for one
:class:`~fem_rodmatrix.solve.case.Geometry`:

* the blocks of the coupled stiffness on the free matrix dofs ``f`` and the rod dofs ``r``
  (:class:`Blocks`): ``K_ff``, ``K_fr = A_ft T``, ``K_rr = T^T A_tt T`` (T the rod-to-surface
  prolongation), plus the rows of ``K_ff`` on the outer surface that the condensation keeps for
  the participation;
* the beam: ``beam`` (one plane), ``planes`` (1: one plane of an exactly degenerate pair; 2: both
  lateral planes, dofs ``[y-plane | z-plane]``), ``k_rod``, ``k_g`` (unit compressive force) and the
  y/z twin tolerances;
* the outer-surface lateral operator in both routes: from the condensation's kept rows
  (:meth:`Discretisation.outer_forms`) and from a lifted or full field
  (:meth:`Discretisation.field_participation`);
* the field of a rod vector and free matrix values (:meth:`Discretisation.full_field`), the mesh
  description and stage timings, the resolution check of its modes and a field writer.

Units: lengths / L, stiffnesses in E_r I_r / L^3 per unit eta (docs/theory.md sections 3-4).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np


@dataclass(frozen=True)
class Blocks:
    """Coupled-system blocks at eta = 1 (this rank's rows for distributed ``k_ff``/``k_fr``).

    ``k_ff`` (PETSc.Mat or scipy sparse, n_f x n_f), ``k_fr`` (same row layout, n_f x n_rod_dofs),
    ``k_rr`` (dense, replicated), ``outer_rows``: local rows of ``k_ff`` at the free outer-surface
    lateral dofs (kept by the condensation for :meth:`Discretisation.outer_forms`)."""

    k_ff: Any
    k_fr: Any
    k_rr: np.ndarray
    outer_rows: np.ndarray


class OuterForms(NamedTuple):
    """Rod-dof matrices with ``participation(q) = |q^T C q| / q^T D q`` (condensed route)."""

    c: np.ndarray
    d: np.ndarray


class Discretisation(Protocol):
    """The model-specific part of a prepared model (see the module docstring)."""

    name: str  #: model name in results ("axisym", "3d")
    coupling: str  #: "surface" or "line"
    geometry: Any  #: :class:`~fem_rodmatrix.solve.case.Geometry`
    formulation: str
    planes: int  #: 1 or 2 lateral planes in the rod dofs
    beam: Any  #: :class:`~fem_rodmatrix.rod.beam.HermiteBeam` of one plane
    k_rod: Any  #: rod bending stiffness (sparse, n_rod_dofs square)
    k_g: Any  #: rod geometric stiffness, unit compressive force
    blocks: Blocks
    comm: Any  #: mpi4py communicator of the blocks (COMM_SELF for a serial model)
    timings: dict  #: preparation stage -> seconds
    twin_tolerances: tuple  #: (eigenvalue, span) tolerances of the y/z twin merge
    refuses_full_at_zero_eta: bool  #: the full pencil is refused at eta = 0

    @property
    def dofs(self) -> int:
        """Unknowns of the coupled FE system (free matrix dofs + rod dofs)."""

    def outer_forms(self, condensation) -> OuterForms | None:
        """(C, D) of the participation from the rows ``condensation`` kept; None when the outer
        surface is held laterally (every participation is 0)."""

    def field_participation(self, q: np.ndarray, field: np.ndarray) -> float:
        """Least-squares co-motion of the outer surface with the rod, from a whole field."""

    def full_field(self, q: np.ndarray, u_free_local: np.ndarray) -> np.ndarray:
        """Field (this rank's dofs) from rod dofs q and this rank's free matrix values."""

    def check_resolution(self, eta: float, ends: str, modes) -> tuple[tuple, dict]:
        """(warnings, mesh-description entries); ParameterError where the mesh cannot resolve."""

    def mesh_description(self, resolution_info: dict, twin_split: float, basis: str = "rod-dofs") -> dict:
        """The ``mesh`` dict of a result (``twin_split``: the largest y/z split merged; ``basis``: the
        condensation space)."""

    def write_modes(self, directory, result, picks: list) -> list[Path]:
        """Write ``picks`` ((ModeRecord, rod vector, field) each) of ``result``; the paths."""

    def with_rod_theory(self, rod_theory: str) -> "Discretisation":
        """The same discretisation with another rod theory, K_ff unchanged (ParameterError where the
        model has no such rod)."""
