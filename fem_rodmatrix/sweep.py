"""Resumable eta sweeps: one ``prepare`` (factorisation) per case, one cheap ``solve(eta, ends)``
per point, each finished point appended to ``results.jsonl`` at once.

Output directory:

* ``study.json``: the resolved study (what was asked);
* ``results.jsonl``: one JSON row per finished point, appended and flushed as it goes (a killed
  sweep loses at most the point that was running; a truncated last line is cut off on resume);
* ``results.csv`` / ``results.json``: all rows, rewritten atomically after every point;
* ``versions.json``: package versions.

Rows carry ``point_id`` (hash of the resolved point), so a resumed sweep skips finished points.
"""

from __future__ import annotations

import csv
import json
import math
import os
import time
from pathlib import Path

from . import backends
from .analytic.foundation import k_from_eta
from .analytic.reference import winkler_spectrum
from .errors import ParameterError
from .study import StudySpec, point_id

CSV_MODES = 4  # lowest modes spelled out as columns in results.csv
ROW_DOC = {
    "eta": "dimensionless matrix stiffness E_m L^4 / (E_r I_r)",
    "matrix_youngs_modulus_pa": "E_m in Pa",
    "k_eq7": "k = K L^4/(pi^4 E_r I_r) from eq 7 at the critical half-wave count",
    "f_cr": "lowest local critical force, units pi^2 E_r I_r / L^2",
    "delta_f_over_f_cr": "(f_2 - f_cr)/f_cr over local modes of one lateral plane",
    "winkler_eq7_*": "Winkler with eq 7, each mode its own K_n",
    "exact_sliding_*": "exact reference (exact-finite foundation, sliding matrix ends; outer free/sleeve)",
}


def package_versions() -> dict:
    import importlib

    versions = {}
    for name in ("fem_rodmatrix", "numpy", "scipy", "dolfinx", "petsc4py", "slepc4py", "gmsh"):
        try:
            module = importlib.import_module(name)
            versions[name] = str(getattr(module, "__version__", "unknown"))
        except ImportError:
            versions[name] = "not installed"
    return versions


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(text)
    tmp.replace(path)


def read_rows(out_dir: Path) -> list[dict]:
    """Finished rows from ``results.jsonl`` (a truncated last line from a killed run is skipped)."""
    path = Path(out_dir) / "results.jsonl"
    if not path.exists():
        return []
    rows = []
    for line in path.read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def _drop_partial_line(path: Path) -> None:
    """Cut off a last line without its newline (a run killed while writing it), so rows appended
    after it are lines of their own."""
    if not path.exists():
        return
    with open(path, "r+b") as fh:
        data = fh.read()
        if data and not data.endswith(b"\n"):
            fh.truncate(data.rfind(b"\n") + 1)


