"""Harmonic-model error against the exact sliding-end reference as a function of the matrix gap
(R - a)/a, a/L, eta, nu and the meridian mesh (issue 11 section 3): the data the thin-gap, thick-rod
and fitted-range terms of ``fem_rodmatrix.solve.resolution`` were fitted on. One JSON line per
solve (refusals switched off, so under-resolved meshes are measured too)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_resolution_gap.py \\
        --a-over-l 1.0464e-3,1e-2,1e-4,0.1 --gaps 0.01,0.1,0.3,1,3,10,30,100 --etas 1e3,1e5,1e7 \\
        --meshes 48x24,96x24 > benchmarks/results/resolution_gap.jsonl

Fields: a_l, gap ((R - a)/a), eta, nx, nr, nu, n (FE critical n), n_ex (exact), x (rod elements per
half-wave of the checked n), err (f_cr / exact - 1), est / est_r (axial / radial estimates of the
code that ran), gh ((R - a) / h).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import sys


def measure(a_l, gap, eta, nx, nr, nu, ends, formulation, length_m=0.097):
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec
    from fem_rodmatrix.solve.case import BucklingCase

    rod = RodSpec(59e9, a_l * length_m, length_m)
    matrix = MatrixSpec(rod.radius_m * (1 + gap), nu)
    row = dict(a_l=a_l, gap=gap, eta=eta, nx=nx, nr=nr, nu=nu, ends=ends, formulation=formulation)
    ref, _ = winkler_spectrum(eta, ends, rod, matrix, "exact-finite", "sleeve", "per-mode", 6)
    if nx / max(ref.critical_n, 1) < 1.3:
        return None
    model = AxisymModel(BucklingCase(eta, ends=ends, rod=rod, matrix=matrix), MeridianMeshSpec(n_x=nx, n_r=nr),
                        formulation=formulation)
    res = model.solve(eta, ends, 6)
    mesh = dict(res.mesh)
    row.update(n=res.critical_n, n_ex=ref.critical_n, x=mesh["elements_per_half_wave"], err=res.f_cr / ref.f_cr - 1,
               est=mesh["resolution_error_estimate"], est_r=mesh["radial_error_estimate"],
               gh=(matrix.radius_m - rod.radius_m) / length_m * nx)
    return row


def main(argv=None) -> int:
    from fem_rodmatrix.solve import resolution

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--a-over-l", default="1.0464e-3")
    p.add_argument("--gaps", default="0.01,0.02,0.05,0.1,0.3,1,10,97.5")
    p.add_argument("--etas", default="1e3,1e5,1e7")
    p.add_argument("--meshes", default="48x24,96x24")
    p.add_argument("--nu", type=float, default=0.495)
    p.add_argument("--ends", default="pinned")
    p.add_argument("--formulation", default="mixed")
    args = p.parse_args(argv)
    resolution.check_resolution.__kwdefaults__["refuse"] = math.inf  # measure, do not refuse
    resolution.check_radial_resolution.__kwdefaults__["refuse"] = math.inf
    floats = lambda text: [float(v) for v in text.split(",")]  # noqa: E731
    meshes = [tuple(int(v) for v in m.split("x")) for m in args.meshes.split(",")]
    for a_l, gap, eta, (nx, nr) in itertools.product(floats(args.a_over_l), floats(args.gaps), floats(args.etas),
                                                     meshes):
        row = measure(a_l, gap, eta, nx, nr, args.nu, args.ends, args.formulation)
        if row is not None:
            print(json.dumps(row), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
