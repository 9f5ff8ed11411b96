"""Atomic output files, the one place every writer of the tool goes through: a file is written under
a temporary name beside its target and renamed into place only when complete (after an fsync), so a
full disk or a crash never leaves a truncated file.

A failed write (``OSError``: disk full, quota, permissions) removes the temporary file and becomes
:class:`OutputError`, which the CLI prints as one line naming the file (exit status 1: the input was
fine, the environment was not).
"""

from __future__ import annotations

import errno
import os
import shutil
import uuid
from contextlib import contextmanager
from pathlib import Path


class OutputError(Exception):
    """An output could not be written; nothing partial was left behind.

    ``what`` names the kind of output (``"render"``, ``"xdmf"``; "" for a plain file), ``reason`` is
    the ``OSError`` or a text, ``hint`` what the user can do (default: free space or choose another
    location)."""

    def __init__(self, path, reason, what: str = "", hint: str = ""):
        if isinstance(reason, OSError):
            reason = "no space left on the device" if reason.errno == errno.ENOSPC else (reason.strerror or str(reason))
        self.path, self.reason, self.what = str(path), str(reason), what
        self.hint = hint or "nothing partial was left; free some space or choose another location"
        super().__init__(f"cannot write {what + ' file ' if what else ''}{path}: {reason} ({self.hint})")


def temporary_name(path, keep_suffix: bool = False, unique: bool = False) -> Path:
    """``X.part`` beside ``path``; ``X.part.msh`` with ``keep_suffix`` (for writers that pick the
    format from the suffix); with ``unique`` a hidden name no other process uses at the same time
    (``.X.part-PID-RANDOM.msh``, for a shared mesh cache)."""
    path = Path(path)
    if unique:
        return path.with_name(f".{path.stem}.part-{os.getpid()}-{uuid.uuid4().hex[:8]}{path.suffix}")
    if keep_suffix:
        return path.with_name(f"{path.stem}.part{path.suffix}")
    return path.with_name(path.name + ".part")


def commit(tmp, path) -> None:
    """Move a fully written ``tmp`` onto ``path`` (same directory, so the rename is atomic)."""
    with open(tmp, "rb") as handle:
        os.fsync(handle.fileno())
    os.replace(tmp, path)


@contextmanager
def atomic_path(path, what: str = "", keep_suffix: bool = False, unique: bool = False, hint: str = ""):
    """Yield a temporary path to write; it replaces ``path`` when the block ends without error.
    On any error the temporary file is removed; an ``OSError`` becomes :class:`OutputError`."""
    path = Path(path)
    tmp = temporary_name(path, keep_suffix, unique)
    try:
        yield tmp
        commit(tmp, path)
    except OSError as exc:
        raise OutputError(path, exc, what, hint) from None
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass


@contextmanager
def atomic_open(path, mode: str = "w", what: str = "", hint: str = "", **kwargs):
    """``open`` of a temporary file that replaces ``path`` when the block ends without error."""
    with atomic_path(path, what, hint=hint) as tmp:
        with open(tmp, mode, **kwargs) as handle:
            yield handle


def write_bytes(path, data: bytes, what: str = "", hint: str = "") -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_open(path, "wb", what, hint) as handle:
        handle.write(data)
    return Path(path)


def write_text(path, text: str, what: str = "", hint: str = "") -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return write_bytes(path, text.encode("utf-8"), what, hint)


def make_directory(path, what: str = "") -> Path:
    """``mkdir -p``; an ``OSError`` becomes :class:`OutputError`."""
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(path, exc, what) from None
    return Path(path)


def require_space(path, nbytes: int, what: str = "") -> None:
    """Refuse before writing when ``nbytes`` will not fit: the free space of ``path``'s file system
    and the process's file size limit (``ulimit -f``). For writers that cannot fail cleanly
    (dolfinx's HDF5 output segfaults on a full disk)."""
    import resource

    free = shutil.disk_usage(Path(path).parent).free
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    limit = min(free, soft if soft != resource.RLIM_INFINITY else free)
    if nbytes > limit:
        kind = "free space" if limit == free else "the file size limit (ulimit -f)"
        raise OutputError(path, f"needs about {nbytes / 1e6:.3g} MB, {kind} is {limit / 1e6:.3g} MB", what)
