"""Run a post-buckling case: imperfection, path, shape measures at the report strains, the linear
spectrum of the same case beside them; results as plain dicts in SI units (docs/postbuckling.md).

Imperfection: a dead lateral load ``F = K_0 q_imp``, where ``K_0`` is the lateral stiffness of the
unloaded rod on its foundation and ``q_imp`` a random combination (normal coefficients, ``seed``) of
the lowest ``imperfection_modes`` linear buckling modes of the discrete rod in each lateral plane,
scaled to a largest deflection of ``imperfection_amplitude`` rod radii: the load that would deflect
the unloaded rod into ``q_imp`` (an equivalent initial deflection, amplified ~1 / (1 - P / P_cr) as
the load grows).
"""

from __future__ import annotations

import time

import numpy as np

from . import linear, path
from .case import ANALYTIC_FOUNDATIONS, PLANAR_MAX_RATIO, PostbuckleSpec, build_foundation
from .equilibrium import Problem
from .kirchhoff import RodEnergy, RodProperties

SCHEMA = "fem_rodmatrix.postbuckle/1"


def rod_properties(spec: PostbuckleSpec) -> RodProperties:
    """The discrete rod of the spec: twist stiffness where the twist costs energy (held end frames or
    the matrix's torsional resistance)."""
    clamped = spec.ends == "clamped"
    k_t = spec.matrix_twist
    return RodProperties(spec.n_elements, spec.stretch, spec.twist if clamped or k_t else 0.0, clamped,
                         matrix_twist=k_t)


