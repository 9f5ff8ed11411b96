"""What a buckling computation is asked to do: the case (physics) and the solver choice.

Shared by every FE model (``axisym``, ``3d``). Boundary-condition names come from
:mod:`fem_rodmatrix.config` (``ROD_ENDS``, ``OUTER_SURFACE``, ``MATRIX_ENDS``); the tables below say
which displacement components each name fixes, so every model applies them identically:

* ``lateral`` = the displacement components normal to the x axis (u_y, u_z; in cylindrical
  terms u_r, u_theta),
* ``axial``  = u_x.

Matrix end faces x = 0, L: ``sliding`` fixes lateral (axially free; the case with the exact
sine-mode reference, docs/theory.md section 2), ``glued`` fixes all, ``free`` nothing.
Outer surface r = R: ``free`` nothing, ``sleeve`` lateral, ``fixed`` all.
Where a rod-surface dof (tied to the rod) also lies on an end face or the outer surface, the tie
wins: the rod section, not the face condition, moves it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..config import MATRIX_ENDS, OUTER_SURFACE, ROD_ENDS, MatrixSpec, RodSpec, require_eta
from ..errors import require_choice, require_integer_at_least

LATERAL = "lateral"
AXIAL = "axial"

#: Components fixed on the matrix end faces by each ``matrix_ends`` name.
MATRIX_END_CONSTRAINTS = {"sliding": (LATERAL,), "glued": (LATERAL, AXIAL), "free": ()}
#: Components fixed on the outer surface by each ``outer`` name.
OUTER_CONSTRAINTS = {"free": (), "sleeve": (LATERAL,), "fixed": (LATERAL, AXIAL)}

SOLVER_METHODS = ("condensed", "full")

assert set(MATRIX_END_CONSTRAINTS) == set(MATRIX_ENDS)
assert set(OUTER_CONSTRAINTS) == set(OUTER_SURFACE)


def constrained_faces(matrix_ends: str, outer: str) -> list[tuple]:
    """(Group, component kind) pairs fixed by the matrix-end and outer-surface conditions, e.g.
    sliding ends + sleeve -> [(END_X0, lateral), (END_XL, lateral), (OUTER, lateral)]. Each model
    maps a kind to its own component indices."""
    from ..mesh.groups import Group

    faces = [(Group.END_X0, MATRIX_END_CONSTRAINTS[matrix_ends]), (Group.END_XL, MATRIX_END_CONSTRAINTS[matrix_ends]),
             (Group.OUTER, OUTER_CONSTRAINTS[outer])]
    return [(group, kind) for group, kinds in faces for kind in kinds]


@dataclass(frozen=True)
class Geometry:
    """What a model is prepared for: the rod, the matrix cylinder and its boundary conditions (no
    per-solve values: eta, rod ends and the mode count are arguments of ``solve``). Defaults: the
    paper's FE case, sliding matrix ends, outer surface held laterally (docs/theory.md section 3)."""

    outer: str = "sleeve"
    matrix_ends: str = "sliding"
    rod: RodSpec = field(default_factory=RodSpec)
    matrix: MatrixSpec = field(default_factory=MatrixSpec)

    def __post_init__(self):
        require_choice("outer", self.outer, OUTER_SURFACE)
        require_choice("matrix_ends", self.matrix_ends, MATRIX_ENDS)
        self.matrix.check_contains(self.rod)

    @property
    def a_over_l(self) -> float:
        """Dimensionless rod radius a / L."""
        return self.rod.radius_m / self.rod.length_m

    @property
    def r_over_l(self) -> float:
        """Dimensionless matrix radius R / L."""
        return self.matrix.radius_m / self.rod.length_m


def as_geometry(spec: "Geometry | BucklingCase") -> Geometry:
    """The geometry of a :class:`Geometry` or of a :class:`BucklingCase` (its eta and ends dropped)."""
    return spec if isinstance(spec, Geometry) else spec.geometry


@dataclass(frozen=True)
class BucklingCase:
    """A :class:`Geometry` with default per-solve values (eta, rod ends): a convenience for callers
    that solve one problem (defaults: the paper's FE case, pinned rod, sliding matrix ends, outer
    surface held laterally as the paper's FE curves imply, docs/theory.md section 3).

    ``eta = E_m L^4 / (E_r I_r)`` (Su et al. 2014, eq 1); ``eta = 0`` is the bare rod.
    """

    eta: float
    ends: str = "pinned"
    outer: str = "sleeve"
    matrix_ends: str = "sliding"
    rod: RodSpec = field(default_factory=RodSpec)
    matrix: MatrixSpec = field(default_factory=MatrixSpec)

    def __post_init__(self):
        object.__setattr__(self, "eta", require_eta(self.eta))
        require_choice("ends", self.ends, ROD_ENDS)
        require_choice("outer", self.outer, OUTER_SURFACE)
        require_choice("matrix_ends", self.matrix_ends, MATRIX_ENDS)
        self.matrix.check_contains(self.rod)

    @property
    def geometry(self) -> Geometry:
        """The geometry of this case (what a model is prepared for)."""
        return Geometry(outer=self.outer, matrix_ends=self.matrix_ends, rod=self.rod, matrix=self.matrix)

    @property
    def a_over_l(self) -> float:
        """Dimensionless rod radius a / L."""
        return self.geometry.a_over_l

    @property
    def r_over_l(self) -> float:
        """Dimensionless matrix radius R / L."""
        return self.geometry.r_over_l


@dataclass(frozen=True)
class SolverSpec:
    """How to solve: ``condensed`` (Schur complement on the rod dofs, dense eigensolve; one
    factorisation per geometry) or ``full`` (SLEPc shift-and-invert on the whole FE system);
    number of distinct modes to report; global/local participation threshold."""

    method: str = "condensed"
    n_modes: int = 6
    global_threshold: float = 0.5

    def __post_init__(self):
        require_choice("solver", self.method, SOLVER_METHODS)
        object.__setattr__(self, "n_modes", require_integer_at_least("modes", self.n_modes, 2))
