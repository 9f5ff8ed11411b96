"""A rod shorter than the matrix (issue 16, fem.axisym_short): critical applied strain, transfer
efficiency and peak force against the rod's length in one matrix, the mesh convergence of eps_cr, and
the 1D Galerkin cross-check (analytic.shear_lag: a free-ended rod on the exact-finite Winkler
foundation at the critical wavenumber under the FE's N(x), and under Nairn's two-phase N(x)).

Scene: a matrix cylinder 0.15 m long, R = 1 cm, nu_m = 0.45, sleeve, sliding platens; a centred rod
(E_r = 1 GPa, a = 1 mm, nu_r = 0.3) of length 0.15 m (spanning, pinned on the platens) down to 0.05 m;
E_m = 1 MPa unless --matrix-modulus-pa.

    .venv/bin/python benchmarks/bench_short_rod.py [--lengths 0.15 0.1 0.05] [--refine 1 2 4] [--paper-rod]
                                                   [--out FILE]

Writes benchmarks/results/short_rod.json (rows, mesh series, cross-check, machine with load average).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks._common import machine, observed_order, write_json  # noqa: E402
from fem_rodmatrix.analytic.shear_lag import galerkin_buckling_strain, two_phase, winkler_modulus  # noqa: E402
from fem_rodmatrix.config import MatrixSpec, RodPlacement, RodSpec  # noqa: E402
from fem_rodmatrix.fem.axisym_short import ShortRodHarmonic, ShortRodMesh  # noqa: E402
from fem_rodmatrix.solve.case import Geometry  # noqa: E402

MATRIX_LENGTH_M, RADIUS_M, MATRIX_RADIUS_M, NU_M = 0.15, 1e-3, 0.01, 0.45
BASE = dict(n_x=25, n_rod=2, n_r=6)


def scene(rod_length_m: float, matrix_modulus_pa: float) -> tuple[Geometry, float]:
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=RADIUS_M, length_m=rod_length_m, poisson=0.3)
    g = Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec(radius_m=MATRIX_RADIUS_M,
                                                                                    poisson=NU_M))
    return g, matrix_modulus_pa * rod_length_m ** 4 / rod.bending_stiffness_nm2


def solve(rod_length_m: float, modulus: float, k: int) -> tuple[ShortRodHarmonic, object, float]:
    g, eta = scene(rod_length_m, modulus)
    a = RADIUS_M / rod_length_m
    side = 0.5 * (MATRIX_LENGTH_M - rod_length_m) / rod_length_m
    mesh = ShortRodMesh.graded(a, **BASE).refined(k, side, side)
    t0 = time.perf_counter()
    model = ShortRodHarmonic(g, RodPlacement(matrix_length_m=MATRIX_LENGTH_M), mesh)
    result = model.result(eta, "pinned", 2)
    return model, result, time.perf_counter() - t0


def row(rod_length_m: float, modulus: float, k: int) -> dict:
    model, r, wall = solve(rod_length_m, modulus, k)
    return {"rod_length_m": rod_length_m, "refine": k, "eta": r.buckling.eta, "dofs": r.buckling.dofs,
            "critical_strain": r.critical_strain, "transfer_efficiency": r.transfer_efficiency,
            "f_peak": r.f_peak, "f_applied_strain": r.f_applied, "critical_n": r.buckling.critical_n,
            "peak_force_n": r.short_rod_fields()["peak_force_n"], "ends": r.buckling.ends,
            "residual": r.buckling.residual_max, "static_residual": r.static.residual, "wall_s": wall}


def cross_check(rod_length_m: float, modulus: float, k: int) -> dict:
    """eps_cr of the FE against the Galerkin beam under the FE's N(x) and under Nairn's N(x)."""
    model, r, _ = solve(rod_length_m, modulus, k)
    a, big_r, eta = model.a, model.geometry.r_over_l, r.buckling.eta
    qs = np.linspace(1.0, 400.0, 800)
    lam = [q * q + winkler_modulus(q, a, big_r, eta, NU_M) / (q * q) for q in qs]
    q = float(qs[int(np.argmin(lam))])
    k_q = winkler_modulus(q, a, big_r, eta, NU_M)
    x0 = model.rod_span[0]
    fe = galerkin_buckling_strain(lambda x: np.interp(x, r.static.x - x0, r.static.force), 1.0, k_q)[0]
    shear_lag = two_phase(model.rod_modulus, 0.3, a, eta, NU_M, big_r, 0.0, 1.0, model.matrix_length, "sleeve")
    nairn = galerkin_buckling_strain(shear_lag.force, 1.0, k_q)[0]
    return {"rod_length_m": rod_length_m, "q_critical": q, "winkler_k": k_q, "fe": r.critical_strain,
            "galerkin_fe_force": float(fe), "galerkin_nairn_force": float(nairn),
            "nairn_efficiency": shear_lag.peak / (model.rod_modulus * np.pi * a * a),
            "fe_efficiency": r.transfer_efficiency}


def paper_rod(matrix_modulus_pa: float, matrix_over_rod: float, n_x: int) -> dict:
    """The paper's rod (RodSpec defaults: 59 GPa, a = 101.5 um, L = 9.7 cm) in its matrix (R = 1 cm,
    nu_m = 0.495, sleeve, sliding platens), spanning it or centred in one matrix_over_rod times longer."""
    rod = RodSpec()
    g = Geometry(outer="sleeve", matrix_ends="sliding", rod=rod, matrix=MatrixSpec())
    eta = matrix_modulus_pa * rod.length_m ** 4 / rod.bending_stiffness_nm2
    a = rod.radius_m / rod.length_m
    mesh = ShortRodMesh.graded(a, n_x, 4, 24) if matrix_over_rod > 1 else ShortRodMesh(n_x=n_x, n_rod=4, n_r=24)
    t0 = time.perf_counter()
    model = ShortRodHarmonic(g, RodPlacement(matrix_length_m=matrix_over_rod * rod.length_m), mesh)
    r = model.result(eta, "pinned", 2)
    return {"matrix_modulus_pa": matrix_modulus_pa, "matrix_over_rod": matrix_over_rod, "n_x": n_x, "eta": eta,
            "critical_strain": r.critical_strain, "transfer_efficiency": r.transfer_efficiency,
            "peak_force_n": r.short_rod_fields()["peak_force_n"], "f_peak": r.f_peak,
            "critical_n": r.buckling.critical_n, "surface_shear_strain": r.surface_shear_strain,
            "dofs": r.buckling.dofs, "wall_s": time.perf_counter() - t0}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--lengths", type=float, nargs="+", default=[0.15, 0.12, 0.10, 0.075, 0.05])
    p.add_argument("--refine", type=int, nargs="+", default=[1, 2, 4])
    p.add_argument("--matrix-modulus-pa", type=float, default=1e6)
    p.add_argument("--paper-rod", action="store_true", help="also the paper's rod at E_m = 0.1 and 10 MPa "
                   "(spanning and in a matrix 1.5 L long; ~3 min)")
    p.add_argument("--out", type=Path, default=REPO / "benchmarks" / "results" / "short_rod.json")
    args = p.parse_args(argv)
    e_m = args.matrix_modulus_pa
    rows = [row(length, e_m, 2) for length in args.lengths]
    series = [row(0.10, e_m, k) for k in args.refine]
    eps = np.array([s["critical_strain"] for s in series])
    order = observed_order([1.0, 0.5], [eps[0] - eps[1], eps[1] - eps[2]]) if eps.size >= 3 else None
    checks = [cross_check(length, e_m, 2) for length in (0.10, 0.05)]
    for r in rows:
        print(f"l = {r['rod_length_m']:.3f} m: eps_cr = {r['critical_strain']:.4g}, efficiency "
              f"{r['transfer_efficiency']:.3f}, f_peak {r['f_peak']:.4g}, N_max {r['peak_force_n']:.4g} N, "
              f"{r['dofs']} dofs, {r['wall_s']:.1f} s")
    print("mesh series eps_cr:", eps.tolist(), "observed order", order)
    for c in checks:
        print(c)
    paper = [paper_rod(e, m, n) for e, n in ((1e5, 100), (1e7, 250)) for m in (1.0, 1.5)] if args.paper_rod else []
    for r in paper:
        print(r)
    write_json(args.out, {"machine": machine(), "matrix_modulus_pa": e_m, "rows": rows, "mesh_series": series,
                          "observed_order": order, "cross_check": checks, "paper_rod": paper})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
