"""Numerical stress tests (issue 7): every case either returns residual-checked eigenpairs that agree
with the exact reference, or is refused with a reason; never a silent wrong answer, never NaN.

Ranges: eta from 1 to 1e8; nu in {0.3, 0.45, 0.495, 0.499, 0.4999}, mixed and displacement
formulations; E_r/E_m up to 1e9 (``E_r/E_m = (4/pi) (L/a)^4 / eta``); a/L from 1e-4 to 1e-1; R/L from
0.02 to 10. Mainly the harmonic model (fast); the 3D model on its coarse mesh in the slow tier.

Reference: pinned rod, sliding matrix ends, outer ``free`` or ``sleeve``: ``f_n = n^2 + k_n / n^2``
with k_n from the exact finite-R foundation, exact for the 3D problem; clamped rod: the rod Galerkin
problem on the sine-diagonal exact foundation (semi-analytic; its Galerkin basis grows with the
half-wave count, :func:`fem_rodmatrix.analytic.winkler.galerkin_basis_size` -- a fixed 40-function
basis was 2.1 % too high at eta = 1e8: 2532.8 instead of 2481.0).

Contract checked by :func:`assess` (mirrors :mod:`fem_rodmatrix.solve.resolution`):

* refused: ``ParameterError`` whose message names the remedy (rod element size / count, or the
  mixed formulation);
* accepted without a resolution warning: the two lowest f agree with the reference to TOL_CLEAN;
* accepted with an "under-resolved" warning (estimated error 0.1-1 %): agree to TOL_WARNED;
* always: every residual < 1e-8, every f finite, the JSON of the result has no NaN.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
import warnings

import numpy as np
import pytest

from fem_rodmatrix.analytic import winkler
from fem_rodmatrix.analytic.foundation import k_from_eta
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.case import BucklingCase

L = 0.097
PAPER_A = 101.5e-6 / L  # a/L of the paper's rod
PAPER_R = 0.01 / L
TOL_CLEAN = 1.5e-3
TOL_WARNED = 1.5e-2
ETAS = [1.0, 1e2, 1e4, 1e5, 1e6, 1e7, 1e8]


def make_case(a_over_l=PAPER_A, r_over_l=PAPER_R, nu=0.495, outer="sleeve", matrix_ends="sliding"):
    return BucklingCase(eta=1.0, outer=outer, matrix_ends=matrix_ends, rod=RodSpec(radius_m=a_over_l * L),
                        matrix=MatrixSpec(radius_m=r_over_l * L, poisson=nu))


def rod_over_matrix_modulus(case, eta) -> float:
    """E_r / E_m = (4 / pi) (L / a)^4 / eta (from eta = E_m L^4 / (E_r I_r))."""
    return 4.0 / np.pi * (1.0 / case.a_over_l) ** 4 / eta


def exact_reference(case, eta, ends, n=2):
    """Lowest ``n`` exact f (sliding matrix ends, outer free or sleeve), or None where none exists."""
    if case.matrix_ends != "sliding" or case.outer not in ("free", "sleeve"):
        return None
    nn = np.arange(1, 801)
    k = k_from_eta(eta, nn, case.rod, case.matrix, "exact-finite", case.outer)
    pinned = nn**2 + k / nn**2
    if ends == "pinned":
        return np.sort(pinned)[:n]
    return winkler.clamped_galerkin_spectrum(k_sine=k[:400], n_modes=n).forces


def build(case, level="default", formulation="mixed", **mesh):
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # slenderness warnings of extreme geometries are expected
        return AxisymModel(case, MeridianMeshSpec(level=level, **mesh), formulation=formulation)


def assess(model, eta, ends):
    """'refused', 'clean' or 'warned' (asserting the contract); also returns the error or the message."""
    try:
        res = model.solve(eta, ends, n_modes=4)
    except ParameterError as exc:
        text = str(exc)
        assert exc.parameter in ("rod_element_size_m", "formulation"), text
        assert re.search(r"<= [0-9.e+-]+ m \(>= \d+ rod elements", text) or "mixed" in text, text
        return "refused", text
    assert res.residual_max < 1e-8, res.residual_max
    assert np.all(np.isfinite(res.f)) and res.f.size >= 2
    json.dumps(res.to_json(), allow_nan=False)  # no NaN reaches an output
    # "under-resolved: ..." concerns the modes that define f_cr / Delta f (not "higher reported modes
    # ..." nor "local modes (a global mode is critical): ...")
    warned = any(w.startswith("under-resolved") for w in res.warnings)
    ref = exact_reference(model.case, eta, ends)
    if ref is None:
        return ("warned" if warned else "clean"), None
    err = float(np.max(np.abs(np.sort(res.f)[:2] / ref - 1)))
    tol = TOL_WARNED if warned else TOL_CLEAN
    assert err < tol, (f"silent wrong answer: eta={eta:g} {ends} a/L={model.case.a_over_l:g} R/L="
                       f"{model.case.r_over_l:g} nu={model.case.matrix.poisson} {model.formulation}: error "
                       f"{err:.2e} > {tol:g} (warnings: {res.warnings})")
    return ("warned" if warned else "clean"), err


# ------------------------------------------------------------------------------- fast sample
@pytest.fixture(scope="module")
def paper_default():
    return build(make_case())


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_eta_from_1_to_1e8_on_the_default_mesh(paper_default, ends):
    outcomes = {eta: assess(paper_default, eta, ends)[0] for eta in ETAS}
    assert outcomes[1e8] == "refused", outcomes  # n_cr = 33 on 48 rod elements: 1.5 per half-wave
    assert all(outcomes[eta] == "clean" for eta in ETAS[:-2]), outcomes


def test_refusal_names_a_mesh_that_then_resolves_it():
    case = make_case()
    with pytest.raises(ParameterError) as info:
        build(case, level="coarse").solve(1e7, "pinned")
    needed = int(re.search(r">= (\d+) rod elements", str(info.value)).group(1))
    outcome, err = assess(build(case, n_x=needed), 1e7, "pinned")
    assert outcome == "clean" and err < 1e-3, (needed, outcome, err)


def test_nearly_incompressible_matrix():
    # mixed form: fine at nu = 0.4999 (no locking)
    outcome, err = assess(build(make_case(nu=0.4999), level="coarse"), 1e5, "clamped")
    assert outcome in ("clean", "warned") and err < 1e-3, (outcome, err)
    # displacement form: refused outright above nu = 0.499 ...
    with pytest.raises(ParameterError) as info:
        build(make_case(nu=0.4999), formulation="displacement")
    assert info.value.parameter == "formulation" and "mixed" in info.value.allowed
    # ... and by its locking estimate where the mesh is too coarse for it
    model = build(make_case(nu=0.495), level="coarse", formulation="displacement")
    assert assess(model, 1e5, "pinned")[0] == "warned"
    assert assess(model, 1e6, "pinned")[0] == "refused"


def test_stiffness_ratio_1e9_thin_rod_wide_matrix():
    case = make_case(a_over_l=1e-4, r_over_l=10.0, outer="free")
    eta = 4.0 / np.pi * 1e16 / 1e9  # E_r / E_m = 1e9
    assert rod_over_matrix_modulus(case, eta) == pytest.approx(1e9)
    model = build(case)
    for ends in ("pinned", "clamped"):
        assert assess(model, eta, ends)[0] in ("clean", "warned")


def test_fat_rod_in_a_stiff_matrix_is_refused_for_clamped_ends():
    """a/L = 0.1: with E_r/E_m ~ 13 fine; with E_r/E_m ~ 0.13 the foundation stiffens with n as fast as
    the rod does (no Winkler balance below n = 67 > 24 elements): clamped ends refused, pinned ones
    (pure sines) still exact."""
    model = build(make_case(a_over_l=0.1, r_over_l=1.0), level="coarse")
    assert assess(model, 1e3, "clamped")[0] == "clean"
    assert assess(model, 1e5, "pinned")[0] == "clean"
    outcome, text = assess(model, 1e5, "clamped")
    assert outcome == "refused" and "boundary layer" in text


def test_no_nan_in_cli_json(tmp_path):
    """Bare rod (participation undefined) and a thin free matrix whose every computed mode is a column
    mode (f_cr over local modes undefined): the JSON has nulls, never NaN."""
    def strict(text):
        return json.loads(text, parse_constant=lambda c: pytest.fail(f"{c} in JSON output"))

    base = [sys.executable, "-m", "fem_rodmatrix.cli", "buckle", "--level", "coarse", "--json"]
    bare = subprocess.run(base + ["--eta", "0"], capture_output=True, text=True, timeout=300)
    assert bare.returncode == 0, bare.stderr
    assert strict(bare.stdout)["f_cr"] == pytest.approx(1.0, rel=1e-3)
    thin = subprocess.run(base + ["--eta", "1e3", "--outer", "free", "--matrix-radius-m", "0.00194", "--modes", "2"],
                          capture_output=True, text=True, timeout=300)
    assert thin.returncode == 0, thin.stderr
    data = strict(thin.stdout)
    assert data["global_modes"] and "global" in thin.stderr


# --------------------------------------------------------------------------------- slow tier
@pytest.mark.slow
@pytest.mark.parametrize("formulation", ["mixed", "displacement"])
@pytest.mark.parametrize("nu", [0.3, 0.45, 0.495, 0.499, 0.4999])
def test_poisson_ratio_grid(nu, formulation):
    case = make_case(nu=nu)
    if formulation == "displacement" and nu > 0.499:
        with pytest.raises(ParameterError):
            build(case, formulation=formulation)
        return
    model = build(case, formulation=formulation)
    outcomes = {}
    for ends in ("pinned", "clamped"):
        for eta in ETAS:
            outcomes[ends, eta] = assess(model, eta, ends)[0]
    assert outcomes["pinned", 1e8] == "refused"
    if formulation == "mixed":
        assert all(outcomes[e, eta] == "clean" for e in ("pinned", "clamped") for eta in ETAS[:-2]), outcomes


GEOMETRIES = [(a, r) for a in (1e-4, 1e-3, 1e-2, 1e-1) for r in (0.02, 0.1, 1.0, 10.0) if r > 1.5 * a]


@pytest.mark.slow
@pytest.mark.parametrize("outer", ["sleeve", "free"])
@pytest.mark.parametrize("a_over_l,r_over_l", GEOMETRIES)
def test_geometry_grid(a_over_l, r_over_l, outer):
    model = build(make_case(a_over_l=a_over_l, r_over_l=r_over_l, outer=outer))
    results = {}
    for ends in ("pinned", "clamped"):
        for eta in (1.0, 1e3, 1e5, 1e7):
            results[ends, eta] = assess(model, eta, ends)[0]
    assert results["pinned", 1.0] == "clean" and results["clamped", 1.0] == "clean", results


@pytest.mark.slow
@pytest.mark.parametrize("a_over_l,r_over_l", [(1e-4, 0.02), (1e-4, 10.0), (PAPER_A, PAPER_R), (1e-2, 1.0)])
def test_stiffness_ratio_up_to_1e9(a_over_l, r_over_l):
    case = make_case(a_over_l=a_over_l, r_over_l=r_over_l)
    model = build(case)
    for ratio in (1e9, 1e7, 1e5):
        eta = 4.0 / np.pi / a_over_l**4 / ratio
        if eta > 1e12:
            continue
        for ends in ("pinned", "clamped"):
            assess(model, eta, ends)


@pytest.mark.slow
def test_eta_1e8_resolved_on_the_suggested_mesh():
    case = make_case()
    for ends in ("pinned", "clamped"):
        with pytest.raises(ParameterError) as info:
            build(case).solve(1e8, ends)
        needed = int(re.search(r">= (\d+) rod elements", str(info.value)).group(1))
        outcome, err = assess(build(case, n_x=needed), 1e8, ends)
        assert outcome == "clean" and err < 1e-3, (ends, needed, err)


@pytest.mark.slow
def test_glued_ends_and_fixed_outer_return_checked_pairs():
    """No exact reference: residual-checked, finite, and the resolution check still applies."""
    model = build(make_case(outer="fixed", matrix_ends="glued"))
    outcomes = [assess(model, eta, ends)[0] for ends in ("pinned", "clamped") for eta in (1e3, 1e5, 1e8)]
    assert outcomes[2] == outcomes[5] == "refused"


THIN_STUDY = ('[study]\nname = "thin"\nends = ["pinned", "clamped"]\n[matrix]\nradius_m = 0.00194\n'
              '[eta]\nstart = 1e2\nstop = 1e5\npoints = 3\nspacing = "log"\n'
              '[[case]]\nmodel = "axisym"\nouter = "free"\nmesh = "coarse"\nmodes = 2\n'
              '[[case]]\nmodel = "winkler"\nouter = "free"\n')


@pytest.fixture(scope="module")
def thin_sweep(tmp_path_factory):
    """A sweep through a thin free matrix (R/L = 0.02): at small eta every computed mode is global."""
    tmp = tmp_path_factory.mktemp("thin")
    (tmp / "thin.toml").write_text(THIN_STUDY)
    out = tmp / "run"
    proc = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "sweep", "--study", str(tmp / "thin.toml"),
                           "--out", str(out), "--no-report"], capture_output=True, text=True, timeout=600)
    return proc, out


@pytest.mark.slow
def test_sweep_outputs_have_no_nan(thin_sweep):
    proc, out = thin_sweep
    assert proc.returncode == 0, proc.stderr[-3000:]
    for name in ("results.csv", "results.json", "results.jsonl"):
        text = (out / name).read_text()
        assert not re.search(r"\bnan\b|\binf\b|NaN|Infinity", text, re.IGNORECASE), name
    rows = json.loads((out / "results.json").read_text())["rows"]
    assert any(r["f_cr"] is None or r["delta_f_over_f_cr"] is None for r in rows)
    assert all(r["residual_max"] < 1e-8 for r in rows)


@pytest.mark.slow
def test_report_of_a_sweep_without_local_modes(thin_sweep):
    proc, out = thin_sweep
    assert proc.returncode == 0
    report = subprocess.run([sys.executable, "-m", "fem_rodmatrix.cli", "report", str(out)], capture_output=True,
                            text=True, timeout=600)
    assert report.returncode == 0 and "Traceback" not in report.stderr, report.stderr[-2000:]


# ------------------------------------------------------------------------------ 3D, slow tier
@pytest.fixture(scope="module")
def coarse_3d():
    from fem_rodmatrix.fem.solid3d import Solid3DModel, mesh_spec_3d

    case = make_case()
    return Solid3DModel(case, mesh_spec_3d("coarse", "surface", case.matrix))


def _check_3d(model, res):
    """The resolution check the 3D model should make (issue 7 report): the same call as the harmonic one."""
    from fem_rodmatrix.solve.resolution import check_modes

    return check_modes(model.beam.nodes, res.modes, model.case, res.eta, res.ends, model.formulation)


@pytest.mark.slow
@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_3d_coarse_agrees_where_resolved(coarse_3d, ends):
    for eta in (1e3, 1e5):
        res = coarse_3d.solve(eta, ends, n_modes=3)
        ref = exact_reference(coarse_3d.case, eta, ends)
        assert res.residual_max < 1e-8
        assert abs(res.f_cr / ref[0] - 1) < 5e-3, (eta, res.f_cr, ref[0])  # 3D coarse discretisation error
        _check_3d(coarse_3d, res)  # accepted by the check (a warning at most)


@pytest.mark.slow
@pytest.mark.parametrize("eta", [1e6, 1e7])
def test_3d_model_refuses_under_resolved_case_itself(coarse_3d, eta):
    """13 rod elements: at eta = 1e6 (n_cr = 10) the unchecked 3D answer was 3.9 % low, at 1e7
    (n_cr = 18) 20 % low (measured before the check was wired in): the model must refuse, naming the
    rod element size."""
    with pytest.raises(ParameterError) as info:
        coarse_3d.solve(eta, "pinned", n_modes=3)
    assert info.value.parameter == "rod_element_size_m"


@pytest.mark.parametrize("n_x", [35, 48])
def test_error_model_matches_a_measurement(n_x):
    """The a-priori estimate e(x) = 0.18 x^-6.3 (solve.resolution) against an error measured here: the
    paper's case (pinned, sleeve, sliding ends) at eta = 1e7, where the exact reference has n_cr = 18,
    on n_x = 35 / 48 rod elements (x = 1.94 / 2.67 per half-wave; measured -2.8e-3 / -4.0e-4)."""
    from fem_rodmatrix.solve.resolution import estimated_error

    case, eta = make_case(), 1e7
    ref = exact_reference(case, eta, "pinned", n=1)[0]
    res = build(case, n_x=n_x, n_r=24).solve(eta, "pinned", n_modes=4)
    assert res.critical_n == 18
    measured = abs(res.f_cr / ref - 1)
    assert 0.7 < estimated_error(n_x / 18) / measured < 1.3, (n_x, estimated_error(n_x / 18), measured)


def test_error_model_for_the_displacement_form():
    """Values of the fit itself (solve.resolution docstring: nu = 0.495, x = 8 measured 7.5e-4)."""
    from fem_rodmatrix.solve.resolution import estimated_error
    assert estimated_error(8.0, "displacement", 0.495) == pytest.approx(9.8e-4, rel=0.3)  # measured 7.5e-4
    assert math.isinf(__import__("fem_rodmatrix.solve.resolution", fromlist=["x"]).elements_needed(
        1e-6, "displacement", 0.499))


@pytest.mark.parametrize("gap_over_a,eta,mesh", [(0.02, 1e3, {}), (0.0049, 1e5, {"rod_element_size_m": 0.0006})])
def test_thin_matrix_gap_is_never_a_silent_wrong_answer(gap_over_a, eta, mesh):
    """Issue 11: R/a = 1.02 at eta = 1e3 was 0.155 % off 'clean' (> TOL_CLEAN), R = 1.02e-4 m at eta = 1e5
    0.55 % off with an estimate of 0.083 %; both now carry the under-resolution warning."""
    model = build(make_case(r_over_l=PAPER_A * (1 + gap_over_a)), **mesh)
    assert assess(model, eta, "pinned")[0] == "warned"
