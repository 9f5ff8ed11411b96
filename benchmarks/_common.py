"""Helpers shared by the benchmark scripts: machine state, JSON output, medians, exact references."""

from __future__ import annotations

import json
import os
import platform
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
RESULTS = REPO / "benchmarks" / "results"
ETA = 1e5


def machine() -> dict:
    """CPU count, load averages (1, 5, 15 min; other jobs share this machine) and memory."""
    info = {"cpus": os.cpu_count(), "loadavg": [round(x, 2) for x in os.getloadavg()],
            "python": platform.python_version(), "time": time.strftime("%Y-%m-%d %H:%M:%S")}
    try:
        with open("/proc/meminfo") as fh:
            mem = dict(line.split(":", 1) for line in fh)
        info["mem_total_gb"] = round(int(mem["MemTotal"].split()[0]) / 2**20, 1)
        info["mem_available_gb"] = round(int(mem["MemAvailable"].split()[0]) / 2**20, 1)
    except (OSError, KeyError, ValueError):
        pass
    return info


def write_json(path, payload) -> None:
    if path is None:
        return
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(json.dumps(payload, indent=1, default=float))
    tmp.replace(path)


def median_dict(samples: list[dict]) -> dict:
    """Per-key median of a list of {stage: seconds} dicts."""
    keys = list(dict.fromkeys(k for s in samples for k in s))
    return {k: float(np.median([s[k] for s in samples if k in s])) for k in keys}


def exact_forces(eta, ends, rod, matrix, outer, n_modes=4) -> np.ndarray:
    """The exact sliding-end reference (``winkler_spectrum(..., 'exact-finite', outer, 'per-mode')``)."""
    from fem_rodmatrix.analytic.reference import winkler_spectrum

    spectrum, _ = winkler_spectrum(eta, ends, rod, matrix, "exact-finite", outer, "per-mode", n_modes)
    return np.asarray(spectrum.forces, dtype=float)


def observed_order(h, err) -> float:
    """Slope of log(err) against log(h) (least squares)."""
    h, err = np.asarray(h, float), np.abs(np.asarray(err, float))
    ok = err > 0
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(h[ok]), np.log(err[ok]), 1)[0])
