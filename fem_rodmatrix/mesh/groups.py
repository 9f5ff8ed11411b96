"""Physical-group tags shared by the mesh builders and the FE code (never bare integers)."""

from enum import IntEnum


class Group(IntEnum):
    """gmsh physical-group tags. In 2D meridian meshes the 'volume' is the (x, r) half-plane domain
    and the boundaries are its edges; the same names apply."""

    MATRIX = 1  # matrix volume (3D) or meridian domain (2D)
    END_X0 = 2  # matrix end face x = 0
    END_XL = 3  # matrix end face x = L
    OUTER = 4  # outer surface r = R
    ROD_SURFACE = 5  # hole surface r = a (coupling "surface")
    ROD_LINE = 6  # embedded axis line (coupling "line"); dolfinx 0.5 does not read edge groups
