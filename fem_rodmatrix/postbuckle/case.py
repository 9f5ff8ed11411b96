"""A post-buckling case: what the user asks for (validated before anything runs) and the discrete
problem built from it (rod stiffnesses, foundation matrix, the linear spectrum of the same case).

Foundations: ``radial-springs`` (constant k, Su et al. 2014 units), the analytic matrix foundations
``eq7`` / ``eq8`` / ``exact-infinite`` / ``exact-finite`` (one k_n per half-wave count from eta), and
``axisym`` / ``3d``: the condensed harmonic or 3D FE model (one factorisation; its rod nodes are
this rod's nodes).

Axial (``axial``): the matrix foundations also resist the axial slip of the rod's material points
(``matrix``, the default for them; ``free`` switches it off): ``exact-finite`` by the exact
axisymmetric response at the matrix radius, ``eq7`` / ``eq8`` / ``exact-infinite`` by that of an
unbounded matrix (:mod:`fem_rodmatrix.analytic.foundation_axial`), ``axisym`` and ``3d`` by the
n = 0 harmonic FE condensation on the harmonic model's meridian mesh (:mod:`fem_rodmatrix.fem.axisym_axial`;
the 3D model's rod has no axial dofs, the scene is axisymmetric). Radial springs are axially free
(the paper's rod simulations) unless ``axial_k`` gives axial springs.

Torsion (``torsion``): the matrix foundations also resist the rotation of the rod's section about its
axis, with the long-wave modulus of :attr:`PostbuckleSpec.matrix_twist` on every edge's material
angle (:func:`fem_rodmatrix.postbuckle.kirchhoff.twist_form`); springs resist no twist.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import weakref

import numpy as np

from ..analytic.foundation import FOUNDATIONS as ANALYTIC_FOUNDATIONS
from ..config import ETA_MAX, MatrixSpec, RodSpec
from ..errors import ParameterError, require_choice, require_integer_at_least, require_nonnegative, require_positive
from . import foundation as fd

FE_FOUNDATIONS = ("axisym", "3d")
POSTBUCKLE_FOUNDATIONS = ("radial-springs", *ANALYTIC_FOUNDATIONS, *FE_FOUNDATIONS)
ENDS = ("pinned", "clamped")
AXIAL = ("auto", "matrix", "free")  # also the choices of ``torsion``
#: largest end shortening: beyond ~30 % a pinned elastica's ends approach each other (Delta = 2 L at
#: the figure-eight); the foundation is linear and the matrix strain small, so the model is meant for a few %
MAX_STRAIN = 0.3
MAX_ELEMENTS = 1000
#: b/a below which a shape counts as planar (Su et al. 2014 Fig 5C: planar shapes have b/a <= 0.05,
#: coiled ones >= 0.8; the threshold sits in the gap their mixed cases 0.2-0.6 straddle)
PLANAR_MAX_RATIO = 0.2


@dataclass(frozen=True)
class PostbuckleSpec:
    """One case. Exactly one of ``k`` (radial springs) and ``eta`` (the other foundations)."""

    ends: str = "pinned"
    foundation: str = "radial-springs"
    k: float | None = None
    eta: float | None = None
    rod: RodSpec = field(default_factory=RodSpec)
    matrix: MatrixSpec = field(default_factory=MatrixSpec)
    outer: str = "sleeve"
    n_elements: int = 200
    max_strain: float = 0.05
    report_strains: tuple = (0.03, 0.05)
    imperfection_amplitude: float = 1e-3  # of the rod radius
    imperfection_modes: int = 4
    seed: int = 0
    max_step: float = 2e-3
    fe_level: str = "default"
    axial: str = "auto"
    axial_k: float = 0.0
    torsion: str = "auto"

    def __post_init__(self):
        require_choice("ends", self.ends, ENDS)
        require_choice("foundation", self.foundation, POSTBUCKLE_FOUNDATIONS)
        if not self.matrix.axisymmetric:
            raise ParameterError("matrix", f"shape {self.matrix.shape}, offset {self.matrix.rod_offset_m:g} m, rods "
                                 f"{self.matrix.rod_positions_m}", "the concentric cylinder (the post-buckling "
                                 "foundations are axisymmetric; scenes without axisymmetry: buckle --model 3d)")
        self._check_stiffness()
        n = self.n_elements
        if isinstance(n, bool) or not isinstance(n, int) or not 8 <= n <= MAX_ELEMENTS:
            raise ParameterError("elements", self.n_elements, f"an integer in 8..{MAX_ELEMENTS}")
        strain = require_positive("strain", self.max_strain)
        if strain > MAX_STRAIN:
            raise ParameterError("strain", self.max_strain, f"in (0, {MAX_STRAIN:g}] (end shortening / L)")
        for s in self.report_strains:
            if not 0.0 < require_positive("report_strains", s) <= strain:
                raise ParameterError("report_strains", s, f"in (0, strain = {strain:g}]")
        require_positive("imperfection_amplitude", self.imperfection_amplitude)
        require_integer_at_least("imperfection_modes", self.imperfection_modes, 1)
        require_integer_at_least("seed", self.seed, 0)
        require_positive("max_step", self.max_step)
        self._check_bond()

    def _check_bond(self) -> None:
        require_choice("torsion", self.torsion, AXIAL)
        if self.foundation == "radial-springs" and self.torsion == "matrix":
            raise ParameterError("torsion", self.torsion, "auto or free for foundation radial-springs (springs "
                                 "resist no twist)")
        require_choice("axial", self.axial, AXIAL)
        require_nonnegative("axial_k", self.axial_k)
        springs = self.foundation == "radial-springs"
        if springs and self.axial == "matrix":
            raise ParameterError("axial", self.axial, "auto or free for foundation radial-springs (axial springs: "
                                 "axial_k)")
        if self.axial_k and not springs:
            raise ParameterError("axial_k", self.axial_k, "0 for a matrix foundation (its axial stiffness follows from "
                                 "eta; axial_k is for radial-springs)")

    @property
    def matrix_twist(self) -> float:
        """``k_t L^2 / (E_r I_r)``: the matrix's torque per unit length and unit rotation of the rod's
        section, ``k_t = 4 pi G_m a^2 R^2 / (R^2 - a^2)`` (a rigid circle turning in a cylinder held at
        r = R: sleeve or fixed outer surface, the finite foundations) or ``4 pi G_m a^2`` (unbounded;
        also used for a free outer surface), with G_m = E_m / (2 (1 + nu_m)) and E_m L^4 / (E_r I_r) =
        eta; the long-wave (uniform rotation) value. 0 for springs and ``torsion = free``."""
        if self.foundation == "radial-springs" or self.torsion == "free":
            return 0.0
        a, r_out = self.rod.radius_m, self.matrix.radius_m
        held = self.outer in ("sleeve", "fixed") and self.foundation in ("exact-finite", *FE_FOUNDATIONS)
        factor = r_out ** 2 / (r_out ** 2 - a ** 2) if held else 1.0
        shear = self.eta / (2.0 * (1.0 + self.matrix.poisson))
        return 4.0 * np.pi * shear * (a / self.rod.length_m) ** 2 * factor

    @property
    def axially_bonded(self) -> bool:
        """Whether the matrix resists the rod's axial slip (``axial``, auto = every matrix foundation)."""
        return self.foundation != "radial-springs" and self.axial != "free"

    def _check_stiffness(self) -> None:
        if self.foundation == "radial-springs":
            if self.k is None or self.eta is not None:
                raise ParameterError("k", self.k, "a spring constant k >= 0 (and no eta) for foundation radial-springs")
            require_nonnegative("k", self.k)
        else:
            if self.eta is None or self.k is not None:
                raise ParameterError("eta", self.eta, f"a matrix stiffness 0 <= eta <= {ETA_MAX:g} (and no k) for "
                                     f"foundation {self.foundation}")
            if not 0.0 <= require_nonnegative("eta", self.eta) <= ETA_MAX:
                raise ParameterError("eta", self.eta, f"0 <= eta <= {ETA_MAX:g}")

    @property
    def stretch(self) -> float:
        """EA L^2 / (E I) = 4 (L / a)^2 for a solid circular section."""
        return 4.0 * (self.rod.length_m / self.rod.radius_m) ** 2

    @property
    def twist(self) -> float:
        """GJ / EI = 1 / (1 + nu_r) (J = 2 I, G = E / (2 (1 + nu_r)))."""
        return 1.0 / (1.0 + self.rod.poisson)


