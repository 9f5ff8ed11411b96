"""--accuracy on axisymmetric scenes: is the delivered error within the request? (issues 14 and 16)

For the paper's wire (eta 1e4, 1e5, 1e7) and issue 14's fat rod (L/a = 100, eta = 12732), pinned and
clamped, requests 1e-2, 1e-3, 1e-4: the harmonic mesh and rod theory of
``solve.accuracy.choose_harmonic``, solved, against the analytic Timoshenko reference (exact-finite,
sleeve, sliding ends) on f_1, f_2; the estimate, the mesh, dofs and the wall time beside it.

    .venv/bin/python benchmarks/bench_accuracy.py [--out FILE]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks._common import machine, write_json  # noqa: E402
from fem_rodmatrix import models  # noqa: E402
from fem_rodmatrix.analytic.reference import winkler_spectrum  # noqa: E402
from fem_rodmatrix.config import MatrixSpec, RodSpec  # noqa: E402
from fem_rodmatrix.solve.accuracy import accuracy_warnings, choose_harmonic  # noqa: E402
from fem_rodmatrix.solve.case import Geometry  # noqa: E402

SCENES = {
    "paper wire": (Geometry(outer="sleeve"), (1e4, 1e5, 1e7)),
    "fat rod L/a=100": (Geometry(outer="sleeve", rod=RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1,
                                                             poisson=0.3),
                                 matrix=MatrixSpec(radius_m=0.01, poisson=0.45)), (12732.0,)),
}
REQUESTS = (1e-2, 1e-3, 1e-4)


def run_one(name: str, geometry: Geometry, eta: float, ends: str, rel: float) -> dict:
    exact, _ = winkler_spectrum(eta, ends, geometry.rod, geometry.matrix, "exact-finite", "sleeve", n_modes=2,
                                rod_theory="timoshenko")
    t0 = time.perf_counter()
    choice = choose_harmonic(geometry, eta, ends, rel)
    prepared = models.prepare("axisym", geometry, models.ModelOptions(n_x=choice.n_x, n_r=choice.n_r,
                                                                      rod_theory=choice.rod_theory))
    f = np.array([m.f for m in prepared.solve(eta, ends, n_modes=2).modes][:2])
    wall = time.perf_counter() - t0
    error = float(np.max(np.abs(f / exact.forces[:2] - 1)))
    return {"scene": name, "eta": eta, "ends": ends, "request": rel, **choice.as_dict(), "dofs": int(prepared.dofs),
            "delivered_vs_timoshenko_reference": error, "within": error <= rel, "wall_s": wall,
            "warnings": list(accuracy_warnings(choice, rel))}


def table(rows: list[dict]) -> str:
    lines = ["| scene | eta | ends | request | mesh n_x x n_r | rod theory | estimate | delivered | dofs | wall (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mark = "" if r["within"] else " (over)"
        lines.append(f"| {r['scene']} | {r['eta']:g} | {r['ends']} | {r['request']:g} | {r['n_x']} x {r['n_r']} | "
                     f"{r['rod_theory']} | {r['estimate']:.2g} | {r['delivered_vs_timoshenko_reference']:.2g}{mark} | "
                     f"{r['dofs']} | {r['wall_s']:.1f} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "accuracy.json")
    args = p.parse_args(argv)
    rows = [run_one(name, g, eta, ends, rel) for name, (g, etas) in SCENES.items() for eta in etas
            for ends in ("pinned", "clamped") for rel in REQUESTS]
    print(table(rows))
    write_json(args.out, {"machine": machine(), "rows": rows, "table": table(rows)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
