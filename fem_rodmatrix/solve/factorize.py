"""Direct factorisations of the matrix block K_ff (MUMPS through PETSc) and the check that one
succeeded: PETSc reports a failed MUMPS factorisation only as a diverged solve with an infinite
solution, so every factorisation here is followed by :func:`check_mumps`."""

from __future__ import annotations

from petsc4py import PETSc


def factorize(k_ff: PETSc.Mat, factor: str = "cholesky") -> PETSc.KSP:
    """Direct MUMPS factorisation of a symmetric matrix (``cholesky`` = LDL^T, also for the
    indefinite mixed u-p matrix; ``lu`` for a general one), wrapped as a preonly KSP."""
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
    ksp.setUp()
    check_mumps(pc.getFactorMatrix())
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
