"""A rod shorter than the matrix in the 3D solid-rod model (fem.solid3d_short, issue 16): a rod
spanning the matrix loaded by the platens against the 3D solid-rod model's uniform pre-stress on the
same mesh, the concentric embedded rod against the harmonic short rod (fem.axisym_short) on the
same axial layers (the difference is the 3D section's error: a refinement series shows it fall),
an offset rod's symmetry (f(e) - f(0) ~ e^2, pure plane modes, the split of the pair), the refusals.

Scene S: a fat rod (L/a = 20, E_r = 1 GPa, nu_r = 0.3) centred in a sleeved matrix of radius 5 a and
length 1.5 L, sliding platens, eta = 1e3 (E_r / E_m = 204); the shear lag carries N_max = 0.19 E_r A
eps to it. (At its eps_cr ~ 0.35 the matrix shear at the rod's ends is far beyond small strains: the
result warns; the scene is a linear-model comparison.)"""

from __future__ import annotations

import json

import numpy as np
import pytest
from helpers import MPI_RESULT, run_under_mpi

from fem_rodmatrix.config import MatrixSpec, RodPlacement, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym_short import ShortRodHarmonic, ShortRodMesh
from fem_rodmatrix.fem.solid3d_short import ShortRod3D, short_rod_mesh_size, solve_short_rod_3d
from fem_rodmatrix.fem.solid3d_solidrod import SolidRod3D
from fem_rodmatrix.dolfinx_compat.mesh_io import integrate_one
from fem_rodmatrix.mesh.solid_rod3d import ROD_END_X0, SolidRod3DMesh
from fem_rodmatrix.solve.case import Geometry

LENGTH_M = 0.1
A_M = LENGTH_M / 20
ETA = 1e3
EMBEDDED = RodPlacement(matrix_length_m=1.5 * LENGTH_M)


def scene(outer: str = "sleeve", nu_m: float = 0.45, offset_over_r: float = 0.0) -> Geometry:
    """Scene S (module docstring), the rod's centre at ``offset_over_r`` R from the axis."""
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=A_M, length_m=LENGTH_M, poisson=0.3)
    matrix = MatrixSpec(radius_m=5 * A_M, poisson=nu_m, rod_offset_m=offset_over_r * 5 * A_M)
    return Geometry(outer=outer, matrix_ends="sliding", rod=rod, matrix=matrix)


@pytest.mark.parametrize("outer, nu_m, section, offset, tol", [
    ("free", 0.3, "quarter", 0.0, 1e-9), ("free", 0.3, "full", 0.25, 1e-9), ("sleeve", 0.45, "quarter", 0.0, 1e-9)])
