"""--accuracy on axisymmetric scenes (solve.accuracy): the harmonic mesh and rod theory chosen from the
a-priori estimates deliver f_1, f_2 within the request against the exact analytic references."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix import models
from fem_rodmatrix.analytic.reference import winkler_spectrum
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.accuracy import accuracy_warnings, choose_harmonic
from fem_rodmatrix.solve.case import Geometry

PAPER = Geometry(outer="sleeve")  # the paper's FE case: a/L = 1.05e-3, R = 1 cm, nu_m = 0.495
FAT = Geometry(outer="sleeve", rod=RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1, poisson=0.3),
               matrix=MatrixSpec(radius_m=0.01, poisson=0.45))


def _delivered(geometry, eta, ends, rel):
    choice = choose_harmonic(geometry, eta, ends, rel)
    prepared = models.prepare("axisym", geometry, models.ModelOptions(n_x=choice.n_x, n_r=choice.n_r,
                                                                      rod_theory=choice.rod_theory))
    f = np.array([m.f for m in prepared.solve(eta, ends, n_modes=2).modes][:2])
    exact, _ = winkler_spectrum(eta, ends, geometry.rod, geometry.matrix, "exact-finite", "sleeve", n_modes=2,
                                rod_theory="timoshenko")
    return choice, float(np.max(np.abs(f / exact.forces[:2] - 1)))


@pytest.mark.parametrize("eta,ends,rel", [(1e5, "pinned", 1e-3), (1e7, "clamped", 1e-3), (1e5, "clamped", 1e-4)])
def test_paper_wire_meets_the_request(eta, ends, rel):
    """Against the analytic Timoshenko reference (exact-finite; the closer of the two beam theories to
    a solid rod): measured 4.5e-4, 2.9e-4, 5.3e-5 for the requests 1e-3, 1e-3, 1e-4 (the estimates
    5.6e-4, 6.3e-4, 7.6e-5), on meshes of 24 x 14 (EB), 79 x 14 and 37 x 22 (Timoshenko)."""
    choice, error = _delivered(PAPER, eta, ends, rel)
    assert error <= rel and choice.estimate <= rel
    assert accuracy_warnings(choice, rel) == ()


def test_fat_rod_switches_rod_theory_and_says_where_beams_stop():
    """Issue 14's fat rod (L/a = 100): the Euler-Bernoulli error (~1.5-1.8 %) is above any request,
    so the Timoshenko rod is chosen (delivered 6.8e-4 at 1e-2, against 1.8e-2 for the EB rod); at
    1e-4 (clamped) its own residual against the solid rod (~7.5e-4, 0.3 (m a/L)^2, m = 5) is out of
    reach: warned."""
    choice, error = _delivered(FAT, 12732.0, "pinned", 1e-2)
    assert choice.rod_theory == "timoshenko" and error <= 1e-2
    tight = choose_harmonic(FAT, 12732.0, "clamped", 1e-4)
    (line,) = accuracy_warnings(tight, 1e-4)
    assert "solid rod" in line and tight.rod_theory == "timoshenko"


def test_tighter_requests_take_more_elements_and_bad_ones_are_refused():
    loose, tight = (choose_harmonic(PAPER, 1e7, "pinned", r) for r in (1e-2, 1e-4))
    assert tight.n_x > loose.n_x and tight.n_r > loose.n_r
    for bad in (0.0, 0.5, -1e-3, True):
        with pytest.raises(ParameterError) as err:
            choose_harmonic(PAPER, 1e5, "pinned", bad)
        assert err.value.parameter == "accuracy"


def test_buckle_accuracy_on_the_command_line(capsys):
    """``buckle --accuracy 1e-3``: the chosen mesh and estimate are in the JSON mesh description, and
    f_cr is within the request of the analytic reference (measured 4.5e-4, the case above)."""
    import json

    from fem_rodmatrix.cli import main

    assert main(["-q", "buckle", "--eta", "1e5", "--accuracy", "1e-3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    choice = out["mesh"]["accuracy_choice"]
    assert out["mesh"]["accuracy"] == 1e-3 and (out["mesh"]["n_x"], out["mesh"]["n_r"]) == (choice["n_x"], choice["n_r"])
    exact, _ = winkler_spectrum(1e5, "pinned", PAPER.rod, PAPER.matrix, "exact-finite", "sleeve", n_modes=2,
                                rod_theory="timoshenko")
    assert out["f_cr"] == pytest.approx(exact.f_cr, rel=1e-3)


# -- scenes without axisymmetry: the 3D model's mesh from the cross-section estimate (issue 16) ---------------
A_M = PAPER.rod.radius_m
OFFSET = Geometry(outer="sleeve", matrix=MatrixSpec(radius_m=0.01, rod_offset_m=0.0025))  # e = R/4
PAIR = Geometry(outer="sleeve", matrix=MatrixSpec(radius_m=0.01, rod_positions_m=[[-5 * A_M, 0.0], [5 * A_M, 0.0]]))


def test_the_model_follows_the_scene():
    """The harmonic model for the concentric cylinder (today's choice, unchanged), the 3D model for an
    offset rod and for two rods; forcing the harmonic model on an offset scene is refused."""
    from fem_rodmatrix.solve.accuracy3d_choice import choose_model

    assert choose_model(PAPER, 1e5, "pinned", 1e-3) == choose_harmonic(PAPER, 1e5, "pinned", 1e-3)
    for scene in (OFFSET, PAIR):
        choice = choose_model(scene, 1e5, "pinned", 1e-3)
        assert choice.model == "3d" and choice.as_dict()["model"] == "3d" and choice.estimate <= 1e-3
    with pytest.raises(ParameterError) as err:
        choose_model(OFFSET, 1e5, "pinned", 1e-3, model="axisym")
    assert err.value.parameter == "model"


def test_3d_choice_tightens_with_the_request_and_stays_in_the_budget():
    """Tighter requests take more estimated dofs; each choice's estimate is within its request; the
    chosen MeshSpec resolves to the counts the choice states (nothing meshed)."""
    from fem_rodmatrix.mesh import resolve_sizes
    from fem_rodmatrix.solve.accuracy3d import choose_3d, estimated_dofs

    for scene in (OFFSET, PAIR):
        choices = [choose_3d(scene, 1e5, "pinned", rel) for rel in (1e-2, 3e-3, 1e-3)]
        assert [c.dofs_estimate for c in choices] == sorted(c.dofs_estimate for c in choices)
        for rel, c in zip((1e-2, 3e-3, 1e-3), choices):
            sizes = resolve_sizes(scene.rod, scene.matrix, c.mesh_spec, warn=False)
            assert c.estimate <= rel and sizes.axial_layers == c.n_axial and sizes.radial_layers == c.radial_layers
            assert estimated_dofs(sizes, c.elements_around_hole) == c.dofs_estimate


def test_3d_request_beyond_the_budget_is_refused_with_the_reachable_range():
    """A request the 3D model cannot meet within the mesh budget: one line naming accuracy and the
    range it can meet (here a budget of 60k dofs, so that 1e-3 is out of reach)."""
    from fem_rodmatrix.solve.accuracy3d import choose_3d, reachable_accuracy

    reach = reachable_accuracy(OFFSET, 1e5, "pinned", max_dofs=6e4)
    assert 1e-3 < reach < 1e-2
    with pytest.raises(ParameterError) as err:
        choose_3d(OFFSET, 1e5, "pinned", 1e-3, max_dofs=6e4)
    message = str(err.value)
    assert err.value.parameter == "accuracy" and "\n" not in message and f"[{reach:.2g}, 0.05]" in message
    assert choose_3d(OFFSET, 1e5, "pinned", 1.05 * reach, max_dofs=6e4).dofs_estimate <= 6e4


def _solve_3d(geometry, eta, ends, rel, n_modes=4):
    """(choice, f of the lowest distinct modes) of the 3D model on the mesh choose_3d picks."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel
    from fem_rodmatrix.solve.accuracy3d import choose_3d
    from fem_rodmatrix.solve.case import BucklingCase

    choice = choose_3d(geometry, eta, ends, rel)
    case = BucklingCase(eta=eta, ends=ends, outer=geometry.outer, matrix=geometry.matrix, rod=geometry.rod)
    result = Solid3DModel(case, choice.mesh_spec).solve(eta, ends, n_modes=n_modes)
    return choice, result


def _exact(eta, ends, n_modes=2):
    exact, _ = winkler_spectrum(eta, ends, PAPER.rod, PAPER.matrix, "exact-finite", "sleeve", n_modes=n_modes)
    return np.sort(exact.forces[:n_modes])


def test_3d_estimate_bounds_the_concentric_error():
    """The calibration scene (the concentric rod, whose exact-finite foundation is the 3D model's
    reference on the same geometry) at the coarsest request: 12 rod elements, 12 around, q = 1.9
    (27.6k dofs); measured -3.10e-3 / -3.02e-3 on f_1, f_2 (benchmarks/results/accuracy3d_full.json),
    estimate 7.4e-3 (2.4x). The three chosen terms are those fitted in docs/resolution.md."""
    choice, result = _solve_3d(PAPER, 1e5, "pinned", 1e-2)
    f = np.array([m.f for m in result.modes][:2])
    error = np.max(np.abs(f / _exact(1e5, "pinned") - 1))
    assert (choice.n_axial, choice.elements_around_hole) == (12, 12)
    assert 1e-3 < error <= choice.estimate_mesh <= 1e-2


#: e = R/4 at eta = 1e5: f_1 (across the offset) and f_2 (along it) over the concentric f_cr on the same
#: 3D mesh, measured on the mesh chosen for 3e-4 (38 rod elements, 28 around, q = 1.4, 417k dofs on the
#: half section; benchmarks/results/accuracy3d_offset_fine.json): 63.73117 / 63.47179 and 63.98590 /
#: 63.47179. The shift is mesh-converged far below the requests: the 1e-3 mesh's ratios differ by
#: 6.0e-5 (the reference's uncertainty), the 3e-3 mesh's by 1.2e-4
OFFSET_SHIFT = (63.73116617572969 / 63.471793375983154, 63.98590246214682 / 63.471793375983154)


def test_offset_rod_within_its_estimate_against_an_independent_reference():
    """A scene without a closed form: the offset rod e = R/4 on the mesh chosen for 1e-2 (13 rod
    elements, 12 around, 29.9k dofs) against the exact concentric f_cr times the offset's shift measured
    on the 3e-4 mesh (OFFSET_SHIFT, uncertain by ~6e-5). Measured -1.85e-3 (across), -1.84e-3 (along),
    estimate 8.1e-3 (4.4x); the critical mode lies across the offset (docs/scenes.md)."""
    choice, result = _solve_3d(OFFSET, 1e5, "pinned", 1e-2)
    f = np.array([m.f for m in result.modes][:2])
    reference = _exact(1e5, "pinned")[0] * np.array(OFFSET_SHIFT)
    error = np.max(np.abs(f / reference - 1))
    assert choice.model == "3d" and 1e-3 < error <= choice.estimate_mesh <= 1e-2
    assert abs(dict(result.mesh)["mode_plane_angles_deg"][0] - 90.0) < 1e-4


@pytest.mark.parametrize("rel", [3e-3, pytest.param(1e-3, marks=pytest.mark.slow)])
def test_large_block_within_its_estimate_against_the_unbounded_foundation(rel):
    """A scene outside the calibration: a square block of half-width L (outer faces fixed; R/a = 956
    against 99 calibrated; the mirror-built block O-grid, 16 around the hole for 12 asked), eta = 1e4,
    against the exact unbounded foundation (analytic exact-infinite, f_cr = 18.0849, n = 3). The held
    faces add ~exp(-2 q W) ~ 1e-8 at W = L (q = 3 pi / L; docs/scenes.md: +2.27 % at L/4 falling 13x
    by L/2), so the difference is the mesh's. Measured on f_1, f_2: +1.21e-3 / +1.05e-3 at 3e-3 (12 rod
    elements, q = 2; estimate 2.8e-3, 2.3x), +7.2e-4 / +4.8e-4 at 1e-3 (17, N = 16, q = 1.75; estimate
    9.3e-4, 1.3x: the tightest margin measured, the block's corner cells being outside the fit)."""
    block = Geometry(outer="fixed", matrix=MatrixSpec(shape="block", block_half_width_m=PAPER.rod.length_m))
    choice, result = _solve_3d(block, 1e4, "pinned", rel)
    spectrum, _ = winkler_spectrum(1e4, "pinned", PAPER.rod, MatrixSpec(), foundation="exact-infinite", outer="free",
                                   n_modes=2)
    f = np.array([m.f for m in result.modes][:2])
    error = np.max(np.abs(f / np.sort(spectrum.forces[:2]) - 1))
    assert error <= choice.estimate_mesh <= rel


#: two rods 10 a apart, eta = 1e5: f_1 (n = 5, in phase along y), f_2 on the mesh chosen for 1e-3 (24 rod
#: elements, 16 around, q = 1.5, 157k dofs), corrected by the centred single rod's error on the same
#: section mesh (f x f_exact,cr / f_single,cr): 50.08369 / 53.58873 and 50.08713 / 53.59113 from two
#: builds of that mesh (benchmarks/results/accuracy3d.json, accuracy3d_full.json; the section's
#: triangulation is not the same from one build to the next), their mean here; uncertain by ~3e-4 (the
#: corrected values of the 3e-3 and 1e-3 meshes differ by 2.0e-4 / 2.8e-4 in the two builds)
PAIR_REFERENCE = ((50.083685661220166 + 50.0871337553724) / 2, (53.58873391273701 + 53.59112743957174) / 2)


@pytest.mark.slow
def test_two_rods_within_their_estimate_against_the_finer_corrected_reference():
    """The pair on the mesh chosen for 3e-3 (16 rod elements, 12 around, 60k dofs, ~25 s): within its
    mesh estimate (2.6e-3) of PAIR_REFERENCE; measured 2.0e-4 and 2.8e-4 in the two builds; both rods
    in phase in the critical mode (docs/scenes.md)."""
    choice, result = _solve_3d(PAIR, 1e5, "pinned", 3e-3)
    f = np.array([m.f for m in result.modes][:2])
    error = np.max(np.abs(f / np.array(PAIR_REFERENCE) - 1))
    assert choice.model == "3d" and error + 3e-4 <= choice.estimate_mesh <= 3e-3
    assert min(dict(result.mesh)["mode_rod_correlations"][0]) > 0.99


def test_choice_summary_names_the_model_and_the_estimate():
    from fem_rodmatrix.solve.accuracy3d_choice import choice_summary, choose_model

    for scene, model in ((PAPER, "harmonic model"), (OFFSET, "3d model")):
        choice = choose_model(scene, 1e5, "pinned", 1e-3)
        line = choice_summary(choice, 1e-3)
        assert "\n" not in line and model in line and f"estimate {choice.estimate:.2g}" in line


def test_mesh_estimate_of_the_named_levels_bounds_their_measured_errors():
    """The estimate of a given mesh (the 3D default and fine levels, eta = 1e5 pinned): their measured
    f_1..f_2 errors against the exact-finite foundation are 3.5e-4 / 5.5e-4 (default, 87.6k dofs;
    benchmarks/results/accuracy3d_calibration.json row axial-25 is the same mesh) and 1.75e-4 (fine f_cr,
    benchmarks/results/solid3d_surface.json); nothing for the tet mesh (not fitted)."""
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d
    from fem_rodmatrix.mesh import mesh_spec_for_level
    from fem_rodmatrix.solve.accuracy3d import mesh_estimate

    default, fine = (mesh_estimate(PAPER, mesh_spec_3d(level), 1e5, "pinned")["estimate"] for level in ("default", "fine"))
    assert 5.5e-4 <= default < 2e-3 and 1.75e-4 <= fine < default
    assert mesh_estimate(PAPER, mesh_spec_for_level("default", "surface", "tet"), 1e5, "pinned") is None


def test_3d_choice_says_where_the_scene_leaves_the_calibration():
    """eta = 1e6 and a free outer surface lie outside the calibration (sleeve, sliding ends, eta 1e3..1e5):
    the warnings say so; the calibrated offset scene at 1e-3 has none."""
    from fem_rodmatrix.solve.accuracy3d import accuracy_warnings_3d, choose_3d

    assert accuracy_warnings_3d(choose_3d(OFFSET, 1e5, "pinned", 1e-3), 1e-3) == ()
    free = Geometry(outer="free", matrix=OFFSET.matrix)
    lines = accuracy_warnings_3d(choose_3d(free, 1e6, "pinned", 3e-3), 3e-3)
    assert len(lines) == 2 and "eta = 1e+06" in lines[0] and "outer free" in lines[1]
