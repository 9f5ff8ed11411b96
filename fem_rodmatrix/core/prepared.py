r"""A prepared coupled model: one discretisation, its condensation, and cheap solves.

Preparation (mesh, assembly at eta = 1, dof partition) is the discretisation's; this class owns
what follows for every model: the :class:`~fem_rodmatrix.solve.condensation.Condensation` (or the
full path), the solve envelope (:mod:`fem_rodmatrix.core.envelope`), both participation routes,
K_eff, the field lift and the :class:`~fem_rodmatrix.result.BucklingResult`.

Public operator: the condensed matrix foundation on the rod dofs,

.. math:: S(\eta) = K_{rod} + \eta S_1,\qquad S_1 = K_{rr} - K_{rf} K_{ff}^{-1} K_{fr},

(:attr:`PreparedModel.foundation_s1`, :meth:`PreparedModel.condensed_stiffness`): dense, symmetric,
replicated on every rank, in units of E_r I_r / L^3 (S_1 per unit eta, eta = E_m L^4 / (E_r I_r));
rod dofs are the Hermite dofs ``[w_0, w_0', w_1, w_1', ...]`` of the beam nodes (``beam.nodes``, x / L)
for one lateral plane (``planes == 1``, the harmonic model) or ``[y-plane | z-plane]`` (``planes ==
2``, the 3D model). S_1 depends neither on eta nor on the rod end conditions.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ..errors import ParameterError, require_choice, require_integer_at_least
from ..result import BucklingResult, FoundationStiffness, mode_records
from .discretisation import Discretisation, OuterForms
from .envelope import Attempt, run_envelope
from .stages import max_time, report_stage

if TYPE_CHECKING:
    from ..rod.beam import HermiteBeam
    from ..solve.case import BucklingCase, Geometry
    from ..solve.condensation import Condensation

SOLVER_METHODS = ("condensed", "full")
#: rod-dof spaces of the condensation: every rod dof (exact in the FE space, both rod end
#: conditions) or a Ritz basis of bare-beam buckling modes of one end condition (upper bounds)
BASES = ("rod-dofs", "ritz")


@dataclass(frozen=True)
class Solution:
    """A solve's result with what a field writer needs: the rod eigenvectors (columns, ascending
    ``f``), their ``f`` and, on the full path, this rank's fields (None: lifted on demand)."""

    result: BucklingResult
    rod_vectors: np.ndarray
    f: np.ndarray
    fields: list | None


