"""Sweep reuse: the same eta sweep done naively (a full SLEPc solve per eta) and with reuse (one
condensation, then a small dense eigenproblem per eta), side by side, for the axisym and the 3D
(coarse, surface) model.

Naive: the model is prepared with ``method='full'`` (mesh, assembly, constraints; no condensation)
and every eta is a SLEPc shift-and-invert solve of the whole FE pencil (a fresh MUMPS factorisation
of K(eta) each time); ``--naive-points`` (5) values of the sweep are enough for the time per point.
Reuse: the model is prepared with ``method='condensed'`` (one factorisation of K_ff, S_1 on the rod
dofs) and all ``--points`` (50) values are solved from S(eta) = K_rod + eta S_1. Both solve pinned
rods over the paper's range eta = 0.54e5..2.69e5 (R = 1 cm, sleeve, sliding ends), so the f_n of the
naive points must equal the reuse ones (checked: max relative difference).

Targets (issue 7): time per point naive / reuse >= 20; the whole reuse sweep (preparation included)
<= 1.5 x one single-eta solve, for which two yardsticks are reported: the standard single solve
(condensed preparation + one eta, what ``fem-rodmatrix buckle`` does) and a naive single solve
(full preparation + one SLEPc solve).

Usage::

    .venv/bin/python benchmarks/bench_sweep_reuse.py                      # axisym and 3d
    .venv/bin/python benchmarks/bench_sweep_reuse.py --models axisym --points 50 --naive-points 5
    .venv/bin/python benchmarks/bench_sweep_reuse.py --json benchmarks/results/sweep_reuse.json
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import machine, write_json

ETA_RANGE = (0.54e5, 2.69e5)


#: rod element length of the 3D sweep (m): the coarse level's 13 rod elements leave the n = 8 mode at
#: eta = 2.69e5 on 1.6 elements, which the resolution check refuses (estimated 1.5 %, measured -0.59 %
#: already at eta = 2.2e5); 22 elements resolve the whole range
ROD_ELEMENT_3D_M = 0.0045


def _model(name, method, level):
    from fem_rodmatrix.solve.case import BucklingCase

    case = BucklingCase(eta=ETA_RANGE[0], outer="sleeve", matrix_ends="sliding")
    if name == "axisym":
        from fem_rodmatrix.fem.axisym import AxisymModel
        from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

        return AxisymModel(case, MeridianMeshSpec(level=level), method=method)
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d

    return Solid3DModel(case, mesh_spec_3d(level, "surface", case.matrix, rod_element_size_m=ROD_ELEMENT_3D_M),
                        method=method)


def _naive_sweep(name, level, naive_etas, out) -> list:
    """Full preparation and one SLEPc solve per eta; stores the naive timings in ``out`` and returns
    the first four f_n of each point (the model is released on return)."""
    t0 = time.perf_counter()
    naive = _model(name, "full", level)
    out["naive_prepare_s"] = time.perf_counter() - t0
    out["dofs"] = naive.dofs
    naive_f, naive_t = [], []
    for eta in naive_etas:
        t1 = time.perf_counter()
        res = naive.solve(eta, "pinned", n_modes=4, method="full")
        naive_t.append(time.perf_counter() - t1)
        naive_f.append(res.f[:4])
    out["naive_solve_s"] = naive_t
    out["naive_per_point_s"] = float(np.mean(naive_t))
    out["naive_total_s"] = out["naive_prepare_s"] + float(np.sum(naive_t))
    out["naive_single_s"] = out["naive_prepare_s"] + naive_t[0]
    return naive_f


def _reuse_points(model, etas) -> tuple[list, dict]:
    """Wall time of ``model.solve`` per eta and the first four f_n, keyed by eta."""
    reuse_t, reuse_f = [], {}
    for eta in etas:
        t1 = time.perf_counter()
        res = model.solve(eta, "pinned", n_modes=4)
        reuse_t.append(time.perf_counter() - t1)
        reuse_f[float(eta)] = res.f[:4]
    return reuse_t, reuse_f


def _core_points(model, name, etas) -> list:
    """Wall time per eta of the reuse core alone: the dense eigenproblem of S(eta) on the free rod dofs
    (what every sweep point needs at least; ``model.solve`` adds participation, labels, K_eff and the
    resolution check)."""
    from fem_rodmatrix.solve.condensation import condensed_buckling_modes

    free = model.beam.free_dofs("pinned") if name == "axisym" else model.free_rod_dofs("pinned")
    core_t = []
    for eta in etas:
        t1 = time.perf_counter()
        condensed_buckling_modes(model.s1, model.k_rod, model.k_g, eta, free, 8 if name == "3d" else 4)
        core_t.append(time.perf_counter() - t1)
    return core_t


def _max_rel_difference(naive_etas, naive_f, reuse_f) -> float:
    """``max |f_reuse - f_naive| / |f_naive|`` over the naive points and their modes."""
    diff = [float(np.max(np.abs(np.asarray(reuse_f[float(e)][:len(f)]) - f) / np.abs(f)))
            for e, f in zip(naive_etas, naive_f)]
    return max(diff)


def _ratios_and_targets(out, points) -> None:
    """Speed-ups, sweep/single ratios and the two targets (per point >= 20, sweep <= 1.5 x single)."""
    out["speedup_per_point"] = out["naive_per_point_s"] / out["reuse_per_point_s"]
    out["sweep_over_single"] = out["reuse_total_s"] / out["single_solve_s"]
    out["sweep_over_naive_single"] = out["reuse_total_s"] / out["naive_single_s"]
    out["naive_sweep_over_reuse_sweep_same_points"] = (
        (out["naive_prepare_s"] + points * out["naive_per_point_s"]) / out["reuse_total_s"])
    out["target_per_point_met"] = out["speedup_per_point"] >= 20
    out["target_sweep_met"] = out["sweep_over_single"] <= 1.5


def run(name, level, points, naive_points):
    etas = np.linspace(*ETA_RANGE, points)
    naive_etas = etas[np.linspace(0, points - 1, naive_points).round().astype(int)]
    out = {"model": name, "level": level, "points": points, "naive_points": naive_points}
    naive_f = _naive_sweep(name, level, naive_etas, out)

    # reuse: one condensation, a dense eigenproblem per eta
    t0 = time.perf_counter()
    model = _model(name, "condensed", level)
    out["reuse_prepare_s"] = time.perf_counter() - t0
    out["reuse_stages_s"] = dict(model.timings)
    reuse_t, reuse_f = _reuse_points(model, etas)
    core_t = _core_points(model, name, etas)
    out["reuse_core_per_point_s"] = float(np.mean(core_t))
    if name == "axisym":  # where the harmonic model's per-point time goes (the 3D one meets the targets)
        out["reuse_breakdown_ms"] = breakdown(model, etas[:20])
    out["core_speedup_per_point"] = out["naive_per_point_s"] / out["reuse_core_per_point_s"]
    out["core_sweep_over_single"] = (out["reuse_prepare_s"] + float(np.sum(core_t))) / (
        out["reuse_prepare_s"] + reuse_t[0])
    out["reuse_solve_s"] = reuse_t
    out["reuse_per_point_s"] = float(np.mean(reuse_t))
    out["reuse_total_s"] = out["reuse_prepare_s"] + float(np.sum(reuse_t))
    out["single_solve_s"] = out["reuse_prepare_s"] + reuse_t[0]
    out["naive_vs_reuse_max_rel"] = _max_rel_difference(naive_etas, naive_f, reuse_f)
    _ratios_and_targets(out, points)
    return out


#: functions whose cumulative time makes up a reuse point (cProfile over 20 points)
BREAKDOWN = {"dense eigenproblem": "condensed_buckling_modes", "field lift (MUMPS solve per mode)": "lift",
             "participation (global/local)": "participation_condensed", "labels (mode_records)": "mode_records",
             "K_eff(n)": "k_eff", "resolution check": "check_modes", "whole solve": "solve"}


def breakdown(model, etas) -> dict:
    """Per-point milliseconds of the parts of ``model.solve`` (cumulative, cProfile; profiling adds a
    little overhead of its own)."""
    import cProfile
    import pstats

    prof = cProfile.Profile()
    prof.enable()
    for eta in etas:
        model.solve(eta, "pinned", n_modes=4)
    prof.disable()
    stats = pstats.Stats(prof).stats
    out = {}
    for label, func in BREAKDOWN.items():
        cum = [v[3] for (path, _, name), v in stats.items() if name == func and "fem_rodmatrix" in path]
        out[label] = 1e3 * max(cum) / len(etas) if cum else 0.0
    return out


def report(r) -> str:
    return (f"{r['model']:6s} {r['level']:7s} dofs {r['dofs']:7d} | naive: prepare {r['naive_prepare_s']:6.2f} s, "
            f"{r['naive_per_point_s']:7.3f} s/point ({r['naive_points']} points) | reuse: prepare "
            f"{r['reuse_prepare_s']:6.2f} s, {r['reuse_per_point_s']:7.3f} s/point ({r['points']} points), sweep "
            f"{r['reuse_total_s']:6.2f} s | per point x{r['speedup_per_point']:.1f} (target >= 20: "
            f"{'met' if r['target_per_point_met'] else 'NOT met'}); sweep / single solve {r['sweep_over_single']:.2f} "
            f"(target <= 1.5: {'met' if r['target_sweep_met'] else 'NOT met'}), / naive single "
            f"{r['sweep_over_naive_single']:.2f}; f_n naive vs reuse {r['naive_vs_reuse_max_rel']:.1e} | core only: "
            f"{r['reuse_core_per_point_s'] * 1e3:.1f} ms/point, x{r['core_speedup_per_point']:.0f}, sweep / single "
            f"{r['core_sweep_over_single']:.2f}" + ("\n    per point (ms): " + ", ".join(
                f"{k} {v:.1f}" for k, v in r["reuse_breakdown_ms"].items()) if "reuse_breakdown_ms" in r else ""))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--models", nargs="+", default=["axisym", "3d"], choices=["axisym", "3d"])
    p.add_argument("--axisym-level", default="default")
    p.add_argument("--3d-level", dest="level_3d", default="coarse")
    p.add_argument("--points", type=int, default=50)
    p.add_argument("--naive-points", type=int, default=5)
    p.add_argument("--json", metavar="FILE")
    args = p.parse_args(argv)
    before = machine()
    _model("axisym", "condensed", "coarse").solve(1e5, "pinned")  # warm-up: JIT, imports
    rows = []
    for name in args.models:
        level = args.axisym_level if name == "axisym" else args.level_3d
        r = run(name, level, args.points, args.naive_points)
        rows.append(r)
        print(report(r), flush=True)
    write_json(args.json, {"bench": "sweep_reuse", "machine_before": before, "machine_after": machine(),
                           "eta_range": ETA_RANGE, "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
