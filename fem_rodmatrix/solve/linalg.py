"""PETSc <-> numpy/scipy conversions used by the solvers (PETSc only, no dolfinx).

Conventions: a "rod block" (the few hundred rod dofs) is always owned by rank 0 and replicated as
a dense numpy array on every rank; matrix (volume) blocks are distributed PETSc AIJ matrices.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from petsc4py import PETSc


def scipy_to_petsc(a, comm=None) -> PETSc.Mat:
    """Serial PETSc AIJ copy of a scipy sparse matrix (``comm`` defaults to COMM_SELF)."""
    a = sp.csr_matrix(a)
    a.sort_indices()
    comm = PETSc.COMM_SELF if comm is None else comm
    m = PETSc.Mat().createAIJ(size=a.shape, csr=(a.indptr.astype(PETSc.IntType),
                                                 a.indices.astype(PETSc.IntType), a.data), comm=comm)
    m.assemble()
    return m


def petsc_local_csr(a: PETSc.Mat) -> sp.csr_matrix:
    """The locally owned rows of a PETSc AIJ matrix as scipy CSR (global column indices)."""
    indptr, indices, data = a.getValuesCSR()
    r0, r1 = a.getOwnershipRange()
    return sp.csr_matrix((data, indices, indptr), shape=(r1 - r0, a.getSize()[1]))


def petsc_to_scipy(a: PETSc.Mat) -> sp.csr_matrix:
    """Whole matrix as scipy CSR on every rank (serial use, or small matrices in parallel)."""
    local = petsc_local_csr(a)
    comm = a.getComm().tompi4py()
    if comm.size == 1:
        return local
    return sp.vstack(comm.allgather(local)).tocsr()


def rod_layout(comm, n_rod: int) -> tuple[int, int]:
    """(local, global) size of a rod block: all ``n_rod`` rows on rank 0, none elsewhere."""
    return (n_rod if comm.rank == 0 else 0, n_rod)


def dense_rod_matrix(a: np.ndarray, comm=None) -> PETSc.Mat:
    """A small dense numpy matrix as a PETSc AIJ whose rows and columns are owned by rank 0."""
    comm = PETSc.COMM_SELF if comm is None else comm
    mpi = comm.tompi4py()
    csr = sp.csr_matrix(np.asarray(a, dtype=float))
    lay_r, lay_c = rod_layout(mpi, csr.shape[0]), rod_layout(mpi, csr.shape[1])
    m = PETSc.Mat().createAIJ(size=(lay_r, lay_c), comm=comm)
    m.setPreallocationNNZ((csr.shape[1] if lay_r[0] else 0, 0))
    if lay_r[0]:
        for i in range(csr.shape[0]):
            lo, hi = csr.indptr[i], csr.indptr[i + 1]
            if hi > lo:
                m.setValues(i, csr.indices[lo:hi].astype(PETSc.IntType), csr.data[lo:hi])
    m.assemble()
    return m


def vec_to_numpy_all(v: PETSc.Vec) -> np.ndarray:
    """Whole vector gathered on every rank."""
    comm = v.getComm().tompi4py()
    local = v.getArray(readonly=True).copy()
    if comm.size == 1:
        return local
    return np.concatenate(comm.allgather(local))

