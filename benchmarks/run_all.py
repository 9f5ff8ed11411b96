"""Run every benchmark (``make bench``), store their JSON in ``benchmarks/results/`` and write
``docs/benchmarks.md`` (tables, targets met or not, the commands) and ``docs/error_vs_time.png``.

Each benchmark runs as its own process (the 3D ones take minutes on this 2-core machine; other jobs
share it, so the load average is recorded before and after each):

* ``bench_axisym.py``  harmonic model, refinement series at eta = 1e5 (pinned, clamped; sleeve, unbounded)
* ``bench_solid3d.py`` 3D model (surface and line coupling, mesh levels), the 3D engineer's script
* ``bench_sweep_reuse.py`` naive (full SLEPc per eta) vs condensed reuse sweeps, axisym and 3D coarse
* ``bench_mpi.py``     3D model on 1 and 2 ranks
* ``bench_sweep_ranks.py`` a study of 8 harmonic cases swept serially and spread over 2 ranks
* ``bench_memory.py``  peak RSS per model and mesh level (child processes)
* whole-process timings of ``fem-rodmatrix buckle`` (median of ``--process-runs`` runs), the
  harmonic model at the mesh that reaches 0.1 % against the 3D model at the mesh that reaches 1 %

Usage::

    .venv/bin/python benchmarks/run_all.py             # default set (~20 min on this machine when idle)
    .venv/bin/python benchmarks/run_all.py --full      # + the 3D unbounded case (R = L; much longer)
    .venv/bin/python benchmarks/run_all.py --report-only   # rebuild docs/ from benchmarks/results/*.json
    .venv/bin/python benchmarks/run_all.py --only axisym sweep_reuse
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _common import REPO, RESULTS, machine, write_json  # noqa: E402

PY = sys.executable
DOCS = REPO / "docs"
BENCH = REPO / "benchmarks"
CLI = [PY, "-m", "fem_rodmatrix.cli"]


def benchmarks(full: bool) -> dict:
    """name -> argv (relative to the repository), JSON file."""
    solid_levels = ["coarse", "default", "fine"]
    solid_cases = ["sleeve", "unbounded"] if full else ["sleeve"]
    memory_levels = ["coarse", "default", "fine"]
    return {
        "axisym": ["benchmarks/bench_axisym.py"],
        "solid3d_surface": ["benchmarks/bench_solid3d.py", "--couplings", "surface", "--cases", *solid_cases,
                            "--levels", *solid_levels],
        "solid3d_line": ["benchmarks/bench_solid3d.py", "--couplings", "line", "--cases", *solid_cases,
                         "--levels", "coarse", "default", "fine"],
        "sweep_reuse": ["benchmarks/bench_sweep_reuse.py"],
        "mpi": ["benchmarks/bench_mpi.py"],
        "sweep_ranks": ["benchmarks/bench_sweep_ranks.py"],
        "memory": ["benchmarks/bench_memory.py", "--levels", *memory_levels],
        "factorize": ["benchmarks/bench_factorize.py"],
        "symmetry": ["benchmarks/bench_symmetry.py", "--levels", "default", "--modes", "full", "reduced",
                     "reduced-both"],
    }


#: whole-process timings: (label, argv after ``fem-rodmatrix``)
PROCESS_RUNS = {
    "axisym 24x8 (0.1 %)": ["buckle", "--model", "axisym", "--eta", "1e5", "--n-x", "24", "--n-r", "8", "--json"],
    "axisym default": ["buckle", "--model", "axisym", "--eta", "1e5", "--level", "default", "--json"],
    "3d surface coarse (1 %)": ["buckle", "--model", "3d", "--eta", "1e5", "--level", "coarse", "--json"],
}


def run_benchmark(name, argv) -> dict:
    out = RESULTS / f"{name}.json"
    cmd = [PY, *argv, "--json", str(out)]
    print(f"== {name}: {' '.join(argv)}", flush=True)
    before = machine()
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=REPO, env=dict(os.environ, OMP_NUM_THREADS="1"), text=True,
                          stdout=sys.stdout, stderr=subprocess.PIPE)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        print(proc.stderr[-4000:], file=sys.stderr)
        raise SystemExit(f"{name} failed (exit {proc.returncode})")
    meta = {"command": ".venv/bin/python " + " ".join(argv), "wall_s": wall, "machine_before": before,
            "machine_after": machine()}
    write_json(RESULTS / f"{name}.meta.json", meta)
    return meta


def process_timings(runs: int) -> dict:
    """Median wall time of whole ``fem-rodmatrix buckle`` processes (imports, JIT cache, mesh cache)."""
    rows = {}
    for label, argv in PROCESS_RUNS.items():
        walls, data = [], None
        subprocess.run(CLI + argv, cwd=REPO, capture_output=True, text=True)  # warm-up (JIT, mesh cache)
        for _ in range(runs):
            t0 = time.perf_counter()
            proc = subprocess.run(CLI + argv, cwd=REPO, capture_output=True, text=True,
                                  env=dict(os.environ, OMP_NUM_THREADS="1"))
            walls.append(time.perf_counter() - t0)
            if proc.returncode != 0:
                raise SystemExit(f"{label} failed: {proc.stderr[-2000:]}")
            data = json.loads(proc.stdout)
        walls.sort()
        rows[label] = {"command": "fem-rodmatrix " + " ".join(argv), "walls_s": walls,
                       "median_s": walls[len(walls) // 2], "f_cr": data["f_cr"], "dofs": data["dofs"],
                       "loadavg": os.getloadavg()}
        print(f"   {label}: median {rows[label]['median_s']:.2f} s of {walls}", flush=True)
    return rows


# ----------------------------------------------------------------------------------------- report
def _load(name):
    path = RESULTS / f"{name}.json"
    meta = RESULTS / f"{name}.meta.json"
    if not path.exists():
        return None, None
    return json.loads(path.read_text()), (json.loads(meta.read_text()) if meta.exists() else {})


def _fmt(x, spec=".3g"):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return format(x, spec)


def _table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def _load_note(meta) -> str:
    if not meta:
        return ""
    b, a = meta.get("machine_before", {}), meta.get("machine_after", {})
    return (f"Command: `{meta.get('command', '')}` ({meta.get('wall_s', 0):.0f} s). Load average (1/5/15 min) "
            f"before {b.get('loadavg')}, after {a.get('loadavg')} on {b.get('cpus')} cores.")


def solid_rows(data):
    return [r for r in (data or []) if isinstance(r, dict) and "dofs" in r]


def cheapest(rows, tol, key="total_s"):
    ok = [r for r in rows if abs(r["f_cr_rel_error"]) <= tol]
    return min(ok, key=lambda r: r[key]) if ok else None


def make_plot(ax_rows, solid, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.0))
    series = {}
    for r in ax_rows:
        series.setdefault((f"axisym {r['case']}", r["ends"]), []).append((r["total_s"], abs(r["f_cr_rel_error"])))
    for r in solid:
        t = r["prepare_s"] + r["solve_s"]
        series.setdefault((f"3d {r['coupling']} {r['case']}", r["ends"]), []).append((t, abs(r["f_cr_rel_error"])))
    styles = {"axisym": "-o", "3d surface": "-s", "3d line": "--^"}
    for (name, ends), pts in sorted(series.items()):
        pts.sort()
        style = next(v for k, v in styles.items() if name.startswith(k))
        ax.loglog([p[0] for p in pts], [max(p[1], 1e-9) for p in pts], style, ms=5,
                  label=f"{name}, {ends}", alpha=0.9 if ends == "pinned" else 0.6)
    for level, text in ((1e-3, "0.1 %"), (1e-2, "1 %")):
        ax.axhline(level, color="grey", lw=0.8, ls=":")
        ax.text(ax.get_xlim()[0] * 1.05, level * 1.1, text, color="grey", fontsize=8)
    ax.set_xlabel("wall time: preparation (mesh, assembly, factorisation, condensation) + eigensolve [s]")
    ax.set_ylabel("|f_cr - f_cr,exact| / f_cr,exact at eta = 1e5")
    ax.set_title("Error vs wall time (this machine, shared; eta = 1e5, sliding matrix ends)")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


_INTRO = (
    "Measured on this machine: 2 cores and 24 GB, **shared with other engineers' jobs**: the load "
    "average is quoted with every table. Times depend strongly on it: a first full run at load "
    "averages of 3-5 (other jobs' factorisations on both cores) took 2-8x longer than the tables below "
    "(3D coarse factorisation 25-43 s instead of 4-5 s, the harmonic 192 x 64 mesh 62 s instead of "
    "9 s), and the ratios moved with them (the 3D factorisation suffers most: harmonic/3D time to "
    "accuracy 0.3 % loaded, 1 % quiet). Rebuild everything with `make bench` "
    "(`.venv/bin/python benchmarks/run_all.py`), or this page alone from the stored JSON in "
    "`benchmarks/results/` with `.venv/bin/python benchmarks/run_all.py --report-only`. All runs use "
    "`OMP_NUM_THREADS=1`. Errors are against the exact sliding-end reference "
    "`winkler_spectrum(eta, ends, rod, matrix, 'exact-finite', outer, 'per-mode')` "
    "(exact for pinned rods, semi-analytic rod Galerkin + sine-diagonal foundation for clamped ones).")


def _section_head(title, meta, text) -> list[str]:
    """``## title``, the command/load note of ``meta`` and one explanatory paragraph."""
    return [f"## {title}", "", _load_note(meta), "", text, ""]


