"""The scripts in examples/ run and give what they claim (scikit-fem's habit of tested examples)."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_harmonic_sweep_matches_the_exact_reference_and_the_public_operator():
    out = _load("harmonic_sweep").main()
    frame = out["frame"]
    # the coarse harmonic mesh: its radial error estimate is 3.4e-4 at eta = 1e5 (measured 2-3e-4 here)
    assert (frame["critical_n"] == frame["critical_n_exact"]).all()
    assert np.all(np.abs(frame["relative_error"]) < 1e-3), frame
    # one factorisation, two eigensolvers (scipy on the public S(eta), the model's own): round-off apart
    assert abs(out["own_f"] / out["model_f"] - 1) < 1e-10


def test_examples_run_as_scripts():
    for script in sorted(EXAMPLES.glob("*.py")):
        proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
        assert proc.returncode == 0, (script.name, proc.stderr[-2000:])
        assert "Traceback" not in proc.stderr
