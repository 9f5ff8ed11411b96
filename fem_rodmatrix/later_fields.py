"""Fields added to the stored specs after studies were first run, with the default that reproduces the
earlier behaviour. A run directory written before a field existed lacks it; with this table it still
resumes (:func:`complete_stored` before the comparison), keeps its point ids (the study leaves such
fields out of the ids at their default) and its report reads it (:func:`with_defaults`)."""

from __future__ import annotations

#: field name -> the default that earlier runs had implicitly
LATER_FIELDS = {"rod_theory": "euler-bernoulli", "rod_offset_m": 0.0, "shape": "cylinder", "block_half_width_m": None,
                "block_half_width_z_m": None, "rod_positions_m": None, "scene": None}


def with_defaults(table: dict, names) -> dict:
    """``table`` with every later field among ``names`` it lacks set to its default."""
    missing = {k: LATER_FIELDS[k] for k in names if k in LATER_FIELDS and k not in table}
    return {**table, **missing}


def complete_stored(stored, current):
    """``stored`` (a resolved study as read back) with the later fields it lacks filled in wherever
    ``current`` has them at their default (dicts by key, lists by position); anything else is left
    as it is, so a real difference still shows."""
    if isinstance(stored, dict) and isinstance(current, dict):
        out = {k: complete_stored(v, current[k]) if k in current else v for k, v in stored.items()}
        for k, v in current.items():
            if k not in stored and k in LATER_FIELDS and v == LATER_FIELDS[k]:
                out[k] = v
        return out
    if isinstance(stored, list) and isinstance(current, list) and len(stored) == len(current):
        return [complete_stored(s, c) for s, c in zip(stored, current)]
    return stored
