"""``buckle --model 3d --coupling solid``: the 3D solid-rod reference (fem/solid3d_solidrod.py,
docs/solid_rod3d.md) through the command line. The wiring is checked against the API on the mesh the
options describe (the same computation by another route: 1e-10), the quarter section that
``--symmetry auto`` picks for the concentric cylinder against the full one (``off``: the same
spectrum up to the quarter's mirror treatment of the pressure, a discretisation difference: measured
3.3e-6 at the coarse level, 3e-5 allowed), and
the refusals before any mesh. Verification of the model itself: tests/test_solid3d_solidrod.py."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.cli import main

FAT = ["--rod-radius-m", "1e-3", "--length-m", "0.1", "--rod-youngs-modulus-pa", "1e9", "--matrix-poisson", "0.45"]
COMMON = ["buckle", "--model", "3d", "--coupling", "solid", "--level", "coarse", "--eta", "12732", "--ends",
          "clamped", "--modes", "3", "--json", *FAT]


@pytest.fixture(scope="module")
def quarter():
    return cli_json_module(COMMON)


def cli_json_module(argv) -> dict:
    import contextlib
    import io
    import json

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(argv) == 0
    return json.loads(out.getvalue())


def test_the_command_line_is_the_api_on_its_mesh(quarter):
    """The options' mesh (commands/solid_rod.solid_rod_3d_mesh: the harmonic solid rod's axial and rod
    layers, the 3D level's section) solved through the API gives the same f to 1e-10."""
    from types import SimpleNamespace

    from fem_rodmatrix.commands.solid_rod import solid_rod_3d_mesh
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.fem.solid3d_solidrod import solve_solid_rod_3d
    from fem_rodmatrix.solve.case import Geometry

    geometry = Geometry(rod=RodSpec(1e9, 1e-3, 0.1), matrix=MatrixSpec(0.01, 0.45), outer="sleeve",
                        matrix_ends="sliding")
    args = SimpleNamespace(level="coarse", n_x=None, n_r=None, refine=0, rod_element_size_m=None, symmetry="auto")
    mesh = solid_rod_3d_mesh(args, geometry)
    assert mesh.section == "quarter"
    api = solve_solid_rod_3d(geometry, 12732.0, "clamped", mesh, n_modes=3)
    np.testing.assert_allclose([m["f"] for m in quarter["modes"]], [m.f for m in api.modes], rtol=1e-10)
    assert quarter["coupling"] == "solid" and quarter["model"] == "3d"


@pytest.mark.slow
def test_symmetry_off_is_the_full_section(quarter):
    """``--symmetry off`` meshes the whole section (3.5x the dofs): the same lowest modes (3e-5)."""
    full = cli_json_module([*COMMON, "--symmetry", "off"])
    assert full["dofs"] > 3 * quarter["dofs"]
    np.testing.assert_allclose([m["f"] for m in full["modes"]], [m["f"] for m in quarter["modes"]], rtol=3e-5)


@pytest.mark.parametrize("extra, parameter", [
    (["--vtk", "out"], "vtk"),
    (["--rod-theory", "timoshenko"], "rod_theory"),
    (["--rod-positions-m=-0.002,0;0.002,0"], "rod_positions_m"),
    (["--n-x", "4000"], "level"),
])
def test_refusals_before_any_mesh(extra, parameter, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main([*COMMON, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and parameter in err[0], err
    assert not any(tmp_path.iterdir())
