"""Harmonic (axisym) model: refinement series at eta = 1e5, pinned and clamped, against the exact reference.

For each geometry (``sleeve``: the paper's R = 1 cm, outer held laterally; ``unbounded``: R = L, outer
free; both with sliding matrix ends, where ``winkler_spectrum(eta, ends, rod, matrix, 'exact-finite',
outer, 'per-mode')`` is exact for pinned rods and semi-analytic for clamped ones) and each mesh of the
series (n_x, n_r) = (24, 8) * 2^k it prepares one :class:`~fem_rodmatrix.fem.axisym.AxisymModel`
(mesh, assembly, constraints, factorisation, condensation: one preparation serves both rod ends) and
solves pinned and clamped. Stage times are medians over ``--repeat`` preparations (after one warm-up
that also fills the form-compiler cache); the error is that of f_cr; the observed order is the slope
of log|error| against log h over the series.

Usage::

    .venv/bin/python benchmarks/bench_axisym.py                         # sleeve + unbounded, k = 0..3
    .venv/bin/python benchmarks/bench_axisym.py --cases sleeve --max-k 2 --repeat 1
    .venv/bin/python benchmarks/bench_axisym.py --json benchmarks/results/axisym.json
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import ETA, exact_forces, machine, median_dict, observed_order, write_json

CASES = {"sleeve": (0.01, "sleeve"), "unbounded": (0.097, "free")}
BASE = (24, 8)
STAGES = ("mesh", "assembly", "constraints", "factorisation", "condensation")


def run_mesh(case_name, k, repeat):
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
    from fem_rodmatrix.solve.case import BucklingCase

    radius, outer = CASES[case_name]
    matrix = MatrixSpec(radius_m=radius)
    case = BucklingCase(eta=ETA, outer=outer, matrix_ends="sliding", matrix=matrix)
    spec = MeridianMeshSpec(n_x=BASE[0] * 2**k, n_r=BASE[1] * 2**k)
    samples, eigen, model = [], {"pinned": [], "clamped": []}, None
    results = {}
    for _ in range(repeat):
        t0 = time.perf_counter()
        model = AxisymModel(case, spec)
        prep = time.perf_counter() - t0
        stages = {s: model.timings.get(s, 0.0) for s in STAGES}
        stages["prepare_total"] = prep
        samples.append(stages)
        for ends in ("pinned", "clamped"):
            t1 = time.perf_counter()
            results[ends] = model.solve(ETA, ends, n_modes=4)
            eigen[ends].append(time.perf_counter() - t1)
    stages = median_dict(samples)
    rows = []
    for ends in ("pinned", "clamped"):
        res = results[ends]
        ref = exact_forces(ETA, ends, case.rod, matrix, outer)
        err = (res.f_cr - ref[0]) / ref[0]
        err2 = (res.f[1] - ref[1]) / ref[1]
        t_eig = float(np.median(eigen[ends]))
        rows.append({"model": "axisym", "case": case_name, "ends": ends, "k": k, "n_x": spec.n_x, "n_r": spec.n_r,
                     "dofs": model.dofs, "h_rod": 1.0 / spec.n_x, "stages_s": stages, "eigen_s": t_eig,
                     "total_s": stages["prepare_total"] + t_eig, "f_cr": res.f_cr, "f_ref": float(ref[0]),
                     "critical_n": res.critical_n, "f_cr_rel_error": err, "f2_rel_error": err2,
                     "delta_f_over_f_cr": res.delta_f_over_f_cr, "residual_max": res.residual_max,
                     "warnings": list(res.warnings), "repeat": repeat})
    return rows


def format_row(r) -> str:
    s = r["stages_s"]
    return (f"{r['case']:9s} {r['ends']:7s} {r['n_x']:4d}x{r['n_r']:<3d} dofs {r['dofs']:7d} | mesh {s['mesh']:5.2f} "
            f"asm {s['assembly']:5.2f} cons {s['constraints']:5.2f} fact {s['factorisation']:6.2f} "
            f"cond {s['condensation']:6.2f} eig {r['eigen_s']:5.2f} total {r['total_s']:6.2f} s | f_cr "
            f"{r['f_cr']:.6f} (n={r['critical_n']}) ref {r['f_ref']:.6f} err {r['f_cr_rel_error']:+.2e}")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--cases", nargs="+", default=sorted(CASES), choices=sorted(CASES))
    p.add_argument("--max-k", type=int, default=3, help="finest mesh: (24, 8) * 2^max_k")
    p.add_argument("--repeat", type=int, default=3, help="preparations per mesh (median of stage times)")
    p.add_argument("--json", metavar="FILE")
    args = p.parse_args(argv)
    before = machine()
    run_mesh(args.cases[0], 0, 1)  # warm-up: form compilation (JIT) and imports, not timed
    rows = []
    for case_name in args.cases:
        for k in range(args.max_k + 1):
            for row in run_mesh(case_name, k, args.repeat if k < 3 else 1):
                rows.append(row)
                print(format_row(row), flush=True)
    orders = {}
    for case_name in args.cases:
        for ends in ("pinned", "clamped"):
            seq = [r for r in rows if r["case"] == case_name and r["ends"] == ends]
            orders[f"{case_name}/{ends}"] = observed_order([r["h_rod"] for r in seq],
                                                           [r["f_cr_rel_error"] for r in seq])
            print(f"{case_name} {ends}: observed order of f_cr in h = {orders[f'{case_name}/{ends}']:.2f}")
    write_json(args.json, {"bench": "axisym", "eta": ETA, "machine_before": before, "machine_after": machine(),
                           "rows": rows, "observed_order": orders})
    return 0


if __name__ == "__main__":
    sys.exit(main())
