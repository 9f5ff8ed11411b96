r"""Mirror symmetry of a 3D scene: which part of the section the 3D model solves, and its families.

docs/symmetry.md. A scene whose matrix and rod are mirror-symmetric about a plane through the rod
axis (the mirror ``R_y: (x, y, z) -> (x, -y, z)`` about y = 0, or ``R_z`` about z = 0) has every
buckling mode either even, ``u(R X) = R u(X)``, or odd, ``u(R X) = -R u(X)``. On the plane itself
an even field has no normal component and an odd one no tangential components:

* even under R_y: ``u_y = 0`` on y = 0 (u_x, u_z free; the pressure of the mixed form even, free);
* odd under R_y: ``u_x = u_z = 0`` on y = 0 (u_y free; the pressure odd, 0 on the plane);

and likewise for R_z with y and z exchanged. The rod on the axis moves rigidly, ``(w_y, w_z)``: its
deflection ``w_y`` is odd under R_y and even under R_z, ``w_z`` the reverse (the Hermite slopes with
them). So

* concentric cylinder, centred block (R_y and R_z): the quarter y, z >= 0; the family (odd R_y, even
  R_z) carries the y plane of the rod, (even R_y, odd R_z) the z plane; the two other families (even
  -even, odd-odd) hold no rod motion: the condensation onto the rod never sees them, they are not
  solved;
* off-axis rod at (e, 0), a block with it (R_z only): the half z >= 0; even R_z carries the y plane
  (the in-plane modes, along the offset), odd R_z the z plane (out of plane, across it).

A family's energy on the part is ``1 / |G|`` of the field's on the whole section (|G| = 4 or 2 images),
so its blocks are assembled times |G| (a power of 2: exact in floating point). The two families'
matrices are independent: the condensation factorises them as one block-diagonal K_ff, and S_1 is
block-diagonal in the planes, ``S_1 = diag(S_1^yy, S_1^zz)`` (the full model's S_1^yz vanishes by
the same symmetry).

Sums over the whole section of a mirror-invariant quantity (the outer-surface participation) are
sums over the part with each dof weighted by the number of its images (``|G| / 2^k``, k the mirror
planes it lies on).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import require_choice

#: the ``symmetry`` choice of the 3D model: reduce where the scene allows it, or never
SYMMETRY_CHOICES = ("auto", "off")
X_, Y_, Z_ = 0, 1, 2
#: the displacement components a mirror plane holds (normal axis -> parity -> components)
_HELD = {Y_: {"even": (Y_,), "odd": (X_, Z_)}, Z_: {"even": (Z_,), "odd": (X_, Y_)}}


@dataclass(frozen=True)
class Family:
    """One symmetry family: its parity under each mirror (normal axis 1 = y, 2 = z -> "even"/"odd")
    and the rod plane it carries (0: w_y, 1: w_z)."""

    parities: tuple  # ((axis, parity), ...)
    rod_plane: int

    @property
    def name(self) -> str:
        """e.g. ``odd-y even-z`` (the parity under R_y, then R_z)."""
        return " ".join(f"{p}-{'yz'[axis - 1]}" for axis, p in self.parities)

    def held_components(self, axis: int) -> tuple:
        """Displacement components held (0) on the mirror plane with normal ``axis``."""
        return _HELD[axis][dict(self.parities)[axis]]

    def pressure_held(self, axis: int) -> bool:
        """The mixed form's pressure vanishes on the plane in an odd family (p = lam div u is odd)."""
        return dict(self.parities)[axis] == "odd"

    def character(self, signs: tuple) -> float:
        """+1 / -1: the family's sign under the image ``signs`` = (s_y, s_z) (a -1 mirrors that axis)."""
        out = 1.0
        for axis, p in self.parities:
            if signs[axis - 1] < 0 and p == "odd":
                out = -out
        return out


@dataclass(frozen=True)
class SymmetryPlan:
    """The part of the section solved (``quarter``/``half``), its mirror planes (normal axes), the
    images whose union is the whole section ((s_y, s_z) sign pairs) and the families solved."""

    section: str
    planes: tuple
    images: tuple
    families: tuple

    @property
    def multiplicity(self) -> int:
        """|G|: the number of images of the part (the energy factor of its blocks)."""
        return len(self.images)

    def as_dict(self) -> dict:
        """What a result's ``mesh`` records about the reduction."""
        return {"section": self.section, "mirror_planes": ["yz"[a - 1] + " = 0" for a in self.planes],
                "families": [f.name for f in self.families]}


QUARTER = SymmetryPlan("quarter", (Y_, Z_), ((1, 1), (-1, 1), (1, -1), (-1, -1)),
                       (Family(((Y_, "odd"), (Z_, "even")), 0), Family(((Y_, "even"), (Z_, "odd")), 1)))
HALF = SymmetryPlan("half", (Z_,), ((1, 1), (1, -1)),
                    (Family(((Z_, "even"),), 0), Family(((Z_, "odd"),), 1)))


def symmetry_plan(geometry, mesh_spec, symmetry: str = "auto", mesh_given: bool = False) -> SymmetryPlan | None:
    """The reduction ``symmetry = "auto"`` makes for this scene and mesh, or None (the full model):
    the one-rod ``surface`` mesh in hexahedra (surface-hex; the split prisms and the tet meshes are
    not mirror-symmetric, the line coupling's mesh is the full cylinder's), built here (not a given
    ``mesh_data``); the quarter with the rod on the axis, else the half (the scene is symmetric about
    z = 0 whatever the offset e)."""
    require_choice("symmetry", symmetry, SYMMETRY_CHOICES)
    matrix = geometry.matrix
    if symmetry == "off" or mesh_given or mesh_spec.variant != "surface-hex" or matrix.rod_positions_m is not None:
        return None
    return QUARTER if matrix.rod_offset_m == 0.0 else HALF