def build_foundation(spec: PostbuckleSpec, fe_model=None) -> tuple[fd.Foundation, object]:
    """(foundation, prepared FE model or None) for the spec; ``fe_model``: a harmonic model prepared
    for this geometry and rod mesh to re-use (its S_1 does not depend on eta: one factorisation
    serves every eta of a study)."""
    lateral, prepared = _lateral_foundation(spec, fe_model)
    if spec.foundation == "radial-springs":
        if spec.axial_k:
            lateral = lateral.with_axial(fd.axial_springs(spec.n_elements, spec.axial_k), f"springs, k_a = {spec.axial_k:g}")
        return lateral, prepared
    if not spec.axially_bonded:
        return lateral, prepared
    if prepared is None:
        return lateral.with_axial(_analytic_axial(spec), "exact axisymmetric slip response"), None
    return lateral.with_axial(spec.eta * _fe_axial_s1(spec, prepared), "n = 0 harmonic FE"), prepared


def _lateral_foundation(spec: PostbuckleSpec, fe_model) -> tuple[fd.Foundation, object]:
    n = spec.n_elements
    if spec.foundation == "radial-springs":
        return fd.radial_springs(n, spec.k), None
    if spec.foundation in ANALYTIC_FOUNDATIONS:
        from ..analytic.foundation import k_from_eta

        k_n = k_from_eta(spec.eta, np.arange(1, n), spec.rod, spec.matrix, spec.foundation, spec.outer)
        return fd.sine_diagonal(n, k_n, f"{spec.foundation}, eta = {spec.eta:g}"), None
    prepared = fe_model if fe_model is not None else prepare_fe(spec)
    s1 = prepared.foundation_s1
    if spec.foundation == "3d":
        found, dropped = fd.from_two_plane_hermite(spec.eta * s1, n, f"3d FE, eta = {spec.eta:g}")
        if dropped > 1e-2:
            from .. import console

            console.warn(f"the 3D foundation's two planes differ by {dropped:.1%} (mesh asymmetry); their mean is used")
        return found, prepared
    return fd.from_hermite(spec.eta * s1, n, f"axisym FE, eta = {spec.eta:g}"), prepared