def imperfection_load(spec: PostbuckleSpec, k_f: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The dead load (N + 1, 2) of the module docstring."""
    n = spec.n_elements
    clamped = spec.ends == "clamped"
    _, modes = linear.critical_force(n, clamped, spec.stretch, k_f, n_modes=spec.imperfection_modes)
    q = modes @ rng.standard_normal((spec.imperfection_modes, 2))
    q *= spec.imperfection_amplitude * spec.rod.radius_m / spec.rod.length_m / np.max(np.abs(q))
    k_b, _ = linear.lateral_matrices(n, clamped, 1.0 / n)
    load = (k_b + k_f) @ q
    load[[0, -1]] = 0.0
    return load


def linear_reference(spec: PostbuckleSpec, prepared) -> dict:
    """f_cr and Delta f / f_cr of the same case by the tool's linear solvers (f in pi^2 E_r I_r / L^2)."""
    from ..analytic.reference import spectrum_for_k, winkler_spectrum

    if spec.foundation == "radial-springs":
        s = spectrum_for_k(spec.ends, spec.k, 4)
        return {"f_cr": s.f_cr, "delta_f_over_f_cr": s.delta_f_over_f_cr, "critical_n": s.critical_n,
                "source": "Winkler closed form / clamped Galerkin (constant k)"}
    if spec.foundation in ANALYTIC_FOUNDATIONS:
        s, _ = winkler_spectrum(spec.eta, spec.ends, spec.rod, spec.matrix, spec.foundation, spec.outer, n_modes=4)
        return {"f_cr": s.f_cr, "delta_f_over_f_cr": s.delta_f_over_f_cr, "critical_n": s.critical_n,
                "source": f"Winkler with per-mode k_n ({spec.foundation})"}
    r = prepared.solve(spec.eta, spec.ends, n_modes=4)
    source = "harmonic FE model, condensed (same rod nodes)" if spec.foundation == "axisym" else \
        "3D FE model, condensed"
    return {"f_cr": r.f_cr, "delta_f_over_f_cr": r.delta_f_over_f_cr, "critical_n": r.critical_n, "source": source}


def measures(spec: PostbuckleSpec, problem: Problem, step: path.Step) -> dict:
    """Shape measures of one state, lengths in m, torque in N m, force in N."""
    from .shape import aspect_ratio, half_wave_counts, wavelength, writhe_gauss

    length = spec.rod.length_m
    ei = spec.rod.bending_stiffness_nm2
    points = step.x * length
    fit = aspect_ratio(points)
    reference_twist = problem.rod.reference_twist(step.x)
    twist_angle, end_torque = problem.rod.twist_state(step.x)  # held frames, k_t = 0: Tw = -Wr (Fuller)
    return {
        "strain": step.strain,
        "end_force_n": step.force * ei / length ** 2,
        "b_over_a": fit.ratio, "ellipse_a_m": fit.a, "ellipse_b_m": fit.b,
        "shape": "planar" if fit.ratio < PLANAR_MAX_RATIO else "coiled",
        "wavelength_m": wavelength(points),
        "half_waves": list(half_wave_counts(points)),
        "writhe": reference_twist / (2 * np.pi),
        "writhe_gauss": writhe_gauss(points),
        "twist_turns": twist_angle / (2 * np.pi),
        "end_torque_nm": end_torque * ei / length,
        "max_lateral_m": float(np.max(np.hypot(points[:, 1], points[:, 2]))),
        "nodes_m": points.tolist(),
    }


def run_case(spec: PostbuckleSpec, prepared_foundation=None, progress=None, keep_series: bool = False) -> dict:
    """One seed of one case (``prepared_foundation``: a (foundation, FE model) pair to re-use);
    ``keep_series`` adds every step's nodes (``series``, for the VTK time series)."""
    t0 = time.perf_counter()
    found, prepared = prepared_foundation or build_foundation(spec)
    t_found = time.perf_counter() - t0
    rng = np.random.default_rng(spec.seed)
    rod = RodEnergy(rod_properties(spec))
    problem = Problem(rod, found, imperfection_load(spec, found.matrix, rng), rng=rng)
    p_cr, _ = linear.critical_force(spec.n_elements, spec.ends == "clamped", spec.stretch, found.matrix, n_modes=2)
    t1 = time.perf_counter()
    followed = path.follow(problem, spec.max_strain, p_cr[0] / spec.stretch, spec.report_strains,
                           spec.max_step, progress=progress)
    t_path = time.perf_counter() - t1
    ei_over_l2 = spec.rod.bending_stiffness_nm2 / spec.rod.length_m ** 2
    result = {
        "schema": SCHEMA,
        "foundation": found.label,
        "seed": spec.seed,
        "linear": {**linear_reference(spec, prepared),
                   "discrete_f_cr": float(p_cr[0] / np.pi ** 2),
                   "discrete_delta_f_over_f_cr": float((p_cr[1] - p_cr[0]) / p_cr[0]),
                   "critical_strain": float(p_cr[0] / spec.stretch)},
        "curve": {"strain": [s.strain for s in followed.steps],
                  "end_force_n": [s.force * ei_over_l2 for s in followed.steps]},
        "switches": [{"strain": sw.stable_strain, "kind": sw.kind, "end_force_n": sw.force * ei_over_l2}
                     for sw in followed.switches],
        "states": [measures(spec, problem, followed.at(s)) for s in sorted(spec.report_strains)],
        "steps": len(followed.steps),
        "newton_iterations": int(sum(s.iterations for s in followed.steps)),
        "time_s": {"foundation": t_found, "path": t_path},
    }
    if keep_series:
        result["series"] = [{"strain": s.strain, "nodes_m": (s.x * spec.rod.length_m).tolist()} for s in followed.steps]
    return result


def summarise(runs: list[dict]) -> list[dict]:
    """Per report strain over the seeds: b/a mean, standard deviation, range, and the coiled fraction."""
    out = []
    for i, state in enumerate(runs[0]["states"]):
        ratios = np.array([r["states"][i]["b_over_a"] for r in runs])
        coiled = sum(r["states"][i]["shape"] == "coiled" for r in runs)
        out.append({"strain": state["strain"], "seeds": len(runs), "b_over_a_mean": float(ratios.mean()),
                    "b_over_a_std": float(ratios.std(ddof=1)) if ratios.size > 1 else 0.0,
                    "b_over_a_min": float(ratios.min()), "b_over_a_max": float(ratios.max()),
                    "coiled_fraction": coiled / len(runs)})
    return out
