"""The Python API: build a scene, prepare a model, solve one eta, sweep many, get DataFrames.

Everything here is re-exported by ``fem_rodmatrix`` (see its ``__all__``)::

    import fem_rodmatrix as frm

    geometry = frm.Geometry(rod=frm.RodSpec(), matrix=frm.MatrixSpec(radius_m=0.01), outer="sleeve")
    model = frm.prepare("axisym", geometry, level="coarse")     # mesh, assembly, one factorisation
    result = model.solve(1e5, "clamped")                          # a BucklingResult
    sweep = frm.eta_sweep(model, [5e4, 1e5, 2e5], ends=("pinned", "clamped"))
    sweep.to_dataframe()                                          # one row per point (pandas)

Units and fields: docs/results.md. Bad input raises :class:`~fem_rodmatrix.errors.ParameterError`
naming the parameter, before any work.
"""

from __future__ import annotations

from typing import Iterable

from .config import ROD_ENDS, require_eta
from .errors import ParameterError, require_choice
from .frames import modes_frame, points_frame
from .models import ModelOptions
from .models import prepare as _prepare_registered
from .solve.case import Geometry


class ResultList(list):
    """The results of a sweep (``BucklingResult`` objects, in the order solved), with DataFrames."""

    def to_dataframe(self, per: str = "point"):
        """One row per point (``per="point"``: the scalar fields) or per mode (``per="mode"``)."""
        require_choice("per", per, ("point", "mode"))
        return points_frame(self) if per == "point" else modes_frame(self)


def prepare(model: str = "axisym", geometry: Geometry | None = None, **options):
    """A prepared model (``winkler``, ``axisym`` or ``3d``) of ``geometry`` (default: the paper's FE
    case); ``options`` are :class:`~fem_rodmatrix.models.ModelOptions` fields (``level``,
    ``coupling``, ``rod_element_size_m``, ``formulation``, ``method``, ``foundation``, ``rod_theory``
    (``euler-bernoulli`` or ``timoshenko``: axisym and winkler, docs/rod_theory.md), ...). Its
    ``solve(eta, ends, n_modes=6)`` returns a :class:`~fem_rodmatrix.result.BucklingResult`; the FE
    models expose the condensed foundation ``foundation_s1`` and ``condensed_stiffness(eta)``."""
    unknown = sorted(set(options) - set(ModelOptions.__dataclass_fields__))
    if unknown:
        raise ParameterError(unknown[0], options[unknown[0]],
                             "a model option: " + ", ".join(ModelOptions.__dataclass_fields__))
    return _prepare_registered(model, geometry or Geometry(), ModelOptions(**options))


def buckle(eta: float, ends: str = "pinned", model: str = "axisym", geometry: Geometry | None = None,
          n_modes: int = 6, **options):
    """One buckling solve: :func:`prepare` then ``solve(eta, ends, n_modes)``."""
    eta = require_eta(eta)
    require_choice("ends", ends, ROD_ENDS)
    return prepare(model, geometry, **options).solve(eta, ends, n_modes=n_modes)


def eta_sweep(prepared, etas: Iterable[float], ends: Iterable[str] = ("pinned",), n_modes: int = 6) -> ResultList:
    """``prepared.solve`` at every eta for every rod end condition (one preparation serves all:
    the condensed matrix depends neither on eta nor on the rod ends). Every value is checked first."""
    etas = [require_eta(eta) for eta in etas]
    ends = [require_choice("ends", e, ROD_ENDS) for e in ([ends] if isinstance(ends, str) else ends)]
    if not etas or not ends:
        raise ParameterError("etas" if not etas else "ends", [], "at least one value")
    return ResultList(prepared.solve(eta, e, n_modes=n_modes) for e in ends for eta in etas)


def read_results(run_dir) -> list[dict]:
    """The rows of a sweep directory (``results.json`` written by ``fem-rodmatrix sweep`` or
    :func:`run_study`), checked as ``report`` checks them; ``points_frame(rows)`` makes a DataFrame."""
    from .post.report_input import load_run

    return load_run(run_dir)[0]


def run_study(study, out_dir, force: bool = False) -> list[dict]:
    """Run (or resume) a study (a :class:`~fem_rodmatrix.study.StudySpec`, a name in ``studies/`` or
    a TOML path) into ``out_dir``, as ``fem-rodmatrix sweep`` does without the report; returns its rows."""
    from .commands.sweep import preflight
    from .study import StudySpec, load_study
    from .sweep import run_sweep

    spec = study if isinstance(study, StudySpec) else load_study(study)
    preflight(spec)
    return run_sweep(spec, out_dir, force=force)


def postbuckling(spec=None, seeds: int = 1, **fields) -> dict:
    """Post-buckling of one case (docs/postbuckling.md): ``spec`` a
    :class:`~fem_rodmatrix.postbuckle.case.PostbuckleSpec` or its fields as keywords (``k=2450.0``,
    ``eta=1.3e5, foundation="axisym"``, ``ends``, ``rod``, ...), run for ``seeds`` imperfection seeds
    from ``spec.seed`` on; returns ``{"runs": [...], "summary": [...]}`` as ``postbuckle --json``.
    The foundation (an FE factorisation for ``axisym`` / ``3d``) is built once for all seeds."""
    from dataclasses import replace

    from .errors import require_integer_at_least
    from .postbuckle.case import PostbuckleSpec, build_foundation
    from .postbuckle.run import run_case, summarise

    spec = spec if spec is not None else PostbuckleSpec(**fields)
    seeds = require_integer_at_least("seeds", seeds, 1)
    prepared = build_foundation(spec)
    runs = [run_case(replace(spec, seed=spec.seed + i), prepared) for i in range(seeds)]
    return {"runs": runs, "summary": summarise(runs)}
