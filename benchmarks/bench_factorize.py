"""The factorisation of K_ff: MUMPS (1 rank, 1 or 2 OpenBLAS threads) against MKL PARDISO (1 or 2
threads), the choice behind ``fem_rodmatrix.solve.factorize`` (``auto``).

For each model and level (the matrix block of the ``surface`` 3D model, R = 1 cm sleeve, eta = 1e5,
mixed u-p, assembled once; and the harmonic model) every solver set-up is timed on the same matrix
in the same process, in interleaved rounds (best of ``--rounds``, default 2, against the other jobs on
this shared 2-core machine): ``factorise`` = analysis + numeric factorisation (for PARDISO including
the copy of the PETSc matrix into scipy CSR and its upper triangle), ``check`` = the residual check
every factorisation is followed by (one solve), ``solve100`` = one solve of 100 random right-hand
sides (what the condensation does with the n_rod columns of K_fr). Agreement: the largest relative
difference of the 100 solutions from MUMPS's with 1 thread.

Usage::

    .venv/bin/python benchmarks/bench_factorize.py                       # harmonic default + fine, 3D coarse + default
    .venv/bin/python benchmarks/bench_factorize.py --levels coarse --rounds 3
    .venv/bin/python benchmarks/bench_factorize.py --json benchmarks/results/factorize.json
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import numpy as np

from _common import ETA, machine, write_json

#: (solver, threads) set-ups compared
SETUPS = (("mumps", 1), ("mumps", 2), ("pardiso", 1), ("pardiso", 2))


def k_ff(model: str, level: str):
    """The PETSc matrix block K_ff of a model (assembled with ``method="full"``: no factorisation)."""
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.solve.case import BucklingCase
    from fem_rodmatrix.solve.linalg import scipy_to_petsc

    sleeve = MatrixSpec(radius_m=0.01)
    case = BucklingCase(eta=ETA, outer="sleeve", matrix=sleeve)
    if model == "harmonic":
        from fem_rodmatrix.fem.axisym import AxisymModel
        from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

        blocks = AxisymModel(case, MeridianMeshSpec(level=level), method="full").blocks
    else:
        from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d

        blocks = Solid3DModel(case, mesh_spec_3d(level, "surface", sleeve), method="full").blocks
    k = blocks.k_ff
    return k if hasattr(k, "getSize") else scipy_to_petsc(k)


def _factorise(k, solver: str, threads: int):
    from fem_rodmatrix.solve.factorize import MumpsFactorisation

    if solver == "mumps":
        return MumpsFactorisation(k, "cholesky", threads)
    from fem_rodmatrix.solve.linalg import petsc_local_csr
    from fem_rodmatrix.solve.pardiso import PardisoFactorisation

    return PardisoFactorisation(petsc_local_csr(k), "cholesky", threads)


def time_setup(k, solver: str, threads: int, rhs: np.ndarray) -> dict:
    """One timed factorisation + residual check + 100-RHS solve; the solutions for the agreement."""
    from fem_rodmatrix.solve.factorize import check_residual

    t0, cpu0 = time.perf_counter(), time.process_time()
    fact = _factorise(k, solver, threads)
    t1, cpu1 = time.perf_counter(), time.process_time()
    residual = check_residual(k, fact)
    t2 = time.perf_counter()
    x = fact.solve_block(rhs)
    t3 = time.perf_counter()
    factor_nnz = (fact.factor_nonzeros if solver == "pardiso"
                  else _mumps_factor_entries(fact.ksp.getPC().getFactorMatrix()))
    fact.destroy()
    return {"factorise_s": t1 - t0, "factorise_cpu_s": cpu1 - cpu0, "check_s": t2 - t1, "solve100_s": t3 - t2,
            "residual": residual, "factor_entries": factor_nnz, "x": x}


def _mumps_factor_entries(factor) -> int:
    """INFOG(29): entries in the factors (negative: millions)."""
    n = int(factor.getMumpsInfog(29))
    return n if n >= 0 else -n * 10**6


def bench_matrix(model: str, level: str, rounds: int) -> list[dict]:
    """Every set-up of :data:`SETUPS` on one matrix, interleaved ``rounds`` times; best per set-up."""
    k = k_ff(model, level)
    n = k.getSize()[0]
    rhs = np.random.default_rng(7).uniform(-1.0, 1.0, (n, 100))
    runs = {s: [] for s in SETUPS}
    for _ in range(rounds):
        for setup in SETUPS:
            runs[setup].append(time_setup(k, *setup, rhs) | {"loadavg_1min": os.getloadavg()[0]})
            print(f"  {model} {level} {setup[0]} x{setup[1]}: factorise {runs[setup][-1]['factorise_s']:.2f} s",
                  file=sys.stderr, flush=True)
    ref = runs[SETUPS[0]][0]["x"]
    rows = []
    for (solver, threads), samples in runs.items():
        best = {key: min(s[key] for s in samples)
                for key in ("factorise_s", "factorise_cpu_s", "check_s", "solve100_s")}
        rows.append({"model": model, "level": level, "n": n, "nnz": int(k.getInfo()["nz_used"]), "solver": solver,
                     "threads": threads, **best, "factorise_all_s": [s["factorise_s"] for s in samples],
                     "loadavg_1min": [s["loadavg_1min"] for s in samples],
                     "total_s": best["factorise_s"] + best["check_s"] + best["solve100_s"],
                     "residual": max(s["residual"] for s in samples), "factor_entries": samples[0]["factor_entries"],
                     "x_rel_diff": max(float(np.abs(s["x"] - ref).max() / np.abs(ref).max()) for s in samples)})
    k.destroy()
    return rows


def markdown(data: dict) -> list[str]:
    """The docs/benchmarks.md table of a result file: seconds, and the speed-up of factorise + check
    + solve100 against MUMPS with 1 thread on the same matrix."""
    lines = ["| model | level | n | solver | threads | factorise s (CPU s) | check s | 100-RHS solve s | total s "
             "| x MUMPS-1 | factor entries | residual | solution diff |", "|---" * 13 + "|"]
    base = {(r["model"], r["level"]): r["total_s"] for r in data["rows"] if (r["solver"], r["threads"]) == SETUPS[0]}
    for r in data["rows"]:
        lines.append(f"| {r['model']} | {r['level']} | {r['n']} | {r['solver']} | {r['threads']} | "
                     f"{r['factorise_s']:.2f} ({r['factorise_cpu_s']:.2f}) | {r['check_s']:.2f} | "
                     f"{r['solve100_s']:.2f} | {r['total_s']:.2f} | "
                     f"{base[(r['model'], r['level'])] / r['total_s']:.2f} | {r['factor_entries'] / 1e6:.1f}M | "
                     f"{r['residual']:.1e} | {r['x_rel_diff']:.1e} |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--levels", nargs="+", default=["coarse", "default"], help="3D mesh levels")
    p.add_argument("--harmonic-levels", nargs="*", default=["default", "fine"], help="harmonic mesh levels")
    p.add_argument("--rounds", type=int, default=2, help="interleaved repetitions (best is reported)")
    p.add_argument("--json", help="write the results here")
    args = p.parse_args(argv)
    from fem_rodmatrix.solve.pardiso import mkl_version, unavailable_reason

    if unavailable_reason():
        raise SystemExit(f"PARDISO unavailable: {unavailable_reason()}")
    before, t0 = machine(), time.perf_counter()
    rows = []
    for model, levels in (("harmonic", args.harmonic_levels), ("3d-surface", args.levels)):
        for level in levels:
            rows += bench_matrix(model, level, args.rounds)
    data = {"machine_before": before, "machine_after": machine(), "wall_s": time.perf_counter() - t0,
            "rounds": args.rounds, "mkl": mkl_version(), "rows": rows}
    write_json(args.json, data)
    print("\n".join(markdown(data)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
