"""--accuracy: is the delivered error within the request? (issues 14 and 16)

Three parts (the first argument; ``axisym`` when omitted):

* ``axisym``: for the paper's wire (eta 1e4, 1e5, 1e7) and issue 14's fat rod (L/a = 100, eta = 12732),
  pinned and clamped, requests 1e-2, 1e-3, 1e-4: the harmonic mesh and rod theory of
  ``solve.accuracy.choose_harmonic``, solved, against the analytic Timoshenko reference (exact-finite,
  sleeve, sliding ends) on f_1, f_2; the estimate, the mesh, dofs and the wall time beside it
  (``benchmarks/results/accuracy.json``).
* ``calibrate3d``: the 3D model's cross-section error, one mesh parameter at a time (rod elements,
  elements around the hole, radial grading, the far field of the several-rod section mesh), on the
  concentric scene against the exact-finite analytic foundation (Euler-Bernoulli, per mode), at
  eta = 1e4 and 1e5, pinned and clamped, and 1e3 pinned (one preparation serves the five)
  (``benchmarks/results/accuracy3d_calibration.json``; the constants of
  ``solve/accuracy3d.py`` are fitted on it).
* ``scenes3d``: the 3D mesh of ``solve.accuracy3d.choose_3d`` at the requests given (default 1e-2 and
  3e-3), solved, for the concentric rod (exact reference), an offset rod e = R/4 and two rods 10 a
  apart (eta = 1e5, the paper's wire, sleeve R = 1 cm, pinned): delivered error, dofs, wall time and
  peak memory (ru_maxrss of the child process that prepared and solved it)
  (``benchmarks/results/accuracy3d.json``).

Each 3D case runs in its own child process (``one`` with a JSON payload), so its ru_maxrss is its own.

    .venv/bin/python benchmarks/bench_accuracy.py [axisym] [--out FILE]
    .venv/bin/python benchmarks/bench_accuracy.py calibrate3d [--only LABEL ...]
    .venv/bin/python benchmarks/bench_accuracy.py scenes3d [--requests 1e-2,3e-3,1e-3] [--scenes offset,pair]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from benchmarks._common import machine, write_json  # noqa: E402
from fem_rodmatrix.config import MatrixSpec, RodSpec  # noqa: E402
from fem_rodmatrix.solve.case import Geometry  # noqa: E402

RESULTS = REPO / "benchmarks" / "results"
SCENES = {
    "paper wire": (Geometry(outer="sleeve"), (1e4, 1e5, 1e7)),
    "fat rod L/a=100": (Geometry(outer="sleeve", rod=RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1,
                                                             poisson=0.3),
                                 matrix=MatrixSpec(radius_m=0.01, poisson=0.45)), (12732.0,)),
}
REQUESTS = (1e-2, 1e-3, 1e-4)


# -- axisym ---------------------------------------------------------------------------------------------
def run_one(name: str, geometry: Geometry, eta: float, ends: str, rel: float) -> dict:
    from fem_rodmatrix import models
    from fem_rodmatrix.analytic.reference import winkler_spectrum
    from fem_rodmatrix.solve.accuracy import accuracy_warnings, choose_harmonic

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


def main_axisym(argv) -> int:
    p = argparse.ArgumentParser(description="harmonic --accuracy against the analytic Timoshenko references")
    p.add_argument("--out", type=Path, default=RESULTS / "accuracy.json")
    args = p.parse_args(argv)
    rows = [run_one(name, g, eta, ends, rel) for name, (g, etas) in SCENES.items() for eta in etas
            for ends in ("pinned", "clamped") for rel in REQUESTS]
    print(table(rows))
    write_json(args.out, {"machine": machine(), "rows": rows, "table": table(rows)})
    return 0


# -- 3D: one case in a child process ----------------------------------------------------------------------
def child(payload: dict) -> dict:
    """Prepare the 3D model of ``payload`` (matrix fields, MeshSpec fields), solve every (eta, ends) of
    it; modes, dofs, timings and this process's peak RSS."""
    import resource

    from fem_rodmatrix.fem.solid3d import Solid3DModel
    from fem_rodmatrix.mesh import MeshSpec
    from fem_rodmatrix.solve.case import BucklingCase

    matrix = MatrixSpec(**payload["matrix"])
    spec = MeshSpec(**payload["mesh"])
    solves = payload["solves"]
    t0 = time.perf_counter()
    model = Solid3DModel(BucklingCase(eta=solves[0][0], ends=solves[0][1], matrix=matrix), spec)
    prepare_s = time.perf_counter() - t0
    out = {"prepare_s": prepare_s, "solves": []}
    for eta, ends in solves:
        t1 = time.perf_counter()
        result = model.solve(eta, ends, n_modes=payload.get("n_modes", 4))
        mesh = dict(result.mesh)
        out["dofs"] = int(result.dofs)
        out["solves"].append({"eta": eta, "ends": ends, "solve_s": time.perf_counter() - t1,
                              "modes": [{"f": m.f, "n": int(m.n), "plane": m.plane} for m in result.modes],
                              "angles_deg": mesh.get("mode_plane_angles_deg"),
                              "correlations": mesh.get("mode_rod_correlations"), "warnings": list(result.warnings),
                              "residual_max": result.residual_max})
    out["axial_elements"], out["cells"] = mesh["axial_elements"], mesh["cells"]
    out["symmetry"] = mesh.get("symmetry")  # the mirror-symmetry reduction used (None: the full model)
    out["wall_s"] = time.perf_counter() - t0
    out["max_rss_gb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    return out


def run_child(payload: dict, threads: int = 1) -> dict:
    """``child(payload)`` in a fresh process (its own ru_maxrss); OMP_NUM_THREADS = ``threads``."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, __file__, "one", json.dumps(payload)], capture_output=True, text=True,
                          env=env, cwd=REPO)
    if proc.returncode:
        raise RuntimeError(f"child failed ({proc.returncode}): {proc.stderr[-2000:]}")
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["process_wall_s"] = time.perf_counter() - t0
    return out


# -- 3D: calibration series -------------------------------------------------------------------------------
ROD = RodSpec()
RADIUS_M = 0.01
CALIBRATION_SOLVES = [(1e5, "pinned"), (1e5, "clamped"), (1e4, "pinned"), (1e4, "clamped"), (1e3, "pinned")]
#: (label, series, rod elements, elements around the hole, grading, far-field size in m or None: no cap,
#: rod centres or None: the O-grid of one rod)
CALIBRATION_SERIES = (
    *[(f"axial-{n}", "axial", n, 12, 1.5, None, None) for n in (13, 17, 21, 25, 29, 41)],
    *[(f"around-{k}", "around", 17, k, 1.5, None, None) for k in (16, 20, 24)],  # 12: axial-17
    *[(f"grading-{g:g}", "grading", 17, 12, g, None, None) for g in (2.0, 1.7, 1.3, 1.2)],
    *[(f"section-grading-{g:g}", "section", 17, 12, g, None, ((0.0, 0.0),)) for g in (2.0, 1.5, 1.3)],
    ("section-around-16", "section", 17, 16, 1.5, None, ((0.0, 0.0),)),
    ("section-far-3.88mm", "section", 25, 12, 1.5, ROD.length_m / 25, ((0.0, 0.0),)),
)


def calibration_spec(n_axial: int, around: int, grading: float, far_m, length_m: float, radius_m: float) -> dict:
    """MeshSpec fields: ``n_axial`` uniform rod elements (no n_max cap), ``around`` elements around the
    hole, radial ratio ``grading``, far-field cap ``far_m`` (None: the matrix radius, which never binds
    the O-grid's layers at R = 1 cm)."""
    from fem_rodmatrix.mesh import mesh_spec_for_level

    h = length_m / n_axial
    spec = mesh_spec_for_level("default", "surface").with_changes(
        rod_element_size_m=h, far_field_size_m=max(h, far_m if far_m else radius_m), n_max=1,
        elements_per_half_wavelength=1, grading=grading, elements_around_hole=around)
    return spec.as_dict()


def exact_forces_by_order(eta: float, ends: str, n_modes: int = 4) -> list[float]:
    """Exact-finite foundation (Euler-Bernoulli, sleeve, sliding ends), the lowest ``n_modes`` f."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum

    spectrum, _ = winkler_spectrum(eta, ends, ROD, MatrixSpec(radius_m=RADIUS_M), "exact-finite", "sleeve",
                                   n_modes=n_modes)
    return sorted(float(f) for f in spectrum.forces[:n_modes])


def distinct_forces(forces, tol: float = 1e-4) -> list[float]:
    """Sorted f with y/z twins merged (relative split < ``tol``): the section mesh of one centred rod is
    not quarter-turn symmetric, so its pairs come out unmerged, split by ~1e-5."""
    out = []
    for f in sorted(forces):
        if not out or f > out[-1] * (1.0 + tol):
            out.append(f)
    return out


def calibration_row(entry) -> dict:
    label, series, n_axial, around, grading, far_m, centres = entry
    matrix = {"radius_m": RADIUS_M} | ({"rod_positions_m": [list(c) for c in centres]} if centres else {})
    mesh = calibration_spec(n_axial, around, grading, far_m, ROD.length_m, RADIUS_M)
    from fem_rodmatrix.mesh import MeshSpec, resolve_sizes

    sizes = resolve_sizes(ROD, MatrixSpec(**matrix), MeshSpec(**mesh), warn=False)
    out = run_child({"matrix": matrix, "mesh": mesh, "solves": CALIBRATION_SOLVES, "n_modes": 4})
    for s in out["solves"]:
        exact = exact_forces_by_order(s["eta"], s["ends"])
        f = distinct_forces([m["f"] for m in s["modes"]])[:4]
        s["exact"], s["rel_errors"] = exact, [fk / ek - 1.0 for fk, ek in zip(f, exact)]
    return {"label": label, "series": series, "n_axial": n_axial, "around": around, "grading": grading,
            "far_field_size_m": mesh["far_field_size_m"], "rod_positions_m": matrix.get("rod_positions_m"),
            "radial_layers": sizes.radial_layers, "grading_used": sizes.grading, "first_layer": sizes.first_layer,
            "mesh": mesh, "machine": machine(), **out}


def main_calibrate3d(argv) -> int:
    p = argparse.ArgumentParser(description="3D cross-section error, one mesh parameter at a time")
    p.add_argument("--only", nargs="*", help="labels to run (default: all not yet in the result file)")
    p.add_argument("--out", type=Path, default=RESULTS / "accuracy3d_calibration.json")
    args = p.parse_args(argv)
    done = json.loads(args.out.read_text())["rows"] if args.out.exists() else []
    have = {r["label"] for r in done}
    todo = [e for e in CALIBRATION_SERIES if (e[0] in args.only if args.only else e[0] not in have)]
    for entry in todo:
        row = calibration_row(entry)
        done = [r for r in done if r["label"] != row["label"]] + [row]
        write_json(args.out, {"rows": done})  # after each case: an interrupted run keeps what it measured
        errs = {f"{s['eta']:g}/{s['ends']}": [f"{e:+.2e}" for e in s["rel_errors"][:2]] for s in row["solves"]}
        print(f"{row['label']}: dofs {row['dofs']}, n_r {row['radial_layers']}, q {row['grading_used']:.3f}, "
              f"{row['wall_s']:.0f} s, {row['max_rss_gb']:.2f} GB, load {row['machine']['loadavg']}: {errs}", flush=True)
    return 0


# -- 3D: delivered error at a request ----------------------------------------------------------------------
A_M = ROD.radius_m
ETA_3D = 1e5
#: scene -> (its matrix fields, the matrix fields of its concentric twin on the same mesh kind)
SCENES_3D = {
    "concentric": ({}, None),
    "offset e=R/4": ({"rod_offset_m": RADIUS_M / 4}, {}),
    "pair 10a": ({"rod_positions_m": [[-5 * A_M, 0.0], [5 * A_M, 0.0]]}, {"rod_positions_m": [[0.0, 0.0]]}),
}


def scene_case(fields: dict, rel: float, threads: int) -> dict:
    """The mesh choose_3d picks for the scene at ``rel``, solved in a child process (pinned, eta 1e5)."""
    from fem_rodmatrix.solve.accuracy3d import choose_3d

    matrix = {"radius_m": RADIUS_M, **fields}
    t0 = time.perf_counter()
    choice = choose_3d(Geometry(outer="sleeve", matrix=MatrixSpec(**matrix)), ETA_3D, "pinned", rel)
    choose_s = time.perf_counter() - t0
    out = run_child({"matrix": matrix, "mesh": choice.mesh_spec.as_dict(), "solves": [(ETA_3D, "pinned")],
                     "n_modes": 4}, threads)
    solve = out.pop("solves")[0]
    return {"choice": choice.as_dict(), "choose_s": choose_s, **out, **solve}


def delivered(rows: dict, exact: list[float]) -> None:
    """Each row's delivered error on f_1, f_2 against its reference: the exact foundation (concentric), or
    the finest request's result corrected by its concentric twin's error on the same mesh
    (f_ref = f_scene(finest) f_exact,cr / f_twin,cr(finest)); the reference's own uncertainty is the change
    of that corrected value between the two finest requests."""
    for name, by_rel in rows.items():
        rels = sorted(by_rel)
        if SCENES_3D[name][1] is None:
            ref, unc = exact[:2], 0.0
        else:
            corrected = {r: [m["f"] * exact[0] / by_rel[r]["twin"]["modes"][0]["f"] for m in by_rel[r]["modes"][:2]]
                         for r in rels}
            ref = corrected[rels[0]]
            unc = (max(abs(a / b - 1) for a, b in zip(corrected[rels[1]], ref)) if len(rels) > 1 else float("nan"))
        for r in rels:
            row = by_rel[r]
            f = [m["f"] for m in row["modes"][:2]]
            row["reference"], row["reference_uncertainty"] = ref, unc
            # the finest request is its own reference: nothing delivered is measured there
            row["delivered"] = (max(abs(a / b - 1) for a, b in zip(f, ref)) if r != rels[0] or "twin" not in row
                                else float("nan"))
            if "twin" in row:  # the same mesh's error where the exact answer is known
                twin = distinct_forces([m["f"] for m in row["twin"]["modes"]])[:2]
                row["twin_error"] = max(abs(f / e - 1) for f, e in zip(twin, exact))


def scenes_table(rows: dict) -> str:
    lines = ["| scene | request | mesh (rod el. x around x radial, q) | estimate | delivered | ref. unc. | "
             "twin's error | dofs | section | wall (s) | peak RSS (GB) | load |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, by_rel in rows.items():
        for r in sorted(by_rel, reverse=True):
            row, c = by_rel[r], by_rel[r]["choice"]
            lines.append(f"| {name} | {r:g} | {c['n_axial']} x {c['elements_around_hole']} x {c['radial_layers']}, "
                         f"{c['grading']:.3g} | {c['estimate']:.2g} | {row['delivered']:.2g} | "
                         f"{row['reference_uncertainty']:.1g} | {row.get('twin_error', float('nan')):.2g} | {row['dofs']} | {(row.get('symmetry') or {}).get('section', 'full')} | {row['process_wall_s']:.0f} | "
                         f"{row['max_rss_gb']:.2f} | {row['machine']['loadavg'][0]:.2f} |")
    return "\n".join(lines)


def main_scenes3d(argv) -> int:
    p = argparse.ArgumentParser(description="3D --accuracy: delivered error, dofs, time and memory")
    p.add_argument("--requests", default="1e-2,3e-3")
    p.add_argument("--scenes", default=",".join(SCENES_3D))
    p.add_argument("--threads", type=int, default=1, help="OMP_NUM_THREADS of each child")
    p.add_argument("--out", type=Path, default=RESULTS / "accuracy3d.json")
    args = p.parse_args(argv)
    requests = sorted((float(r) for r in args.requests.split(",")), reverse=True)
    rows = {}
    for name in args.scenes.split(","):
        fields, twin = SCENES_3D[name]
        rows[name] = {}
        for rel in requests:
            row = scene_case(fields, rel, args.threads)
            row["machine"] = machine()
            if twin is not None:
                row["twin"] = scene_case(twin, rel, args.threads)
            rows[name][rel] = row
            print(f"{name} {rel:g}: {row['choice']} dofs {row['dofs']} {row['process_wall_s']:.0f} s "
                  f"{row['max_rss_gb']:.2f} GB f {[m['f'] for m in row['modes'][:2]]} load {row['machine']['loadavg']}",
                  flush=True)
    delivered(rows, exact_forces_by_order(ETA_3D, "pinned"))
    print(scenes_table(rows))
    write_json(args.out, {"machine": machine(), "threads": args.threads, "eta": ETA_3D, "ends": "pinned",
                          "rows": {n: {f"{r:g}": v for r, v in b.items()} for n, b in rows.items()},
                          "table": scenes_table(rows)})
    return 0


def main() -> int:
    argv = sys.argv[1:]
    if argv and argv[0] == "one":
        print(json.dumps(child(json.loads(argv[1])), default=float))
        return 0
    if argv and argv[0] == "calibrate3d":
        return main_calibrate3d(argv[1:])
    if argv and argv[0] == "scenes3d":
        return main_scenes3d(argv[1:])
    return main_axisym(argv[1:] if argv and argv[0] == "axisym" else argv)


if __name__ == "__main__":
    raise SystemExit(main())
