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
    # k = 144 = 3^2 4^2: modes 3 and 4 degenerate at f = 25 (Su et al. 2014 eq 6)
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
        # a 2e75-function Galerkin basis (ValueError: Maximum allowed size exceeded)
        (["--ends", "clamped", "--k", "1e300"], "k"),
        (["--ends", "pinned", "--k", "1", "--modes", "100000000000000000000"], "modes"),
        # printed a negative f_cr with exit 0
        (["--ends", "clamped", "--eta", "1e40"], "eta"),
        # inf / inf in the exact foundation: RuntimeWarning, then a 60-value "invalid k = [nan ...]"
        (["--ends", "pinned", "--eta", "1e5", "--matrix-radius-m", "1e300"], "matrix_radius_m"),
        (["--ends", "pinned", "--eta", "1e5", "--rod-radius-m", "1e-120"], "rod_radius_m"),  # RodSpec: L/a <= 1e6
        # eq 8 has ln(2 L / (n a)) <= 0 from n = 4: a 400-value "invalid k" message
        (["--ends", "pinned", "--eta", "1e5", "--rod-radius-m", "0.05", "--matrix-radius-m", "0.1", "--foundation",
          "eq8"], "rod_radius_m"),
        # free outer surface with q R < 1e-5: K ~ (q R)^4 lost its digits
        (["--ends", "clamped", "--eta", "1e5", "--rod-radius-m", "1e-7", "--matrix-radius-m", "2e-7", "--outer",
          "free"], "matrix_radius_m"),
    ],
)
def test_bad_input_exit_2_without_traceback(args, parameter):
    assert_refused(run_cli("winkler", *args), parameter)


def assert_refused(proc, parameter):
    """Exit 2, one stderr line "...: error: ..." naming the parameter, no traceback, nothing on stdout."""
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "error:" in lines[0] and parameter in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr and proc.stdout == ""


def test_pinned_constant_k_beyond_60_half_waves(capsys):
    # k = 100^4: f_100 = 2 * 100^2 = 20000 (eq 4); a 60-term spectrum printed 31377.8 at n = 60
    assert main(["winkler", "--ends", "pinned", "--k", "1e8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["critical_n"] == 100 and out["f_cr"] == pytest.approx(20000.0, rel=1e-15)


@pytest.mark.parametrize(
    "out, k_max, parameter",
    [
        ("afile/x.png", "1e4", "out"),  # parent is a regular file: NotADirectoryError before
        ("/proc/x.png", "1e4", "out"),  # FileNotFoundError for /proc/x.png.part.png before
        ("p.png", "1e300", "k_max"),  # asked clamped_degeneracy_k for ~1e75 roots: never finished
    ],
)
def test_winkler_plot_refusals(tmp_path, out, k_max, parameter):
    (tmp_path / "afile").write_text("not a directory")
    proc = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "winkler-plot", "--out", out, "--k-max", k_max],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert_refused(proc, parameter)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]


def test_winkler_plot_writes_png(tmp_path):
    out = tmp_path / "w.png"
    assert main(["winkler-plot", "--out", str(out), "--k-max", "700"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
    assert list(tmp_path.iterdir()) == [out]  # no partial file left behind


def test_help_lists_subcommands():
    proc = run_cli("--help")
    assert proc.returncode == 0 and "winkler" in proc.stdout and "winkler-plot" in proc.stdout