def _finite_or_none(value):
    """NaN/inf never reach an output file: undefined values are stored as null (CSV: empty)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite_or_none(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_finite_or_none(v) for v in value]
    return value


def _show(value) -> str:
    return "   (none)" if value is None else f"{value:9.5g}"


def _flat(row: dict) -> dict:
    """One CSV row: scalars as they are, the lowest modes spelled out, other lists/dicts as JSON."""
    flat = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v)
            for k, v in row.items() if k not in ("modes", "global_modes")}
    for i in range(CSV_MODES):
        mode = row["modes"][i] if i < len(row["modes"]) else {}
        for key in ("f", "n", "plane", "kind"):
            flat[f"mode{i + 1}_{key}"] = mode.get(key, "")
    flat["global_modes_f"] = " ".join(f"{m['f']:.6g}" for m in row.get("global_modes", []))
    return flat


def write_tables(rows: list[dict], out_dir: Path) -> None:
    out_dir = Path(out_dir)
    _write_atomic(out_dir / "results.json", json.dumps({"columns": ROW_DOC, "rows": rows}, indent=1))
    if not rows:
        return
    flat = [_flat(r) for r in rows]
    columns = list(dict.fromkeys(k for r in flat for k in r))
    tmp = out_dir / "results.csv.part"
    with open(tmp, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns)
        writer.writeheader()
        writer.writerows(flat)
    tmp.replace(out_dir / "results.csv")


def _winkler_columns(study: StudySpec, ends: str, eta: float, case) -> dict:
    """Winkler (eq 7 per mode) and the exact sliding-end reference beside each FE point."""
    cols, matrix = {}, study.matrix_for(case)
    spectrum, _ = winkler_spectrum(eta, ends, study.rod, matrix, "eq7", "free", "per-mode", 4)
    cols.update(winkler_eq7_f_cr=spectrum.f_cr, winkler_eq7_delta_f_over_f_cr=spectrum.delta_f_over_f_cr,
                winkler_eq7_critical_n=spectrum.critical_n)
    outer = case.outer if case.outer in ("free", "sleeve") else None
    if outer is not None:
        exact, _ = winkler_spectrum(eta, ends, study.rod, matrix, "exact-finite", outer, "per-mode", 4)
        cols.update(exact_sliding_f_cr=exact.f_cr, exact_sliding_delta_f_over_f_cr=exact.delta_f_over_f_cr,
                    exact_sliding_critical_n=exact.critical_n)
    return cols


def showcase_modes(prepared, case, rows: list[dict], out_dir: Path, log=print) -> None:
    """VTK + PNG renders of the two lowest modes of ``case`` at the eta where Delta f/f_cr is
    smallest (the likeliest coil), for each rod end condition; skipped if already rendered."""
    if not hasattr(prepared, "write_vtk"):
        return
    from .post.render import render_modes_isolated

    for ends in ("pinned", "clamped"):
        mine = [r for r in rows if r["label"] == case.label and r["ends"] == ends
                and r["delta_f_over_f_cr"] is not None]
        if not mine:
            continue
        best = min(mine, key=lambda r: r["delta_f_over_f_cr"])
        directory = out_dir / "vtk" / case.label / f"{ends}_eta{best['eta']:.6g}"
        if (directory / "render_01.png").exists():
            continue
        titles = prepared.write_vtk(directory, best["eta"], ends)
        render_modes_isolated(directory, 2, [f"{case.label}, {ends}, eta = {best['eta']:.4g}: {t}" for t in titles])
        log(f"wrote VTK and renders of {case.label} ({ends}, eta = {best['eta']:.4g}) to {directory}")


def run_sweep(study: StudySpec, out_dir, log=print, vtk: bool = True) -> list[dict]:
    """Run (or resume) every (case, ends, eta) point of ``study``; returns all rows."""
    from .config import matrix_youngs_modulus_pa

    out_dir = Path(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        probe = out_dir / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise ParameterError("--out", str(out_dir), f"a writable directory ({exc.strerror})") from None
    _write_atomic(out_dir / "study.json", json.dumps(study.resolved(), indent=1))
    _write_atomic(out_dir / "versions.json", json.dumps(package_versions(), indent=1))
    _drop_partial_line(out_dir / "results.jsonl")
    rows = read_rows(out_dir)
    done = {r["point_id"] for r in rows}
    todo = [(case, ends, float(eta)) for case in study.cases for ends in study.ends
            for eta in study.eta_values(case)]
    total, skipped = len(todo), sum(point_id(study, c, e, x) in done for c, e, x in todo)
    if skipped:
        log(f"resuming: {skipped} of {total} points already in {out_dir / 'results.jsonl'}")
    prepared_key, prepared = None, None
    with open(out_dir / "results.jsonl", "a") as journal:
        for index, (case, ends, eta) in enumerate(todo, 1):
            pid = point_id(study, case, ends, eta)
            if pid in done:
                continue
            if prepared_key != case:  # one factorisation per case serves both rod ends and all eta
                if vtk and prepared is not None:
                    showcase_modes(prepared, prepared_key, rows, out_dir, log)
                t0 = time.perf_counter()
                prepared, prepared_key = backends.prepare(study, case), case
                log(f"prepared {case.label}: {getattr(prepared, 'dofs', 0)} dofs in "
                    f"{time.perf_counter() - t0:.2f} s")
            t0 = time.perf_counter()
            result = prepared.solve(eta, ends)
            n_cr = int(result["critical_n"] or 0)
            row = {
                "point_id": pid, "study": study.name, "label": case.label, "eta": eta, "ends": ends,
                "model": case.model, "coupling": case.coupling if case.model != "winkler" else "none",
                "outer": case.outer, "matrix_ends": case.matrix_ends, "mesh": case.mesh,
                "matrix_youngs_modulus_pa": float(matrix_youngs_modulus_pa(eta, study.rod)),
                "matrix_radius_m": study.matrix_for(case).radius_m,
                "k_eq7": float(k_from_eta(eta, n_cr, study.rod, study.matrix_for(case), "eq7")) if n_cr else None,
                **result,
                **_winkler_columns(study, ends, eta, case),
                "wall_time_s": time.perf_counter() - t0,
                "prepare_time_s": float(getattr(prepared, "prepare_time_s", 0.0)),
            }
            if row["delta_f_over_f_cr"] is None or not math.isfinite(row["delta_f_over_f_cr"]):
                row.setdefault("warnings", []).append("fewer than two local modes found: Delta f/f_cr undefined")
            row = _finite_or_none(row)
            journal.write(json.dumps(row) + "\n")
            journal.flush()
            os.fsync(journal.fileno())
            rows.append(row)
            write_tables(rows, out_dir)
            warn = "  WARNING: a global (column) mode is critical" if result.get("global_critical") else ""
            log(f"[{index:>4}/{total}] {case.label:<34} {ends:<8} eta={eta:10.4g}  f_cr={_show(row['f_cr'])}  "
                f"n_cr={n_cr:<3d} df/f={_show(row['delta_f_over_f_cr'])}  {row['wall_time_s']:.2f} s{warn}")
    if vtk and prepared is not None:
        showcase_modes(prepared, prepared_key, rows, out_dir, log)
    write_tables(rows, out_dir)
    return rows