def _analytic_axial(spec: PostbuckleSpec) -> np.ndarray:
    """``eta K_a(n) / pi^4`` per half-wave count on the sine transform (module docstring)."""
    from ..analytic.foundation_axial import axial_k_per_eta

    finite = spec.foundation == "exact-finite"
    k_a = axial_k_per_eta(np.arange(1, spec.n_elements), spec.rod.length_m, spec.rod.radius_m,
                          spec.matrix.radius_m if finite else None, spec.matrix.poisson,
                          spec.outer if finite else "infinite")
    return fd.sine_diagonal(spec.n_elements, spec.eta * k_a / np.pi ** 4, "axial").matrix


#: S_a per unit eta of each prepared FE model (it depends on the geometry and rod mesh only)
_AXIAL_S1 = weakref.WeakKeyDictionary()


def _fe_axial_s1(spec: PostbuckleSpec, prepared) -> np.ndarray:
    from ..fem.axisym_axial import axial_s1

    if prepared not in _AXIAL_S1:
        # the 3D foundation's axial part needs only the harmonic mesh, not its lateral condensation
        harmonic = prepared if spec.foundation == "axisym" else prepare_fe(replace(spec, foundation="axisym"), "full")
        _AXIAL_S1[prepared] = axial_s1(harmonic)
    return _AXIAL_S1[prepared]


def prepare_fe(spec: PostbuckleSpec, method: str = "condensed"):
    """The harmonic FE model with this rod's N equal elements along the axis, or the 3D model at its
    mesh level (surface coupling), also with N equal rod elements: a foundation coarser than the rod
would let the rod's finer wiggles through at no cost (on a coarse 3D mesh, reached by a spline, the
critical force came out 1.2 % low). ``method = "full"`` leaves the lateral condensation undone."""
    from .. import models
    from ..solve.case import Geometry

    geometry = Geometry(outer=spec.outer, rod=spec.rod, matrix=spec.matrix)
    options = models.ModelOptions(level=spec.fe_level, rod_element_size_m=spec.rod.length_m / spec.n_elements,
                                  method=method)
    prepared = models.prepare(spec.foundation, geometry, options)
    nodes = prepared.beam.nodes
    if nodes.size != spec.n_elements + 1 or not np.allclose(nodes, np.linspace(0, 1, nodes.size), atol=1e-12):
        raise ParameterError("elements", spec.n_elements, f"a count the FE mesh reproduces (it made {nodes.size - 1})")
    return prepared