def _axisym_section(ax, ax_meta) -> list[str]:
    """Refinement table of the harmonic model and its observed order."""
    lines = _section_head(
        "Harmonic (axisym) model: refinement series at eta = 1e5", ax_meta,
        "Mixed P2/P1 on the graded meridian mesh, (n_x, n_r) = (24, 8) * 2^k. Stage times in seconds "
        "(medians of 3 preparations for k <= 2, one for k = 3); `eigen` = one `solve` (dense "
        "eigenproblem on the rod dofs + participation + labels); `total` = preparation + eigen.")
    rows = []
    for r in ax["rows"]:
        s = r["stages_s"]
        rows.append([r["case"], r["ends"], f"{r['n_x']} x {r['n_r']}", r["dofs"], _fmt(s["mesh"], ".2f"),
                     _fmt(s["assembly"], ".2f"), _fmt(s["constraints"], ".2f"), _fmt(s["factorisation"], ".2f"),
                     _fmt(s["condensation"], ".2f"), _fmt(r["eigen_s"], ".2f"), _fmt(r["total_s"], ".2f"),
                     _fmt(r["f_cr"], ".6f"), r["critical_n"], _fmt(r["f_ref"], ".6f"),
                     _fmt(r["f_cr_rel_error"], "+.2e")])
    lines += _table(["case", "ends", "n_x x n_r", "dofs", "mesh", "assembly", "constraints", "factorisation",
                     "condensation", "eigen", "total", "f_cr", "n_cr", "f_cr exact", "rel. error"], rows)
    lines += ["", "Observed order of f_cr in h (slope of log|error| vs log h over the series): "
              + ", ".join(f"{k} {_fmt(v, '.2f')}" for k, v in ax["observed_order"].items()) + ".", ""]
    return lines


