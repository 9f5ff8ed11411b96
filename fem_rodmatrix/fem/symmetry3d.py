r"""The 3D model solved on a quarter or a half of the section, its symmetry families side by side.

docs/symmetry.md; the families and their plane conditions are :mod:`fem_rodmatrix.fem.symmetry`'s.
One FE space on the reduced mesh (:func:`fem_rodmatrix.mesh.build_mesh` with ``section``), assembled
once at eta = 1 and times |G| (the number of images of the part: the energy of the whole section);
each family c has its own dof partition: the hole dofs tied to the rod plane it carries (``T_c = T
P_c``, P_c keeping that plane's columns of the full model's tie), the Dirichlet dofs of the scene
plus its mirror-plane conditions, the rest free. The blocks are those of the families stacked:

.. math:: K_{ff} = \mathrm{diag}(K_{ff}^{(1)}, K_{ff}^{(2)}),\quad K_{fr} = \begin{pmatrix} A^{(1)}_{ft} T_1 \\
          A^{(2)}_{ft} T_2 \end{pmatrix},\quad K_{rr} = \sum_c T_c^T A^{(c)}_{tt} T_c,

on the full model's rod dofs ``[w_y | w_z]``: the condensation (one factorisation of the block
diagonal K_ff), S_1, the eigensolve, the labels and the twin merge of
:class:`~fem_rodmatrix.core.PreparedModel` run unchanged and give the full model's spectrum. For
the concentric cylinder and a centred square (``twins``) the second quarter family is the first's
90-degree image: only the first is factorised for S_1 (:class:`TwinCondensation`). A field
is the families' fields one after the other (``families x owned dofs``); the outer-surface
participation weighs each dof by its number of images; VTK files show the whole section (the part
and its mirror images, each family with its sign).

The rod theory enters only the tie: the Timoshenko rod's section rotation ``psi`` has the parities of
the slope it replaces (``psi_y`` with ``w_y``), so the families, their plane conditions and K_ff are
the same for both theories, and ``with_rod_theory`` rebuilds ``T_c``, K_fr and K_rr only.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from ..core import Blocks, OuterForms
from ..mesh.groups import Group
from ..solve.case import AXIAL, LATERAL, constrained_faces
from .symmetry import X_, Y_, Z_, SymmetryPlan

_COMPONENTS = {LATERAL: (Y_, Z_), AXIAL: (X_,)}
#: a dof lies on a mirror plane when its coordinate normal to it is below this times a / L (the
#: mirror-built mesh puts those nodes at exactly 0; the nearest others are ~a / 4 away)
PLANE_TOL = 1e-6


@dataclass
class FamilyPartition:
    """One family's dof bookkeeping on this rank (the full model's ``_Partition``; local = owned rows)."""

    free: np.ndarray  # owned local dofs that are free matrix unknowns of this family (sorted)
    tied: np.ndarray  # owned local dofs tied to the rod (sorted; every hole dof)
    t_local: sp.csr_matrix  # rows of T_c for ``tied`` (columns: every rod dof, nonzero in the family's plane)
    dirichlet: np.ndarray  # owned local dofs held at zero (the scene's conditions and the mirror planes')
    n_free_global: int
    n_tied_global: int


class SymmetryReduction:
    """What the reduced model changes in :class:`~fem_rodmatrix.fem.solid3d.Solid3DDiscretisation`
    (a mixin: ``SymmetricSolid3DDiscretisation(SymmetryReduction, Solid3DDiscretisation)`` there):
    the part ``plan.section`` of the section with the families ``plan.families`` (see the module
    docstring); the other parameters are the full model's (no ``mesh_data``: the reduced mesh is
    built here)."""

    def __init__(self, geometry, mesh=None, *, plan: SymmetryPlan, formulation: str = "mixed", degree: int = 2,
                 comm=None, use_cache: bool = True, twins: bool = True, rod_theory: str = "euler-bernoulli"):
        self.plan = plan
        self.section = plan.section
        #: the y/z twins reduced (concentric cylinder, centred square; ``twins``): the second quarter
        #: family is the 90-degree image of the first, so the blocks are the first family's only and
        #: :class:`TwinCondensation` copies its S_1 to the z plane (the second family is factorised
        #: only when a field is lifted; the full pencil gets both families' blocks)
        self.twins = bool(twins) and plan.section == "quarter" and geometry.matrix.quarter_turn_symmetric
        self._stacked = None
        #: shared by the copies of :meth:`with_rod_theory` (the rod does not enter a K_ff): the second
        #: twin family's factorisation, made on the first field lift
        self._factorisations = {}
        super().__init__(geometry, mesh, formulation=formulation, degree=degree, comm=comm, use_cache=use_cache,
                         rod_theory=rod_theory)

    def _mesh_and_assembly(self, fem_compat, mesh_data, use_cache: bool) -> None:
        super()._mesh_and_assembly(fem_compat, mesh_data, use_cache)
        self.a1.scale(float(self.plan.multiplicity))  # a power of 2: exact

    # -- dofs ------------------------------------------------------------------------------------
    def _on_plane(self, xyz: np.ndarray, axis: int) -> np.ndarray:
        return np.abs(xyz[:, axis]) < PLANE_TOL * self.mesh_data.hole_radius

    def image_counts(self, xyz: np.ndarray) -> np.ndarray:
        """Images of each point under the mirrors: |G| / 2^k, k the mirror planes it lies on."""
        k = sum(self._on_plane(xyz, axis).astype(int) for axis in self.plan.planes)
        return self.plan.multiplicity / 2.0 ** k

    def _plane_held(self, fem_compat, family) -> np.ndarray:
        """Owned dofs the family's mirror-plane conditions hold (displacement and, mixed, pressure)."""
        held = []
        for axis in self.plan.planes:
            for c in family.held_components(axis):
                dofs, xyz = self._all_component_dofs[c]
                held.append(dofs[self._on_plane(xyz, axis)])
            if self.mixed and family.pressure_held(axis):
                dofs, xyz = self._pressure_dofs
                held.append(dofs[self._on_plane(xyz, axis)])
        return np.concatenate(held)

    def _plane_columns(self, family) -> sp.csr_matrix:
        """P_c: the identity on the rod dofs of the family's plane, zero on the other plane's."""
        nb = self.beam.ndofs
        keep = np.zeros(self.n_rod_dofs)
        keep[family.rod_plane * nb:(family.rod_plane + 1) * nb] = 1.0
        return sp.diags(keep).tocsr()

    def _family_tie(self, t_full: sp.csr_matrix, family) -> sp.csr_matrix:
        """``T_c = T P_c``: the full model's tie rows keeping the family's rod plane."""
        t_local = (t_full @ self._plane_columns(family)).tocsr()
        t_local.eliminate_zeros()
        return t_local

    def _locate(self, fem_compat) -> None:
        from mpi4py import MPI

        fdim = self._locate_boundary_dofs(fem_compat)
        self._all_component_dofs = {c: fem_compat.component_dofs(self.space, self.mixed, c) for c in (X_, Y_, Z_)}
        self._pressure_dofs = fem_compat.pressure_dofs(self.space) if self.mixed else None
        tied, t_full, _ = self._sorted_tie(fem_compat, fdim)
        scene = [self.dofs_on[g, c][0] for g, kind in constrained_faces(self.geometry.matrix_ends, self.geometry.outer)
                 for c in _COMPONENTS[kind]]
        self.n_owned = fem_compat.owned_dof_count(self.space)
        self.parts = []
        for family in self.plan.families:
            fixed = np.unique(np.concatenate(scene + [self._plane_held(fem_compat, family)]))
            dirichlet = np.setdiff1d(fixed, tied)  # the tie wins (it is 0 where the plane holds)
            mask = np.ones(self.n_owned, dtype=bool)
            mask[tied] = False
            mask[dirichlet] = False
            free = np.flatnonzero(mask)
            self.parts.append(FamilyPartition(free, tied, self._family_tie(t_full, family), dirichlet,
                                              self.comm.allreduce(int(free.size), op=MPI.SUM),
                                              self.comm.allreduce(int(tied.size), op=MPI.SUM)))
        self.owned_offset = fem_compat.owned_global_offset(self.space)
        self.n_all = fem_compat.global_dof_count(self.space)

    @property
    def dofs(self) -> int:
        """Unknowns of the reduced system: every family's free matrix dofs + the rod dofs."""
        return int(sum(p.n_free_global for p in self.parts) + self.n_rod_dofs)

    def _retie(self, fem_compat) -> None:
        """After :meth:`_build_rod` on a copy (``with_rod_theory``): every family's ``T_c = T P_c`` of
        the new rod, K_fr, K_rr and the outer-surface rows again; the families' tied, free and
        Dirichlet dofs are the copied model's (checked), and so is K_ff (kept; the full pencil's
        stacked blocks of a twin-reduced model are rebuilt on use)."""
        tied, t_full, _ = self._sorted_tie(fem_compat, self.mesh_data.mesh.topology.dim - 1)
        if not np.array_equal(tied, self.parts[0].tied):
            raise RuntimeError("the tied dofs changed with the rod theory")  # the tie's dofs are the mesh's
        self.parts = [replace(part, t_local=self._family_tie(t_full, family))
                      for part, family in zip(self.parts, self.plan.families)]
        self._stacked = None
        self.outer_evaluation, outer_rows = self._outer_lateral_rows()
        self.blocks = self._blocks(outer_rows, k_ff=self.blocks.k_ff)

    # -- blocks ----------------------------------------------------------------------------------
    def _family_blocks(self, part: FamilyPartition, with_k_ff: bool = True):
        """(K_ff^(c) PETSc or None, this rank's rows of A_ft T_c, T_c^T A_tt T_c of this rank's rows)."""
        from petsc4py import PETSc

        from ..solve.linalg import petsc_local_csr

        is_f = PETSc.IS().createGeneral((part.free + self.owned_offset).astype(PETSc.IntType), comm=self.comm)
        is_t = PETSc.IS().createGeneral((part.tied + self.owned_offset).astype(PETSc.IntType), comm=self.comm)
        k_ff = self.a1.createSubMatrix(is_f, is_f) if with_k_ff else None
        a_ft = self.a1.createSubMatrix(is_f, is_t)
        a_tt = self.a1.createSubMatrix(is_t, is_t)
        t_global = sp.vstack(self.comm.allgather(part.t_local)).tocsr()
        kfr = (petsc_local_csr(a_ft) @ t_global).tocsr()
        krr = np.asarray((part.t_local.T @ (petsc_local_csr(a_tt) @ t_global)).todense())
        for obj in (a_ft, a_tt, is_f, is_t):
            obj.destroy()
        return k_ff, kfr, krr

    def _coupling_aij(self, kfr_local: sp.csr_matrix, k_ff):
        """K_fr as a PETSc AIJ, rows laid out like ``k_ff``, columns the rod dofs (rank 0's)."""
        from petsc4py import PETSc

        from ..solve.linalg import rod_layout

        kfr_local = kfr_local.tocsr()
        kfr_local.sort_indices()
        k_fr = PETSc.Mat().createAIJ(
            size=((kfr_local.shape[0], k_ff.getSize()[0]), rod_layout(self.comm, self.n_rod_dofs)),
            csr=(kfr_local.indptr.astype(PETSc.IntType), kfr_local.indices.astype(PETSc.IntType),
                 kfr_local.data), comm=self.comm)
        k_fr.assemble()
        return k_fr

    def _blocks(self, outer_rows: np.ndarray, k_ff=None) -> Blocks:
        """The blocks the condensation factorises: the families' stacked (:meth:`stacked_blocks`), or
        with ``twins`` the first family's alone; a given ``k_ff`` (the same partition's) is kept."""
        if not self.twins:
            return self.stacked_blocks(outer_rows, k_ff)
        built, kfr, krr = self._family_blocks(self.parts[0], with_k_ff=k_ff is None)
        k_ff = built if k_ff is None else k_ff
        krr = self.comm.allreduce(krr)
        return Blocks(k_ff, self._coupling_aij(kfr, k_ff), 0.5 * (krr + krr.T), outer_rows)

    def stacked_blocks(self, outer_rows: np.ndarray | None = None, k_ff=None) -> Blocks:
        """Every family's blocks stacked (module docstring): K_ff block-diagonal (MatNest converted to
        AIJ: this rank's rows are its rows of each family in turn; a given ``k_ff`` is kept), K_fr's
        rows likewise. With ``twins`` (the full pencil's blocks) built once, on first use."""
        from petsc4py import PETSc

        if self._stacked is not None:
            return self._stacked
        blocks = [self._family_blocks(p, with_k_ff=k_ff is None) for p in self.parts]
        n = len(blocks)
        if k_ff is None:
            nest = PETSc.Mat().createNest([[blocks[i][0] if i == j else None for j in range(n)] for i in range(n)],
                                          comm=self.comm)
            k_ff = nest.convert("aij")  # in place: the nest object is now the AIJ matrix
            for b in blocks:
                b[0].destroy()
        krr = self.comm.allreduce(sum(b[2] for b in blocks))
        kfr = self._coupling_aij(sp.vstack([b[1] for b in blocks]), k_ff)
        out = Blocks(k_ff, kfr, 0.5 * (krr + krr.T), np.zeros(0, dtype=np.int64) if outer_rows is None else outer_rows)
        if self.twins:
            self._stacked = out
        return out

    def twin_condensation(self, basis):
        """The second family's own condensation (its factorisation, made on the first call and kept for
        the copies of ``with_rod_theory``, whose K_ff is the same): the lifts of the z plane."""
        from ..solve.condensation import Condensation

        k_ff, kfr, krr = self._family_blocks(self.parts[1])
        krr = self.comm.allreduce(krr)
        condensation = Condensation(k_ff, self._coupling_aij(kfr, k_ff), 0.5 * (krr + krr.T), basis=basis,
                                    factor="cholesky", factorisation=self._factorisations.get("second twin"))
        self._factorisations["second twin"] = condensation.factorisation
        return condensation

    def twin_fill(self, a: np.ndarray) -> np.ndarray:
        """A rod-dof (or Ritz-basis) matrix of the first family's plane with its z-plane block set to
        its y-plane block (the 90-degree image; the y-z blocks are zero)."""
        a = np.array(a, dtype=float)
        h = a.shape[0] // 2
        a[h:, h:] = a[:h, :h]
        return a

    # -- fields and participation ----------------------------------------------------------------
    def _family_outer(self, family):
        """(this rank's outer-surface dofs of the component of the family's rod plane, their
        coordinates): the only outer dofs whose motion pairs with the family's rod deflection."""
        return self.dofs_on[Group.OUTER, (Y_, Z_)[family.rod_plane]]

    def _outer_lateral_rows(self) -> tuple[sp.csr_matrix, np.ndarray]:
        """``(W, rows)`` as the full model's, per family (its plane's outer dofs evaluate its plane's
        deflection; rows: positions among the stacked free dofs); ``outer_weights``: their images."""
        nb = self.beam.ndofs
        rows_w, free_pos, weights, offset = [], [], [], 0
        solved = 1 if self.twins else len(self.parts)  # the families in the factorised blocks
        for part, family in zip(self.parts[:solved], self.plan.families):
            pos = np.full(self.n_owned, -1, dtype=np.int64)
            pos[part.free] = np.arange(part.free.size) + offset
            dofs, xyz = self._family_outer(family)
            w = sp.lil_matrix((dofs.size, self.n_rod_dofs))
            if dofs.size:
                start = family.rod_plane * nb
                w[:, start:start + nb] = self.beam.interpolation_matrix(np.clip(xyz[:, 0], 0, 1), 0)
            rows_w.append(w.tocsr())
            free_pos.append(pos[dofs])
            weights.append(self.image_counts(xyz))
            offset += part.free.size
        w, fp, wt = sp.vstack(rows_w).tocsr(), np.concatenate(free_pos), np.concatenate(weights)
        self.outer_weights = wt[fp >= 0]
        return w[fp >= 0], fp[fp >= 0]

    def outer_forms(self, condensation) -> OuterForms | None:
        """The full model's ``D = W^T W`` and ``C`` with every outer dof weighted by its images (one
        rod; the families' cross terms vanish on the whole section by the mirror symmetry)."""
        if self.geometry.outer != "free":
            return None
        w = self.outer_evaluation
        g = sp.diags(self.outer_weights) @ w
        d = self.comm.allreduce(np.asarray((w.T @ g).todense()))
        c = condensation.response_form(g)
        return OuterForms(self.twin_fill(c), self.twin_fill(d)) if self.twins else OuterForms(c, d)

    def family_fields(self, field: np.ndarray) -> list[np.ndarray]:
        """The families' owned dof vectors of a field (:meth:`full_field`'s layout)."""
        return list(np.asarray(field).reshape(len(self.parts), self.n_owned))

    def full_field(self, q: np.ndarray, u_free_local: np.ndarray) -> np.ndarray:
        """The families' fields one after the other (``families x owned dofs``, flattened) from rod
        dofs q and this rank's stacked free values (the layout of K_ff)."""
        out, offset = [], 0
        for part in self.parts:
            u = np.zeros(self.n_owned)
            u[part.tied] = part.t_local @ np.asarray(q)
            u[part.free] = u_free_local[offset:offset + part.free.size]
            offset += part.free.size
            out.append(u)
        return np.concatenate(out)

    def field_participation(self, q: np.ndarray, field: np.ndarray) -> float:
        """The full model's least-squares factor (``Solid3DDiscretisation.field_participation``),
        every outer dof weighted by its images. Collective."""
        from mpi4py import MPI

        nb = self.beam.ndofs
        num = den = 0.0
        for family, values in zip(self.plan.families, self.family_fields(field)):
            dofs, xyz = self._family_outer(family)
            if not dofs.size:
                continue
            p = family.rod_plane
            w = self.beam.evaluate(np.asarray(q)[p * nb:(p + 1) * nb], np.clip(xyz[:, 0], 0, 1))
            weight = self.image_counts(xyz)
            num += float((weight * values[dofs]) @ w)
            den += float((weight * w) @ w)
        num, den = self.comm.allreduce(np.array([num, den]), op=MPI.SUM)
        return abs(num) / max(den, np.finfo(float).tiny)

    def vtk_piece(self, field: np.ndarray) -> tuple:
        """This rank's VTK piece of the whole section: the part and its mirror images, the image of a
        family's field under the mirrors ``g`` being ``chi_c(g) g u_c(g X)``."""
        from ..dolfinx_compat import fem3d as fem_compat
        from ..dolfinx_compat.mesh_io import function_vtk_piece, reflected_cells

        pieces = [function_vtk_piece(fem_compat.displacement_function(self.space, self.mixed, f))
                  for f in self.family_fields(field)]
        points, conn, offsets, types, _ = pieces[0]
        conn, offsets = np.asarray(conn, dtype=np.int64), np.asarray(offsets, dtype=np.int64)
        mirrored = reflected_cells(conn, offsets)  # an odd number of mirrors reverses the cells
        out = ([], [], [], [], [])
        for k, signs in enumerate(self.plan.images):
            flip = np.array([1.0, *signs])
            values = sum(fam.character(signs) * p[4] * flip for fam, p in zip(self.plan.families, pieces))
            cells = (conn if np.prod(signs) > 0 else mirrored) + k * len(points)
            for lst, item in zip(out, (points * flip, cells, offsets + k * conn.size, types, values)):
                lst.append(item)
        return tuple(np.concatenate(lst) for lst in out)

    def mesh_description(self, resolution_info: dict, twin_split: float, basis: str = "rod-dofs") -> dict:
        """The full model's description with ``symmetry``: the part solved, its mirror planes, the
        families and their free dofs, the elements around the hole of the whole section's mirror-built
        O-grid (``matrix_dofs_total`` counts the reduced space's dofs)."""
        from ..mesh.spec import mirror_sector_elements

        info = super().mesh_description(resolution_info, twin_split, basis)
        sectors, per_sector = mirror_sector_elements(self.mesh_spec.elements_around_hole,
                                                     self.geometry.matrix.shape == "block")
        info["symmetry"] = self.plan.as_dict() | {"family_free_dofs": [int(p.n_free_global) for p in self.parts],
                                                  "elements_around_hole": sectors * per_sector}
        return info


