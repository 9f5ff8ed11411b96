"""``buckle --model 3d --symmetry auto|off``: the choice reaches the 3D model (issue 15).

The reduced model's equality with the full one is tested on the API (tests/test_symmetry3d.py, to
<= 2e-13); here the command line: ``auto`` (default) solves the concentric scene on a quarter, ``off``
on the whole section, the same spectrum."""

from __future__ import annotations

import json

import pytest

from fem_rodmatrix.cli import main

COMMON = ["buckle", "--model", "3d", "--level", "coarse", "--eta", "1e5", "--modes", "4", "--json"]


def _json(capsys, argv) -> dict:
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_symmetry_auto_is_the_full_model_on_a_quarter(capsys):
    reduced = _json(capsys, COMMON)
    full = _json(capsys, [*COMMON, "--symmetry", "off"])
    assert reduced["mesh"]["symmetry"]["section"] == "quarter"
    assert "symmetry" not in full["mesh"]  # the whole section
    # the full section's free dofs are about 4x a quarter family's (shared plane dofs aside)
    family = reduced["mesh"]["symmetry"]["family_free_dofs"][0]
    assert 3.0 * family < full["dofs"] < 4.5 * family
    # the same FE space up to the mirror images: round-off (measured 2e-12 at this mesh)
    assert [m["f"] for m in reduced["modes"]] == pytest.approx([m["f"] for m in full["modes"]], rel=1e-8)