def _series(rows_3d):
    """(case, ends, rows) for every case/ends pair of the 3D rows with at least two mesh levels."""
    for case in sorted({r["case"] for r in rows_3d}):
        for ends in ("pinned", "clamped"):
            seq = [r for r in rows_3d if r["case"] == case and r["ends"] == ends]
            if len(seq) >= 2:
                yield case, ends, seq


def _surface_order_lines(rows_3d) -> list[str]:
    """Observed order p of |error| ~ h^p per series; a sign change is flagged (p is then not asymptotic)."""
    from _common import observed_order

    lines = []
    for case, ends, seq in _series(rows_3d):
        o = observed_order([r["h_rod"] for r in seq], [r["f_cr_rel_error"] for r in seq])
        signs = {math.copysign(1, r["f_cr_rel_error"]) for r in seq}
        note = ""
        if len(signs) > 1:
            tail = seq[-2:]
            o2 = observed_order([r["h_rod"] for r in tail], [r["f_cr_rel_error"] for r in tail])
            note = (" — the error changes sign, so this slope from |error| is not an asymptotic "
                    f"order; over the last two levels (same sign) {o2:.2f} (the levels also change "
                    "the cross-section mesh, not only the axial size)")
        lines.append(f"\nObserved order, {case} {ends}: {o:.2f} (errors "
                     + ", ".join(_fmt(r["f_cr_rel_error"], "+.2e") for r in seq) + f"){note}.")
    return lines


def _line_drift_lines(rows_3d) -> list[str]:
    """Relative drift (f_{k+1} - f_k) / f_k of f_cr between successive levels (line coupling)."""
    lines = []
    for case, ends, seq in _series(rows_3d):
        drift = [(b["f_cr"] - a["f_cr"]) / a["f_cr"] for a, b in zip(seq, seq[1:])]
        lines.append(f"\nDrift of f_cr per halving of the element size at the line, {case} {ends}: "
                     + ", ".join(f"{d:+.1%}" for d in drift) + " (the line force is log-singular: "
                     "no convergence, by design of that coupling).")
    return lines


def _solid_section(rows_3d, meta) -> list[str]:
    """Table of one 3D coupling's mesh levels, then its convergence (surface) or drift (line)."""
    coupling = rows_3d[0]["coupling"]
    lines = _section_head(
        f"3D model, `{coupling}` coupling, eta = 1e5", meta,
        "From `benchmarks/bench_solid3d.py` (one preparation per mesh serves both rod ends); stage times "
        "in seconds (max over ranks), `eigen` = one condensed solve.")
    rows = []
    for r in rows_3d:
        t = r["timings_s"]
        rows.append([r["case"], r["level"], r["ends"], r["dofs"], r["rod_elements"], _fmt(t.get("mesh"), ".2f"),
                     _fmt(t.get("assembly"), ".2f"), _fmt(t.get("factorisation"), ".1f"),
                     _fmt(t.get("condensation"), ".1f"), _fmt(r["solve_s"], ".2f"),
                     _fmt(r["prepare_s"] + r["solve_s"], ".1f"), _fmt(r["f_cr"], ".4f"), r["critical_n"],
                     _fmt(r["f_ref"][0], ".4f"), _fmt(r["f_cr_rel_error"], "+.2e")])
    lines += _table(["case", "level", "ends", "dofs", "rod elements", "mesh", "assembly", "factorisation",
                     "condensation", "eigen", "total", "f_cr", "n_cr", "f_cr exact", "rel. error"], rows)
    lines += _surface_order_lines(rows_3d) if coupling == "surface" else _line_drift_lines(rows_3d)
    lines.append("")
    return lines