def test_rod_spanning_the_matrix_is_the_uniform_prestress_solid_rod(outer, nu_m, section, offset, tol):
    """A rod spanning the matrix, loaded by the platens, against the 3D solid-rod model loaded by the
    uniform pre-stress P / (pi a^2) on the same mesh (12 axial layers, mixed form, pinned rod ends).
    With a free outer surface and nu_r = nu_m the static field is u = (-x, nu y, nu z) eps up to a
    rigid motion, in the FE space: sigma_xx = -E_r eps exactly, so eps_cr E_r pi a^2 (the applied
    strain as a force, f_applied) is the solid-rod model's f to the eigensolver's convergence
    (measured 1e-12 on the quarter and 1e-11 on the full section of an offset rod, whose sliding
    platens and free outer surface leave the lateral rigid motions to the static solve's reaction-free
    holds; asserted 1e-9), N is uniform and equals E_r A_h eps to round-off (A_h the meshed section,
    integrated over the rod's end face: 1 - 4.9e-5 of pi a^2 on the quarter of 16 around, 1 - 7.8e-4
    on the full section of 8; asserted 2e-3), and the platens carry E_r A_h + eta A_matrix,h
    (A_matrix,h within 2e-3 of pi (R^2 - a^2)). In general the uniform pre-stress P / (pi a^2) acts on
    A_h, so the solid-rod f is eps_cr N pi a^2 / A_h: measured within 5e-13 (free, quarter), 8e-13
    (free, offset, full section) and 2e-11 (sleeve, nu_m = 0.45: the confined rod's stress is E_r
    eps plus the Poisson part of the matrix's radial pressure, 0.99 % above E_r eps, uniform in the
    rod, N uniform to 4e-13); asserted 1e-9."""
    geometry = scene(outer, nu_m, offset)
    mesh = SolidRod3DMesh(n_x=12, n_around=16 if section == "quarter" else 8, n_rod=2 if section == "quarter" else 1,
                          n_r=4 if section == "quarter" else 3, section=section)
    model = ShortRod3D(geometry, RodPlacement(), mesh)
    short = model.result(ETA, "pinned", 2)
    solid = SolidRod3D(geometry, mesh).solve(ETA, "pinned", 2)
    ea, quarters = short.axial_stiffness, 4 if section == "quarter" else 1
    end_face = integrate_one(model.mesh_data.mesh, model.mesh_data.facet_tags, ROD_END_X0)
    area = quarters * end_face / (A_M / LENGTH_M) ** 2  # A_h / a^2
    force = short.static.force
    np.testing.assert_allclose(force, force.mean(), rtol=1e-10)
    # the uniform pre-stress's P acts on the meshed section as P A_h / (pi a^2): its f is N pi a^2 / A_h
    np.testing.assert_allclose(np.array(short.strains) * force.mean() * np.pi / area / np.pi ** 2, solid, rtol=tol)
    assert short.static.residual < 1e-12 and short.buckling.ends == "pinned"
    np.testing.assert_allclose(model.solve(ETA, "pinned", 2), short.buckling.f, rtol=1e-9)  # same solve
    if outer == "free":
        assert force.mean() / ea == pytest.approx(area / np.pi, rel=1e-10)
        assert short.f_applied == pytest.approx(solid[0], rel=tol)
        assert abs(area / np.pi - 1.0) < 2e-3  # A_h / (pi a^2): the O(h^4) geometry error
        r2 = (5 * A_M / LENGTH_M) ** 2 - (A_M / LENGTH_M) ** 2
        assert short.static.platen_force - force.mean() == pytest.approx(ETA * np.pi * r2, rel=2e-3)


def harmonic_reference(formulation_mesh_x: int = 16):
    """The harmonic short rod of scene S on the same axial layers as the 3D one (n_x rod elements
    graded to a / 2 at its ends, the matrix beyond graded from them), radially converged (16 rod, 48
    matrix layers: its radial error < 5e-5, from 8 x 24)."""
    geometry = scene()
    mesh = ShortRodMesh.for_placement(geometry, EMBEDDED, formulation_mesh_x, 16, 48)
    return ShortRodHarmonic(geometry, EMBEDDED, mesh).result(ETA, "pinned", 2)


def section_errors(reference, counts: tuple) -> dict:
    """Relative differences of the 3D short rod (displacement form, the harmonic model's, on the
    quarter of ``counts`` = (n_around, n_rod, n_r), 16 rod elements) to the harmonic reference."""
    n_around, n_rod, n_r = counts
    mesh = SolidRod3DMesh(n_x=16, n_around=n_around, n_rod=n_rod, n_r=n_r, section="quarter")
    model = ShortRod3D(scene(), EMBEDDED, mesh, formulation="displacement")
    assert short_rod_mesh_size(scene(), EMBEDDED, mesh, mixed=False)[0] == model.n_all  # the estimate is exact
    result = model.result(ETA, "pinned", 2)
    x, n_ref = reference.static.x, reference.static.force
    assert np.allclose(result.static.x, x, rtol=0, atol=1e-12)  # the same axial node planes
    gap = np.abs(result.static.force - n_ref) / n_ref.max()
    interior = (x > x[0] + A_M / LENGTH_M) & (x < x[-1] - A_M / LENGTH_M)
    return {"strains": np.array(result.strains[:2]) / np.array(reference.strains[:2]) - 1.0,
            "peak": result.static.force.max() / n_ref.max() - 1.0, "interior": gap[interior].max(), "ends": gap.max(),
            "efficiency": result.transfer_efficiency / reference.transfer_efficiency - 1.0,
            "slip": result.static.slip / reference.static.slip - 1.0, "result": result}


