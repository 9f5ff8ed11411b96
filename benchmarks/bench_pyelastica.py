"""Peer side by side for the post-buckling solver (issue 13, "Comparison and performance"): the
Table S2 cases k = 2450 and k = 1764 of paper 001 (Su et al. 2014, ESI S7) in PyElastica.

Runs in the project's .venv. The PyElastica run itself is ``benchmarks/peer_pyelastica.py`` in the
separate venv ``peers/elastica-venv`` (``make peer-elastica``; its numba and numpy 2.x from PyPI cannot
share the .venv with Debian's numpy 1.24), started here as a subprocess, one process per case; this
script reads its JSON and computes b/a with ``fem_rodmatrix.postbuckle.shape.aspect_ratio`` on the
PyElastica centreline::

    make peer-elastica
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/bench_pyelastica.py            # both cases
    .venv/bin/python benchmarks/bench_pyelastica.py --k 2450 --rate-check        # + the rate halved
    .venv/bin/python benchmarks/bench_pyelastica.py --reuse                      # table from the JSON

Paper values (Table S2, b/a at 5 % strain): k = 2450 -> 0.05 (mode 7, planar), k = 1764 -> 0.34
(mode 6/7). ``our_solver_row`` runs our solver on the same case in this process.

Measured 2026-12-21 (peer defaults: dt 1e-7 s, damping 200 /s, rotary inertia x100, imperfection
1e-3 r over sine modes 1-12, seed 0, hold 50 ms at 1.01 epsilon_cr, then (tau/T)^2 to 5 %), ramp time T
doubled to check the rate (b/a by postbuckle.shape; half-waves (major, minor) at 5 %; F the end force
at 5 %, mean of both ends):

    k     T (s)  b/a 3 %   b/a 5 %   half-waves  F 5 % (N)    max |(y, z)| 5 % (mm)
    2450  0.1    1.3e-10   1.5e-09   (7, 8)      3.1825e-02   2.61
    2450  0.2    4.2e-11   2.1e-09   (7, 6)      3.1546e-02   3.13
    2450  0.4    1.2e-10   2.4e-08   (7, 6)      3.1513e-02   3.17
    2450  0.8    9.8e-11   1.2e-09   (7, 6)      3.1484e-02   3.21
    1764  0.1    0.067     3.2e-03   (6, 6)      2.6752e-02   3.54
    1764  0.2    0.023     6.0e-05   (6, 6)      2.6747e-02   3.54
    1764  0.4    0.0029    8.6e-08   (6, 6)      2.6745e-02   3.54
    1764  0.8    4.5e-05   7.0e-09   (6, 6)      2.6744e-02   3.54

Both cases end planar in the quasi-static limit: k = 2450 in mode 7 at every rate, k = 1764 in mode 6
(an out-of-plane mode-7 part present at 3 % decays the slower the loading; seed 1 at T = 0.2: b/a
0.063 at 3 %, 1.2e-4 at 5 %, mode 6 again). From T = 0.4 s on, b/a does not change at the paper's two
decimals when the rate is halved; F changes by 4e-5 (k = 1764) and 9e-4 (k = 2450, whose mode-7 wave
keeps localising slowly towards the moving end: its largest deflection grows ~1 % per halving of the
rate). Without the hold (``--peer-args --hold-margin -1 --ramp-power 1``: constant rate from zero, the
force overshoots F_cr by x5-6 at T = 0.1, x2.3-2.7 at T = 0.4) k = 1764 had b/a 0.18 and 0.04 at 3 %.
At the end of the hold (deflection 7 um) the end force is within 2.2e-4 (relative) of the closed-form
F_cr = pi^2 f E I / L^2 (0.032747 N, 0.028116 N): a check of the springs' stiffness and the rod.
PyElastica's time to 5 % at T = 0.4 s (4.52e6 steps of 1e-7 s): 346-377 s on one core at load ~1
(76-92 us per step), 18 min at load 6 on these 2 shared cores.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
PEER_VENV = REPO / "peers" / "elastica-venv"
PEER_PY = PEER_VENV / "bin" / "python"
PEER_SCRIPT = REPO / "benchmarks" / "peer_pyelastica.py"
OUT_DIR = REPO / "runs" / "peer_pyelastica"
PAPER_BA = {2450.0: 0.05, 1764.0: 0.34}  # paper 001, ESI Table S2, b/a at epsilon = 5 %
PAPER_MODE = {2450.0: "7", 1764.0: "6/7"}
DEFAULT_LOAD_TIME_S = 0.4  # converged: see the module docstring


def peer_available() -> bool:
    """The peer venv is complete: ``make peer-elastica`` leaves its stamp after pyelastica imported."""
    return PEER_PY.is_file() and (PEER_VENV / ".pip-done").is_file()


def run_peer(k_dim: float, out: Path, load_time_s: float, extra: list[str]) -> dict:
    """Run the peer script in the peer venv (one process per case) and return its JSON."""
    cmd = [str(PEER_PY), str(PEER_SCRIPT), "--k", f"{k_dim:g}", "--out", str(out),
           "--load-time", f"{load_time_s:g}", *extra]
    print("$", " ".join(cmd), file=sys.stderr, flush=True)
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    result = json.loads(out.read_text())
    result["metadata"]["process_wall_s"] = time.perf_counter() - t0
    return result


def shape_measures(points_m: np.ndarray) -> tuple[float, tuple[int, int]]:
    """b/a of the minimum-area enclosing ellipse of the cross-sectional view (paper 001, ESI S2) and
    the dominant half-wave counts (major, minor plane), by ``fem_rodmatrix.postbuckle.shape``."""
    from fem_rodmatrix.postbuckle.shape import aspect_ratio, half_wave_counts

    points_m = np.asarray(points_m, dtype=float)
    return float(aspect_ratio(points_m).ratio), half_wave_counts(points_m)


def peer_row(k_dim: float, result: dict) -> dict:
    """b/a and half-wave counts at the report strains, wall time to 5 % and the end force at 5 %
    (mean of the two ends over the last sampling interval) of one peer run."""
    meta, hist = result["metadata"], result["force_history"]
    row = {"k": k_dim, "load_time_s": meta["load_time_s"], "dt_s": meta["dt_s"],
           "wall_to_5pct_s": meta["wall_s_to_strain"].get("0.05"), "first_step_s": meta["first_step_wall_s"],
           "force_5pct_n": 0.5 * (hist["force_start_n"][-1] + hist["force_end_n"][-1]),
           "damping_rate_1_s": meta["damping_rate_1_s"], "schedule": meta["schedule"],
           "loadavg": meta["loadavg"]}
    for key, shape in result["shapes"].items():
        row[f"ba_{key}"], row[f"n_{key}"] = shape_measures(shape["positions_m"])
    return row


def our_solver_row(k_dim: float) -> dict:
    """Our post-buckling solver on the same case: the study table_s2's rod and settings (pinned,
    radial springs, 203 elements, report strains 3 and 5 %), seed 0; b/a and half-waves by the same
    ``postbuckle.shape`` functions as the peer's, wall time of ``run_case`` in this process."""
    from dataclasses import replace

    from fem_rodmatrix.postbuckle.run import run_case
    from fem_rodmatrix.postbuckle.study import load_study

    spec = replace(load_study("table_s2").base, k=k_dim)
    t0 = time.perf_counter()
    result = run_case(spec)
    wall_s = time.perf_counter() - t0
    row = {"wall_to_5pct_s": wall_s}
    for state in result["states"]:
        key = f"{state['strain']:g}"
        row[f"ba_{key}"], row[f"n_{key}"] = shape_measures(state["nodes_m"])
    row["force_5pct_n"] = result["states"][-1]["end_force_n"]
    return row


