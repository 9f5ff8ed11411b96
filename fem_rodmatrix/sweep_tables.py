"""The tables of a sweep directory, rebuilt from its rows (each written atomically):

* ``results.json``: ``{"columns": ROW_DOC, "rows": [...]}``, every row as stored in the journal;
* ``results.csv``: one line per point, scalars as they are, the lowest ``CSV_MODES`` modes as
  ``mode1_f`` ... columns, other lists as JSON text;
* ``modes.csv``: the long table, one line per point and mode (``MODE_COLUMNS`` first, then any other
  per-mode value), readable by ``pandas.read_csv`` / ``csv.DictReader`` without parsing cells.

Empty cells (CSV) and null (JSON) mean "not applicable" or "undefined", never 0.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from .result import SCHEMA_VERSION
from .atomic import atomic_open
from .rundir import RESUME_HINT, output_path

CSV_MODES = 4  # lowest modes spelled out as columns in results.csv
ROW_DOC = {
    "eta": "dimensionless matrix stiffness E_m L^4 / (E_r I_r)",
    "matrix_youngs_modulus_pa": "E_m in Pa",
    "k_eq7": "k = K L^4/(pi^4 E_r I_r) from eq 7 at the critical half-wave count",
    "f_cr": "lowest local critical force, units pi^2 E_r I_r / L^2",
    "delta_f_over_f_cr": "(f_2 - f_cr)/f_cr over local modes of one lateral plane",
    "winkler_eq7_*": "Winkler with eq 7, each mode its own K_n",
    "exact_sliding_*": "exact reference (exact-finite foundation, sliding matrix ends; outer free/sleeve)",
    "modes": "every distinct mode (local and global, each with its kind), ascending f (docs/results.md)",
    "coupling, mesh_level, outer, matrix_ends": "null where the model has no such setting (winkler: no "
                                                "coupling or mesh; outer and matrix_ends only for the "
                                                "exact-finite foundation)",
    "accuracy": "the case's requested relative error (null without); the choice in mesh.accuracy_choice",
    "short_rod_*": "a rod shorter than the matrix: critical applied strain, peak force, ... (docs/short_rods.md)",
}
#: leading columns of modes.csv; ``mode_index`` counts the point's modes from 1 by ascending f,
#: ``kind`` says local or global
MODE_COLUMNS = ("point_id", "label", "model", "ends", "eta", "matrix_youngs_modulus_pa", "mode_index", "f",
                "n", "plane", "kind")


def _flat(row: dict) -> dict:
    """One CSV row: scalars as they are, the lowest modes (local and global, as in ``modes``)
    spelled out, other lists/dicts as JSON."""
    flat = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v)
            for k, v in row.items() if k not in ("modes", "global_modes")}
    for i in range(CSV_MODES):
        mode = row["modes"][i] if i < len(row["modes"]) else {}
        for key in ("f", "n", "plane", "kind"):
            flat[f"mode{i + 1}_{key}"] = mode.get(key, "")
    flat["global_modes_f"] = " ".join(f"{m['f']:.6g}" for m in row.get("global_modes", []))
    return flat


def mode_rows(rows: list[dict]) -> list[dict]:
    """One dict per (point, mode), in the order of ``modes`` (ascending f, local and global)."""
    out = []
    for row in rows:
        head = {k: row.get(k) for k in MODE_COLUMNS[:6]}
        for index, mode in enumerate(row.get("modes") or [], 1):
            extra = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v) for k, v in mode.items()}
            out.append({**head, "mode_index": index, **extra})
    return out


def _write_csv(path: Path, records: list[dict], leading=()) -> None:
    columns = list(dict.fromkeys([*leading, *(k for r in records for k in r)]))
    with atomic_open(path, hint=RESUME_HINT, newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns, restval="")
        writer.writeheader()
        writer.writerows({k: ("" if v is None else v) for k, v in r.items()} for r in records)


def write_tables(rows: list[dict], out_dir) -> None:
    """results.json, results.csv and modes.csv of ``rows`` (the CSVs only once there is a row)."""
    with atomic_open(output_path(out_dir, "results.json"), hint=RESUME_HINT, encoding="utf-8") as handle:
        json.dump({"schema_version": SCHEMA_VERSION, "columns": ROW_DOC, "rows": rows}, handle, indent=1)
    if not rows:
        return
    _write_csv(output_path(out_dir, "results.csv"), [_flat(r) for r in rows])
    _write_csv(output_path(out_dir, "modes.csv"), mode_rows(rows), MODE_COLUMNS)