def test_concentric_short_rod_is_the_harmonic_one_to_its_section_error():
    """Scene S on the quarter, 16 around, 2 rod and 6 matrix layers (32,955 dofs), in the harmonic
    model's displacement form on its axial layers: the difference to the harmonic short rod is the
    3D section's error. Measured: eps_1 / eps_2 -1.16e-3 / -4.2e-4, N_max +9.4e-4, the profile N(x)
    within 1.2e-3 of N_max more than a from the rod's ends and 9.8e-3 at them (the end faces' stress
    singularity), the transfer efficiency +9.4e-4. At 24 around (3, 9 layers) these fall to -4.6e-4
    / -2.3e-4, +3.3e-4, 4.7e-4, 4.0e-3 (observed order 2.3-2.6, slow test below), at 8 around (1, 3)
    they are -4.3e-3 / +6.3e-4, +5.0e-3, 5.8e-3, 3.5e-2: the gap is the section's discretisation
    error. Asserted: 2.5x the measured values. The rod's ends are embedded (ends label
    ``embedded``), the critical mode is local with n = 2 as the harmonic model's."""
    reference = harmonic_reference()
    gap = section_errors(reference, (16, 2, 6))
    assert np.all(np.abs(gap["strains"]) < 2.5 * np.array([1.16e-3, 4.2e-4]))
    assert abs(gap["peak"]) < 2.5 * 9.4e-4 and abs(gap["efficiency"]) < 2.5 * 9.4e-4
    assert gap["interior"] < 2.5 * 1.2e-3 and gap["ends"] < 2.5 * 9.8e-3
    assert abs(gap["slip"]) < 2.5 * 2.2e-4  # the shear-strain warning's slip
    result = gap["result"]
    fields = json.loads(json.dumps(result.to_json()))["short_rod"]  # buckle --json's object, JSON-safe
    assert fields["critical_strain"] == result.critical_strain and len(fields["force_profile"]["x_m"]) == 41
    assert result.buckling.warnings  # eps_cr ~ 0.35 shears the matrix far beyond small strains
    assert result.buckling.ends == "embedded" and result.transfer_efficiency == pytest.approx(0.19, abs=0.01)
    assert [m.n for m in result.buckling.modes] == [m.n for m in reference.buckling.modes]
    assert result.f_peak == pytest.approx(result.f_applied * result.transfer_efficiency, rel=1e-12)


@pytest.mark.parametrize("outer, matrix_ends, matrix_prestress, strain_gap, peak_gap", [
    ("sleeve", "sliding", True, 2.9e-4, 9.4e-4), ("fixed", "sliding", False, 1.5e-3, 9.4e-4),
    ("free", "glued", False, 2.6e-3, 2.1e-3)])
def test_other_conditions_follow_the_harmonic_short_rod(outer, matrix_ends, matrix_prestress, strain_gap, peak_gap):
    """The other platen / outer conditions and the matrix's pre-stress in K_G, on the quarter of the
    concentric test (16 around, 2, 6 layers, displacement form) against the harmonic short rod on the
    same axial layers: the largest gap of eps_1, eps_2 measured 2.9e-4 (sleeve, K_G with the matrix's
    sigma_xx: eps_cr falls from 0.35 to 0.039, the matrix's own pre-stress dominating in scene S),
    1.5e-3 (fixed outer surface: Cox's rigid tube), 2.6e-3 (glued platens, free outer surface; 9.9e-3
    at 8 around: the section error), N_max 9.4e-4, 9.4e-4, 2.1e-3; asserted 2.5x. (The fixed outer
    surface's platen force is not compared: the corner where platen and tube meet splits its singular
    reaction between them by the mesh, 13 % / 6.8 % apart at 8 / 16 around.)"""
    base = scene(outer)
    geometry = Geometry(outer=outer, matrix_ends=matrix_ends, rod=base.rod, matrix=base.matrix)
    harmonic = ShortRodHarmonic(geometry, EMBEDDED, ShortRodMesh.for_placement(geometry, EMBEDDED, 16, 16, 48))
    static_h = harmonic.prestress(ETA)
    eps_h = harmonic.eigenpairs(ETA, "pinned", 2, static_h, matrix_prestress=matrix_prestress)[0]
    mesh = SolidRod3DMesh(n_x=16, n_around=16, n_rod=2, n_r=6, section="quarter")
    model = ShortRod3D(geometry, EMBEDDED, mesh, formulation="displacement")
    static = model.prestress(ETA)
    eps = model.eigenpairs(ETA, "pinned", 2, static, matrix_prestress=matrix_prestress)[0]
    assert np.max(np.abs(eps / eps_h[:2] - 1.0)) < 2.5 * strain_gap
    assert abs(static.force.max() / static_h.force.max() - 1.0) < 2.5 * peak_gap