def _time_to_accuracy_section(ax_rows, solid, targets) -> list[str]:
    """Cheapest harmonic mesh to 0.1 % against the cheapest 3D surface level to 1 % (sleeve, in-process)."""
    lines = ["## Time to accuracy: harmonic model to 0.1 % vs 3D model to 1 %", ""]
    rows = []
    for ends in ("pinned", "clamped"):
        h = cheapest([r for r in ax_rows if r["case"] == "sleeve" and r["ends"] == ends], 1e-3)
        s3 = [dict(r, total_s=r["prepare_s"] + r["solve_s"]) for r in solid
              if r["coupling"] == "surface" and r["case"] == "sleeve" and r["ends"] == ends]
        d = cheapest(s3, 1e-2)
        if h and d:
            ratio = h["total_s"] / d["total_s"]
            met = ratio <= 0.05
            targets.append((f"harmonic 0.1 % in <= 5 % of the 3D time to 1 % ({ends}, sleeve, in-process)",
                            met, f"{ratio:.1%}"))
            rows.append([ends, f"{h['n_x']} x {h['n_r']}", _fmt(h["f_cr_rel_error"], "+.1e"),
                         _fmt(h["total_s"], ".2f"), d["level"], _fmt(d["f_cr_rel_error"], "+.1e"),
                         _fmt(d["total_s"], ".1f"), f"{ratio:.2%}", "met" if met else "NOT met"])
    lines += ["In-process wall times (preparation + one solve; mesh from the cache for 3D; form compilation "
              "cached): the cheapest mesh of each series that reaches the accuracy (R = 1 cm, sleeve, "
              "sliding ends, eta = 1e5).", ""]
    lines += _table(["ends", "axisym mesh", "axisym error", "axisym s", "3D level", "3D error", "3D s",
                     "ratio", "target <= 5 %"], rows)
    lines.append("")
    return lines


def _process_section(process, targets) -> list[str]:
    """Whole-process ``fem-rodmatrix buckle`` timings and their harmonic/3D ratio."""
    lines = ["Whole processes (`fem-rodmatrix buckle ... --json`, pinned, sleeve, eta = 1e5; median of "
             f"{len(next(iter(process.values()))['walls_s'])} runs after a warm-up; includes Python start, "
             "imports of dolfinx/PETSc/SLEPc, about 1 s of each run):", ""]
    rows = [[k, f"`{v['command']}`", v["dofs"], _fmt(v["f_cr"], ".5f"), _fmt(v["median_s"], ".2f"),
             " / ".join(_fmt(w, ".2f") for w in v["walls_s"]), [round(x, 2) for x in v["loadavg"]]]
            for k, v in process.items()]
    lines += _table(["run", "command", "dofs", "f_cr", "median s", "all runs s", "load avg"], rows)
    a = process.get("axisym 24x8 (0.1 %)")
    d = process.get("3d surface coarse (1 %)")
    if a and d:
        ratio = a["median_s"] / d["median_s"]
        targets.append(("harmonic 0.1 % in <= 5 % of the 3D time to 1 % (whole processes)", ratio <= 0.05,
                        f"{ratio:.1%}"))
        lines += ["", f"Whole-process ratio: {ratio:.1%} (most of the harmonic process is the Python and "
                  "dolfinx start-up)."]
    lines.append("")
    return lines


def _sweep_row(r, targets) -> list:
    """One table row of the sweep-reuse benchmark; its two targets go to ``targets``."""
    targets.append((f"sweep reuse >= 20x less time per point ({r['model']} {r['level']})",
                    r["speedup_per_point"] >= 20, f"x{r['speedup_per_point']:.1f} (core alone "
                    f"x{r['core_speedup_per_point']:.0f})"))
    targets.append((f"50-point sweep <= 1.5 x one single-eta solve ({r['model']} {r['level']})",
                    r["sweep_over_single"] <= 1.5, f"{r['sweep_over_single']:.2f} (core alone "
                    f"{r['core_sweep_over_single']:.2f})"))
    return [r["model"], r["level"], r["dofs"], _fmt(r["naive_prepare_s"], ".2f"),
            _fmt(r["naive_per_point_s"], ".3f"), _fmt(r["reuse_prepare_s"], ".2f"),
            _fmt(r["reuse_per_point_s"], ".4f"), _fmt(r["reuse_total_s"], ".2f"),
            _fmt(r["single_solve_s"], ".2f"), f"{r['speedup_per_point']:.1f}",
            f"{r['sweep_over_single']:.2f}", _fmt(r["reuse_core_per_point_s"] * 1e3, ".1f"),
            f"{r['core_speedup_per_point']:.0f}", f"{r['core_sweep_over_single']:.2f}",
            _fmt(r["naive_vs_reuse_max_rel"], ".1e")]


def _sweep_breakdown_lines(sweep_rows) -> list[str]:
    """Per-point cProfile breakdown of the reuse sweeps (empty if none was recorded)."""
    parts = [r for r in sweep_rows if r.get("reuse_breakdown_ms")]
    if not parts:
        return []
    keys = list(parts[0]["reuse_breakdown_ms"])
    lines = ["", "Where a reuse point goes (ms per point, cumulative, cProfile over 20 points; the parts "
             "overlap where one calls another):", ""]
    lines += _table(["model"] + keys, [[r["model"]] + [_fmt(r["reuse_breakdown_ms"][k], ".1f") for k in keys]
                                       for r in parts])
    lines += ["", "The dense eigenproblem is most of a point. Until 2026-12-14 the harmonic `solve` lifted "
              "every mode's matrix field (one MUMPS back-substitution each, ~28 ms of 42 ms per point) to "
              "measure its outer-surface participation and re-assembled the beam mass matrix for K_eff; "
              "that gave x13.8 and 4.79 (both targets missed). The participation is now a rod-dof "
              "quadratic form (`Condensation.response_form`) built from the outer-surface rows of "
              "K_ff^-1 K_fr that the condensation keeps (no extra solve; the same in the 3D model), "
              "and fields are lifted only for VTK."]
    return lines


