"""``buckle --model 3d --symmetry auto|off``: the choice reaches the 3D model (issue 15).

The reduced model's equality with the full one is tested on the API (tests/test_symmetry3d.py, to
<= 2e-13); here the command line: ``auto`` (default) solves the concentric scene on a quarter, ``off``
on the whole section, the same spectrum."""

from __future__ import annotations

import pytest

from helpers import cli_json

COMMON = ["buckle", "--model", "3d", "--level", "coarse", "--eta", "1e5", "--modes", "4", "--json"]


def test_symmetry_auto_is_the_full_model_on_a_quarter(capsys):
    reduced = cli_json(capsys, COMMON)
    full = cli_json(capsys, [*COMMON, "--symmetry", "off"])
    assert reduced["mesh"]["symmetry"]["section"] == "quarter"
    assert "symmetry" not in full["mesh"]  # the whole section
    # the full section's free dofs are about 4x a quarter family's (shared plane dofs aside)
    family = reduced["mesh"]["symmetry"]["family_free_dofs"][0]
    assert 3.0 * family < full["dofs"] < 4.5 * family
    # the same FE space up to the mirror images: round-off (measured 2e-12 at this mesh)
    assert [m["f"] for m in reduced["modes"]] == pytest.approx([m["f"] for m in full["modes"]], rel=1e-8)
