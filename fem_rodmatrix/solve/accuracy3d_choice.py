"""Which model and mesh for ``--accuracy REL`` (issue 16): the harmonic model
(:func:`fem_rodmatrix.solve.accuracy.choose_harmonic`) when the scene is axisymmetric, the 3D model
(:func:`fem_rodmatrix.solve.accuracy3d.choose_3d`) otherwise. Both choices have ``model``,
``rod_theory``, ``estimate`` and ``as_dict()``; both pick the rod theory by the same rule (the
Timoshenko rod where the Euler--Bernoulli rod's own error exceeds a third of the request; issue 14)."""

from __future__ import annotations

from ..errors import ParameterError, require_choice
from .accuracy import accuracy_warnings, check_accuracy, choose_harmonic
from .accuracy3d import accuracy_warnings_3d, choose_3d
from .case import Geometry


def choose_model(geometry: Geometry, eta: float, ends: str, rel: float, model: str | None = None):
    """The model and mesh for ``rel``: the harmonic one (:class:`AccuracyChoice`) when the scene is
    axisymmetric, the 3D one (:class:`~fem_rodmatrix.solve.accuracy3d.Accuracy3DChoice`) otherwise;
    ``model`` ("axisym" or "3d") forces one (the harmonic model refuses other scenes:
    ParameterError naming ``model``). Both have ``model``, ``estimate`` and ``as_dict()``."""
    check_accuracy(rel)
    if model is None:
        model = "axisym" if geometry.matrix.axisymmetric else "3d"
    require_choice("model", model, ("axisym", "3d"))
    if model == "3d":
        return choose_3d(geometry, eta, ends, rel)
    if not geometry.matrix.axisymmetric:
        raise ParameterError("model", model, "3d with --accuracy for a scene without axisymmetry (the harmonic model "
                             "solves the concentric cylinder only)")
    return choose_harmonic(geometry, eta, ends, rel)


def choice_warnings(choice, rel: float) -> tuple:
    """The warnings of either model's choice (:func:`accuracy_warnings`,
    :func:`~fem_rodmatrix.solve.accuracy3d.accuracy_warnings_3d`)."""
    return accuracy_warnings_3d(choice, rel) if choice.model == "3d" else accuracy_warnings(choice, rel)


def choice_summary(choice, rel: float) -> str:
    """One line for stderr: what the choice picked and its estimate (either model)."""
    if choice.model != "3d":
        return (f"accuracy {rel:g}: harmonic model, {choice.n_x} x {choice.n_r} meridian elements, {choice.rod_theory} "
                f"rod (estimate {choice.estimate:.2g}: rod elements {choice.estimate_rod_elements:.1g}, radial "
                f"{choice.estimate_radial:.1g}, rod theory {choice.estimate_rod_theory:.1g})")
    shear = f" + shear {choice.estimate_rod_element:.1g}" if choice.rod_theory == "timoshenko" else ""
    return (f"accuracy {rel:g}: 3d model, {choice.n_axial} rod elements, {choice.elements_around_hole} around the hole, "
            f"{choice.radial_layers} radial layers of ratio {choice.grading:.3g}, {choice.rod_theory} rod, "
            f"~{choice.dofs_estimate} dofs (~{choice.memory_gb_estimate:.1f} GB without symmetry) (estimate "
            f"{choice.estimate:.2g}: rod elements {choice.estimate_axial:.1g}{shear}, around {choice.estimate_around:.1g}, "
            f"radial {choice.estimate_radial:.1g}, rod theory {choice.estimate_rod_theory:.1g})")
