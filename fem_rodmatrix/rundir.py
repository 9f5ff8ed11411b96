"""The run directory of a sweep: safe names, paths that stay inside it, atomic writes, one sweep at a
time (a lock) and one study per directory (the stored ``study.json`` must match to resume).

* :func:`safe_name` refuses names that cannot be one path component (``/``, ``..``, control
  characters, ...): case labels and study names become directory names.
* :func:`output_path` builds every path a sweep writes and refuses one that leaves the directory.
* :func:`write_atomic`: :mod:`fem_rodmatrix.atomic` with the sweep's hint (finished points are kept,
  run the same command to resume).
* :func:`locked` holds ``fcntl.flock`` on ``DIR/.lock`` (non-blocking; the file holds the PID and is
  removed when the sweep ends); a second sweep on the directory is refused naming the PID.
* :func:`check_same_study` compares the stored resolved study with this one; :func:`set_aside` moves
  a previous study's outputs into ``DIR/superseded/TIME/`` (``sweep --force``), so rows of two studies
  never mix.
"""

from __future__ import annotations

import fcntl
import hashlib
import json
import os
import re
import time
from contextlib import contextmanager
from pathlib import Path

from .atomic import OutputError, write_text
from .errors import ParameterError
from .later_fields import complete_stored

STUDY_FILE = "study.json"
JOURNAL_FILE = "results.jsonl"
LOCK_FILE = ".lock"
SUPERSEDED_DIR = "superseded"
#: what a sweep and its report write at the top of a run directory (set aside by --force)
OUTPUT_NAMES = (STUDY_FILE, JOURNAL_FILE, "results.json", "results.csv", "modes.csv", "versions.json",
                "results.rejected.jsonl", "sweep.log", "report.md", "vtk")
#: what a failed sweep write tells the user (the journal keeps every finished point)
RESUME_HINT = f"nothing partial left; finished points stay in {JOURNAL_FILE}, run the same command to resume"
NAME_MAX = 100
_SAFE_NAME = re.compile(r"[A-Za-z0-9_+=,][A-Za-z0-9._+=,-]*")
SAFE_NAME_RULE = (f"1 to {NAME_MAX} letters, digits and . _ - + = , (not starting with . or -): "
                  "it becomes a file name")


def safe_name(parameter: str, value) -> str:
    """``value`` if it is a string usable as one file name component, else ParameterError."""
    if not isinstance(value, str):
        raise ParameterError(parameter, value, f"a string of {SAFE_NAME_RULE}")
    if len(value) > NAME_MAX or not _SAFE_NAME.fullmatch(value):
        raise ParameterError(parameter, value, SAFE_NAME_RULE)
    return value


def output_path(run_dir, *parts) -> Path:
    """``run_dir / part / ...``, refused unless it resolves (symlinks followed) inside ``run_dir``."""
    root = Path(run_dir).resolve()
    path = root.joinpath(*map(str, parts))
    resolved = path.resolve()
    if resolved != root and root not in resolved.parents:
        raise ParameterError("output path", str(path), f"a path inside the run directory {root}")
    return path


def write_atomic(path, text: str) -> None:
    """``text`` to ``path`` atomically (:mod:`fem_rodmatrix.atomic`), a failure naming how to resume."""
    write_text(path, text, hint=RESUME_HINT)


# ------------------------------------------------------------------------------------------- lock
def _holder(fd: int) -> str:
    try:
        text = os.pread(fd, 32, 0).decode(errors="replace").strip()
    except OSError:
        text = ""
    return f"PID {text}" if text.isdigit() else "another process"


@contextmanager
def locked(run_dir):
    """Hold an exclusive, non-blocking ``flock`` on ``run_dir/.lock`` for the ``with`` body."""
    run_dir = Path(run_dir)
    path = output_path(run_dir, LOCK_FILE)
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        except OSError as exc:
            raise OutputError(path, exc, hint=RESUME_HINT) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = _holder(fd)
            os.close(fd)
            raise ParameterError("--out", str(run_dir), f"a run directory no other sweep is using (locked by "
                                 f"{holder}: wait for it to finish or stop it)") from None
        try:  # the holder may have removed the file between our open and flock: lock the new one
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            break
        os.close(fd)
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
    except OSError:  # a full disk: the lock holds without the PID
        pass
    try:
        yield path
    finally:
        try:
            path.unlink()
        except OSError:
            pass
        os.close(fd)


