"""``buckle --accuracy REL`` for the 3D model (issue 16), through the command line.

The chooser's estimate is calibrated and tested on the API (tests/test_accuracy.py); here: the
command picks the 3D model for a scene the harmonic model cannot solve, solves on the mesh it chose,
and delivers the request against an exact reference (the concentric scene: the exact-finite
foundation with pinned ends and sliding matrix ends is the 3D problem's exact answer,
docs/theory.md section 2)."""

from __future__ import annotations

import pytest

from helpers import cli_json


def test_concentric_3d_request_is_delivered(capsys):
    rel = 1e-2
    fe = cli_json(capsys, ["buckle", "--model", "3d", "--eta", "1e5", "--accuracy", str(rel), "--modes", "2", "--json"])
    exact = cli_json(capsys, ["winkler", "--ends", "pinned", "--eta", "1e5", "--json"])
    assert fe["model"] == "3d" and fe["mesh"]["accuracy_choice"]["model"] == "3d"
    error = abs(fe["f_cr"] / exact["f_cr"] - 1.0)
    assert error <= rel  # the request itself is the tolerance (measured ~3e-3 at 1e-2: bench_accuracy.py)
    assert error <= fe["mesh"]["accuracy_choice"]["estimate"]  # the estimate bounds it (1.25-36x, 90 cases)


def test_an_off_axis_scene_gets_the_3d_model_by_itself(capsys):
    out = cli_json(capsys, ["buckle", "--eta", "1e5", "--rod-offset-m", "0.0025", "--accuracy", "1e-2", "--modes", "2",
                         "--json"])
    assert out["model"] == "3d"
    assert out["mesh"]["symmetry"]["section"] == "half"  # one mirror plane: through the axis and the offset
    # the concentric 3D choice at the same request is within 1e-2 of exact; an offset of R/4 raises f_cr by
    # ~0.4 % (docs/scenes.md): the two together bound this f_cr to a few per cent of the exact concentric one
    exact = cli_json(capsys, ["winkler", "--ends", "pinned", "--eta", "1e5", "--json"])
    assert out["f_cr"] == pytest.approx(exact["f_cr"], rel=0.03)


def test_a_fat_rod_gets_the_timoshenko_rod_it_was_chosen_for(capsys):
    """Issue 14's fat rod (L/a = 100), clamped, 3e-3 in the 3D model: the choice takes the Timoshenko
    rod (tests/test_accuracy3d_theory.py) and buckle solves that rod on that mesh, the API route
    (choose_model, then models.prepare with the choice's model_options) giving the same f (1e-10)."""
    from fem_rodmatrix import models
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.solve.accuracy3d_choice import choose_model
    from fem_rodmatrix.solve.case import Geometry

    fat = ["--rod-radius-m", "1e-3", "--length-m", "0.1", "--rod-youngs-modulus-pa", "1e9", "--matrix-poisson", "0.45"]
    out = cli_json(capsys, ["buckle", "--model", "3d", "--eta", "12732", "--ends", "clamped", "--accuracy", "3e-3",
                            "--modes", "2", "--json", *fat])
    assert out["mesh"]["rod_theory"] == "timoshenko" and out["mesh"]["accuracy_choice"]["rod_theory"] == "timoshenko"
    geometry = Geometry(rod=RodSpec(1e9, 1e-3, 0.1), matrix=MatrixSpec(0.01, 0.45), outer="sleeve",
                        matrix_ends="sliding")
    choice = choose_model(geometry, 12732.0, "clamped", 3e-3, model="3d")
    api = models.prepare("3d", geometry, choice.model_options()).solve(12732.0, "clamped", 2)
    assert [m["f"] for m in out["modes"]] == pytest.approx([m.f for m in api.modes], rel=1e-10)
