r"""The static pre-stress of a short rod in the 3D solid-rod model (issue 16): the matrix compressed
by its platens, solved in 3D, the rod's axial stress ``sigma_xx`` and force ``N(x)``.

The 3D counterpart of :mod:`fem_rodmatrix.fem.axisym_short_static` (same load, same conditions,
the same fields per unit applied strain). Mesh and operator: those of
:class:`~fem_rodmatrix.fem.solid3d_short.ShortRod3D` (``K = E_r A_rod + eta A_matrix``, the rod's
cells on its span only, mixed or displacement form in the matrix). Held:

* platens: ``u_x = 0`` on x = 0 and ``u_x = -L_m`` on x = L_m (the whole end face, the butterfly's
  part included); ``glued`` also ``u_y = u_z = 0`` there, ``sliding`` leaves them free;
* outer surface: ``sleeve`` ``u_y = u_z = 0``; ``fixed`` also ``u_x = -x`` (Cox's rigid tube shortened
  with the platens); ``free`` nothing;
* the pressure dofs strictly inside the rod (the rod's form has none), the quarter section's mirror
  conditions of an axisymmetric field (``u_y = 0`` on y = 0, ``u_z = 0`` on z = 0);
* on the full section with nothing holding the lateral rigid motions (sliding platens, free outer
  surface): ``u_y = u_z = 0`` at the platen node nearest the rod's centre and ``u_z = 0`` at the
  platen node of largest y (reaction-free: the platens' load has no lateral resultant or torque).

``N(x) = -int_rod-section sigma_xx dA`` (compressive positive), ``sigma_xx = E_r (2 mu_r eps_xx +
lam_r div u)``, is the L2 projection on the 1D Lagrange space of the Q2 node planes: the hexahedra
are extruded along x (their map a product of the section's and an affine axial one), so the sum of
``int sigma_xx phi_ij`` over a node plane's nodes j is ``int N(x) l_i(x) dx``
(:func:`fem_rodmatrix.fem.axisym_short_static._solve_1d_mass` then solves the 1D mass matrix). On
the quarter section N, the platen force and K_G's integrals are the quarter's: N and the platen
force are reported times 4.
"""

from __future__ import annotations

import numpy as np

from ..mesh.groups import Group
from ..mesh.solid_rod3d import MIRROR_Y0, MIRROR_Z0, ROD_CELLS, ROD_END_X0, ROD_END_XL
from .axisym_short_static import STATIC_MATRIX_ENDS, STATIC_OUTER, StaticPrestress, _solve_1d_mass

X_, Y_, Z_ = 0, 1, 2


def axial_stress(u, youngs: float, nu: float, pressure=None):
    """``sigma_xx = E (2 mu eps_xx + lam div u)`` at Young's modulus ``youngs``; with ``pressure`` (the
    mixed form's p = lam div u at unit modulus) ``E (2 mu eps_xx + p)``; UFL."""
    import ufl

    mu, lam = 1.0 / (2.0 * (1.0 + nu)), nu / ((1.0 + nu) * (1.0 - 2.0 * nu))
    volume = lam * ufl.div(u) if pressure is None else pressure
    return youngs * (2.0 * mu * u[0].dx(0) + volume)