def _sweep_section(sw, sw_meta, targets) -> list[str]:
    """Naive vs condensed-reuse sweep table, its targets and the per-point breakdown."""
    lines = _section_head(
        "Sweep reuse: naive (full SLEPc per eta) vs condensed (one factorisation)", sw_meta,
        "Pinned rod, R = 1 cm, sleeve, sliding ends, eta from 0.54e5 to 2.69e5. Naive: `method='full'`, "
        "5 points (a fresh MUMPS factorisation of the whole pencil per eta). Reuse: `method='condensed'`, "
        "50 points. `single solve` = condensed preparation + one eta (what `fem-rodmatrix buckle` "
        "does). `core` = the dense eigenproblem of S(eta) alone (`condensed_buckling_modes`), without "
        "what `PreparedModel.solve` (`fem_rodmatrix/core`) adds per point (global/local participation "
        "from a precomputed rod-dof form, labels, K_eff, resolution check; no matrix field is lifted "
        "unless VTK is asked for).")
    rows = [_sweep_row(r, targets) for r in sw["rows"]]
    lines += _table(["model", "mesh", "dofs", "naive prepare s", "naive s/point", "reuse prepare s",
                     "reuse s/point", "50-pt sweep s", "single solve s", "per-point x", "sweep / single",
                     "core ms/point", "core x", "core sweep / single", "f_n naive vs reuse"], rows)
    lines += _sweep_breakdown_lines(sw["rows"])
    lines.append("")
    return lines


def _mpi_section(mp, mp_meta, targets) -> list[str]:
    """3D model on 1 and N ranks: stage times and the largest relative f_n difference."""
    first = mp["runs"][0]
    section = {"auto": "the mirror-reduced section where the scene allows it", "off": "the whole section"}
    lines = _section_head(
        "MPI: 3D model, 1 vs 2 ranks", mp_meta,
        f"Surface coupling, {first.get('level', 'coarse')} mesh, "
        f"{section.get(first.get('symmetry', 'off'))} (runs stored before the mirror symmetry: the whole section), "
        "R = 1 cm, sleeve, sliding ends, eta = 1e5, pinned and clamped (`mpirun -n N`, one process set per run; "
        "times are max over ranks).")
    rows = []
    for r in mp["runs"]:
        st = r["stages_s"]
        rows.append([r["ranks"], r["dofs"], _fmt(st.get("mesh"), ".2f"), _fmt(st.get("assembly"), ".2f"),
                     _fmt(st.get("factorisation"), ".1f"), _fmt(st.get("condensation"), ".1f"),
                     _fmt(r["prepare_s"], ".1f"), _fmt(r["total_s"], ".1f"),
                     _fmt(r["results"]["pinned"]["f_cr"], ".10f"), _fmt(r["results"]["clamped"]["f_cr"], ".10f")])
    lines += _table(["ranks", "dofs", "mesh", "assembly", "factorisation", "condensation", "prepare s",
                     "total s", "f_cr pinned", "f_cr clamped"], rows)
    for n, d in mp["max_rel_difference"].items():
        targets.append((f"f_n agree between 1 and {n} ranks to 1e-6", d <= mp["tolerance"], f"{d:.1e}"))
        lines += ["", f"Largest relative difference of the reported f_n, {n} vs 1 rank: {d:.1e}."]
    lines.append("")
    return lines


def _sweep_ranks_section(sr, sr_meta, targets) -> list[str]:
    """A study of 8 harmonic cases, serial vs spread over 2 ranks: times, ratios, agreement."""
    lines = _section_head(
        "Sweeps spread over ranks: 8 harmonic cases, 1 vs 2 ranks", sr_meta,
        f"`benchmarks/bench_sweep_ranks.py`: {sr['level']} mesh, {sr['eta_points']} eta x 2 rod ends per case; "
        "`points` = the sweep without mode shapes, `sweep` = with them (16 renders, rank 0's child "
        "processes). Medians of interleaved fresh processes; `free-core ratio` = 2 x serial CPU / the 2-rank "
        "run's CPU (what two free cores would give with no rank idle; the wall ratio is bounded by the other "
        "jobs' load).")
    rows = []
    for r in sr["results"]:
        med = r["median"]
        rows.append([r["variant"], r["points"], _fmt(med["1"]["sweep_s"], ".1f"), _fmt(med["2"]["sweep_s"], ".1f"),
                     _fmt(r["ratio_sweep"], ".2f"), _fmt(r["ratio_process"], ".2f"), _fmt(r["ratio_cpu_bound"], ".2f"),
                     f"{100 * r['cpu_overhead']:+.0f} %", _fmt(r["max_rel_difference_f"], ".1e")])
        targets.append((f"sweep over 2 ranks >= {sr['target']}x serial throughput ({r['variant']})",
                        r["ratio_sweep"] >= sr["target"], f"{r['ratio_sweep']:.2f}x"))
    lines += _table(["variant", "points", "serial s", "2 ranks s", "ratio", "whole processes", "free-core ratio",
                     "CPU overhead", "max rel. diff. f"], rows)
    lines.append("")
    return lines


