"""The Euler-Bernoulli rod's error estimate and its warning (issue 14; docs/rod_theory.md section 7).

The estimate ``e = pi^2 m^2 (phi min(m^2/f, 1) + (a/L)^2/4)`` (``m = n`` pinned, ``n + 1`` clamped;
fem_rodmatrix/analytic/rod_theory_error.py) is checked against (i) the closed forms of the
shear-deformable rod (an independent first-order check), (ii) the Euler-Bernoulli vs Timoshenko
difference measured with the harmonic model (benchmarks/bench_rod_theory_error.py: estimate /
measured 0.99-1.08 pinned, 0.92-1.29 clamped where the error is below 10 %, so the tests allow the
factor 1.3 either way), (iii) issue 14's solid-rod peer. Coarse meshes, ~0.3 s per solve."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from fem_rodmatrix.analytic import timoshenko as closed
from fem_rodmatrix.analytic.rod_theory_error import estimate_for_result, estimate_from_modes, mode_error
from fem_rodmatrix.api import prepare
from fem_rodmatrix.cli import main
from fem_rodmatrix.config import MatrixSpec, RodSpec, eta_from_matrix_modulus
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.result import ModeRecord
from fem_rodmatrix.rod.timoshenko import phi_total_solid_circle
from fem_rodmatrix.solve import resolution
from fem_rodmatrix.solve.case import Geometry

#: the fit's stated factor (estimate / measured) over the benchmark grid where the error is < 10 %
FIT_FACTOR = 1.3
#: the paper's geometry with a thick rod: L = 0.097 m, a = L / 100 (R = 1 cm, nu_m = 0.495)
THICK = Geometry(rod=RodSpec(59e9, 0.00097, 0.097, 0.3), matrix=MatrixSpec(0.01, 0.495))
THICK_CLI = ["--rod-radius-m", "0.00097", "--level", "coarse", "--modes", "4"]


def _local(result):
    return [(m.n, m.f) for m in result.modes if m.kind == "local"]


def test_pinned_estimate_is_the_first_order_closed_form():
    """Pinned sine on a Winkler bed: e is the first-order expansion of
    ``pinned_force(n, phi, k, g2)`` (analytic/timoshenko.py, exact), so at L/a = 2000 the two agree to
    O(e^2) relative (e ~ 1e-4 here: 1e-3 is a margin of 10x over e)."""
    a_l = 5e-4
    phi, g2 = phi_total_solid_circle(1.0, a_l, 0.3), a_l**2 / 4
    for n, k in [(1, 0.0), (3, 50.0), (6, 988.9)]:  # bare, light bed, the paper's k_6 at eta = 1e5
        f_eb = float(closed.pinned_force(n, 0.0, k))
        exact = f_eb / float(closed.pinned_force(n, phi, k, g2)) - 1
        assert mode_error(n, f_eb, a_l, 0.3, "pinned") == pytest.approx(exact, rel=1e-3)


def test_clamped_rule_on_the_bare_rod_closed_forms():
    """Bare clamped rod (closed forms of analytic/timoshenko.py): mode 1 (1 - cos 2 pi x, label 1) is
    exactly m = 2 to first order (the pinned formula at q = 2 pi); the antisymmetric mode 2 (f =
    8.183, label 2, m = 3, bending share capped at 1) is 2.4 % above the closed form's shift
    (tan(al/2) = (1 - lambda phi) al/2: shear also enters through the end condition), inside 5 %."""
    a_l = 5e-4
    phi, g2 = phi_total_solid_circle(1.0, a_l, 0.3), a_l**2 / 4
    eb = closed.clamped_forces(0.0, 0.0, 2)
    exact = eb / closed.clamped_forces(phi, g2, 2) - 1
    assert mode_error(1, eb[0], a_l, 0.3, "clamped") == pytest.approx(exact[0], rel=1e-3)
    assert 1.0 < mode_error(2, eb[1], a_l, 0.3, "clamped") / exact[1] < 1.05


@pytest.mark.parametrize("ends,eta,l_over_a", [("pinned", 1e5, 100), ("clamped", 1e5, 100), ("clamped", 1e4, 200)])
def test_estimate_against_the_measured_timoshenko_difference(ends, eta, l_over_a):
    """Both rods on the same coarse mesh (its error cancels in the difference: coarse and default
    agree to 5 %, benchmark). Measured (benchmark, coarse): estimate / measured 1.05, 1.09, 1.00."""
    g = Geometry(rod=RodSpec(59e9, 0.097 / l_over_a, 0.097, 0.3), matrix=MatrixSpec(0.01, 0.495))
    eb = prepare("axisym", g, level="coarse").solve(eta, ends, 6)
    ti = prepare("axisym", g, level="coarse", rod_theory="timoshenko").solve(eta, ends, 6)
    measured = eb.f_cr / ti.f_cr - 1
    assert measured > 1e-3  # the case is one the warning is for
    ratio = estimate_for_result(eb).f_cr / measured
    assert 1 / FIT_FACTOR < ratio < FIT_FACTOR, (ratio, measured)
    if ends == "pinned":  # Delta f/f_cr: every mode shifted by its own e (benchmark: 1.00-1.18 on sliding ends)
        est = estimate_for_result(eb).delta_f_over_f_cr
        assert est / (eb.delta_f_over_f_cr - ti.delta_f_over_f_cr) == pytest.approx(1.0, abs=0.2)
    else:  # clamped: a bound only (benchmark: measured 0.0015-0.82 of it)
        est = estimate_for_result(eb)
        assert est.delta_is_bound and abs(eb.delta_f_over_f_cr - ti.delta_f_over_f_cr) < est.delta_f_over_f_cr


def test_thick_clamped_rod_against_the_solid_rod_peer():
    """Issue 14's case (L = 0.1 m, a = 1 mm, R = 1 cm, E_r = 1e9, nu_m = 0.45, eta = 12732, clamped):
    the peer's f_1 is 1.46 % below the Euler-Bernoulli rod, an EB error of 1 / (1 - 0.0146) - 1 =
    1.48 %; estimated 1.88 % (1.27x, inside the fit's factor)."""
    rod = RodSpec(1e9, 1e-3, 0.1, 0.3)
    g = Geometry(rod=rod, matrix=MatrixSpec(0.01, 0.45))
    eb = prepare("axisym", g, level="coarse").solve(eta_from_matrix_modulus(1e5, rod), "clamped", 4)
    peer = 1 / (1 - 0.0146) - 1
    assert 1 / FIT_FACTOR < estimate_for_result(eb).f_cr / peer < FIT_FACTOR


def test_estimate_scales_as_a_over_l_squared():
    """At fixed (n, f) every term carries (a/L)^2: doubling a/L multiplies e by 4 (to round-off)."""
    for ends in ("pinned", "clamped"):
        for n, f in [(2, 10.2), (7, 92.7), (12, 335.0)]:
            ratio = mode_error(n, f, 0.02, 0.3, ends) / mode_error(n, f, 0.01, 0.3, ends)
            assert ratio == pytest.approx(4.0, rel=1e-12)


def test_warning_threshold_is_one_permille():
    """rod_theory_warnings fires exactly when the estimate exceeds 1e-3 (a/L chosen on either side)."""
    modes = [ModeRecord(92.7, 7, "y", "local"), ModeRecord(93.5, 6, "y", "local")]
    e_unit = mode_error(7, 92.7, 1.0 / 1000, 0.3, "pinned") * 1000**2  # e = e_unit (a/L)^2
    a_edge = math.sqrt(1e-3 / e_unit)
    for factor, warns in [(0.95, False), (1.05, True)]:
        a_l = a_edge * factor
        rod = RodSpec(59e9, a_l * 0.097, 0.097, 0.3)
        assert bool(resolution.rod_theory_warnings(modes, rod, "pinned")) is warns


def test_thick_rod_warns_in_the_cli_and_json(capsys):
    """L/a = 100, eta = 1e5, pinned: estimated 3.1 % (measured 3.0 %): one line naming the option."""
    assert main(["buckle", "--eta", "1e5", *THICK_CLI, "--json"]) == 0
    captured = capsys.readouterr()
    lines = [w for w in captured.err.splitlines() if "Euler-Bernoulli rod" in w]
    assert len(lines) == 1 and "--rod-theory timoshenko" in lines[0], captured.err
    warnings = [w for w in json.loads(captured.out)["warnings"] if w.startswith("Euler-Bernoulli rod")]
    assert len(warnings) == 1 and warnings[0] in lines[0]
    estimate = float(re.search(r"estimated ([0-9.]+)%", warnings[0]).group(1)) / 100
    assert 1 / FIT_FACTOR < estimate / 0.0295 < FIT_FACTOR  # measured 2.95 % on this mesh (benchmark)


def test_no_warning_with_the_timoshenko_rod(capsys):
    assert main(["buckle", "--eta", "1e5", *THICK_CLI, "--rod-theory", "timoshenko", "--json"]) == 0
    captured = capsys.readouterr()
    assert "Euler-Bernoulli rod" not in captured.err
    assert not any("Euler-Bernoulli rod" in w for w in json.loads(captured.out)["warnings"])


@pytest.mark.parametrize("eta,ends", [(1e5, "pinned"), (2.69e5, "pinned"), (2.69e5, "clamped")])
def test_paper_wire_does_not_warn(capsys, eta, ends):
    """a = 101.5 um, L = 9.7 cm over the paper's eta range (top 2.69e5): estimate 2.6e-4 .. ~4e-4
    (measured 2.6e-4 at 1e5, pinned), below 1e-3."""
    assert main(["buckle", "--eta", f"{eta:g}", "--ends", ends, "--level", "coarse", "--modes", "4"]) == 0
    assert "Euler-Bernoulli rod" not in capsys.readouterr().err
    result = prepare("axisym", Geometry(), level="coarse").solve(eta, ends, 4)
    assert 1e-4 < estimate_for_result(result).f_cr < 6e-4


def test_the_line_names_the_timoshenko_rod():
    """Every model has --rod-theory timoshenko (winkler: the analytic references; axisym and 3d: the
    FE rod, docs/rod_theory.md 5 and 9): the line ends by naming it."""
    winkler = prepare("winkler", THICK).solve(1e5, "pinned", 4)
    (line,) = resolution.result_rod_theory_warnings(winkler)
    assert line.endswith("use --rod-theory timoshenko")


def test_check_modes_adds_it_only_when_told_the_rod_theory():
    """check_modes: rod_theory None (callers that do not say) adds nothing; euler-bernoulli adds the
    warning; timoshenko does not."""
    result = prepare("winkler", THICK).solve(1e5, "pinned", 4)
    nodes = np.linspace(0.0, 1.0, 97)
    texts = {}
    for theory in (None, "euler-bernoulli", "timoshenko"):
        res = resolution.check_modes(nodes, result.modes, THICK, 1e5, "pinned", rod_theory=theory)
        texts[theory] = [w for w in res.warnings if w.startswith("Euler-Bernoulli rod")]
    assert texts[None] == [] and texts["timoshenko"] == [] and len(texts["euler-bernoulli"]) == 1


@pytest.mark.parametrize("call", [
    lambda: mode_error(0, 10.0, 0.01),
    lambda: mode_error(2, -1.0, 0.01),
    lambda: mode_error(2, 10.0, 1.5),
    lambda: mode_error(2, 10.0, 0.01, 0.7),
    lambda: mode_error(2, 10.0, 0.01, 0.3, "free"),
    lambda: estimate_from_modes([], 0.01),
])
def test_bad_input_is_a_parameter_error(call):
    with pytest.raises(ParameterError):
        call()