class StaticProblem3D:
    """The platen compression of a :class:`~fem_rodmatrix.fem.solid3d_short.ShortRod3D` scene
    (module docstring): the held dofs once, ``solve(eta)`` per matrix modulus."""

    def __init__(self, model, matrix_ends: str, outer: str):
        from ..errors import require_choice

        require_choice("matrix_ends", matrix_ends, STATIC_MATRIX_ENDS)
        require_choice("outer", outer, STATIC_OUTER)
        self.model, self.scale = model, 4.0 if model.quarter else 1.0
        self.held, self.values = self._conditions(matrix_ends, outer)
        on = model.dofs_on
        platen = np.union1d(on[int(Group.END_XL), X_][0], on[ROD_END_XL, X_][0])
        self.platen_dofs = np.setdiff1d(platen, on[int(Group.OUTER), X_][0]) if outer == "fixed" else platen
        self._force_map()

    def _conditions(self, matrix_ends: str, outer: str) -> tuple[np.ndarray, np.ndarray]:
        """(owned local dofs, values) held in the static solve (module docstring)."""
        m, on = self.model, self.model.dofs_on
        length = m.axial.length
        held = {}

        def hold(dofs, value=0.0):
            held.update({int(d): value for d in dofs})

        if outer in ("sleeve", "fixed"):
            hold(np.concatenate([on[int(Group.OUTER), c][0] for c in (Y_, Z_)]))
        if outer == "fixed":
            d, xyz = on[int(Group.OUTER), X_]
            held.update({int(k): -float(x) for k, x in zip(d, xyz[:, 0])})
        for faces, value in (((int(Group.END_X0), ROD_END_X0), 0.0), ((int(Group.END_XL), ROD_END_XL), -length)):
            for face in faces:
                if matrix_ends == "glued":
                    hold(np.concatenate([on[face, c][0] for c in (Y_, Z_)]))
                hold(on[face, X_][0], value)
        hold(m.rod_pressure_dofs)
        if m.quarter:
            hold(on[MIRROR_Y0, Y_][0])
            hold(on[MIRROR_Z0, Z_][0])
        elif matrix_ends == "sliding" and outer == "free":
            hold(self._rigid_motion_dofs())
        keys = np.array(sorted(held), dtype=np.int64)
        return keys, np.array([held[int(d)] for d in keys])

    def _rigid_motion_dofs(self) -> np.ndarray:
        """u_y, u_z at the x = 0 platen node nearest the rod's centre, u_z at its node of largest y
        (each on the lowest rank holding the best one: collective)."""
        m, on = self.model, self.model.dofs_on
        yc, zc = m.mesh_data.hole_centre
        picked = []
        for c, score in ((Y_, None), (Z_, None), (Z_, "y")):
            d, xyz = (np.concatenate(p) for p in zip(on[int(Group.END_X0), c], on[ROD_END_X0, c]))
            s = -xyz[:, 1] if score == "y" else np.hypot(xyz[:, 1] - yc, xyz[:, 2] - zc)
            best = float(np.min(s)) if s.size else np.inf
            values = m.comm.allgather(best)
            winner = int(np.argmin(values))
            if m.comm.rank == winner:
                picked.append(d[np.argmin(s)][None])
        return np.concatenate(picked) if picked else np.zeros(0, dtype=np.int64)

    def _force_map(self) -> None:
        """``B`` with ``(B u)_i = int_rod (-sigma_xx) z_i`` (scalar Q2 test functions z_i), the node
        planes of the rod's span and each owned scalar dof's plane index."""
        from ..dolfinx_compat import fem as fem_compat
        from ..dolfinx_compat import fem3d

        m, g = self.model, self.model.geometry
        scalar = fem_compat.vector_space(m.mesh_data.mesh, 2, False, components=1)
        u = fem_compat.split_mixed(fem_compat.trial_test(m.space)[0], m.mixed)[0]
        z = fem_compat.trial_test(scalar)[1]
        self.b = fem3d.assemble_petsc(-axial_stress(u, m.rod_modulus, g.rod.poisson) * z[0] * m.dx(ROD_CELLS))
        dofs, xyz = fem3d.component_dofs(scalar, False, 0)
        planes = m.node_planes()
        x0, x1 = m.rod_span
        self.stations = planes[(planes >= x0 - 1e-12) & (planes <= x1 + 1e-12)]
        bins = np.searchsorted(self.stations, xyz[:, 0] - 1e-9)
        keep = (xyz[:, 0] >= x0 - 1e-9) & (xyz[:, 0] <= x1 + 1e-9)
        self.scalar_dofs, self.scalar_bins = dofs[keep], np.clip(bins[keep], 0, self.stations.size - 1)

    def solve(self, eta: float) -> StaticPrestress:
        """The compression at matrix modulus ``eta`` per unit applied strain (``u``: the owned dof
        values)."""
        from petsc4py import PETSc

        m = self.model
        k = m.stiffness(eta)
        u = _solve_dirichlet(k, self.held, self.values, m.offset, m.n_owned, m.comm, definite=not m.mixed)
        ku = k.createVecLeft()
        k.mult(u, ku)
        r = ku.getArray().copy()
        platen = self.scale * m.comm.allreduce(float(-np.sum(r[self.platen_dofs])))
        r[self.held] = 0.0
        norm_r = np.sqrt(m.comm.allreduce(float(r @ r)))
        residual = norm_r / (k.norm(PETSc.NormType.INFINITY) * u.norm())
        force = self._force(u)
        values = u.getArray().copy()
        for obj in (k, u, ku):
            obj.destroy()
        return StaticPrestress(values, self.stations.copy(), force, platen, float(residual), self._slip(values))

    def _force(self, u) -> np.ndarray:
        """N(x) at the rod's node planes (module docstring; times 4 on the quarter)."""
        bu = self.b.createVecLeft()
        self.b.mult(u, bu)
        sums = np.zeros(self.stations.size)
        np.add.at(sums, self.scalar_bins, bu.getArray()[self.scalar_dofs])
        bu.destroy()
        return self.scale * _solve_1d_mass(self.stations, self.model.comm.allreduce(sums), 2)

    def _slip(self, values: np.ndarray) -> float:
        """The largest axial displacement of the rod's centre line relative to the outer surface's
        mean in the same node plane (Cox's slip, for the shear-strain warning)."""
        m = self.model
        planes = m.node_planes()
        yc, zc = m.mesh_data.hole_centre
        dofs, xyz = m.all_dofs[X_]
        axis = np.hypot(xyz[:, 1] - yc, xyz[:, 2] - zc) < 1e-9 * max(1.0, m.a)
        means = []
        for d, x in ((dofs[axis], xyz[axis, 0]), m.dofs_on[int(Group.OUTER), X_]):
            x = x[:, 0] if x.ndim == 2 else x
            bins = np.clip(np.searchsorted(planes, x - 1e-9), 0, planes.size - 1)
            sums, counts = np.zeros(planes.size), np.zeros(planes.size)
            np.add.at(sums, bins, values[d])
            np.add.at(counts, bins, 1.0)
            means.append((m.comm.allreduce(sums), m.comm.allreduce(counts)))
        (s_a, c_a), (s_o, c_o) = means
        both = (c_a > 0) & (c_o > 0)
        return float(np.max(np.abs(s_a[both] / c_a[both] - s_o[both] / c_o[both]))) if np.any(both) else float("nan")


