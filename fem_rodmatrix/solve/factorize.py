"""Direct factorisations of the matrix block K_ff (MUMPS through PETSc) and the check that one
succeeded: PETSc reports a failed MUMPS factorisation only as a diverged solve with an infinite
solution, so every factorisation here is followed by :func:`check_mumps`."""

from __future__ import annotations

from petsc4py import PETSc


def factorize(k_ff: PETSc.Mat, factor: str = "cholesky") -> PETSc.KSP:
    """Direct MUMPS factorisation of a symmetric matrix (``cholesky`` = LDL^T, also for the
    indefinite mixed u-p matrix; ``lu`` for a general one), wrapped as a preonly KSP.

    MUMPS sizes its workspace from the analysis plus ICNTL(14) percent; the pivoting of the
    indefinite u-p matrix in parallel can exceed that (INFOG(1) = -9 in about 1 of 4 ``mpirun -n 2``
    coarse 3D runs): then the factorisation is repeated with the margin doubled (20 -> 40 -> 80 -> 160 %).
    INFOG is global, so every rank takes the same decision."""
    margin = None  # MUMPS's own default first
    for _ in range(4):
        ksp = _factorize_once(k_ff, factor, margin)
        info = int(ksp.getPC().getFactorMatrix().getMumpsInfog(1))
        if info not in (-8, -9) or margin == 160:
            break
        ksp.destroy()
        margin = 40 if margin is None else 2 * margin
        from .. import console

        console.debug(f"MUMPS workspace too small (INFOG(1) = {info}): factorising again with ICNTL(14) = {margin} %")
    check_mumps(ksp.getPC().getFactorMatrix())
    return ksp


def _factorize_once(k_ff: PETSc.Mat, factor: str, workspace_margin_percent: int | None) -> PETSc.KSP:
    ksp = PETSc.KSP().create(k_ff.getComm())
    ksp.setOperators(k_ff)
    ksp.setType(PETSc.KSP.Type.PREONLY)
    pc = ksp.getPC()
    if factor == "cholesky":
        k_ff.setOption(PETSc.Mat.Option.SYMMETRIC, True)
        pc.setType(PETSc.PC.Type.CHOLESKY)
    else:
        pc.setType(PETSc.PC.Type.LU)
    pc.setFactorSolverType("mumps")
    if workspace_margin_percent is not None:
        pc.setFactorSetUpSolverType()
        pc.getFactorMatrix().setMumpsIcntl(14, int(workspace_margin_percent))
    ksp.setUp()
    return ksp


#: what MUMPS's INFOG(1) error codes mean here (MUMPS 5 user guide, section 8)
_MUMPS_ERRORS = {
    -8: "integer workspace too small (raise ICNTL(14))",
    -9: "real workspace too small (raise ICNTL(14))",
    -10: "the matrix is numerically singular: some matrix dofs are held by nothing (a rigid motion "
         "or a detached part of the mesh); check the boundary conditions",
    -13: "memory allocation failed (the mesh is too large for this machine)",
    -38: "parallel analysis requested but not available in this MUMPS build",
}


def check_mumps(factor: PETSc.Mat) -> None:
    """Raise when a MUMPS factorisation failed. PETSc does not: the failure only shows later as a
    DIVERGED_PC_FAILED solve with an infinite solution, and a Schur complement built from it would be
    garbage."""
    info = int(factor.getMumpsInfog(1))
    if info < 0:
        what = _MUMPS_ERRORS.get(info, "see the MUMPS user guide")
        raise RuntimeError(f"MUMPS factorisation of the matrix block failed: INFOG(1) = {info}, "
                           f"INFOG(2) = {int(factor.getMumpsInfog(2))}: {what}")
