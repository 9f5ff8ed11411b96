"""Winkler-foundation theory and exact foundation stiffness (imports without dolfinx, gmsh or PETSc).

Modules: ``winkler`` (rod on springs: pinned closed form, clamped by determinant and by Galerkin),
``foundation`` (K(q): eq 7, eq 8, exact infinite/finite matrix; eta <-> k), ``wavelength``
(eq 9, eq 10), ``reference`` (exact 3D reference with sliding matrix ends).
"""
