"""The public Python API (fem_rodmatrix.__all__): every name resolves, importing stays light, bad
input is refused before work, and the API gives the numbers the CLI gives."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

import fem_rodmatrix as frm


def test_every_public_name_resolves():
    for name in frm.__all__:
        assert getattr(frm, name) is not None, name


def test_import_loads_neither_scipy_nor_the_fe_stack():
    code = "import sys, fem_rodmatrix; print([m for m in ('scipy', 'dolfinx', 'petsc4py', 'gmsh') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


@pytest.mark.parametrize("call, parameter", [
    (lambda: frm.prepare("abaqus"), "model"),
    (lambda: frm.prepare("winkler", mesh_level="coarse"), "mesh_level"),
    (lambda: frm.buckle(-1.0, model="winkler"), "eta"),
    (lambda: frm.buckle(1e5, "hinged", model="winkler"), "ends"),
    (lambda: frm.eta_sweep(frm.prepare("winkler"), [1e5, float("nan")]), "eta"),
    (lambda: frm.eta_sweep(frm.prepare("winkler"), []), "etas"),
    (lambda: frm.Geometry(outer="glued"), "outer"),
    (lambda: frm.prepare("axisym", coupling="line"), "coupling"),  # was silently surface
    (lambda: frm.prepare("3d", n_x=10), "n_x"),  # a meridian option the 3D model ignored
])
def test_bad_input_is_a_parameter_error_naming_the_parameter(call, parameter):
    with pytest.raises(frm.ParameterError) as info:
        call()
    assert info.value.parameter == parameter


def test_api_solve_equals_the_cli_json():
    """Two routes to one number: buckle --json (a subprocess) and frm.buckle, harmonic coarse mesh."""
    cli = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "buckle", "--eta", "1e5", "--level", "coarse",
                          "--ends", "clamped", "--json"], capture_output=True, text=True, check=True).stdout
    api = frm.buckle(1e5, "clamped", model="axisym", level="coarse").to_json()
    data = json.loads(cli)
    assert data["schema_version"] == api["schema_version"] == frm.SCHEMA_VERSION
    # same code, same machine, one thread: equal to round-off (MUMPS is deterministic here)
    assert data["f_cr"] == pytest.approx(api["f_cr"], rel=1e-12)
    assert [m["f"] for m in data["modes"]] == pytest.approx([m["f"] for m in api["modes"]], rel=1e-12)


def test_run_study_then_read_results(tmp_path):
    rows = frm.run_study(frm.load_study("template", ["eta.points=2"]), tmp_path)
    stored = frm.read_results(tmp_path)
    assert [r["point_id"] for r in stored] == [r["point_id"] for r in rows]
    frame = frm.points_frame(stored)
    assert len(frame) == 8 and frame["f_cr"].notna().all()


def test_no_public_name_is_also_a_submodule():
    """``fem_rodmatrix.solve`` is a subpackage: an API function of that name would turn into the
    module as soon as anything imported it (it did, the first time)."""
    import pkgutil

    submodules = {m.name for m in pkgutil.iter_modules(frm.__path__)}
    assert not submodules & set(frm.__all__)


def test_a_result_as_a_dataframe_has_one_row_per_mode():
    result = frm.buckle(1e5, "pinned", model="winkler", n_modes=5)
    frame = result.to_dataframe()
    assert frame["f"].tolist() == [m.f for m in result.modes] and len(frame) == 5
    assert set(frame["ends"]) == {"pinned"} and (frame["mode_index"] == range(1, 6)).all()