def _mpi_values() -> dict:
    """The offset short rod of the symmetry test at e = R / 4 (the full section's static holds of the
    lateral rigid motions do not apply here: sleeve)."""
    mesh = SolidRod3DMesh(n_x=16, n_around=8, n_rod=1, n_r=3, section="full")
    result = ShortRod3D(scene(offset_over_r=0.25), EMBEDDED, mesh).result(ETA, "pinned", 2)
    return {"strains": list(result.strains), "force": result.static.force.tolist(),
            "platen": result.static.platen_force, "planes": [m.plane for m in result.buckling.modes]}


@pytest.mark.mpi
@pytest.mark.slow
def test_mpi_two_ranks_agree_with_serial():
    """2 ranks against 1 (collective static solve, force profile and labels): measured eps 1.4e-14,
    N_max 5e-15; asserted 1e-9 (round-off of two factorisation orders)."""
    parallel, serial = run_under_mpi(__file__), _mpi_values()
    assert parallel["planes"] == serial["planes"]
    for key in ("strains", "force", "platen"):
        np.testing.assert_allclose(parallel[key], serial[key], rtol=1e-9, err_msg=key)


@pytest.mark.slow
def test_the_gap_to_the_harmonic_short_rod_falls_with_the_section_mesh():
    """The refinement pair 16 -> 24 around (layers 2, 6 -> 3, 9: h / 1.5) of the test above: the gaps
    of eps_1, N_max, the interior and the end profile fall by more than 1.5^1.5 = 1.84 (measured
    factors 2.5, 2.8, 2.6, 2.5: order 2.3-2.6, the singular end corners keep it below 4; eps_2's,
    1.8, is not asserted). 70,395 dofs, ~20 s at load 2.5."""
    reference = harmonic_reference()
    coarse, fine = (section_errors(reference, counts) for counts in ((16, 2, 6), (24, 3, 9)))
    assert abs(fine["strains"][0]) < abs(coarse["strains"][0]) / 1.84
    for key in ("peak", "interior", "ends"):
        assert abs(fine[key]) < abs(coarse[key]) / 1.84, key


@pytest.mark.slow
def test_mixed_form_is_closer_to_the_axially_converged_force():
    """The default (mixed) form is free of the displacement form's end-zone stiffness: the peak force
    against the harmonic short rod's axially converged one (64 rod elements graded to a / 16, 16 x 48
    layers) on the axial layers (16, a / 2) and (32, a / 4): the harmonic model measured +5.5e-3 /
    +1.9e-3, the mixed 3D one on a coarse section (8 around, 1, 3 layers) +1.4e-3 / +7.0e-4 (its
    section error then dominates: +9.4e-4 at (64, a / 16)). Asserted: the mixed 3D closer on both, and
    within 3e-3."""
    geometry = scene()
    best = ShortRodHarmonic(geometry, EMBEDDED, ShortRodMesh.graded(0.05, 64, 16, 48, end_size_over_a=1 / 16))
    n_best = best.prestress(ETA).force.max()
    for n_x, end_size in ((16, 0.5), (32, 0.25)):
        axial = ShortRodMesh.graded(0.05, n_x, 16, 48, end_size_over_a=end_size)
        harmonic = ShortRodHarmonic(geometry, EMBEDDED, axial)
        mesh = SolidRod3DMesh(n_x=n_x, n_around=8, n_rod=1, n_r=3, section="quarter")
        solid = ShortRod3D(geometry, EMBEDDED, mesh, end_size_over_a=end_size)
        gap_h, gap_3d = (abs(m.prestress(ETA).force.max() / n_best - 1.0) for m in (harmonic, solid))
        assert gap_3d < gap_h and gap_3d < 3e-3


