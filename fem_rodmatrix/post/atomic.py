"""Atomic output files: every file is written under a temporary name beside its target and renamed
into place only when complete, so a full disk or a crash never leaves a truncated file.

A failed write (``OSError``: disk full, quota, permissions) removes the temporary file and becomes
:class:`OutputError`, a :class:`~fem_rodmatrix.errors.ParameterError` the CLI prints as one line.
"""

from __future__ import annotations

import os
import shutil
from contextlib import contextmanager
from pathlib import Path

from ..errors import ParameterError


class OutputError(ParameterError):
    """An output file could not be written (nothing partial is left behind)."""

    def __init__(self, parameter: str, path, exc):
        super().__init__(parameter, str(path), "a writable location with free space")
        reason = (exc.strerror or str(exc)) if isinstance(exc, OSError) else str(exc)
        self.reason = reason
        ValueError.__init__(self, f"cannot write {parameter} file {path}: {reason} (nothing partial was "
                                  "left; free some space or choose another location)")


def require_space(path, nbytes: int, parameter: str = "output") -> None:
    """Refuse before writing when ``nbytes`` will not fit: free space of the file system of ``path``'s
    directory, and the process's file size limit (``ulimit -f``). For writers that cannot fail
    cleanly (dolfinx's HDF5 output segfaults on a full disk)."""
    import resource

    directory = Path(path).parent
    free = shutil.disk_usage(directory).free
    soft, _ = resource.getrlimit(resource.RLIMIT_FSIZE)
    limit = min(free, soft if soft != resource.RLIM_INFINITY else free)
    if nbytes > limit:
        what = "free space" if limit == free else "the file size limit (ulimit -f)"
        raise OutputError(parameter, path, f"needs about {nbytes / 1e6:.3g} MB, {what} is {limit / 1e6:.3g} MB")


def temporary_name(path: Path, keep_suffix: bool = False) -> Path:
    """``X.part`` beside ``path`` (``X.part.msh`` with ``keep_suffix``, for writers that pick the
    format from the suffix)."""
    path = Path(path)
    if keep_suffix:
        return path.with_name(f"{path.stem}.part{path.suffix}")
    return path.with_name(path.name + ".part")


def _commit(tmp: Path, path: Path) -> None:
    with open(tmp, "rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, path)


@contextmanager
def atomic_path(path, parameter: str = "output", keep_suffix: bool = False):
    """Yield a temporary path to write; it replaces ``path`` when the block ends without error.
    On any error the temporary file is removed; an ``OSError`` becomes :class:`OutputError`."""
    path = Path(path)
    tmp = temporary_name(path, keep_suffix)
    try:
        yield tmp
        _commit(tmp, path)
    except OSError as exc:
        raise OutputError(parameter, path, exc) from None
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass


def write_bytes(path, data: bytes, parameter: str = "output") -> Path:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path, parameter) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(data)
    return Path(path)


def write_text(path, text: str, parameter: str = "output") -> Path:
    """Write UTF-8 ``text`` to ``path`` atomically."""
    return write_bytes(path, text.encode("utf-8"), parameter)


def copy_file(source, path, parameter: str = "output") -> Path:
    """Copy ``source`` to ``path`` atomically."""
    with atomic_path(path, parameter) as tmp:
        shutil.copyfile(source, tmp)
    return Path(path)


def make_directory(path, parameter: str = "output") -> Path:
    """``mkdir -p``; an OSError becomes :class:`OutputError`."""
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(parameter, path, exc) from None
    return Path(path)
