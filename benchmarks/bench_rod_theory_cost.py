"""Cost of the Timoshenko rod in the harmonic or the 3D model (``--model``; issue 14: a sweep point at
most 1.5x the Euler--Bernoulli one; switching rod theory re-uses the matrix factorisation).

For each geometry (issue 14's fat rod, L/a = 100, and the paper's wire, L/a = 956; sleeve, sliding
matrix ends) and mesh level, in one process and interleaved (EB, T, EB, T, ... ``--repeats`` times,
medians; this machine is shared, ``machine()`` records its load):

* **preparation** per rod theory (``models.prepare("axisym", ...)``): the discretisation's stages
  (mesh, assembly, constraints) and the condensation's (factorisation of K_ff, S_1);
* **sweep point**: one ``solve(eta, ends, 6)`` on the prepared model (what a sweep repeats) over
  ``--points`` etas x {pinned, clamped} after the first (which builds per-model caches); and the
  single solve (preparation + the first point). Wall and CPU seconds (``time.process_time``, all
  threads of the process), as medians and minima over all samples: on a loaded machine the minimum
  is the least-disturbed sample, and busy-waiting BLAS threads inflate CPU times at random;
* **switch with a re-used factorisation**: harmonic, the Timoshenko discretisation built anew, its
  condensation handed the Euler--Bernoulli model's factorisation of K_ff
  (``Condensation(..., factorisation=)``, reached through ``PreparedModel.condense``, which re-uses
  the factorisation of the condensation it replaces); 3D, ``Solid3DPrepared.with_rod_theory`` (the
  same K_ff object and factorisation, the tie rebuilt). Checked: the two K_ff are identical (same
  sparsity and values, or the same object) and the forces equal the freshly prepared Timoshenko
  model's.

Usage::

    .venv/bin/python benchmarks/bench_rod_theory_cost.py --json benchmarks/results/rod_theory_cost.json
    .venv/bin/python benchmarks/bench_rod_theory_cost.py --model 3d --json benchmarks/results/rod_theory_cost_3d.json
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from _common import machine, median_dict, write_json

#: (name, rod E_r Pa, a m, L m, nu_r, matrix R m, nu_m, eta): issue 14's fat rod and the paper's wire
GEOMETRIES = {
    "fat rod L/a = 100 (issue 14)": (1e9, 1e-3, 0.1, 0.3, 0.01, 0.45, 12732.4),
    "paper wire L/a = 956": (59e9, 101.5e-6, 0.097, 0.3, 0.01, 0.495, 1e5),
}
THEORIES = ("euler-bernoulli", "timoshenko")


def _geometry(spec):
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.solve.case import Geometry

    e_r, a, length, nu_r, radius, nu_m, _ = spec
    return Geometry(rod=RodSpec(e_r, a, length, nu_r), matrix=MatrixSpec(radius, nu_m), outer="sleeve",
                    matrix_ends="sliding")


def _clock() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _since(t0) -> dict:
    """Wall and CPU (this process, all threads) seconds since ``t0 = _clock()``."""
    wall, cpu = _clock()
    return {"wall": wall - t0[0], "cpu": cpu - t0[1]}


def _prepare(geometry, level, theory, model_name="axisym"):
    from fem_rodmatrix import models

    t0 = _clock()
    model = models.prepare(model_name, geometry, models.ModelOptions(level=level, rod_theory=theory))
    return model, _since(t0)


def _points(model, etas) -> tuple[dict, dict, np.ndarray]:
    """One solve per eta x (pinned, clamped): the first one's wall/CPU time (it also builds the
    model's per-condensation caches, K_eff per unit eta and the participation forms), the list of
    the others (sweep points), and the forces (6 per point)."""
    times, forces = [], []
    for ends in ("pinned", "clamped"):
        for eta in etas:
            t0 = _clock()
            result = model.solve(eta, ends, 6)
            times.append(_since(t0))
            forces.append([m.f for m in result.modes[:6]])
    return times[0], times[1:], np.array(forces)


def _switch(eb_model, geometry, level, model_name="axisym"):
    """The Timoshenko model built with the EB model's factorisation of K_ff; (model, stage times,
    whether K_ff is the same)."""
    if model_name == "3d":
        t0 = _clock()
        model = eb_model.with_rod_theory("timoshenko")
        same = model.discretisation.blocks.k_ff is eb_model.discretisation.blocks.k_ff
        return model, {"total": _since(t0)}, bool(same)
    from fem_rodmatrix.core.prepared import PreparedModel
    from fem_rodmatrix.fem.axisym import AxisymDiscretisation, mesh_spec
    from fem_rodmatrix.models import ModelOptions

    t0 = _clock()
    disc = AxisymDiscretisation(geometry, mesh_spec(geometry, ModelOptions(level=level)), rod_theory="timoshenko")
    t1 = _since(t0)
    model = PreparedModel(disc, "full")  # no condensation of its own ...
    model.condensation = eb_model.condensation  # ... condense() re-uses this one's factorisation
    model.condense("rod-dofs")
    model.method = "condensed"
    t2 = _since(t0)
    same = _same_matrix(eb_model.blocks.k_ff, disc.blocks.k_ff)
    stages = {"discretisation": t1, "total": t2, **model.timings}
    return model, stages, same


def _same_matrix(a, b) -> bool:
    a, b = a.tocsr(), b.tocsr()
    return a.shape == b.shape and a.nnz == b.nnz and bool(np.array_equal(a.indices, b.indices)) and \
        bool(np.array_equal(a.data, b.data))


def run_case(name, spec, level, repeats, n_points, model_name="axisym") -> dict:
    """Interleaved EB / Timoshenko preparations and sweep points, then the switch (module docstring)."""
    geometry, eta = _geometry(spec), spec[-1]
    etas = list(np.geomspace(0.5 * eta, 2 * eta, n_points))
    samples = {t: {"prepare": [], "stages": [], "first": [], "point": []} for t in THEORIES}
    models, forces = {}, {}
    for _ in range(repeats):
        for theory in THEORIES:
            model, wall_cpu = _prepare(geometry, level, theory, model_name)
            first, point, forces[theory] = _points(model, etas)
            for key, value in (("prepare", [wall_cpu]), ("stages", [model.timings]), ("first", [first]),
                               ("point", point)):
                samples[theory][key].extend(value)
            models[theory] = model
    switched, switch_times, same_kff = _switch(models["euler-bernoulli"], geometry, level, model_name)
    switched_forces = _points(switched, etas)[2]
    out = {"model": model_name, "geometry": name, "level": level, "eta": eta, "etas": etas, "repeats": repeats,
           "dofs": {t: int(models[t].dofs) for t in THEORIES},
           "rod_dofs": {t: int(models[t].n_rod_dofs) for t in THEORIES}}
    for theory in THEORIES:
        out[theory] = {key: median_dict(v) for key, v in samples[theory].items()}
        out[theory]["min"] = {key: min_dict(samples[theory][key]) for key in ("prepare", "first", "point")}
    for stat in ("median", "min"):
        eb, t = ((out[th] if stat == "median" else out[th]["min"]) for th in THEORIES)
        for clock in ("wall", "cpu"):
            out[f"ratio_{stat}_{clock}"] = {
                "prepare": t["prepare"][clock] / eb["prepare"][clock],
                "point": t["point"][clock] / eb["point"][clock],
                "single_solve": (t["prepare"][clock] + t["first"][clock]) / (eb["prepare"][clock] + eb["first"][clock])}
    t = out["timoshenko"]
    out["switch"] = {"k_ff_identical": same_kff, "stages_s": switch_times,
                     "forces_vs_fresh_max_rel": float(np.max(np.abs(switched_forces / forces["timoshenko"] - 1))),
                     "fresh_timoshenko_stages_s": t["stages"]}
    out["shift_timoshenko_vs_eb_max_rel"] = float(np.max(np.abs(forces["timoshenko"] / forces["euler-bernoulli"] - 1)))
    return out


def min_dict(samples: list[dict]) -> dict:
    """Per-key minimum (the least-disturbed sample on a shared machine)."""
    return {k: float(min(s[k] for s in samples)) for k in samples[0]}


def _warm_up(model_name: str) -> None:
    """One untimed coarse preparation and solve per theory (imports, JIT-compiled forms, caches)."""
    geometry = _geometry(next(iter(GEOMETRIES.values())))
    for theory in THEORIES:
        _points(_prepare(geometry, "coarse", theory, model_name)[0], [1e4])


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--levels", nargs="+", default=["coarse", "default"])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--points", type=int, default=3, help="etas per end condition for the per-point time")
    p.add_argument("--model", choices=("axisym", "3d"), default="axisym")
    p.add_argument("--json", help="write the results here")
    args = p.parse_args(argv)
    rows = []
    _warm_up(args.model)
    for name, spec in GEOMETRIES.items():
        for level in args.levels:
            row = run_case(name, spec, level, args.repeats, args.points, args.model)
            rows.append(row)
            r = row["ratio_min_cpu"]
            print(f"{name:30s} {level:8s} T/EB (min CPU): point {r['point']:.2f}  prepare {r['prepare']:.2f}  "
                  f"single solve {r['single_solve']:.2f};  switch: K_ff identical {row['switch']['k_ff_identical']}, "
                  f"forces vs fresh {row['switch']['forces_vs_fresh_max_rel']:.1e}", flush=True)
    write_json(args.json, {"machine": machine(), "rows": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
