"""The winkler CLI: JSON fields, values, bad input (exit 2, no traceback)."""

import json
import subprocess
import sys

import pytest

from fem_rodmatrix.cli import main


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", *args], capture_output=True, text=True)


def test_json_fields_and_values(capsys):
    assert main(["winkler", "--ends", "pinned", "--k", "144", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"ends", "k", "eta", "f_cr", "delta_f_over_f_cr", "critical_n", "modes"}
    # k = 144 = 3^2 4^2: modes 3 and 4 degenerate at f = 25 (paper 001 eq 6)
    assert out["f_cr"] == pytest.approx(25.0) and out["delta_f_over_f_cr"] == pytest.approx(0.0, abs=1e-14)
    forces = [m["f"] for m in out["modes"]]
    assert forces == sorted(forces) and {m["n"] for m in out["modes"][:2]} == {3, 4}
    assert set(out["modes"][0]) == {"n", "f", "family"}


def test_eta_path_reports_k_and_modulus(capsys):
    assert main(["winkler", "--ends", "clamped", "--eta", "1e5", "--foundation", "eq7", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["eta"] == 1e5 and out["k"] > 0 and out["f_cr"] > 4.0
    # E_m = eta E_r I_r / L^4 with the paper's rod: 59e9 * pi (101.5e-6)^4 / 4 / 0.097^4 * 1e5
    assert out["matrix_youngs_modulus_pa"] == pytest.approx(1e5 * 59e9 * 3.141592653589793 * 101.5e-6**4 / 4 / 0.097**4)


@pytest.mark.parametrize(
    "args, parameter",
    [
        (["--ends", "pinned", "--k", "-1"], "k"),
        (["--ends", "pinned", "--eta", "-3"], "eta"),
        (["--ends", "hinged", "--k", "1"], "ends"),
        (["--ends", "pinned", "--eta", "1e5", "--foundation", "abaqus"], "foundation"),
        (["--ends", "pinned", "--eta", "1e5", "--matrix-poisson", "0.5"], "matrix_poisson"),
        (["--ends", "pinned", "--eta", "1e5", "--matrix-radius-m", "1e-5"], "rod_radius_m"),
        (["--ends", "pinned", "--eta", "1e5", "--length-m", "0"], "length_m"),
    ],
)
def test_bad_input_exit_2_without_traceback(args, parameter):
    proc = run_cli("winkler", *args)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and parameter in proc.stderr
    assert proc.stdout == ""


def test_winkler_plot_writes_png(tmp_path):
    out = tmp_path / "w.png"
    assert main(["winkler-plot", "--out", str(out), "--k-max", "700"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert list(tmp_path.iterdir()) == [out]  # no partial file left behind


def test_help_lists_subcommands():
    proc = run_cli("--help")
    assert proc.returncode == 0 and "winkler" in proc.stdout and "winkler-plot" in proc.stdout