def _memory_section(mem, mem_meta, targets) -> list[str]:
    """Peak RSS per model and mesh level; the default 3D mesh must stay under ``target_gb``."""
    lines = _section_head(
        "Peak memory per model and mesh level", mem_meta,
        "Peak resident set size of a child process that prepares the model and solves eta = 1e5 once "
        "(`os.wait4` rusage, the figure `/usr/bin/time -v` reports); `baseline` only imports dolfinx, "
        "PETSc and SLEPc.")
    rows = []
    for r in mem["rows"]:
        rows.append([r["model"], r["level"] if r["model"] != "baseline" else "-", r.get("dofs", "-"),
                     _fmt(r["peak_rss_gb"], ".2f"), _fmt(r["wall_s"], ".1f"),
                     "ok" if r["exit"] == 0 else r.get("error", "failed")])
        if r["model"] == "3d-surface" and r["level"] == "default":
            targets.append(("default 3D mesh under 8 GB", r["peak_rss_gb"] < mem["target_gb"],
                            f"{r['peak_rss_gb']:.2f} GB"))
    lines += _table(["model", "level", "dofs", "peak RSS GB", "wall s", "status"], rows)
    lines.append("")
    return lines


def _plot_section(ax_rows, solid) -> list[str]:
    """Write ``docs/error_vs_time.png`` and the paragraph that shows it."""
    make_plot(ax_rows, solid, DOCS / "error_vs_time.png")
    return ["## Error vs wall time", "", "![error vs wall time](error_vs_time.png)", "",
            "Each point is one mesh (preparation + one solve, in-process). The harmonic model converges "
            "with order ~4 and reaches 1e-5 in a few seconds; the 3D `surface` model converges slowly in "
            "time (its factorisation dominates); the 3D `line` coupling does not converge (log-singular "
            "line force).", ""]


def _targets_and_commands(targets) -> list[str]:
    """The targets table (met or not) and the commands that rebuild every result."""
    lines = ["## Targets", ""]
    lines += _table(["target", "met", "measured"], [[t, "yes" if m else "**no**", v] for t, m, v in targets])
    lines += ["", "## Commands", "", "```bash", "make bench                                   # all of the above",
              ".venv/bin/python benchmarks/run_all.py --report-only   # this page from benchmarks/results/"]
    for name, argv in benchmarks(False).items():
        lines.append(f".venv/bin/python {' '.join(argv)} --json benchmarks/results/{name}.json")
    lines += [".venv/bin/python benchmarks/run_all.py --full      # + the 3D unbounded case (R = L)", "```", ""]
    return lines


def _solid_sections():
    """(lines, rows) of the 3D surface and line benchmarks that have results."""
    lines, solid = [], []
    for name in ("solid3d_surface", "solid3d_line"):
        data, meta = _load(name)
        rows_3d = solid_rows(data)
        solid += rows_3d
        if rows_3d:
            lines += _solid_section(rows_3d, meta)
    return lines, solid


def _optional_sections(targets) -> list[str]:
    """Sweep-reuse, MPI and memory sections of the benchmarks that have results."""
    lines = []
    for name, section in (("sweep_reuse", _sweep_section), ("mpi", _mpi_section),
                          ("sweep_ranks", _sweep_ranks_section), ("factorize", _factorize_section),
                          ("memory", _memory_section), ("symmetry", _symmetry_section)):
        data, meta = _load(name)
        if data:
            lines += section(data, meta, targets)
    return lines


def _symmetry_rows(data) -> tuple[list, list, list]:
    """Table rows of bench_symmetry.py (one per level entry and mode, best of its rounds), the
    full-vs-reduced preparation speed-ups at the default level and the reduced fine level's peak GB."""
    rows, speedups, fine_gb = [], [], []
    for entry in data["levels"]:
        best, full = entry["best"], entry["best"].get("full")
        for mode, r in best.items():
            ratio = full["prepare_s"] / r["prepare_s"] if full else float("nan")
            rows.append([entry["level"], mode, r["section"], r["dofs"], f"{r['factor_entries'] / 1e6:.1f}M",
                         _fmt(r["timings_s"]["factorisation"], ".3g"), _fmt(r["prepare_s"], ".3g"),
                         _fmt(ratio, ".2f"), _fmt(r["maxrss_gb"], ".2f"), _fmt(r["loadavg_1min_before"], ".1f")])
        if full and "reduced" in best and entry["level"] == "default":
            speedups.append(entry["comparison"]["prepare_speedup"])
        if "reduced" in best and entry["level"] == "fine":
            fine_gb.append(best["reduced"]["maxrss_gb"])
    return rows, speedups, fine_gb