class TwinCondensation:
    """A :class:`~fem_rodmatrix.solve.condensation.Condensation` of the first quarter family (y plane)
    standing for both (``SymmetryReduction.twins``): S_1 with its z-plane block the y-plane block, the
    lifts of both planes (the second family's condensation made on the first lift: its own
    factorisation, so only field output pays for it), the first family's factorisation as ``ksp``."""

    def __init__(self, first, discretisation):
        self._first, self._d, self._second = first, discretisation, None
        self.S1 = discretisation.twin_fill(first.S1)
        self.basis, self.timings, self.keep_rows = first.basis, first.timings, first.keep_rows

    @property
    def factorisation(self):
        return self._first.factorisation

    ksp = factorisation

    @property
    def n_rhs(self) -> int:
        return self._first.n_rhs

    def response_form(self, g_rows) -> np.ndarray:
        """The first family's form (the discretisation fills the z plane, :meth:`SymmetryReduction.outer_forms`)."""
        return self._first.response_form(g_rows)

    def stiffness(self, eta: float, k_rod) -> np.ndarray:
        """``K_rod + eta S_1`` (dense, rod dofs or basis)."""
        k_rod = np.asarray(k_rod.todense() if sp.issparse(k_rod) else k_rod, dtype=float)
        if self.basis is not None and k_rod.shape[0] != self.S1.shape[0]:
            k_rod = self.basis.T @ k_rod @ self.basis
        return k_rod + eta * self.S1

    def lift(self, q):
        """The stacked families' matrix dofs of rod dofs (or basis coefficients) q: the first family's
        lift, then the second's (the layout :meth:`SymmetryReduction.full_field` reads)."""
        from petsc4py import PETSc

        if self._second is None:
            self._second = self._d.twin_condensation(self.basis)
        first, second = self._first.lift(q), self._second.lift(q)
        values = np.concatenate([first.getArray(readonly=True), second.getArray(readonly=True)])
        first.destroy()
        second.destroy()
        return PETSc.Vec().createWithArray(values, comm=self._d.comm)
