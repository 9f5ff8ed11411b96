"""Benchmark of the 3D solid model: dofs, wall time per stage, f_n and the error against the exact reference.

For every coupling (``surface``, ``line``), geometry (``unbounded``: R = L, outer free;
``sleeve``: R = 1 cm, outer held laterally; both with sliding matrix ends) and mesh level
(coarse/default/fine) it builds one :class:`~fem_rodmatrix.fem.solid3d.Solid3DModel` (mesh, assembly,
factorisation, condensation: one preparation serves both rod end conditions) and solves eta = 1e5
for pinned and clamped rods. The reference is ``analytic.reference.winkler_spectrum`` with the exact
finite-R foundation (exact for pinned rods with sliding matrix ends, semi-analytic for clamped).

It also compares the two condensation spaces on one mesh (``--ritz``): all rod dofs vs a Ritz basis
of bare-beam modes (right-hand sides, time, f_n error), which is how the default (``rod-dofs``) was
chosen, and the full SLEPc path against the condensed one (``--full``).

Usage::

    .venv/bin/python benchmarks/bench_solid3d.py                      # all couplings, cases, levels
    .venv/bin/python benchmarks/bench_solid3d.py --couplings surface --levels coarse default
    .venv/bin/python benchmarks/bench_solid3d.py --ritz --full --levels default --cases sleeve
    mpirun -n 2 .venv/bin/python benchmarks/bench_solid3d.py --levels coarse --couplings line

Prints one table row per (coupling, case, level, ends) and, with ``--json FILE``, writes all rows.
Timings are wall-clock on this machine (max over ranks); other load on the machine inflates them.
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

CASES = {"unbounded": (0.097, "free"), "sleeve": (0.01, "sleeve")}
ETA = 1e5
N_SHOW = 6


def reference(ends, matrix, outer, n_modes=N_SHOW):
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.config import RodSpec

    spectrum, _ = winkler_spectrum(ETA, ends, RodSpec(), matrix, foundation="exact-finite", outer=outer,
                                   n_modes=n_modes)
    return np.asarray(spectrum.forces, dtype=float)


def run_case(coupling, case_name, level, formulation, comm, full=False, ritz=False, out=print):
    from fem_rodmatrix.config import MatrixSpec
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d
    from fem_rodmatrix.solve.case import BucklingCase

    radius, outer = CASES[case_name]
    matrix = MatrixSpec(radius_m=radius)
    case = BucklingCase(eta=ETA, outer=outer, matrix_ends="sliding", matrix=matrix)
    spec = mesh_spec_3d(level, coupling, matrix)
    t0 = time.perf_counter()
    model = Solid3DModel(case, spec, formulation=formulation, comm=comm)
    prep = time.perf_counter() - t0
    rows = []
    for ends in ("pinned", "clamped"):
        t1 = time.perf_counter()
        res = model.solve(ETA, ends, n_modes=N_SHOW)
        t_solve = time.perf_counter() - t1
        ref = reference(ends, matrix, outer)
        f = np.array([m.f for m in res.modes])
        local = np.array([m.f for m in res.local_modes])
        err_cr = (res.f_cr - ref[0]) / ref[0]
        k4 = min(4, local.size)
        err4 = float(np.max(np.abs(local[:k4] - ref[:k4]) / ref[:k4]))
        row = {"coupling": coupling, "case": case_name, "level": level, "ends": ends,
               "formulation": formulation, "ranks": comm.size, "dofs": model.dofs,
               "rod_elements": model.beam.n_elements,
               "h_rod": float(np.max(np.diff(model.beam.nodes))),
               "timings_s": {k: round(v, 3) for k, v in model.timings.items()},
               "prepare_s": prep, "solve_s": t_solve, "f": f.tolist(), "n": [m.n for m in res.modes],
               "kind": [m.kind for m in res.modes], "f_local": local.tolist(),
               "f_cr": res.f_cr, "delta_f_over_f_cr": res.delta_f_over_f_cr, "critical_n": res.critical_n,
               "f_ref": ref.tolist(), "f_cr_rel_error": err_cr, "f1to4_max_rel_error": err4, "residual_max": res.residual_max,
               "K_over_G": [k.K_over_G for k in res.k_eff[:10]]}
        if full:
            t2 = time.perf_counter()
            rf = model.solve(ETA, ends, n_modes=N_SHOW, method="full")
            row["full_s"] = time.perf_counter() - t2
            ff = np.array([m.f for m in rf.modes])
            k = min(ff.size, f.size)
            row["full_vs_condensed_max_rel"] = float(np.max(np.abs(ff[:k] - f[:k]) / f[:k]))
            row["full_residual_max"] = rf.residual_max
        rows.append(row)
        if comm.rank == 0:
            out(format_row(row))
    if ritz:
        rows.append(ritz_comparison(model, comm, out))
    return rows


def ritz_comparison(model, comm, out=print):
    """Ritz basis of bare-beam modes (m per plane) vs all rod dofs, on the same factorised mesh."""
    from fem_rodmatrix.solve.condensation import Condensation, condensed_buckling_modes
    from fem_rodmatrix.fem.solid3d import ritz_basis

    exact = {}
    for ends in ("pinned", "clamped"):
        q = condensed_buckling_modes(model.s1, model.k_rod, model.k_g, ETA, model.free_rod_dofs(ends), 12)
        exact[ends] = q.f
    t_rod = model.timings["condensation"]
    record = {"ritz": [], "rod_dofs_rhs": model.n_rod_dofs, "rod_dofs_condensation_s": t_rod}
    if comm.rank == 0:
        out(f"  condensation on all rod dofs: {model.n_rod_dofs} rhs, {t_rod:.2f} s (serves both rod ends)")
    for m in (8, 16, 24):
        for ends in ("pinned", "clamped"):
            b = ritz_basis(model.beam, ends, m)
            t0 = time.perf_counter()
            c = Condensation(model.blocks.k_ff, model.blocks.k_fr, model.blocks.k_rr, basis=b)
            dt = time.perf_counter() - t0
            p = condensed_buckling_modes(c.S1, model.k_rod, model.k_g, ETA, None, 12, basis=b)
            err = float(np.max((p.f[:8] - exact[ends][:8]) / exact[ends][:8]))
            rec = {"modes_per_plane": m, "ends": ends, "rhs": b.shape[1], "condensation_s": c.timings["condensation"],
                   "factorisation_s": c.timings["factorisation"], "max_rel_excess_f8": err}
            record["ritz"].append(rec)
            if comm.rank == 0:
                out(f"  ritz {m:2d}/plane {ends:7s}: {b.shape[1]:3d} rhs, condensation {rec['condensation_s']:.2f} s "
                    f"(+ its own factorisation {dt - rec['condensation_s']:.1f} s), max rel excess of f_1..8 "
                    f"{err:.2e}")
            c.ksp.destroy()
    return record


def format_row(r) -> str:
    t = r["timings_s"]
    f = " ".join(f"{x:8.3f}" for x in r["f_local"][:N_SHOW])
    return (f"{r['coupling']:7s} {r['case']:9s} {r['level']:7s} {r['ends']:7s} dofs {r['dofs']:7d} "
            f"h {r['h_rod']:.4f} | mesh {t.get('mesh', 0):6.1f} asm {t.get('assembly', 0):5.1f} "
            f"fact {t.get('factorisation', 0):7.1f} cond {t.get('condensation', 0):6.1f} "
            f"eig {r['solve_s']:5.2f} s | f_cr {r['f_cr']:8.3f} (n={r['critical_n']}) ref {r['f_ref'][0]:8.3f} "
            f"err {r['f_cr_rel_error']:+.2e} max|err f1..4| {r['f1to4_max_rel_error']:.2e} | local f: {f}"
            + (f" | full-cond {r['full_vs_condensed_max_rel']:.1e}" if "full_vs_condensed_max_rel" in r else ""))


def main(argv=None) -> int:
    from mpi4py import MPI

    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--couplings", nargs="+", default=["surface", "line"])
    p.add_argument("--cases", nargs="+", default=["unbounded", "sleeve"], choices=sorted(CASES))
    p.add_argument("--levels", nargs="+", default=["coarse", "default", "fine"])
    p.add_argument("--formulation", default="mixed")
    p.add_argument("--full", action="store_true", help="also solve the full SLEPc pencil and compare")
    p.add_argument("--ritz", action="store_true", help="compare Ritz bases with the rod-dof condensation")
    p.add_argument("--json", metavar="FILE", help="write all rows as JSON")
    args = p.parse_args(argv)
    comm = MPI.COMM_WORLD
    rows = []
    for coupling in args.couplings:
        for case_name in args.cases:
            for level in args.levels:
                rows += run_case(coupling, case_name, level, args.formulation, comm, args.full, args.ritz,
                                 out=lambda s: print(s, flush=True))
    for case_name in args.cases:
        for ends in ("pinned", "clamped"):
            surf = [r for r in rows if r.get("coupling") == "surface" and r.get("case") == case_name
                    and r.get("ends") == ends]
            if comm.rank == 0 and len(surf) >= 2:
                h = np.array([r["h_rod"] for r in surf])
                for key in ("f_cr_rel_error", "f1to4_max_rel_error"):
                    e = np.abs([r[key] for r in surf])
                    order = np.polyfit(np.log(h), np.log(e), 1)[0]
                    print(f"surface, {case_name}, {ends}: observed order of |{key}| in h_rod = {order:.2f} "
                          f"(errors {', '.join(f'{x:.2e}' for x in e)})")
    for case_name in args.cases:
        line = [r for r in rows if r.get("coupling") == "line" and r.get("case") == case_name]
        for ends in ("pinned", "clamped"):
            seq = [r for r in line if r["ends"] == ends]
            if comm.rank == 0 and len(seq) >= 2:
                drift = [(b["f_cr"] - a["f_cr"]) / a["f_cr"] for a, b in zip(seq, seq[1:])]
                print(f"line, {case_name}, {ends}: f_cr drift per refinement "
                      + ", ".join(f"{d:+.1%}" for d in drift) + " (h " + " -> ".join(f"{r['h_rod']:.4f}" for r in seq)
                      + ")")
    if args.json and comm.rank == 0:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