def _symmetry_section(data, meta, targets) -> list[str]:
    rows, speedups, fine_gb = _symmetry_rows(data)
    f_diff = max(e["comparison"]["f_max_rel_diff"] for e in data["levels"] if "comparison" in e)
    if speedups:
        targets.append(("default 3D preparation >= 4x faster than the full model (mirror symmetry)",
                        min(speedups) >= 4, f"x{min(speedups):.1f}-{max(speedups):.1f}"))
    if fine_gb:
        targets.append(("fine 3D level under 3 GB (mirror symmetry)", max(fine_gb) < 3, f"{max(fine_gb):.2f} GB"))
    targets.append(("reduced = full model's f_n to 1e-8", f_diff <= 1e-8, f"{f_diff:.1e}"))
    lines = _section_head("3D model on a quarter of the section (mirror symmetry)", meta,
                          "`benchmarks/bench_symmetry.py` (docs/symmetry.md): the default-level (and fine) 3D "
                          "preparation of the concentric scene (R = 1 cm sleeve, eta = 1e5), the full model against "
                          "the reduced one (`reduced`: one quarter family factorised, its 90-degree twin copied; "
                          "`reduced-both`: both families factorised), a child process per run, best of the rounds; "
                          "MUMPS, 1 rank, 1 thread. Conditions: " + data.get("notes", ""))
    lines += _table(["level", "model", "section", "dofs", "factor entries", "factorisation s", "prepare s",
                     "x full", "peak RSS GB", "load"], rows)
    lines += ["", f"Largest relative difference of f_n (pinned and clamped, 6 modes) from the full model: {f_diff:.1e}.", ""]
    return lines


#: what the set-ups of bench_factorize.py are (docs/benchmarks.md)
_FACTORISE_DEFINITIONS = "The matrix block K_ff (mixed u-p, symmetric indefinite; R = 1 cm sleeve, eta = 1e5) of the harmonic model and of the 3D `surface` model, assembled once; every set-up on the same matrix in the same process, interleaved, best of 2 rounds. `factorise` = analysis + numeric factorisation (PARDISO: including the copy of the PETSc matrix into scipy CSR and its upper triangle), with its CPU time (all threads); `check` = the residual check after every factorisation (one solve of a random right-hand side; limit 1e-8); `100-RHS solve` = one solve of 100 random right-hand sides (the condensation solves the n_rod columns of K_fr so); `x MUMPS-1` = MUMPS with 1 thread's total over this set-up's; `solution diff` = largest relative difference of the 100 solutions from MUMPS with 1 thread. MUMPS threads are OpenBLAS threads (threadpoolctl), PARDISO's MKL OpenMP threads. MUMPS LDL^T (PETSc `cholesky`, Debian's PORD ordering); PARDISO mtype -2 with METIS, symmetric scaling and weighted matching (`iparm(11) = iparm(13) = 1`)."

#: the findings of the factorisation runs of sessions 5 and 6 (the measurements are in the table above them)
_FACTORISE_FINDINGS = """The table above (session 6) ran at a load of 2.4-2.5 (the machine was idle, load 0.4, only before it: the sweep benchmark). Three runs of session 5 (total, x MUMPS-1): 3D coarse / default at 1.2-1.65: MUMPS 2 threads x0.95 / x1.18, PARDISO 1 thread x0.63 / x0.72, 2 threads x1.05 / x1.10; 3D coarse at 2.58-3.16: MUMPS 2 threads x1.25, PARDISO 1 / 2 threads x0.81 / x1.09; coarse / default at 1.17-2.9: MUMPS 2 threads x0.65 / x1.20, PARDISO 2 threads x0.57 / x0.74. Two earlier quiet runs (load 1.2-1.5) measured MUMPS with 2 threads at x1.41 / x1.35 and x1.29 / x1.45 (coarse / default); their PARDISO 2-thread rows are void (threadpoolctl had pinned MKL to one thread, fixed since).

* Both solvers are exact: residuals 5e-13..4e-12 (limit 1e-8), solutions equal to 1.4e-14, S_1 and
  f_n equal to 1.2e-13 / 1.6e-14 (`tests/test_linear_solver.py`). PARDISO with MKL's *default*
  settings is not: 33 perturbed pivots and a relative residual of 1.9e-2 on the 3D coarse block (3
  and 2.4e-3 on the harmonic coarse one); scaling without matching still 33 (8e-3); matching pairs the
  pressure dofs in 2x2 pivots (0 perturbed, 1.3e-12). The check refuses such a factor (tested).
* With a second core partly free, PARDISO with 2 threads and MUMPS with 2 OpenBLAS threads are
  within the noise of each other: 0.74-1.20x (PARDISO) and 0.65-1.45x (MUMPS) as fast as
  MUMPS with 1 thread on the 3D blocks; PARDISO was ahead in 2 of 7 side-by-side comparisons (the
  default level above, x1.20 against x1.16). On one thread PARDISO costs
  more: 0.55-0.85x MUMPS's speed on the 3D blocks, 0.45-0.6x on the harmonic ones (its METIS ordering
  and matching cost more than their 0.1-0.8 s factorisation). It stores 10 % fewer factor entries (3D default).
  Issue 15's idle-machine figures (PARDISO 2 threads 1.18 / 5.58 s, MUMPS 2 BLAS threads 1.24 /
  7.3 s, coarse / default, analysis + factorisation only) put PARDISO 1.05-1.3x ahead; no run here
  had both cores free to confirm that.
* Hence `auto` is MUMPS, with all the cores of a process that runs alone (1 per rank under `mpirun`,
  and `OMP_NUM_THREADS` when set: `make` sets 1, so `make test` / `make bench` factorise as before);
  `FEM_RODMATRIX_LINEAR_SOLVER=pardiso` (or `factorize.configure("pardiso")`) selects PARDISO on one
  rank. The solver and threads of the last factorisation are in every result's `versions`.
* Stage times (MUMPS, 1 thread, factorisation alone) over this session's runs: 3D coarse 1.75-3.6 s,
  default 9.96-23 s, the lower figure in the quietest moment (the 3D table above: 1.8 s / 9.7 s).
"""


