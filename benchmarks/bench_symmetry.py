"""The 3D preparation with and without the mirror-symmetry reduction (issue 15, docs/symmetry.md).

The default-level (or any level's) 3D model of the paper's rod in the R = 1 cm sleeve (outer surface
held laterally, sliding matrix ends, eta = 1e5, surface coupling, structured hexahedra, mixed u-p),
prepared once in full (``symmetry="off"``: today's model) and once reduced (``symmetry="auto"``: the
quarter of the section; of its two families, 90-degree images of each other here, one factorised;
``--modes ... reduced-both``: both factorised, the cost of a scene without that image), in
interleaved rounds (best of ``--rounds``, default 2), each run in a child process of its own so that
its peak memory (``ru_maxrss`` at the end of the child) is its own. MUMPS, 1 rank, 1 thread
(OMP_NUM_THREADS=1: the issue's "today" row). The meshes are built (and cached under meshes/) by an
untimed warm-up child first, so ``prepare`` reads them from the cache; the warm-up's build time is
reported apart. Per run: the stage times (mesh, assembly, constraints, factorisation,
condensation), the whole preparation's wall time, the dofs, the factor entries (MUMPS INFOG(29)),
the peak memory, and f_n of the lowest 6 distinct modes for pinned and clamped rods; the reduced
f_n must equal the full model's to 1e-8 (exit status 1 otherwise).

Usage::

    .venv/bin/python benchmarks/bench_symmetry.py                                 # default level
    .venv/bin/python benchmarks/bench_symmetry.py --levels coarse default --json benchmarks/results/symmetry.json
    .venv/bin/python benchmarks/bench_symmetry.py --levels fine --modes reduced --rounds 1 --append
    .venv/bin/python benchmarks/bench_symmetry.py --levels fine --rounds 1 --no-warm-up --append --json ...
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

from _common import ETA, REPO, machine, write_json

#: full = today's model; reduced = the default (the concentric quarter's twin families: one factorised);
#: reduced-both = the quarter with both families factorised (what a rectangle or an offset rod costs)
MODES = {"full": "off", "reduced": "auto", "reduced-both": "auto"}
DEFAULT_MODES = ["full", "reduced"]
N_MODES = 6
F_TOL = 1e-8  # issue 15: the reduced model's f_n equal the full model's


def child(level: str, mode: str) -> dict:
    """One preparation and both solves (in this process); its numbers."""
    import warnings

    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d, prepare_model
    from fem_rodmatrix.solve.case import BucklingCase

    warnings.simplefilter("ignore")
    sleeve = MatrixSpec(radius_m=0.01)
    case = BucklingCase(eta=ETA, outer="sleeve", matrix_ends="sliding", matrix=sleeve)
    spec = mesh_spec_3d(level, "surface", sleeve)
    t0 = time.perf_counter()
    if mode == "reduced-both":
        from fem_rodmatrix.fem.solid3d import Solid3DPrepared, SymmetricSolid3DDiscretisation
        from fem_rodmatrix.fem.symmetry import QUARTER
        from fem_rodmatrix.solve.case import as_geometry

        d = SymmetricSolid3DDiscretisation(as_geometry(case), spec, plan=QUARTER, twins=False)
        model = Solid3DPrepared(d, defaults=case)
    else:
        model = prepare_model(case, spec, symmetry=MODES[mode])
    prepare = time.perf_counter() - t0
    f = {}
    for ends in ("pinned", "clamped"):
        f[ends] = [m.f for m in model.solve(ETA, ends, N_MODES).modes]
    d = model.discretisation
    fact = model.condensation.factorisation
    entries = None
    if getattr(fact, "name", "") == "mumps":
        n = int(fact.ksp.getPC().getFactorMatrix().getMumpsInfog(29))
        entries = n if n >= 0 else -n * 10**6
    return {"level": level, "mode": mode, "dofs": model.dofs, "matrix_dofs_total": d.n_all,
            "section": d.section, "solver": getattr(fact, "name", "?"), "factor_entries": entries,
            "cache_hit": bool(getattr(d.mesh_data, "cache_hit", False)), "prepare_s": prepare,
            "timings_s": dict(model.timings), "f": f,
            "maxrss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20}


def run_child(level: str, mode: str) -> dict:
    """``child`` in a fresh process (1 thread), with the load average before it."""
    load = os.getloadavg()[0]
    env = dict(os.environ, OMP_NUM_THREADS="1", FEM_RODMATRIX_LINEAR_SOLVER="mumps")
    proc = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--child", level, mode],
                          capture_output=True, text=True, env=env, cwd=REPO)
    if proc.returncode != 0:
        raise RuntimeError(f"{level} {mode} failed:\n{proc.stderr[-3000:]}")
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("BENCH ")][-1]
    return json.loads(line[len("BENCH "):]) | {"loadavg_1min_before": load, "loadavg_1min_after": os.getloadavg()[0]}


def compare(best: dict) -> dict:
    """Speed-ups and the largest relative f_n difference of the reduced model against the full one."""
    full, red = best["full"], best["reduced"]
    diff = max(abs(a / b - 1.0) for ends in ("pinned", "clamped") for a, b in zip(red["f"][ends], full["f"][ends]))
    same_count = all(len(red["f"][e]) == len(full["f"][e]) for e in ("pinned", "clamped"))
    return {"prepare_speedup": full["prepare_s"] / red["prepare_s"],
            "factorisation_speedup": full["timings_s"]["factorisation"] / red["timings_s"]["factorisation"],
            "memory_ratio": full["maxrss_gb"] / red["maxrss_gb"], "f_max_rel_diff": diff, "same_mode_count": same_count}


def bench_level(level: str, modes: list, rounds: int, warm_up: bool = True) -> dict:
    """Warm-up (mesh build, untimed; skipped with ``warm_up=False`` when the meshes are cached), then
    ``rounds`` interleaved rounds of the ``modes``; best of each."""
    warm = {mode: run_child(level, mode) for mode in modes} if warm_up else {}  # builds and caches the meshes
    runs = {mode: [] for mode in modes}
    for _ in range(rounds):
        for mode in modes:
            runs[mode].append(run_child(level, mode))
            r = runs[mode][-1]
            print(f"  {level} {mode}: prepare {r['prepare_s']:.2f} s, factorisation "
                  f"{r['timings_s']['factorisation']:.2f} s, {r['maxrss_gb']:.2f} GB, "
                  f"load {r['loadavg_1min_before']:.2f}", file=sys.stderr, flush=True)
    best = {mode: min(samples, key=lambda r: r["prepare_s"]) for mode, samples in runs.items()}
    out = {"level": level, "rounds": rounds, "warm_up": {m: {"mesh_s": w["timings_s"].get("mesh"),
                                                             "cache_hit": w["cache_hit"]} for m, w in warm.items()},
           "best": best, "runs": runs,
           "factorisation_best_s": {m: min(r["timings_s"]["factorisation"] for r in s) for m, s in runs.items()}}
    if {"full", "reduced"} <= set(modes):
        out["comparison"] = compare(best)
    if {"full", "reduced-both"} <= set(modes):
        out["comparison_both_families"] = compare({"full": best["full"], "reduced": best["reduced-both"]})
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--levels", nargs="+", default=["default"])
    p.add_argument("--modes", nargs="+", default=DEFAULT_MODES, choices=list(MODES))
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--json", help="write the results here")
    p.add_argument("--append", action="store_true", help="add the levels to an existing --json file")
    p.add_argument("--no-warm-up", action="store_true", help="skip the untimed first run (meshes already cached)")
    p.add_argument("--child", nargs=2, metavar=("LEVEL", "MODE"), help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.child:
        print("BENCH " + json.dumps(child(*args.child), default=float), flush=True)
        return 0
    data = {"levels": []}
    if args.append and args.json and Path(args.json).exists():
        data = json.loads(Path(args.json).read_text())
    before, t0, status = machine(), time.perf_counter(), 0
    for level in args.levels:
        row = bench_level(level, args.modes, args.rounds, not args.no_warm_up) | {"machine_before": before}
        data["levels"] = [r for r in data["levels"]
                          if not (r["level"] == level and r["best"].keys() == row["best"].keys())]
        data["levels"].append(row | {"machine_after": machine(), "wall_s": time.perf_counter() - t0})
        if "comparison" in row:
            c = row["comparison"]
            print(f"{level}: prepare x{c['prepare_speedup']:.2f}, factorisation x{c['factorisation_speedup']:.2f}, "
                  f"memory x{c['memory_ratio']:.2f}, f diff {c['f_max_rel_diff']:.1e}")
            if not (c["f_max_rel_diff"] <= F_TOL and c["same_mode_count"]):
                print(f"{level}: the reduced f_n differ from the full model's by more than {F_TOL:g}", file=sys.stderr)
                status = 1
        write_json(args.json, data)
    return status


if __name__ == "__main__":
    sys.exit(main())