class PreparedModel:
    """A discretisation made ready to solve (see the module docstring).

    Parameters
    ----------
    discretisation : Discretisation
    method : {"condensed", "full"}
        ``condensed`` factorises K_ff now and builds S_1; ``full`` keeps the blocks and solves the
        whole pencil with SLEPc at each solve (S_1 is still built on demand).
    basis : {"rod-dofs", "ritz"}
        Condensation space; ``ritz`` takes ``ritz_modes`` bare-beam modes per plane of ``ritz_ends``
        and then serves that end condition only.
    defaults : BucklingCase, optional
        Default ``eta`` and ``ends`` of :meth:`solve` (a convenience; solves may always pass them).
    factorisation : optional
        A factorisation of this discretisation's K_ff made by another model (:meth:`with_rod_theory`):
        the first condensation re-uses it.
    """

    def __init__(self, discretisation: Discretisation, method: str = "condensed", *, basis: str = "rod-dofs",
                 ritz_modes: int = 16, ritz_ends: str | None = None, defaults: BucklingCase | None = None,
                 factorisation=None):
        require_choice("solver", method, SOLVER_METHODS)
        require_choice("basis", basis, BASES)
        self.discretisation = discretisation
        #: the discretisation's beam (one plane), rod stiffness, geometric stiffness, blocks at eta = 1
        self.beam, self.k_rod, self.k_g = discretisation.beam, discretisation.k_rod, discretisation.k_g
        self.blocks, self.formulation = discretisation.blocks, discretisation.formulation
        self.method, self.basis_kind, self.ritz_modes = method, basis, ritz_modes
        self.defaults = defaults
        self.default_ends = defaults.ends if defaults is not None else "pinned"
        self.timings = dict(discretisation.timings)
        self.condensation = None
        self._factorisation = factorisation
        self.ritz_ends = None
        #: per-condensation caches: participation forms, K_eff per unit eta by n_max
        self.cache = {"outer_forms": None, "k_over_eta": {}}
        if method == "condensed":
            self.condense(basis, ritz_ends or self.default_ends)

    # -- what the discretisation holds ----------------------------------------------------------
    @property
    def geometry(self) -> Geometry:
        """The :class:`~fem_rodmatrix.solve.case.Geometry` this model was prepared for."""
        return self.discretisation.geometry

    @property
    def case(self) -> BucklingCase | Geometry:
        """The BucklingCase given as ``defaults``, else the geometry."""
        return self.defaults if self.defaults is not None else self.geometry

    @property
    def dofs(self) -> int:
        """Unknowns of the coupled FE system: free matrix dofs + rod dofs."""
        return self.discretisation.dofs

    @property
    def n_rod_dofs(self) -> int:
        """Rod dofs of all planes (the size of S_1 without a Ritz basis)."""
        return int(self.k_rod.shape[0])

    def constrained_rod_dofs(self, ends: str) -> np.ndarray:
        """Rod dofs fixed by the rod end condition, in every plane."""
        c = self.beam.constrained_dofs(ends)
        return np.concatenate([c + p * self.beam.ndofs for p in range(self.discretisation.planes)])

    def free_rod_dofs(self, ends: str) -> np.ndarray:
        """Complement of :meth:`constrained_rod_dofs`, sorted."""
        return np.setdiff1d(np.arange(self.n_rod_dofs), self.constrained_rod_dofs(ends))

    # -- the condensed foundation --------------------------------------------------------------
    def condense(self, basis: str | None = None, ends: str | None = None) -> Condensation:
        """Factorise K_ff (once per model; a later call re-uses it) and build S_1 on the rod dofs or
        on a Ritz basis of ``ends``. Returns the Condensation."""
        from ..solve.condensation import Condensation

        basis = basis or self.basis_kind
        require_choice("basis", basis, BASES)
        b = None
        if basis == "ritz":
            ends = ends or self.default_ends
            b = ritz_basis(self.beam, ends, self.ritz_modes, self.discretisation.planes)
            self.ritz_ends = ends
        blocks = self.blocks
        previous = self.condensation.ksp if self.condensation is not None else self._factorisation
        self.condensation = Condensation(blocks.k_ff, blocks.k_fr, blocks.k_rr, basis=b, factor="cholesky",
                                         keep_rows=blocks.outer_rows, factorisation=previous)
        self.cache = {"outer_forms": None, "k_over_eta": {}}  # they belong to a condensation
        self.basis_kind = basis
        self.timings.update(self.condensation.timings)
        for name in ("factorisation", "condensation"):
            if name in self.condensation.timings:
                report_stage(name, self.condensation.timings[name])
        return self.condensation

    def with_rod_theory(self, rod_theory: str) -> "PreparedModel":
        """The same model with another rod theory (docs/rod_theory.md): the matrix, its mesh and the
        factorisation of K_ff (which the rod does not enter) are kept; only the rod, its tie and
        the coupling blocks are rebuilt and condensed again. Models without the choice refuse."""
        factorisation = self.condensation.ksp if self.condensation is not None else None
        return PreparedModel(self.discretisation.with_rod_theory(rod_theory), self.method, basis=self.basis_kind, ritz_modes=self.ritz_modes,
                             ritz_ends=self.ritz_ends, defaults=self.defaults, factorisation=factorisation)

    @property
    def foundation_s1(self) -> np.ndarray:
        """S_1: the condensed matrix stiffness on the rod dofs at eta = 1 (or on the Ritz basis);
        see the module docstring for dofs, units and planes. Condenses on first use."""
        if self.condensation is None:
            self.condense()
        return self.condensation.S1

    s1 = foundation_s1

    def condensed_stiffness(self, eta: float) -> np.ndarray:
        """``K_rod + eta S_1``: the rod's stiffness with the condensed matrix foundation (dense)."""
        if self.condensation is None:
            self.condense()
        return self.condensation.stiffness(eta, self.k_rod)

    def k_eff(self, eta: float, n_max: int = 12) -> tuple:
        """K_eff(n), n = 1..n_max: the condensed energy of ``sin(n pi x)`` in the first plane over
        ``int sin^2`` (:func:`~fem_rodmatrix.solve.condensation.sine_foundation_k_over_eta`); ``()``
        without a rod-dof condensation."""
        from ..solve.condensation import sine_foundation_k_over_eta

        if self.condensation is None or self.condensation.basis is not None:
            return ()
        per_eta = self.cache["k_over_eta"].get(n_max)
        if per_eta is None:
            nb = self.beam.ndofs
            per_eta = sine_foundation_k_over_eta(self.s1[:nb, :nb], self.beam, np.arange(1, n_max + 1))
            self.cache["k_over_eta"][n_max] = per_eta
        nu = self.geometry.matrix.poisson
        return tuple(FoundationStiffness(int(m), float(eta * k), float(k), float(k * 2 * np.pi**4 * (1 + nu)))
                     for m, k in enumerate(per_eta, start=1))

    # -- participation ------------------------------------------------------------------------
    def participation(self, q: np.ndarray, field: np.ndarray) -> float:
        """Outer-surface co-motion with the rod from a whole (lifted or full) field."""
        return self.discretisation.field_participation(q, field)

    def participation_condensed(self, q: np.ndarray) -> np.ndarray:
        """Participations of rod eigenvectors (columns of q) without lifting them (``|q^T C q| /
        q^T D q`` from the outer-surface rows the condensation kept)."""
        if self.cache["outer_forms"] is None:
            self.cache["outer_forms"] = self.discretisation.outer_forms(self.condensation) or "held"
        forms = self.cache["outer_forms"]
        if not isinstance(forms, OuterForms):
            return np.zeros(q.shape[1])  # outer surface held laterally: no column motion at all
        num = np.einsum("ij,ij->j", q, forms.c @ q)
        den = np.einsum("ij,ij->j", q, forms.d @ q)
        return np.abs(num) / np.maximum(den, np.finfo(float).tiny)

    # -- fields -------------------------------------------------------------------------------
    def lift_fields(self, q: np.ndarray) -> list:
        """Fields of rod vectors (columns of q) by the static lift ``u_f = -K_ff^{-1} K_fr q`` (one
        solve each with the condensation's factorisation). Collective."""
        if self.condensation is None:
            self.condense()
        basis = self.condensation.basis
        fields = []
        for j in range(q.shape[1]):
            coef = q[:, j] if basis is None else np.linalg.lstsq(basis, q[:, j], rcond=None)[0]
            u_f = self.condensation.lift(coef)
            fields.append(self.discretisation.full_field(q[:, j], u_f.getArray(readonly=True).copy()))
            u_f.destroy()
        return fields

    # -- solve --------------------------------------------------------------------------------
    def eigenpairs(self, eta: float, ends: str, n_pairs: int,
                   method: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, list | None]:
        """(lambda, rod vectors (n_rod_dofs, m), residuals, fields or None) of the lowest
        ``n_pairs`` pairs by either path (the condensed one lifts no field)."""
        from ..solve.condensation import condensed_buckling_modes

        if method == "full":
            return self._full_eigenpairs(eta, ends, n_pairs)
        if self.condensation is None:
            self.condense()
        if self.basis_kind == "ritz" and ends != self.ritz_ends:
            raise ParameterError("ends", ends, f"{self.ritz_ends} (the Ritz basis of this model)")
        pairs = condensed_buckling_modes(self.s1, self.k_rod, self.k_g, eta, self.free_rod_dofs(ends), n_pairs,
                                         basis=self.condensation.basis,
                                         inverted=self.beam.kg_singular)
        return pairs.values, pairs.vectors, pairs.residuals, None

    def _full_eigenpairs(self, eta: float, ends: str, n_pairs: int):
        from ..solve.condensation import full_system
        from ..solve.eigen import slepc_buckling_modes

        b, comm = self.blocks, self.discretisation.comm
        kk, kg, n_rod = full_system(b.k_ff, b.k_fr, b.k_rr, self.k_rod, self.k_g, eta,
                                    self.constrained_rod_dofs(ends))
        pairs = slepc_buckling_modes(kk, kg, n_pairs)
        q, fields = [], []
        for v in pairs.vectors:  # the rod block lives on rank 0
            local = v.getArray(readonly=True)
            rod_part = comm.bcast(np.array(local[:n_rod] if comm.rank == 0 else np.zeros(n_rod)), root=0)
            q.append(rod_part)
            fields.append(self.discretisation.full_field(rod_part, local[n_rod:] if comm.rank == 0 else local.copy()))
        kk.destroy()
        kg.destroy()
        q = np.column_stack(q) if q else np.zeros((n_rod, 0))
        return pairs.values, q, pairs.residuals, fields

    def _attempt(self, eta: float, ends: str, n_pairs: int, method: str, threshold: float) -> Attempt:
        """One eigensolve of the envelope, labelled."""
        d = self.discretisation
        values, q, residuals, fields = self.eigenpairs(eta, ends, n_pairs, method)
        if eta == 0:  # the matrix carries no load: "moving with the rod" means nothing (local)
            part = np.full(q.shape[1], np.nan)
        elif fields is None:
            part = self.participation_condensed(q)
        else:
            part = np.array([self.participation(q[:, j], fields[j]) for j in range(q.shape[1])])
        twin_tol, span_tol = d.twin_tolerances
        modes, split = mode_records(self.beam, ends, values / np.pi**2, q, part, residuals, planes=d.planes,
                                    threshold=threshold, twin_tol=twin_tol, span_tol=span_tol, return_split=True)
        return Attempt(values, q, residuals, fields, modes, split, n_pairs)

    def _solve_arguments(self, eta, ends, n_modes, method) -> tuple[float, str, int, str]:
        from ..config import ROD_ENDS, require_eta

        if eta is None and self.defaults is None:
            raise ParameterError("eta", None, "a matrix stiffness (this model has no default case)")
        eta = self.defaults.eta if eta is None else require_eta(eta)
        ends = self.default_ends if ends is None else ends
        require_choice("ends", ends, ROD_ENDS)
        method = method or self.method
        require_choice("solver", method, SOLVER_METHODS)
        n_modes = require_integer_at_least("modes", n_modes, 1)
        if method == "full" and eta == 0.0 and self.discretisation.refuses_full_at_zero_eta:
            raise ParameterError("eta", eta, "> 0 with solver full (at eta = 0 the matrix block of the full "
                                 "pencil vanishes and K is singular; the condensed solver gives the bare rod "
                                 "exactly)")
        return eta, ends, n_modes, method

    def solve_with_vectors(self, eta: float | None = None, ends: str | None = None, n_modes: int = 6,
                           global_threshold: float = 0.5, method: str | None = None) -> Solution:
        """Like :meth:`solve`, with the rod eigenvectors (and full-path fields) a writer needs."""
        from ..solve.eigen import check_residuals

        t_start = time.perf_counter()
        eta, ends, n_modes, method = self._solve_arguments(eta, ends, n_modes, method)
        d = self.discretisation
        timings = dict(self.timings)
        t0 = time.perf_counter()
        attempt, modes = run_envelope(lambda n: self._attempt(eta, ends, n, method, global_threshold),
                                      n_modes, d.planes)
        timings["eigen"] = max_time(d.comm, t0)
        if attempt.values.size < 2:
            raise RuntimeError(f"only {attempt.values.size} eigenpair(s) converged")
        check_residuals(attempt.residuals)
        warnings, resolution_info = d.check_resolution(eta, ends, attempt.modes)
        info = d.mesh_description(resolution_info, attempt.twin_split, self.basis_kind)
        geometry = self.geometry
        result = BucklingResult(
            model=d.name, coupling=d.coupling, eta=eta, ends=ends, outer=geometry.outer,
            matrix_ends=geometry.matrix_ends, modes=modes, dofs=self.dofs,
            wall_time_s=time.perf_counter() - t_start, prepare_time_s=sum(self.timings.values()),
            residual_max=float(np.max(attempt.residuals)), k_eff=self.k_eff(eta), solver=method,
            rod=geometry.rod, matrix=geometry.matrix, mesh=tuple(sorted(info.items())),
            timings_s=tuple(timings.items()))
        if warnings:  # keep the global-mode warnings BucklingResult derives
            result = replace(result, warnings=tuple(result.warnings) + tuple(warnings))
        return Solution(result, attempt.rod_vectors, attempt.values / np.pi**2, attempt.fields)

    def solve(self, eta: float | None = None, ends: str | None = None, n_modes: int = 6,
              global_threshold: float = 0.5, method: str | None = None) -> BucklingResult:
        """Buckling modes at ``eta`` for rod ``ends`` (defaults: ``defaults``' case): the lowest
        ``n_modes`` distinct modes, more when global modes hide the local ones (the envelope of
        :mod:`fem_rodmatrix.core.envelope`)."""
        return self.solve_with_vectors(eta, ends, n_modes, global_threshold, method).result

    # -- output -------------------------------------------------------------------------------
    def mode_vectors(self, solved: Solution | BucklingResult, n_modes: int) -> list[tuple]:
        """(ModeRecord, rod vector, field) of the lowest ``n_modes`` distinct modes of ``solved``: a
        :class:`Solution`, or a BucklingResult of this model (solved again at its eta, ends and
        solver). One eigenpair per y/z twin (its first); fields lifted here where needed."""
        if isinstance(solved, BucklingResult):
            r = solved
            solved = self.solve_with_vectors(r.eta, r.ends, max(len(r.modes), 1), method=r.solver)
        modes = sorted(solved.result.modes[:n_modes], key=lambda m: m.f)
        picks = [int(np.argmin(np.abs(solved.f - m.f))) for m in modes]
        q = solved.rod_vectors[:, picks]
        fields = [solved.fields[j] for j in picks] if solved.fields is not None else self.lift_fields(q)
        return [(m, q[:, k], fields[k]) for k, m in enumerate(modes)]

    def write_modes(self, directory: str | Path, solved: Solution | BucklingResult, n_modes: int = 4) -> list[Path]:
        """Write the lowest ``n_modes`` modes of ``solved`` (a :class:`Solution` or a BucklingResult)
        with the discretisation's field writer (VTK, metres). Collective; the paths written."""
        result = solved if isinstance(solved, BucklingResult) else solved.result
        return self.discretisation.write_modes(directory, result, self.mode_vectors(solved, n_modes))


def ritz_basis(beam: HermiteBeam, ends: str, modes_per_plane: int, planes: int = 2) -> np.ndarray:
    """Ritz basis of rod deflections: the lowest bare-beam buckling modes of one end condition in
    every plane (shape ``(planes * n_b, planes * m)``; columns vanish on the constrained dofs)."""
    import scipy.sparse as sp

    from ..solve.eigen import dense_buckling_modes, inverted_buckling_modes

    m = require_integer_at_least("ritz_modes", modes_per_plane, 1)
    free = beam.free_dofs(ends)
    k = beam.stiffness().toarray()[np.ix_(free, free)]
    g = beam.geometric_stiffness().toarray()[np.ix_(free, free)]
    solver = inverted_buckling_modes if beam.kg_singular else dense_buckling_modes
    pairs = solver(k, g, min(m, free.size))
    b1 = np.zeros((beam.ndofs, pairs.vectors.shape[1]))
    b1[free] = pairs.vectors
    return np.asarray(sp.block_diag([b1] * planes).todense())
