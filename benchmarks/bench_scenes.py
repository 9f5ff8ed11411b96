"""Benchmark of the scenes of issue 16 (docs/scenes.md): what each costs and what it changes.

For each scene (the paper's rod, eta = 1e5, pinned, sliding matrix ends, outer sleeve unless said) it
prepares the 3D model at one mesh level (one preparation: mesh, assembly, factorisation,
condensation) and solves once, printing dofs, preparation and solve time, f_cr, Delta f/f_cr, the
lowest modes with their plane (and, for several rods, which rods move and in which phase), and the
concentric harmonic model's f_cr as the reference the scene departs from:

* ``concentric``: R = 1 cm (the paper's), the reference scene;
* ``offset``: the rod at e = R/4 = 2.5 mm;
* ``square``: a square block of half-width R (outer faces held as the sleeve);
* ``rectangle``: half-widths 1.5 R x R;
* ``pair``: two rods 10 a apart (centres at +-5 a on y) in R = 1 cm;
* ``ring3``, ``ring4``: rings of 3 and 4 rods about the axis, neighbours 10 a apart
  (:func:`fem_rodmatrix.study.ring_positions`).

Each row also records the load average before and after, and the process's peak resident memory so
far (``ru_maxrss``: run one scene per process, e.g. under ``/usr/bin/time -v``, for a per-scene peak).

Usage::

    .venv/bin/python benchmarks/bench_scenes.py                         # every scene, default level
    .venv/bin/python benchmarks/bench_scenes.py --scenes offset --level coarse --json out.json

Timings are wall-clock on this (shared) machine; other load inflates them.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import time

from fem_rodmatrix.study import ring_positions

ETA = 1e5
RADIUS_M = 0.01
A_M = 101.5e-6
SCENES = {
    "concentric": dict(),
    "offset": dict(rod_offset_m=RADIUS_M / 4),
    "square": dict(shape="block", block_half_width_m=RADIUS_M),
    "rectangle": dict(shape="block", block_half_width_m=1.5 * RADIUS_M, block_half_width_z_m=RADIUS_M),
    "pair": dict(rod_positions_m=[[-5 * A_M, 0.0], [5 * A_M, 0.0]]),
    "ring3": dict(rod_positions_m=ring_positions(3, 10 * A_M / (2 * math.sin(math.pi / 3)))),
    "ring4": dict(rod_positions_m=ring_positions(4, 10 * A_M / (2 * math.sin(math.pi / 4)))),
}


def run_scene(name: str, level: str, n_modes: int) -> dict:
    """Prepare and solve one scene; its row (timings, dofs, f_cr, Delta f/f_cr, modes)."""
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
    from fem_rodmatrix.solve.case import BucklingCase

    matrix = MatrixSpec(radius_m=RADIUS_M, **SCENES[name])
    load_before = os.getloadavg()
    t0 = time.perf_counter()
    model = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix), mesh_spec_3d(level, "surface", matrix))
    prepare_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = model.solve(ETA, "pinned", n_modes=n_modes)
    mesh = dict(result.mesh)
    modes = []
    for k, m in enumerate(result.modes):
        mode = {"f": m.f, "n": m.n, "plane": m.plane}
        for key in ("mode_plane_angles_deg", "mode_rod_amplitudes", "mode_rod_correlations"):
            if key in mesh:
                mode[key.removeprefix("mode_")] = mesh[key][k]
        modes.append(mode)
    return {"scene": name, "level": level, "dofs": result.dofs, "cells": mesh["cells"], "prepare_s": prepare_s,
            "solve_s": time.perf_counter() - t0, "f_cr": result.f_cr, "delta_f_over_f_cr": result.delta_f_over_f_cr,
            "critical_n": result.critical_n, "modes": modes, "warnings": list(result.warnings),
            "load_before": load_before, "load_after": os.getloadavg(),
            "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
            "symmetry": mesh.get("symmetry")}


def harmonic_reference(level: str) -> float:
    """f_cr of the concentric scene by the harmonic model (the axisymmetric reference)."""
    from fem_rodmatrix import models
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.solve.case import Geometry

    prepared = models.prepare("axisym", Geometry(matrix=MatrixSpec(radius_m=RADIUS_M)), models.ModelOptions(level=level))
    return prepared.solve(ETA, "pinned").f_cr


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", nargs="+", default=list(SCENES), choices=list(SCENES))
    parser.add_argument("--level", default="default", choices=("coarse", "default", "fine"))
    parser.add_argument("--modes", type=int, default=6)
    parser.add_argument("--json", help="write every row to this file")
    args = parser.parse_args()
    reference = harmonic_reference(args.level)
    print(f"harmonic model, concentric, {args.level}: f_cr = {reference:.6f}")
    rows = []
    for name in args.scenes:
        row = run_scene(name, args.level, args.modes)
        rows.append(row)
        print(f"{name:>10} {row['dofs']:7d} dofs  prepare {row['prepare_s']:6.1f} s  solve {row['solve_s']:5.2f} s  "
              f"f_cr {row['f_cr']:.6f} ({row['f_cr'] / reference - 1:+.4%} vs concentric harmonic)  "
              f"Delta f/f_cr {row['delta_f_over_f_cr']:.5f}  n_cr {row['critical_n']}  peak RSS "
              f"{row['peak_rss_mb']:.0f} MB  load {row['load_before'][0]:.2f} -> {row['load_after'][0]:.2f}")
        for mode in row["modes"]:
            print("            ", json.dumps(mode))
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"eta": ETA, "harmonic_f_cr": reference, "rows": rows}, handle, indent=1)


if __name__ == "__main__":
    main()
