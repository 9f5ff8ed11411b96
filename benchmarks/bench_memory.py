"""Peak memory (resident set size) per model and mesh level, each measured in its own child process.

A child prepares one model (mesh, assembly, factorisation, condensation) and solves eta = 1e5 for a
pinned rod; the parent reads the child's peak RSS from the kernel (``os.wait4`` rusage, ``ru_maxrss``,
the same figure ``/usr/bin/time -v`` prints as "Maximum resident set size"). The import of dolfinx,
PETSc and friends alone costs ~150-200 MB: the ``baseline`` row is a child that only imports them.
Target (issue 7): the default 3D mesh under 8 GB.

Usage::

    .venv/bin/python benchmarks/bench_memory.py                               # axisym + 3d surface/line, coarse+default
    .venv/bin/python benchmarks/bench_memory.py --levels coarse default fine
    .venv/bin/python benchmarks/bench_memory.py --models 3d-surface --levels default
    .venv/bin/python benchmarks/bench_memory.py --json benchmarks/results/memory.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from _common import ETA, REPO, machine, write_json

MODELS = ("axisym", "3d-surface", "3d-line")
TARGET_GB = 8.0

CHILD = r"""
import json, sys, time
level, model = sys.argv[1], sys.argv[2]
t0 = time.perf_counter()
import dolfinx, petsc4py, slepc4py  # noqa: F401
from fem_rodmatrix.solve.case import BucklingCase
case = BucklingCase(eta={eta}, outer="sleeve", matrix_ends="sliding")
if model == "baseline":
    print(json.dumps({{"dofs": 0, "seconds": time.perf_counter() - t0}}))
    sys.exit(0)
if model == "axisym":
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
    m = AxisymModel(case, MeridianMeshSpec(level=level))
else:
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
    m = Solid3DModel(case, mesh_spec_3d(level, model.split("-")[1], case.matrix))
r = m.solve({eta}, "pinned", n_modes=4)
print(json.dumps({{"dofs": m.dofs, "f_cr": r.f_cr, "seconds": time.perf_counter() - t0,
                  "stages_s": dict(m.timings)}}))
""".format(eta=ETA)


def measure(model: str, level: str) -> dict:
    """Run one child (stdout/stderr to temporary files) and reap it with ``os.wait4``: its own rusage."""
    import tempfile

    env = dict(os.environ, OMP_NUM_THREADS="1")
    with tempfile.TemporaryFile(mode="w+") as out, tempfile.TemporaryFile(mode="w+") as err:
        t0 = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-c", CHILD, level, model], stdout=out, stderr=err,
                                cwd=REPO, env=env)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        wall = time.perf_counter() - t0
        out.seek(0)
        err.seek(0)
        text, errors = out.read(), err.read()
    row = {"model": model, "level": level, "peak_rss_gb": usage.ru_maxrss / 2**20, "wall_s": wall,
           "exit": proc.returncode}
    if proc.returncode == 0:
        row.update(json.loads(text.strip().splitlines()[-1]))
    else:
        row["error"] = errors.strip().splitlines()[-1] if errors.strip() else "failed"
    return row


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--models", nargs="+", default=list(MODELS), choices=MODELS)
    p.add_argument("--levels", nargs="+", default=["coarse", "default"], choices=["coarse", "default", "fine"])
    p.add_argument("--json", metavar="FILE")
    args = p.parse_args(argv)
    before = machine()
    rows = [measure("baseline", "coarse")]
    print(f"baseline (imports only): {rows[0]['peak_rss_gb']:.2f} GB", flush=True)
    for model in args.models:
        for level in args.levels:
            r = measure(model, level)
            rows.append(r)
            if r["exit"] == 0:
                flag = ""
                if model.startswith("3d") and level == "default":
                    flag = f"  (target < {TARGET_GB:g} GB: {'met' if r['peak_rss_gb'] < TARGET_GB else 'NOT met'})"
                print(f"{model:10s} {level:7s} dofs {r['dofs']:8d} peak RSS {r['peak_rss_gb']:6.2f} GB "
                      f"wall {r['wall_s']:7.1f} s{flag}", flush=True)
            else:
                print(f"{model:10s} {level:7s} FAILED: {r['error']}", flush=True)
    write_json(args.json, {"bench": "memory", "machine_before": before, "machine_after": machine(), "rows": rows,
                           "target_gb": TARGET_GB})
    return 0


if __name__ == "__main__":
    sys.exit(main())
