"""fem_rodmatrix: buckling of a slender rod embedded on the axis of a soft elastic cylinder.

Data path: ``config`` -> ``mesh`` -> ``fem`` -> ``solve`` -> ``post``. The ``analytic`` package,
``config`` and ``errors`` import without dolfinx, gmsh or PETSc.
"""

__version__ = "0.1.0"
