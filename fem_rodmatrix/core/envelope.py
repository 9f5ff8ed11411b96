r"""The solve envelope shared by every model: how many eigenpairs to ask for.

Global (column) modes do not count towards Delta f / f_cr, and with two lateral planes every mode
comes as a y/z twin. So a solve asks first for

    ``planes * n_modes + 2 * (planes - 1)`` pairs (one plane: ``n_modes``; two: ``2 n_modes + 2``,
    the extra twin completing one split at the top of the spectrum),

labels them (:func:`fem_rodmatrix.result.mode_records`) and, while fewer than two distinct
*local* modes are among them, asks again for twice as many, up to four times the first count (or
until the solver returns fewer pairs than asked: the rod's free dofs are exhausted). The result
reports the lowest ``n_modes`` distinct modes; when the envelope had to grow, every distinct mode it
computed (so the two local modes that define Delta f / f_cr are among them).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

#: the envelope stops at this multiple of the first pair count
GROWTH_CAP = 4


def initial_pair_count(n_modes: int, planes: int) -> int:
    """Eigenpairs asked for first (see the module docstring)."""
    return planes * n_modes + 2 * (planes - 1)


@dataclass(frozen=True)
class Attempt:
    """One eigensolve of the envelope: pairs, their participations and labelled modes."""

    values: np.ndarray  # eigenvalues lambda = pi^2 f, ascending
    rod_vectors: np.ndarray  # (n_rod_dofs, m)
    residuals: np.ndarray
    fields: list | None  # full-path fields (None: the condensed path lifts on demand)
    modes: tuple  # ModeRecord of every distinct mode
    twin_split: float
    n_asked: int


def run_envelope(attempt_with: Callable[[int], Attempt], n_modes: int, planes: int) -> tuple[Attempt, tuple]:
    """(last attempt, reported modes) by the rule of the module docstring."""
    n_asked = initial_pair_count(n_modes, planes)
    cap = GROWTH_CAP * n_asked
    grown = False
    while True:
        attempt = attempt_with(n_asked)
        n_local = sum(m.kind == "local" for m in attempt.modes)
        if n_local >= 2 or n_asked >= cap or attempt.values.size < n_asked:
            break
        n_asked, grown = min(cap, 2 * n_asked), True
    return attempt, attempt.modes if grown else attempt.modes[:n_modes]