def _solve_dirichlet(k, held: np.ndarray, values: np.ndarray, offset: int, n_owned: int, comm,
                     definite: bool = False):
    """The PETSc vector u with ``u[held] = values`` and ``(K u)_free = 0`` (MUMPS Cholesky of the
    symmetric K_ff, LDL^T unless ``definite``: the mixed form's K is indefinite; half the memory of
    LU)."""
    from petsc4py import PETSc

    from ..solve.factorize import check_mumps

    u = k.createVecRight()
    u.set(0.0)
    u.getArray()[held] = values
    r = k.createVecLeft()
    k.mult(u, r)
    mask = np.ones(n_owned, dtype=bool)
    mask[held] = False
    free = np.flatnonzero(mask)
    index = PETSc.IS().createGeneral((free + offset).astype(PETSc.IntType), comm=comm)
    k_ff = k.createSubMatrix(index, index)
    k_ff.setOption(PETSc.Mat.Option.SYMMETRIC, True)
    k_ff.setOption(PETSc.Mat.Option.SPD, bool(definite))
    sub = r.getSubVector(index)
    rhs = sub.copy()
    r.restoreSubVector(index, sub)
    rhs.scale(-1.0)
    x = k_ff.createVecRight()
    ksp = PETSc.KSP().create(comm)
    ksp.setOperators(k_ff)
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    pc.setType(PETSc.PC.Type.CHOLESKY)
    pc.setFactorSolverType("mumps")
    ksp.solve(rhs, x)
    check_mumps(pc.getFactorMatrix())
    u.getArray()[free] = x.getArray()
    for obj in (ksp, k_ff, rhs, x, r, index):
        obj.destroy()
    return u
