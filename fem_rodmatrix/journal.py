"""The sweep journal ``results.jsonl``: one JSON row per finished point, each with a ``checksum``
(sha256 of the row's canonical JSON without that field), appended, flushed and fsynced as it goes.

On resume :func:`read_journal` keeps the rows that are intact, of this result schema
(:data:`~fem_rodmatrix.result.SCHEMA_VERSION`) and of the study; every other line (garbage, ``123``,
``{"foo": 1}``, a hand-edited value, a repeated point, a row of an older schema) is reported by line
number, moved to ``results.rejected.jsonl`` and its point recomputed. A last line without its newline
(a run killed while writing it) is dropped quietly.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from .result import SCHEMA_VERSION
from .atomic import OutputError, atomic_open
from .rundir import JOURNAL_FILE, RESUME_HINT, canonical, output_path

REJECTED_FILE = "results.rejected.jsonl"


def checksum(row: dict) -> str:
    body = {k: v for k, v in row.items() if k != "checksum"}
    return hashlib.sha256(canonical(body).encode()).hexdigest()


def seal(row: dict) -> str:
    """The journal line of ``row`` (with its checksum), newline included."""
    return json.dumps({**row, "checksum": checksum(row)}) + "\n"


def _problem(line: str, point_ids) -> tuple[str | None, dict | None]:
    """(why the line is not a usable row, or None; the row without its checksum)."""
    try:
        row = json.loads(line)
    except ValueError:
        return "not JSON", None
    if not isinstance(row, dict):
        return "not a JSON object", None
    if not isinstance(row.get("checksum"), str) or not isinstance(row.get("point_id"), str):
        return "not a sweep row (no point_id or checksum)", None
    try:
        ok = row["checksum"] == checksum(row)
    except (TypeError, ValueError):  # NaN or an unsortable key: not written by us
        ok = False
    if not ok:
        return "checksum mismatch (edited or damaged)", None
    if row.get("schema_version") != SCHEMA_VERSION:
        return f"result schema {row.get('schema_version', 1)}, this version writes {SCHEMA_VERSION}", None
    if point_ids is not None and row["point_id"] not in point_ids:
        return "a point of another study", None
    return None, {k: v for k, v in row.items() if k != "checksum"}


@dataclass
class JournalState:
    rows: list = field(default_factory=list)
    bad: list = field(default_factory=list)  # (line number, reason, text)
    truncated: bool = False


def read_journal(path, point_ids=None) -> JournalState:
    """Intact rows of ``path`` (first occurrence of each point; only ``point_ids`` if given)."""
    path = Path(path)
    state = JournalState()
    if not path.exists():
        return state
    data = path.read_bytes()
    lines = data.decode("utf-8", errors="replace").split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    elif lines:
        lines.pop()  # no newline at the end: an interrupted write
        state.truncated = True
    seen = set()
    for number, line in enumerate(lines, 1):
        if not line.strip():
            continue
        reason, row = _problem(line, point_ids)
        if reason is None and row["point_id"] in seen:
            reason = "repeats an earlier row of the same point"
        if reason is not None:
            state.bad.append((number, reason, line))
            continue
        seen.add(row["point_id"])
        state.rows.append(row)
    return state


def repair(run_dir, state: JournalState) -> None:
    """Rewrite the journal with only its intact rows; rejected lines go to ``results.rejected.jsonl``."""
    if not state.bad and not state.truncated:
        return
    if state.bad:
        rejected = output_path(run_dir, REJECTED_FILE)
        try:
            with open(rejected, "a", encoding="utf-8") as handle:
                handle.writelines(f"{text}\n" for _, _, text in state.bad)
        except OSError as exc:
            raise OutputError(rejected, exc, hint=RESUME_HINT) from None
    with atomic_open(output_path(run_dir, JOURNAL_FILE), hint=RESUME_HINT, encoding="utf-8") as handle:
        handle.writelines(seal(row) for row in state.rows)


def describe_bad(state: JournalState, limit: int = 8) -> str:
    """``lines 3 (not JSON), 7 (checksum mismatch ...)``."""
    shown = ", ".join(f"{n} ({reason})" for n, reason, _ in state.bad[:limit])
    more = f" and {len(state.bad) - limit} more" if len(state.bad) > limit else ""
    return f"line{'s' if len(state.bad) > 1 else ''} {shown}{more}"


class Journal:
    """Append rows to an open journal; a failed append is cut off again (no partial line stays)."""

    def __init__(self, path):
        self.path = Path(path)
        try:
            self.handle = open(self.path, "ab")
        except OSError as exc:
            raise OutputError(self.path, exc, hint=RESUME_HINT) from None

    def append(self, row: dict) -> None:
        line = seal(row).encode()
        start = self.handle.tell()
        try:
            self.handle.write(line)
            self.handle.flush()
            os.fsync(self.handle.fileno())
        except BaseException as exc:
            self._cut(start)
            if isinstance(exc, OSError):
                raise OutputError(self.path, exc, hint=RESUME_HINT) from None
            raise

    def _cut(self, size: int) -> None:
        try:
            self.handle.close()
        except OSError:
            pass
        try:
            os.truncate(self.path, size)
            self.handle = open(self.path, "ab")
        except OSError:
            pass

    def close(self) -> None:
        try:
            self.handle.close()
        except OSError:
            pass
