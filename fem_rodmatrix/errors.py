"""The one exception type for invalid user input, and the checks that raise it."""

from __future__ import annotations

import errno
import math


class ParameterError(ValueError):
    """Invalid input: names the parameter, the value given and the allowed range.

    The CLI turns it into one line on stderr and exit status 2 (no traceback).
    """

    def __init__(self, parameter: str, value, allowed: str):
        self.parameter = parameter
        self.value = value
        self.allowed = allowed
        super().__init__(f"invalid {parameter} = {value!r}: allowed {allowed}")


def _finite_number(parameter: str, value) -> float:
    # a string ("1e-4" from a quoted TOML value) or a boolean is not a number, even if float() takes it
    if isinstance(value, (str, bytes, bool)):
        raise ParameterError(parameter, value, "a real number (not a string or boolean)")
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ParameterError(parameter, value, "a real number") from None
    if not math.isfinite(x):
        raise ParameterError(parameter, value, "a finite real number")
    return x


def require_positive(parameter: str, value) -> float:
    """Return ``value`` as float if it is finite and > 0."""
    x = _finite_number(parameter, value)
    if x <= 0.0:
        raise ParameterError(parameter, value, "> 0")
    return x


def require_nonnegative(parameter: str, value) -> float:
    """Return ``value`` as float if it is finite and >= 0."""
    x = _finite_number(parameter, value)
    if x < 0.0:
        raise ParameterError(parameter, value, ">= 0")
    return x


def require_open_interval(parameter: str, value, low: float, high: float) -> float:
    """Return ``value`` as float if low < value < high."""
    x = _finite_number(parameter, value)
    if not low < x < high:
        raise ParameterError(parameter, value, f"in the open interval ({low}, {high})")
    return x


def require_choice(parameter: str, value, choices) -> str:
    """Return ``value`` if it is one of ``choices``."""
    if value not in choices:
        raise ParameterError(parameter, value, "one of " + ", ".join(map(str, choices)))
    return value


def require_integer_at_least(parameter: str, value, minimum: int) -> int:
    """Return ``value`` as int if it is an integer >= minimum."""
    if isinstance(value, bool) or not float(_finite_number(parameter, value)).is_integer():
        raise ParameterError(parameter, value, f"an integer >= {minimum}")
    n = int(value)
    if n < minimum:
        raise ParameterError(parameter, value, f"an integer >= {minimum}")
    return n


def require_nonnegative_array(parameter: str, value):
    """Return ``value`` as a float ndarray if every entry is finite and >= 0."""
    import numpy as np

    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(parameter, value, "real numbers >= 0") from None
    if not np.all(np.isfinite(x)) or np.any(x < 0):
        raise ParameterError(parameter, x.tolist(), "finite and >= 0")
    return x


#: OSError numbers that say the file system cannot take the output (full, quota, read-only, failing),
#: not that the user chose a wrong place
FULL_OR_BROKEN_ERRNOS = frozenset(getattr(errno, name) for name in ("ENOSPC", "EDQUOT", "EROFS", "EIO")
                                  if hasattr(errno, name))


def require_writable_directory(parameter: str, path) -> None:
    """The directory ``path`` exists and is writable, or can be created: checked without leaving
    anything behind (a probe directory is made and removed in the nearest existing ancestor, which is
    reliable also for root, for whom permission bits do not apply)."""
    import os
    import tempfile
    from pathlib import Path

    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ParameterError(parameter, str(path), "a directory (this path is a file)")
    ancestor = target
    while not ancestor.exists():
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise ParameterError(parameter, str(path), f"a directory that can be created ({ancestor} is a file)")
    try:
        probe = tempfile.mkdtemp(prefix=".write-test-", dir=ancestor)
        os.rmdir(probe)
    except OSError as exc:
        if exc.errno in FULL_OR_BROKEN_ERRNOS:  # the choice was fine, the file system is not: exit 1
            from .atomic import OutputError

            raise OutputError(ancestor, exc) from None
        raise ParameterError(parameter, str(path), f"a writable directory ({ancestor}: {exc.strerror})") from None
