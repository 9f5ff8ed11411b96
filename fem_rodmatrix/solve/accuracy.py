r"""The cheapest harmonic-model mesh and rod theory whose a-priori error estimate meets a requested
accuracy (``--accuracy REL``; issues 14 and 16, axisymmetric scenes;
:func:`fem_rodmatrix.solve.accuracy3d_choice.choose_model` picks between it and the 3D model's
:func:`~fem_rodmatrix.solve.accuracy3d.choose_3d`).

The estimate of the relative error of f_1 and f_2 is the sum of three a-priori terms, each given a
third of REL:

* rod (axial) elements: :func:`fem_rodmatrix.solve.resolution.estimated_error` of ``x`` elements per
  half-wave of the finest mode that matters, ``n_check = n_2 + 1`` (+1 more for clamped ends, whose
  boundary layers are shorter), with the thin-gap term; ``n_x = ceil(x n_check)``; the Timoshenko
  element adds ``1.4 e_EB x^-2`` (:data:`TIMOSHENKO_ELEMENT`: its shear part converges at order 2);
* radial layers: :func:`~fem_rodmatrix.solve.resolution.radial_error` (geometric layers from a to R);
* rod theory: the Euler--Bernoulli error :func:`fem_rodmatrix.analytic.rod_theory_error.mode_error`
  of the critical mode; above its share the Timoshenko rod is chosen, whose own residual against the
  solid rod is ~0.3 (m a / L)^2 (m = n, clamped n + 1; tests/test_axisym_solid.py): where that alone
  exceeds REL the choice says so (:func:`accuracy_warnings`) instead of refining a mesh that cannot help.

The half-wave counts and forces come from the analytic reference of the same geometry
(:func:`fem_rodmatrix.analytic.reference.winkler_spectrum`, exact-finite, milliseconds). What is
delivered against exact references is measured in ``benchmarks/bench_accuracy.py``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from .case import Geometry

ACCURACY_RANGE = (1e-5, 0.05)
#: fewest axial / radial elements chosen (the coarse level's)
MIN_AXIAL, MIN_RADIAL = 24, 6
#: Timoshenko-vs-solid residual coefficient, measured on the bare pinned rod (0.28-0.30 (n a/L)^2)
SOLID_RESIDUAL = 0.3
#: the Timoshenko element converges at order 2 in its shear part: ``1.4 e_EB x^-2`` on top of the
#: Euler--Bernoulli element's estimate (fitted: issue 14's fat rod, 1.9e-3 / 4.0e-4 at x = 3.4 / 6.9,
#: e_EB = 0.016; the paper's wire at eta = 1e7, x = 4: 1.3e-4 measured, 1.8e-4 estimated)
TIMOSHENKO_ELEMENT = 1.4


@dataclass(frozen=True)
class AccuracyChoice:
    """What :func:`choose_harmonic` picked and why (estimates are relative errors of f)."""

    n_x: int
    n_r: int
    rod_theory: str
    critical_n: int
    n_check: int
    estimate_rod_elements: float
    estimate_radial: float
    estimate_rod_theory: float
    theory_half_waves: int  # m of the rod-theory estimates: n, clamped n + 1

    #: the model this choice is for (:func:`choose_model`)
    model = "axisym"

    @property
    def estimate(self) -> float:
        return self.estimate_rod_elements + self.estimate_radial + self.estimate_rod_theory

    def as_dict(self) -> dict:
        return {"model": self.model, "n_x": self.n_x, "n_r": self.n_r, "rod_theory": self.rod_theory, "critical_n": self.critical_n,
                "n_check": self.n_check, "estimate": float(f"{self.estimate:.3g}"),
                "estimate_rod_elements": float(f"{self.estimate_rod_elements:.3g}"),
                "estimate_radial": float(f"{self.estimate_radial:.3g}"),
                "estimate_rod_theory": float(f"{self.estimate_rod_theory:.3g}"), "theory_half_waves": self.theory_half_waves}


def check_accuracy(rel) -> float:
    lo, hi = ACCURACY_RANGE
    if isinstance(rel, bool) or not isinstance(rel, (int, float)) or not lo <= float(rel) <= hi:
        raise ParameterError("accuracy", rel, f"a relative error in [{lo:g}, {hi:g}]")
    return float(rel)


def choose_harmonic(geometry: Geometry, eta: float, ends: str, rel: float) -> AccuracyChoice:
    """The harmonic model's (n_x, n_r, rod theory) for f_1, f_2 within ``rel`` (module docstring)."""
    from ..analytic.reference import winkler_spectrum
    from ..analytic.rod_theory_error import mode_error
    from .resolution import elements_needed, estimated_error, radial_error

    share = check_accuracy(rel) / 3.0
    rod, matrix = geometry.rod, geometry.matrix
    outer = "free" if geometry.outer == "free" else "sleeve"
    spectrum, _ = winkler_spectrum(eta, ends, rod, matrix, "exact-finite", outer, n_modes=2)
    n1, n2 = (int(n) for n in spectrum.n[:2])
    n_check = max(n1, n2) + 1 + (1 if ends == "clamped" else 0)
    a, gap = geometry.a_over_l, geometry.r_over_l - geometry.a_over_l
    x = elements_needed(share, gap_half_waves=gap * n_check)
    if not math.isfinite(x):
        raise ParameterError("accuracy", rel, f">= the harmonic model's reach here (no rod mesh gives {share:.1e})")
    n_x = max(MIN_AXIAL, math.ceil(x * n_check))
    qa = math.pi * n_check * a
    n_r = MIN_RADIAL
    while radial_error(n_r, geometry.r_over_l / a, qa) > share:
        n_r += 2
    e_eb = float(mode_error(n1, spectrum.f_cr, a, rod.poisson, ends))
    m = n1 + (1 if ends == "clamped" else 0)
    theory, e_theory = ("euler-bernoulli", e_eb) if e_eb <= share else ("timoshenko", SOLID_RESIDUAL * (m * a) ** 2)
    shear = e_eb if theory == "timoshenko" else 0.0

    def element_error(count: int) -> float:
        x = count / n_check
        return estimated_error(x, gap_half_waves=gap * n_check) + TIMOSHENKO_ELEMENT * shear * x ** -2

    while element_error(n_x) > share:
        n_x = math.ceil(1.1 * n_x)
    return AccuracyChoice(n_x, n_r, theory, n1, n_check, element_error(n_x),
                          radial_error(n_r, geometry.r_over_l / a, qa), e_theory, m)


def accuracy_warnings(choice: AccuracyChoice, rel: float) -> tuple:
    """A warning when the rod theory alone cannot meet ``rel`` (the Timoshenko rod's residual against a
    solid rod is above it: only the solid-rod reference would)."""
    if choice.estimate <= rel:
        return ()
    return (f"--accuracy {rel:g} is out of a beam theory's reach here: the Timoshenko rod's own error against a "
            f"solid rod is ~{choice.estimate_rod_theory:.1e} (0.3 (m a/L)^2, m = {choice.theory_half_waves}); the "
            f"mesh chosen meets the rest (total estimate {choice.estimate:.1e})",)

