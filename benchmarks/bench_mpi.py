"""MPI: the 3D model on 1 and 2 ranks (``mpirun -n N``): wall time per stage and agreement of f_n.

Each run is a separate ``mpirun -n N python benchmarks/bench_mpi.py --worker`` process that prepares
one :class:`~fem_rodmatrix.fem.solid3d.Solid3DModel` (``surface`` coupling, R = 1 cm, sleeve, sliding
ends; mesh, assembly, factorisation and condensation distributed by dolfinx/PETSc/MUMPS) and solves
eta = 1e5 for pinned and clamped rods; rank 0 writes the f_n and the stage times (max over ranks).
The parent compares the runs: target |f_n(2) - f_n(1)| / f_n(1) <= 1e-6 for every reported mode.
This machine has 2 cores shared with other jobs, so the 2-rank speed-up is bounded by the load.

Usage::

    .venv/bin/python benchmarks/bench_mpi.py                    # coarse, 1 vs 2 ranks
    .venv/bin/python benchmarks/bench_mpi.py --level default --ranks 1 2
    .venv/bin/python benchmarks/bench_mpi.py --json benchmarks/results/mpi.json
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from _common import ETA, REPO, machine, write_json

TOL = 1e-6


def worker(level: str, coupling: str, out: str, symmetry: str = "auto") -> int:
    from mpi4py import MPI

    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
    from fem_rodmatrix.solve.case import BucklingCase

    comm = MPI.COMM_WORLD
    comm.barrier()
    t0 = time.perf_counter()
    case = BucklingCase(eta=ETA, outer="sleeve", matrix_ends="sliding")
    model = Solid3DModel(case, mesh_spec_3d(level, coupling, case.matrix), comm=comm, symmetry=symmetry)
    prepare = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    rows = {}
    for ends in ("pinned", "clamped"):
        t1 = time.perf_counter()
        res = model.solve(ETA, ends, n_modes=4)
        rows[ends] = {"f": [m.f for m in res.modes], "n": [m.n for m in res.modes], "f_cr": res.f_cr,
                      "residual_max": res.residual_max,
                      "solve_s": comm.allreduce(time.perf_counter() - t1, op=MPI.MAX)}
    total = comm.allreduce(time.perf_counter() - t0, op=MPI.MAX)
    if comm.rank == 0:
        Path(out).write_text(json.dumps({"ranks": comm.size, "level": level, "coupling": coupling, "symmetry": symmetry,
                                         "dofs": model.dofs, "stages_s": dict(model.timings),
                                         "prepare_s": prepare, "total_s": total, "results": rows}))
    return 0


def launch(ranks: int, level: str, coupling: str, symmetry: str = "auto") -> dict:
    mpirun = shutil.which("mpirun") or shutil.which("mpiexec")
    if mpirun is None:
        raise SystemExit("mpirun not found (make setup installs mpi-default-bin)")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "rank0.json"
        cmd = [mpirun, "-n", str(ranks)]
        if os.geteuid() == 0:
            cmd.insert(1, "--allow-run-as-root")
        cmd += [sys.executable, str(Path(__file__).resolve()), "--worker", "--level", level, "--symmetry", symmetry,
                "--coupling", coupling, "--out", str(out)]
        env = dict(os.environ, OMP_NUM_THREADS="1")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, cwd=REPO)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise SystemExit(f"mpirun -n {ranks} failed:\n{proc.stderr[-3000:]}")
        data = json.loads(out.read_text())
    data["process_wall_s"] = wall
    return data


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    p.add_argument("--out", help=argparse.SUPPRESS)
    p.add_argument("--level", default="coarse")
    p.add_argument("--coupling", default="surface")
    p.add_argument("--symmetry", default="auto", choices=("auto", "off"),
                   help="the 3D model's mirror reduction (off: the whole section, as measured before issue 15's symmetry)")
    p.add_argument("--ranks", nargs="+", type=int, default=[1, 2])
    p.add_argument("--json", metavar="FILE")
    args = p.parse_args(argv)
    if args.worker:
        return worker(args.level, args.coupling, args.out, args.symmetry)
    before = machine()
    runs = []
    for n in args.ranks:
        r = launch(n, args.level, args.coupling, args.symmetry)
        runs.append(r)
        st = r["stages_s"]
        print(f"{n} rank(s): dofs {r['dofs']} | mesh {st.get('mesh', 0):.2f} asm {st.get('assembly', 0):.2f} "
              f"fact {st.get('factorisation', 0):.2f} cond {st.get('condensation', 0):.2f} s | prepare "
              f"{r['prepare_s']:.2f} s, total {r['total_s']:.2f} s, process {r['process_wall_s']:.2f} s | f_cr pinned "
              f"{r['results']['pinned']['f_cr']:.8f} clamped {r['results']['clamped']['f_cr']:.8f}", flush=True)
    base = runs[0]
    agreement = {}
    for r in runs[1:]:
        worst = 0.0
        for ends in ("pinned", "clamped"):
            f1 = np.asarray(base["results"][ends]["f"])
            f2 = np.asarray(r["results"][ends]["f"])
            k = min(f1.size, f2.size)
            worst = max(worst, float(np.max(np.abs(f2[:k] - f1[:k]) / np.abs(f1[:k]))))
        agreement[r["ranks"]] = worst
        print(f"{r['ranks']} vs {base['ranks']} ranks: max relative difference of f_n {worst:.2e} (target <= {TOL:g}: "
              f"{'met' if worst <= TOL else 'NOT met'}); speed-up of the preparation "
              f"{base['prepare_s'] / r['prepare_s']:.2f}")
    write_json(args.json, {"bench": "mpi", "machine_before": before, "machine_after": machine(), "runs": runs,
                           "max_rel_difference": agreement, "tolerance": TOL})
    return 0


if __name__ == "__main__":
    sys.exit(main())
