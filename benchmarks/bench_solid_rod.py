"""Rod theory against the solid rod (issue 14): f_1..f_4 and Delta f/f_cr of the harmonic model with
the Euler-Bernoulli and the Timoshenko rod against the solid-rod harmonic model (fem.axisym_solid),
issue 14's case (L = 0.1 m, E_r = 1 GPa, nu_r = 0.3, R = 10 mm, nu_m = 0.45, sleeve, sliding matrix
ends) at several L/a, the same eta = 12732 (E_m scaled with a^4), pinned and clamped.

    .venv/bin/python benchmarks/bench_solid_rod.py [--slenderness 50 100 200] [--out FILE]

Writes benchmarks/results/solid_rod.json: per case the three models' f_n, their relative
differences to the solid rod, the solid model on two meshes (its own mesh error) and wall times.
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
from fem_rodmatrix.config import MatrixSpec, RodSpec  # noqa: E402
from fem_rodmatrix.fem.axisym_solid import SolidRodHarmonic, SolidRodMesh  # noqa: E402
from fem_rodmatrix.solve.case import Geometry  # noqa: E402

LENGTH_M, ETA = 0.1, 12732.395447351628  # issue 14: E_m = 1e5 Pa at L/a = 100
SOLID_MESHES = ((100, 24), (200, 48))  # (axial, matrix radial) elements; rod layers ~ a / (L / n_x) x 4


def geometry(slenderness: float) -> Geometry:
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=LENGTH_M / slenderness, length_m=LENGTH_M, poisson=0.3)
    return Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec(radius_m=0.01, poisson=0.45))


def solid_forces(g: Geometry, n_x: int, n_r: int, slenderness: float) -> dict:
    n_rod = max(2, int(round(4 * n_x / slenderness)))  # radial size in the rod ~ axial size / 4
    t0 = time.perf_counter()
    model = SolidRodHarmonic(g, SolidRodMesh(n_x=n_x, n_rod=n_rod, n_r=n_r))
    out = {e: model.solve(ETA, e, 4).tolist() for e in ("pinned", "clamped")}
    return {"mesh": [n_x, n_rod, n_r], "dofs": int(model.n_all), "wall_s": time.perf_counter() - t0, **out}


def beam_forces(g: Geometry, theory: str) -> dict:
    t0 = time.perf_counter()
    prepared = models.prepare("axisym", g, models.ModelOptions(level="fine", rod_theory=theory))
    out = {e: [m.f for m in prepared.solve(ETA, e, n_modes=4).modes][:4] for e in ("pinned", "clamped")}
    return {"wall_s": time.perf_counter() - t0, **out}


def gap(f) -> float:
    return (f[1] - f[0]) / f[0]


def case(slenderness: float) -> dict:
    g = geometry(slenderness)
    solids = [solid_forces(g, n_x, n_r, slenderness) for n_x, n_r in SOLID_MESHES]
    beams = {t: beam_forces(g, t) for t in ("euler-bernoulli", "timoshenko")}
    ref = solids[-1]
    row = {"slenderness": slenderness, "eta": ETA, "solid": solids, **beams, "differences": {}}
    for ends in ("pinned", "clamped"):
        s = np.array(ref[ends])
        row["differences"][ends] = {
            name: {"f_rel": (np.array(b[ends]) / s - 1).tolist(), "gap_rel": gap(b[ends]) / gap(s) - 1}
            for name, b in {**beams, "solid-coarser-mesh": solids[0]}.items()}
    return row


def table(rows: list[dict]) -> str:
    lines = ["| L/a | ends | model | f_1 | f_2 | f_3 | f_4 | Delta f/f_cr |", "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        for ends in ("pinned", "clamped"):
            s = r["solid"][-1][ends]
            lines.append(f"| {r['slenderness']:g} | {ends} | solid | " + " | ".join(f"{v:.4f}" for v in s)
                         + f" | {gap(s):.5f} |")
            for name, d in r["differences"][ends].items():
                cells = " | ".join(f"{100 * v:+.2f} %" for v in d["f_rel"])
                lines.append(f"| | | {name} | {cells} | {100 * d['gap_rel']:+.1f} % |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--slenderness", type=float, nargs="+", default=[50.0, 100.0, 200.0])
    p.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "solid_rod.json")
    args = p.parse_args(argv)
    rows = [case(s) for s in args.slenderness]
    print(table(rows))
    write_json(args.out, {"machine": machine(), "rows": rows, "table": table(rows)})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
