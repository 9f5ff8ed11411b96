"""Eigenproblems and static condensation (PETSc/SLEPc; imported lazily by the models).

``case``: what to solve (BucklingCase, SolverSpec, boundary-condition component tables);
``condensation``: Schur complement onto the rod dofs, the full coupled pencil, K_eff(n);
``eigen``: dense condensed and SLEPc shift-and-invert eigensolvers with residual checks;
``linalg``: PETSc <-> numpy/scipy conversions.
"""