def test_offset_short_rod_keeps_the_symmetry_of_the_scene():
    """Scene S with the rod at e = 0, R / 8, R / 4 from the axis along y (full section, 8 around, 1
    and 3 layers, 31,188 dofs each). The mirror z -> -z makes every mode a pure y- or z-plane mode and
    e -> -e makes eps_cr(e) even: (eps(R/4) - eps(0)) / (eps(R/8) - eps(0)) = 4 + O(e^2), measured
    4.29 (asserted 3.6..5); the concentric pair (degenerate at e = 0 to < 1e-6) splits, the critical
    mode across the offset (plane z, n = 2) as in the 3D beam model's offset scene (docs/scenes.md):
    f 10.8440, 10.8454, 10.8508 (z) against 10.8707, 10.9657 (y) at R/8, R/4; the split grows as e^2
    too (measured ratio 4.6 of f_y - f_z; asserted 3.6..5.5). The rod nearer the sleeve takes less
    force (N_max 306.2, 304.3, 298.2 E_r I_r / L^2 per unit strain)."""
    results = {}
    for e in (0.0, 0.125, 0.25):
        mesh = SolidRod3DMesh(n_x=16, n_around=8, n_rod=1, n_r=3, section="full")
        results[e] = ShortRod3D(scene(offset_over_r=e), EMBEDDED, mesh).result(ETA, "pinned", 2)
    eps = {e: r.critical_strain for e, r in results.items()}
    assert 3.6 < (eps[0.25] - eps[0.0]) / (eps[0.125] - eps[0.0]) < 5.0
    assert results[0.0].buckling.modes[0].plane == "yz"
    split = {}
    for e in (0.125, 0.25):
        modes = results[e].buckling.modes
        assert [(m.n, m.plane) for m in modes[:2]] == [(2, "z"), (2, "y")]
        split[e] = modes[1].f - modes[0].f
    assert 3.6 < split[0.25] / split[0.125] < 5.5
    peaks = [results[e].static.force.max() for e in (0.0, 0.125, 0.25)]
    assert peaks[0] > peaks[1] > peaks[2]


def test_refusals():
    """One ParameterError naming the parameter, before any mesh: free platens (they compress
    nothing), a rod longer than the matrix, a rod end outside it, eta <= 0, the quarter of an offset
    rod, an end grading that does not fit the rod's elements or a negative end size, a bad
    formulation."""
    with pytest.raises(ParameterError, match="matrix_ends.*sliding, glued"):
        ShortRod3D(Geometry(outer="sleeve", matrix_ends="free", rod=scene().rod, matrix=scene().matrix), EMBEDDED)
    with pytest.raises(ParameterError, match="matrix_length_m"):
        ShortRod3D(scene(), RodPlacement(matrix_length_m=0.5 * LENGTH_M))
    with pytest.raises(ParameterError, match="rod_start_m"):
        ShortRod3D(scene(), RodPlacement(matrix_length_m=1.5 * LENGTH_M, rod_start_m=0.06))
    for eta in (0.0, -1.0):
        with pytest.raises(ParameterError, match="eta"):
            solve_short_rod_3d(scene(), EMBEDDED, eta)
    with pytest.raises(ParameterError, match="section"):
        ShortRod3D(scene(offset_over_r=0.25), EMBEDDED, SolidRod3DMesh(n_x=16, n_around=8, section="quarter"))
    with pytest.raises(ParameterError, match="rod_end_size.*fits the rod's 8 elements"):  # the harmonic's grading
        ShortRod3D(scene(), EMBEDDED, SolidRod3DMesh(n_x=8, n_around=8, section="quarter"))
    with pytest.raises(ParameterError, match="rod_end_size_over_a"):
        ShortRod3D(scene(), EMBEDDED, end_size_over_a=-1.0)
    with pytest.raises(ParameterError, match="formulation"):
        ShortRod3D(scene(), EMBEDDED, formulation="hybrid")


if __name__ == "__main__":  # the parallel side of the MPI test
    from mpi4py import MPI

    values = _mpi_values()
    if MPI.COMM_WORLD.rank == 0:
        print(MPI_RESULT + json.dumps(values), flush=True)
