"""Results as pandas DataFrames (pandas is imported here only).

Both functions take what the tool produces in any of its forms: a ``BucklingResult``, a list of
them (one per eta of a sweep), or sweep rows as stored in ``results.json`` / ``results.jsonl``
(dicts of the result schema, docs/results.md). Column names are the schema's field names.

* :func:`points_frame`: one row per result (point) with its scalar fields; ``warnings`` joined into
  one text, the lists (``modes``, ``k_eff``, ...) and objects (``mesh``, ``timings_s``) left out.
* :func:`modes_frame`: one row per (point, mode), the point's identifying fields first, then the
  mode's ``mode_index`` (1 = lowest f), ``f``, ``n``, ``plane``, ``kind``, ... .
"""

from __future__ import annotations

from typing import Iterable

#: point fields repeated on every mode row (those present in the data)
POINT_KEYS = ("point_id", "study", "label", "model", "coupling", "outer", "matrix_ends", "ends", "eta",
              "matrix_youngs_modulus_pa")


def _records(results) -> list[dict]:
    """Plain schema dicts from a result, a list of results or sweep rows."""
    if hasattr(results, "point_fields") or isinstance(results, dict):
        results = [results]
    return [r.point_fields() if hasattr(r, "point_fields") else dict(r) for r in results]


def points_frame(results: Iterable):
    """One row per point: the scalar fields of the result schema."""
    import pandas as pd

    rows = []
    for record in _records(results):
        row = {k: v for k, v in record.items() if not isinstance(v, (list, dict))}
        row["warnings"] = "; ".join(record.get("warnings") or [])
        rows.append(row)
    return pd.DataFrame(rows)


def modes_frame(results: Iterable):
    """One row per (point, mode), ascending f within a point."""
    import pandas as pd

    rows = []
    for record in _records(results):
        head = {k: record[k] for k in POINT_KEYS if k in record}
        for index, mode in enumerate(record.get("modes") or [], 1):
            rows.append({**head, "mode_index": index, **mode})
    return pd.DataFrame(rows)
