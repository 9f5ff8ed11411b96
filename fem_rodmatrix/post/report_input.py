"""What the sweep report reads from a run directory, checked completely before anything is written.

``results.json`` rows: every field the report reads is type-checked (one-line ParameterError naming
the row and the field); ``study.json``: the resolved study (rod, matrix, and the cases/ends/eta
from which the expected number of points follows).
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from pathlib import Path

from ..config import ROD_ENDS, MatrixSpec, RodSpec
from ..errors import ParameterError
from ..later_fields import with_defaults

ROW_KEYS = ("label", "ends", "eta", "f_cr", "modes", "winkler_eq7_f_cr")  # read from every row
RERUN = "rerun the sweep: finished points in results.jsonl are kept"
_REFERENCES = ("winkler_eq7", "exact_sliding")
_NUMBERS = ("f_cr", "delta_f_over_f_cr", *(f"{r}_{k}" for r in _REFERENCES for k in ("f_cr", "delta_f_over_f_cr")))
_COUNTS = ("critical_n", *(f"{r}_critical_n" for r in _REFERENCES))
_POSITIVE = ("winkler_eq7_f_cr", "exact_sliding_f_cr")  # divisors


def _refuser(run_dir: Path):
    def refuse(allowed):
        return ParameterError("run directory", str(run_dir), f"a sweep directory {allowed}")
    return refuse


def _read_json(path: Path, refuse):
    if not path.is_file():
        raise refuse(f"containing {path.name}")
    try:
        return json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError):
        raise refuse(f"whose {path.name} is complete JSON (this one is damaged; {RERUN})") from None


def _spec(cls, table):
    """``cls`` from a stored table that names every field (those added later may be missing: their
    defaults), else None."""
    names = {f.name for f in fields(cls)}
    if isinstance(table, dict):
        table = with_defaults(table, names)
    if not isinstance(table, dict) or set(table) != names:
        return None
    try:
        return cls(**table)
    except ParameterError:
        return None


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _mode_list(value) -> bool:
    return isinstance(value, list) and all(isinstance(m, dict) and _is_number(m.get("f")) for m in value)


def _field_problem(row: dict):
    """(field, what it must be) of the first field of ``row`` the report cannot read, else None."""
    checks = [("label", isinstance(row["label"], str) and row["label"] != "", "a non-empty text"),
              ("ends", row["ends"] in ROD_ENDS, "one of " + ", ".join(ROD_ENDS)),
              ("eta", _is_number(row["eta"]) and row["eta"] >= 0, "a finite number >= 0"),
              ("modes", _mode_list(row["modes"]), "a list of modes, each with a number f"),
              ("global_modes", _mode_list(row.get("global_modes", [])), "a list of modes, each with a number f"),
              ("global_critical", isinstance(row.get("global_critical", False), bool), "true or false"),
              ("warnings", isinstance(row.get("warnings", []), list)
               and all(isinstance(w, str) for w in row.get("warnings", [])), "a list of texts")]
    for key in _NUMBERS:
        ok = row.get(key) is None or (_is_number(row[key]) and (key not in _POSITIVE or row[key] > 0))
        checks.append((key, ok, "a number > 0 or null" if key in _POSITIVE else "a number or null"))
    for key in _COUNTS:
        value = row.get(key)
        ok = value is None or (_is_number(value) and float(value).is_integer() and value >= 1)
        checks.append((key, ok, "an integer >= 1 or null"))
    k_eff = row.get("k_eff")
    checks.append(("k_eff", k_eff is None or (isinstance(k_eff, list) and all(
        isinstance(k, dict) and _is_number(k.get("n")) and _is_number(k.get("K_over_G")) for k in k_eff)),
        "a list of {n, K_over_G, ...} objects or null"))
    return next(((key, allowed) for key, ok, allowed in checks if not ok), None)


def check_rows(rows, refuse) -> None:
    """Every row has the keys and field types the report reads."""
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        raise refuse(f"whose results.json holds a list of rows ({RERUN})")
    if not rows:
        raise refuse("with at least one result row")
    for i, row in enumerate(rows):
        missing = [k for k in ROW_KEYS if k not in row]
        if missing:
            raise refuse(f"whose result rows have {', '.join(ROW_KEYS)} (row {i} lacks {', '.join(missing)})")
        problem = _field_problem(row)
        if problem:
            key, allowed = problem
            raise refuse(f"whose results.json row {i} has {key}: {allowed} (found {json.dumps(row.get(key))}; "
                         f"{RERUN})")


def load_run(run_dir) -> tuple[list[dict], dict]:
    """The rows and the resolved study (``rod``, ``matrix`` as specs) of a sweep directory, refused
    unless they hold everything the report reads."""
    run_dir = Path(run_dir)
    refuse = _refuser(run_dir)
    data = _read_json(run_dir / "results.json", refuse)
    check_rows(data.get("rows") if isinstance(data, dict) else None, refuse)
    study = _read_json(run_dir / "study.json", refuse)
    specs = [_spec(cls, study.get(key)) if isinstance(study, dict) else None
             for key, cls in (("rod", RodSpec), ("matrix", MatrixSpec))]
    if None in specs or not isinstance(study.get("name"), str) or not isinstance(study.get("description", ""), str):
        raise refuse("whose study.json is a resolved study (name, description, every rod and matrix value)")
    return data["rows"], {**study, "rod": specs[0], "matrix": specs[1]}


def expected_points(study: dict) -> dict | None:
    """Points per case label the study asks for (cases x ends x eta values), or None if study.json
    does not say (an older or hand-made one)."""
    cases, ends, eta = study.get("cases"), study.get("ends"), study.get("eta")
    if not (isinstance(cases, list) and isinstance(ends, list) and isinstance(eta, dict)):
        return None
    out = {}
    for case in cases:
        if not isinstance(case, dict) or not isinstance(case.get("label"), str):
            return None
        values = case.get("eta_values")
        count = len(values) if isinstance(values, list) else eta.get("points")
        if not isinstance(count, int) or isinstance(count, bool):
            return None
        out[case["label"]] = out.get(case["label"], 0) + count * len(ends)
    return out