# ------------------------------------------------------------------------------ one study per dir
def canonical(data) -> str:
    """JSON text with sorted keys and no spaces: equal data, equal text (tuples as lists)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def study_hash(resolved: dict) -> str:
    return hashlib.sha256(canonical(resolved).encode()).hexdigest()


def _flatten(data, prefix="") -> dict:
    if isinstance(data, dict):
        out = {}
        for key, value in data.items():
            out.update(_flatten(value, f"{prefix}{key}."))
        return out
    if isinstance(data, list) and data and all(isinstance(v, dict) for v in data):
        out = {f"{prefix}count": len(data)}
        for index, value in enumerate(data):
            out.update(_flatten(value, f"{prefix}{index}."))
        return out
    return {prefix[:-1]: data}


def study_differences(stored: dict, now: dict, limit: int = 3) -> list[str]:
    """``key: A stored, B now`` for the first ``limit`` keys whose values differ (cases as case.N.KEY)."""
    rename = lambda key: "case" + key[5:] if key.startswith("cases.") else key  # noqa: E731
    old, new = _flatten(stored), _flatten(json.loads(canonical(now)))
    keys = list(dict.fromkeys([*new, *old]))
    diffs = [f"{rename(k)}: {json.dumps(old.get(k))} stored, {json.dumps(new.get(k))} now"
             for k in keys if old.get(k, "<absent>") != new.get(k, "<absent>")]
    return diffs[:limit] + ([f"{len(diffs) - limit} more"] if len(diffs) > limit else [])


def previous_study(run_dir) -> tuple[dict | None, str | None]:
    """The stored resolved study of ``run_dir`` (None if none) and why it cannot be used (or None)."""
    run_dir = Path(run_dir)
    path, journal = run_dir / STUDY_FILE, run_dir / JOURNAL_FILE
    if not path.exists():
        has_rows = journal.exists() and journal.stat().st_size > 0
        return None, (f"{JOURNAL_FILE} without {STUDY_FILE}: which study its rows belong to is unknown"
                      if has_rows else None)
    try:
        stored = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        return None, f"{STUDY_FILE} is unreadable ({type(exc).__name__})"
    if not isinstance(stored, dict):
        return None, f"{STUDY_FILE} is not a resolved study"
    return stored, None


def _has_results(run_dir: Path) -> bool:
    journal = run_dir / JOURNAL_FILE
    return (journal.exists() and journal.stat().st_size > 0) or (run_dir / "vtk").exists()


def check_same_study(run_dir, resolved: dict, force: bool) -> bool:
    """Whether ``run_dir`` holds outputs of another study (True: set them aside, only with ``force``);
    without ``force`` such a directory is refused naming the first differences."""
    stored, problem = previous_study(run_dir)
    if problem is None and stored is None or not _has_results(Path(run_dir)):
        return False  # nothing that could mix (study.json of a sweep that stopped before its first point)
    if problem is None:
        stored = complete_stored(stored, json.loads(canonical(resolved)))  # written before a field existed
    if problem is None and study_hash(stored) == study_hash(json.loads(canonical(resolved))):
        return force
    if force:
        return True
    what = problem or "it holds another study: " + "; ".join(study_differences(stored, resolved))
    raise ParameterError("--out", str(run_dir), f"a run directory of this study ({what}); use another --out, "
                         "or --force to move its results into superseded/ and start afresh")


def set_aside(run_dir) -> Path | None:
    """Move a previous study's outputs into ``run_dir/superseded/TIME/``; returns that directory."""
    run_dir = Path(run_dir)
    present = [p for p in run_dir.iterdir() if p.name in OUTPUT_NAMES
               or (p.is_file() and p.suffix == ".png")]
    if not present:
        return None
    target = output_path(run_dir, SUPERSEDED_DIR, time.strftime("%Y%m%d-%H%M%S"))
    suffix = 1
    while target.exists():
        target = target.with_name(f"{target.name.split('.')[0]}.{suffix}")
        suffix += 1
    try:
        target.mkdir(parents=True)
        for item in present:
            item.rename(target / item.name)
    except OSError as exc:
        raise OutputError(target, exc, hint=RESUME_HINT) from None
    return target