def table(rows: list[dict]) -> str:
    """Markdown table: k, code, ramp time, b/a at 3 % and 5 %, half-waves at 5 %, the paper's b/a,
    wall time to 5 %, end force at 5 %."""
    nan = float("nan")
    lines = ["| k | code | ramp T (s) | b/a 3 % | b/a 5 % | half-waves 5 % | paper b/a 5 % (mode) "
             "| wall to 5 % (s) | F at 5 % (N) |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        k = r["k"]
        lines.append(f"| {k:g} | {r['code']} | {r.get('load_time_s', nan):g} | {r.get('ba_0.03', nan):.3g} | "
                     f"{r.get('ba_0.05', nan):.3g} | {r.get('n_0.05', '-')} | "
                     f"{PAPER_BA.get(k, nan):.2f} ({PAPER_MODE.get(k, '?')}) | "
                     f"{r.get('wall_to_5pct_s') or nan:.0f} | {r.get('force_5pct_n', nan):.4e} |")
    return "\n".join(lines)


def settings(rows: list[dict]) -> str:
    """One line per peer run: step, damping, schedule, the first step's share (numba compilation)."""
    out = []
    for r in rows:
        if r["code"] != "PyElastica":
            continue
        sch = r["schedule"]
        out.append(f"k = {r['k']:g}, T = {r['load_time_s']:g} s: dt = {r['dt_s']:.1e} s, damping "
                   f"{r['damping_rate_1_s']:g} /s, hold at strain {sch['hold_strain']:.3e} for "
                   f"{sch['hold_time_s']:g} s, ramp ~ (t/T)^{sch['ramp_power']:g} ending at "
                   f"{sch['final_strain_rate_1_s']:.3g} /s; first step "
                   f"(numba compilation) {r['first_step_s']:.1f} s of the wall time; load {r['loadavg']}")
    return "\n".join(out)


def case_rows(k_dim: float, args) -> list[dict]:
    """Peer row(s) for one k (the chosen rate and, with --rate-check, the rate halved), ours after."""
    rows = []
    load_times = [args.load_time] + ([2 * args.load_time] if args.rate_check else [])
    for load_time_s in load_times:
        out = args.out_dir / f"k{k_dim:g}_T{load_time_s:g}.json"
        if args.reuse and out.is_file():
            result = json.loads(out.read_text())
        else:
            result = run_peer(k_dim, out, load_time_s, args.peer_args)
        rows.append({"code": "PyElastica", **peer_row(k_dim, result)})
    ours = our_solver_row(k_dim)
    if ours is not None:
        rows.append({"code": "fem_rodmatrix", "k": k_dim, **ours})
    return rows


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--k", type=float, nargs="+", default=sorted(PAPER_BA, reverse=True))
    p.add_argument("--load-time", type=float, default=DEFAULT_LOAD_TIME_S,
                   help="peer ramp time T (s) from the hold to 5 %")
    p.add_argument("--rate-check", action="store_true", help="also run with the loading rate halved")
    p.add_argument("--reuse", action="store_true", help="read existing peer JSON instead of re-running")
    p.add_argument("--out-dir", type=Path, default=OUT_DIR)
    p.add_argument("--peer-args", nargs=argparse.REMAINDER, default=[],
                   help="passed on to peer_pyelastica.py (e.g. --dt 1e-7 --damping 200)")
    args = p.parse_args(argv)
    if not peer_available():
        print(f"bench_pyelastica: skipped, no PyElastica venv at {PEER_VENV.relative_to(REPO)}: "
              "run `make peer-elastica` first", file=sys.stderr)
        return 0
    rows = [row for k_dim in args.k for row in case_rows(k_dim, args)]
    print(table(rows))
    print(settings(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
