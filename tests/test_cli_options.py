"""The command line a new user meets (issue 11 sections 2 and 6): help, version, verbosity, stages,
output errors, mode caps, the line-coupling warning and the JIT form shared by every Poisson ratio.
Bad inputs are in the catalogue (tests/test_bad_input.py); these are the accepted paths."""

from __future__ import annotations

import errno
import json
import logging
import subprocess
import sys
from dataclasses import fields
from pathlib import Path

import pytest

import fem_rodmatrix
from fem_rodmatrix.cli import build_parser, main

REPO = Path(__file__).resolve().parents[1]
STAGES = ("mesh:", "assembly:", "factorisation:", "condensation:", "eigensolve:")


def help_text(capsys, *command) -> str:
    with pytest.raises(SystemExit) as info:
        build_parser().parse_args([*command, "--help"])
    assert info.value.code == 0
    return capsys.readouterr().out


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"fem-rodmatrix {fem_rodmatrix.__version__}"


def test_top_level_help_is_a_description(capsys):
    text = help_text(capsys)
    assert "Linear buckling of a slender rod" in text and "Console entry point" not in text
    assert "--version" in text and "-q, --quiet" in text


def test_buckle_help_shows_choices_defaults_and_units(capsys):
    text = " ".join(help_text(capsys, "buckle").split())
    for shown in ("--ends {pinned,clamped}", "--outer {free,sleeve,fixed}", "--model {axisym,3d}",
                  "--matrix-ends {sliding,glued,free}", "(default: sleeve)", "(default: mixed)",
                  "--rod-radius-m M rod radius a, in m", "Young's modulus E_r of the rod, in Pa",
                  "(default: 0.0001015)", "--matrix-poisson NU"):
        assert shown in text, shown


def test_sweep_help_lists_every_set_key(capsys):
    from fem_rodmatrix.config import MatrixSpec, RodSpec
    from fem_rodmatrix.study import CaseSpec, EtaGrid

    joined = " ".join(help_text(capsys, "sweep").split())
    for section, cls in (("rod", RodSpec), ("matrix", MatrixSpec), ("eta", EtaGrid), ("case", CaseSpec)):
        part = joined.split(f"{section}.KEY:")[1].split(".KEY:")[0]
        for f in fields(cls):
            assert f.name in part, (section, f.name)
    assert "points=50" in joined and "model=axisym {winkler,axisym,3d}" in joined


def test_quiet_hides_the_stages_and_default_shows_them(capsys):
    argv = ["buckle", "--eta", "1e5", "--level", "coarse", "--json"]
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert all(stage in err for stage in STAGES), err
    assert main(["-q", *argv]) == 0
    captured = capsys.readouterr()
    assert not any(stage in captured.err for stage in STAGES), captured.err
    assert json.loads(captured.out)["f_cr"] == pytest.approx(63.488, rel=1e-4)  # coarse harmonic mesh


def test_buckle_modes_up_to_the_rod_dofs(capsys):
    # coarse meridian mesh: 24 rod elements -> 50 Hermite dofs, 48 free with pinned ends
    assert main(["-q", "buckle", "--eta", "1e5", "--level", "coarse", "--modes", "48", "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["modes"]) == 48
    assert main(["buckle", "--eta", "1e5", "--level", "coarse", "--modes", "49"]) == 2
    assert "invalid modes = 49: allowed an integer in 2..48" in capsys.readouterr().err
    assert main(["buckle", "--eta", "1e5", "--level", "coarse", "--modes", "47", "--ends", "clamped"]) == 2
    assert "2..46" in capsys.readouterr().err  # clamped: w' held too


@pytest.mark.parametrize("modes", ["2", "200"])
def test_winkler_modes_bounds_are_the_message(capsys, modes):
    assert main(["winkler", "--ends", "pinned", "--k", "144", "--modes", modes, "--json"]) == 0
    assert len(json.loads(capsys.readouterr().out)["modes"]) == int(modes)


def test_line_coupling_warns_and_3d_prints_its_stages(capsys):
    assert main(["buckle", "--model", "3d", "--coupling", "line", "--level", "coarse", "--eta", "1e5", "--json"]) == 0
    captured = capsys.readouterr()
    assert "fem-rodmatrix buckle: warning: line coupling" in captured.err and "11 %" in captured.err
    assert all(stage in captured.err for stage in STAGES), captured.err
    out = json.loads(captured.out)
    assert any(w.startswith("line coupling") for w in out["warnings"])
    assert out["f_cr"] > 66  # coarse line mesh: 70.5, 11 % above the surface coupling's 63.4


def _run(*args, stdout=None):
    return subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", *args], stdout=stdout,
                          stderr=subprocess.PIPE, text=True, cwd=REPO, timeout=300)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="no /dev/full")
@pytest.mark.parametrize("argv", [["winkler", "--ends", "pinned", "--k", "1"],
                                  ["buckle", "--eta", "1e5", "--level", "coarse", "--json", "-q"],
                                  ["--version"]])
def test_stdout_on_a_full_device_is_one_error_line(argv):
    with open("/dev/full", "w") as full:
        proc = _run(*argv, stdout=full)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.strip().count("\n") == 0 and "Traceback" not in proc.stderr, proc.stderr
    assert "error: cannot write the output (stdout): No space left on device" in proc.stderr


def test_a_full_disk_names_the_file_and_leaves_nothing(tmp_path, monkeypatch, capsys):
    import fem_rodmatrix.post.winkler_plot as plot

    def full_disk(path, **_):
        Path(path).write_bytes(b"\x89PNG half")  # a partial file, as a real full disk leaves
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(plot, "plot_winkler", full_disk)
    out = tmp_path / "dfk.png"
    assert main(["winkler-plot", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    # the message names the file the user asked for, not the temporary one the writer was filling
    assert err.startswith(f"fem-rodmatrix winkler-plot: error: cannot write plot file {out}: no space left")
    assert "\n" not in err
    assert list(tmp_path.iterdir()) == []


def test_one_compiled_form_for_every_poisson_ratio():
    """mu and lambda are form constants: the form signature (the JIT cache key) does not change with nu."""
    import dolfinx.mesh
    from mpi4py import MPI

    from fem_rodmatrix.dolfinx_compat import fem as dfc
    from fem_rodmatrix.dolfinx_compat import fem3d
    from fem_rodmatrix.fem.axisym import harmonic_energy_form

    meridian = dfc.create_mesh_from_arrays(MPI.COMM_SELF, [[0, 1, 2], [1, 3, 2]],
                                           [[0.0, 1.0], [1.0, 1.0], [0.0, 2.0], [1.0, 2.0]], "triangle")
    harmonic = dfc.vector_space(meridian, 2, True)
    solid = dfc.vector_space(dolfinx.mesh.create_unit_cube(MPI.COMM_SELF, 1, 1, 1), 2, True)
    for build in (lambda nu: harmonic_energy_form(harmonic, nu, True, 6),
                  lambda nu: fem3d.elasticity_form(solid, nu, True, 4)):
        assert build(0.3).signature() == build(0.495).signature()


def test_compiler_chatter_stays_off_stderr(caplog):
    import fem_rodmatrix.dolfinx_compat.fem  # noqa: F401  (installs the filter)

    with caplog.at_level(logging.INFO):  # what distutils does while cffi compiles a form
        logging.info("running build_ext")
        logging.warning("a real warning")
    messages = [r.getMessage() for r in caplog.records]
    assert "running build_ext" not in messages and "a real warning" in messages