def _factorize_section(data, meta, targets) -> list[str]:
    """MUMPS against PARDISO on the same K_ff (benchmarks/bench_factorize.py)."""
    import bench_factorize

    head = ["## Factorisation of K_ff: MUMPS against MKL PARDISO", "",
            "Command: `.venv/bin/python benchmarks/bench_factorize.py --json benchmarks/results/factorize.json` "
            f"({data['wall_s']:.0f} s; {data['mkl']}; load average before {data['machine_before']['loadavg']}, after "
            f"{data['machine_after']['loadavg']} on 2 cores shared with other jobs).", "", _FACTORISE_DEFINITIONS, ""]
    return head + bench_factorize.markdown(data) + ["", _FACTORISE_FINDINGS]


#: the measurements behind the 3D model's defaults (benchmarks/bench_solid3d.py, eta = 1e5, sliding
#: matrix ends; numbers from the closing note of issue 4), kept with the benchmark report
_SOLID3D_CHOICES = """## 3D model: measured choices

* Formulation: `mixed` by default. The displacement form locks at nu = 0.495 (K_eff 3-4 % too stiff on
  the coarse O-grid, against 0.3 % for Taylor-Hood on the same mesh).
* Condensation space: all rod dofs (`rod-dofs`) by default. On the coarse unbounded mesh the
  condensation over all 56 rod dofs cost 11.5 s against 166 s of factorisation (reference BLAS),
  serves both rod end conditions and is exact in the FE space; a Ritz basis of 8 bare-beam modes per
  plane saved ~9 s but is per end condition and left f_1..8 too high by up to 7e-5 (pinned) / 4e-3
  (clamped), 16 modes per plane still 7e-5 (pinned). The factorisation dominates, so fewer Ritz
  right-hand sides buy almost nothing.
* Participation (global/local criterion): two rod-dof quadratic forms from the outer-surface rows the
  condensation keeps (no extra solve; only for a free outer surface), so a sweep point needs no lift.
* `line` coupling drifts by about -10 % per halving of the axial element size (both rod ends, R = 1 cm
  and R = L): f_cr(h) ~ f_0 + c ln h, the signature of the line load's log singularity.
* `surface` coupling converges to the exact reference (R = 1 cm sleeve, pinned, sliding): f_cr error
  -1.8e-3 / +3.5e-4 / +1.75e-4 on the coarse / default / fine levels; along the axis alone (fixed
  cross-section, h = 8, 4, 2 mm) the observed order is 4.1-4.3; what remains is the cross-section error
  (12 or 16 sectors at the hole), positive (too stiff).
* Cost: the K_ff factorisation is most of a 3D preparation (stage columns of the 3D tables above).
"""


def write_report(process=None) -> Path:
    """Write ``docs/benchmarks.md`` (and the error-vs-time plot) from ``benchmarks/results/``."""
    DOCS.mkdir(exist_ok=True)
    lines = ["# Benchmarks", "", _INTRO, ""]
    targets = []
    ax, ax_meta = _load("axisym")
    ax_rows = ax["rows"] if ax else []
    if ax:
        lines += _axisym_section(ax, ax_meta)
    solid_lines, solid = _solid_sections()
    lines += solid_lines
    if ax_rows and solid:
        lines += _time_to_accuracy_section(ax_rows, solid, targets)
    if process:
        lines += _process_section(process, targets)
    lines += _optional_sections(targets)
    if ax_rows or solid:
        lines += _plot_section(ax_rows, solid)
    lines += [_SOLID3D_CHOICES]
    lines += _targets_and_commands(targets)
    path = DOCS / "benchmarks.md"
    path.write_text("\n".join(lines))
    return path


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--full", action="store_true", help="also the 3D unbounded case (R = L)")
    p.add_argument("--only", nargs="+", help="run only these benchmarks (names as in the results files)")
    p.add_argument("--report-only", action="store_true", help="rebuild docs/ from benchmarks/results/")
    p.add_argument("--process-runs", type=int, default=3, help="runs per whole-process timing (0: skip)")
    args = p.parse_args(argv)
    RESULTS.mkdir(parents=True, exist_ok=True)
    process_path = RESULTS / "process.json"
    if not args.report_only:
        for name, bench_argv in benchmarks(args.full).items():
            if args.only and name not in args.only:
                continue
            run_benchmark(name, bench_argv)
        if args.process_runs and (not args.only or "process" in args.only):
            print("== process: whole fem-rodmatrix buckle runs", flush=True)
            write_json(process_path, process_timings(args.process_runs))
    process = json.loads(process_path.read_text()) if process_path.exists() else None
    print(f"wrote {write_report(process)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
