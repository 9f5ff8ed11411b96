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


THICK = ["--rod-radius-m", "0.005", "--length-m", "0.1", "--matrix-radius-m", "0.025"]  # L/a = 20, R = 5 a
SHORT = ["buckle", "--model", "3d", "--coupling", "solid", "--matrix-length-m", "0.15", "--eta", "1e3", "--level",
         "coarse", "--modes", "2", "--json", *THICK]


def test_a_short_rod_in_3d_is_the_api_on_its_mesh():
    """``--model 3d --coupling solid --matrix-length-m``: the 3D short rod (fem/solid3d_short.py) on
    the options' mesh, the API route giving the same critical strain and f (1e-10); against the
    harmonic short rod the critical strain agrees to the models' mesh errors (measured 7e-4 at this
    level; docs/short_rods.md section 9 finds ~4e-3 from the harmonic model's own end error: 1e-2
    allowed)."""
    from types import SimpleNamespace

    from fem_rodmatrix.commands.solid_rod import solid_rod_3d_mesh
    from fem_rodmatrix.config import MatrixSpec, RodPlacement, RodSpec
    from fem_rodmatrix.fem.solid3d_short import solve_short_rod_3d
    from fem_rodmatrix.solve.case import Geometry

    out = cli_json_module(SHORT)
    geometry = Geometry(rod=RodSpec(radius_m=0.005, length_m=0.1), matrix=MatrixSpec(radius_m=0.025), outer="sleeve",
                        matrix_ends="sliding")
    args = SimpleNamespace(level="coarse", n_x=None, n_r=None, refine=0, rod_element_size_m=None, symmetry="auto")
    api = solve_short_rod_3d(geometry, RodPlacement(matrix_length_m=0.15), 1e3, "pinned",
                             solid_rod_3d_mesh(args, geometry), 2)
    fields = api.short_rod_fields()
    assert out["short_rod"]["critical_strain"] == pytest.approx(fields["critical_strain"], rel=1e-10)
    np.testing.assert_allclose([m["f"] for m in out["modes"]], [m.f for m in api.buckling.modes], rtol=1e-10)
    harmonic = cli_json_module([a for a in SHORT if a not in ("--model", "3d")])
    assert out["short_rod"]["critical_strain"] == pytest.approx(harmonic["short_rod"]["critical_strain"], rel=1e-2)


@pytest.mark.parametrize("extra, parameter", [(["--rod-theory", "timoshenko"], "rod_theory"),
                                              (["--n-x", "4000"], "level")])
def test_short_rod_3d_refusals(extra, parameter, capsys):
    assert main([*SHORT, *extra]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and parameter in err[0], err
