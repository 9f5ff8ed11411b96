"""The solid-rod reference of the 3D model (fem.solid3d_solidrod, mesh.solid_rod3d; issue 14): on the
concentric scene against the harmonic solid-rod model (fem.axisym_solid: the same continuum, Fourier
mode 1 exact), the bare rod against the Timoshenko closed form (analytic.timoshenko) within the 3D
effects the harmonic tests allow, and a convergence series of the section mesh.

The comparison meshes share the axial discretisation (n_x Q2 layers in both models), so the
difference to the harmonic model radially converged (16 rod, 48 matrix layers: its radial error
< 1e-7, measured against 32 x 96) is the 3D model's section error alone. Measured section errors
(docs/solid_rod3d.md), scene A below, f_1 / f_2: n_around 8 (1 rod layer, 3 matrix layers)
+5.3e-3 / +2.0e-3, 12 (2, 6) +1.19e-3 / +3.7e-4, 16 (2, 6) +5.0e-4 / +1.8e-4, 24 (3, 6) +2.2e-4 /
+0.97e-4 (observed order ~2: the stress singularity where the rod-matrix interface meets the end
faces; from above, as a displacement discretisation)."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.analytic.timoshenko import pinned_force
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.fem.axisym_solid import SolidRodHarmonic, SolidRodMesh
from fem_rodmatrix.fem.solid3d_solidrod import SolidRod3D, require_solid_eta, solid_rod_mesh
from fem_rodmatrix.mesh.solid_rod3d import SolidRod3DMesh
from fem_rodmatrix.rod.timoshenko import phi_total_solid_circle
from fem_rodmatrix.solve.case import Geometry

LENGTH_M = 0.1
SLENDERNESS = 20.0


def fat_geometry(ratio: float = 5.0, matrix_poisson: float = 0.45) -> Geometry:
    """Scene A: a fat rod (L/a = 20, E_r = 1 GPa, nu_r = 0.3) in a sleeve of R = ratio a, sliding ends."""
    a = LENGTH_M / SLENDERNESS
    rod = RodSpec(youngs_modulus_pa=1e9, radius_m=a, length_m=LENGTH_M, poisson=0.3)
    return Geometry(outer="sleeve", matrix_ends="sliding", rod=rod,
                    matrix=MatrixSpec(radius_m=ratio * a, poisson=matrix_poisson))


def _harmonic_reference(geometry: Geometry, eta: float, n_x: int) -> np.ndarray:
    """The harmonic solid-rod model on the same axial layers, radially converged (16 x 48)."""
    return SolidRodHarmonic(geometry, SolidRodMesh(n_x=n_x, n_rod=16, n_r=48)).solve(eta, "pinned", 2)


def test_concentric_3d_solid_rod_is_the_harmonic_one_to_its_section_error():
    """Scene A, eta = 1e3, pinned: f_1 (n = 2, antisymmetric) and f_2 (n = 3, symmetric) of the 3D
    solid-rod model in the harmonic model's displacement form (16 axial layers, 12 around, 2 rod
    and 6 matrix layers: 42,867 dofs) against the
    harmonic solid-rod model on the same axial layers: measured +1.19e-3 / +3.7e-4 (the section error
    above: it falls to +2.2e-4 / +0.97e-4 at 24 around); asserted above the harmonic value and within
    2.5e-3, twice the larger. The y/z twins of the concentric scene are degenerate to < 1e-6 and
    merged; the labels are the harmonic model's."""
    geometry, eta = fat_geometry(), 1e3
    mesh = SolidRod3DMesh(n_x=16, n_around=12, n_rod=2, n_r=6)
    model = SolidRod3D(geometry, mesh, formulation="displacement")
    assert model.n_all == mesh.estimated_dofs(mixed=False) == 42867
    result = model.result(eta, "pinned", 2)
    reference = _harmonic_reference(geometry, eta, 16)
    error = result.f[:2] / reference - 1.0
    assert np.all(error > 0) and np.all(error < 2.5e-3)
    assert [(m.n, m.symmetry, m.plane, m.kind) for m in result.modes] == [
        (2, "antisymmetric", "yz", "local"), (3, "symmetric", "yz", "local")]
    assert result.residual_max < 1e-12 and result.model == "3d" and result.coupling == "solid"


def test_bare_solid_rod_is_timoshenko_up_to_3d_terms():
    """The bare pinned rod (L/a = 20; eta = 1e-6 in a sleeve of R = 2a holds nothing: its Winkler
    share is ~1e-7 of f) on 20 axial layers, 12 around, 2 rod and 2 matrix layers (the default mixed
    form, 30,987 dofs; the displacement form gives the same f to 1e-11):
    against the harmonic solid rod on the same axial layers measured -9.9e-5 / -9.0e-5 (n = 1, 2;
    the section's geometry: the mesh's I_r is 3.1e-4 and its area 1.6e-4 low at 12 around), asserted
    3e-4; against the Timoshenko rod with the tilting-section term (P_E / (1 + P_E / (kappa G A)),
    Cowper's kappa) the 3D residual of tests/test_axisym_solid.py: measured 7.4e-4 / 2.8e-3 there,
    i.e. 0.30 (n a / L)^2 and 0.28 (n a / L)^2, asserted in the same band 0.15-0.5 (n a / L)^2 (the
    axial mesh error of 20 layers, 5e-5 / 2.1e-4, is inside it)."""
    geometry, eta = fat_geometry(ratio=2.0, matrix_poisson=0.3), 1e-6
    mesh = SolidRod3DMesh(n_x=20, n_around=12, n_rod=2, n_r=2)
    model = SolidRod3D(geometry, mesh)
    assert model.n_all == mesh.estimated_dofs(mixed=True) == 30987
    f = model.solve(eta, "pinned", 2)
    harmonic = SolidRodHarmonic(geometry, SolidRodMesh(n_x=20, n_rod=16, n_r=8)).solve(eta, "pinned", 2)
    np.testing.assert_allclose(f, harmonic, rtol=3e-4)
    a = LENGTH_M / SLENDERNESS
    beam = pinned_force([1, 2], phi_total_solid_circle(LENGTH_M, a, 0.3), 0.0, 0.25 / SLENDERNESS ** 2)
    for n, d in enumerate(f / beam - 1.0, start=1):
        scale = (n / SLENDERNESS) ** 2
        assert 0.15 * scale < d < 0.5 * scale


def test_offset_rod_modes_come_singly_and_stiffer_towards_the_wall():
    """Scene A with the rod's centre at e = 2a (its surface 2a from the sleeve): no quarter-turn
    symmetry, so every eigenpair is its own mode, in the plane y (towards the wall) or z (along it).
    On 12 around (the 3D beam model in brackets, an Euler-Bernoulli rod: 5-16 % above at this L/a = 20)
    measured n = 3: f_z 11.236, f_y 11.493 (13.006, 13.267); n = 2: f_z 11.638, f_y 12.701 (12.187,
    13.294); concentric n = 2, 3: 10.914, 11.031. Asserted on a coarse mesh (8 around, 1 rod and 3
    matrix layers: its section error ~5e-3 against gaps of 2-9 %): each n's z mode below its y mode
    and both above the concentric rod's, as the beam model orders them."""
    geometry = fat_geometry()
    offset = Geometry(outer="sleeve", matrix_ends="sliding", rod=geometry.rod,
                      matrix=MatrixSpec(radius_m=geometry.matrix.radius_m, poisson=0.45,
                                        rod_offset_m=2 * geometry.rod.radius_m))
    mesh = SolidRod3DMesh(n_x=16, n_around=8, n_rod=1, n_r=3)
    modes = SolidRod3D(offset, mesh).result(1e3, "pinned", 4).modes
    concentric = SolidRod3D(geometry, mesh).solve(1e3, "pinned", 2)  # n = 2, 3
    f = {(m.n, m.plane): m.f for m in modes}
    assert sorted(f) == [(2, "y"), (2, "z"), (3, "y"), (3, "z")]
    for n, f_concentric in zip((2, 3), concentric):
        assert f_concentric < f[n, "z"] < f[n, "y"]


def test_quarter_section_is_the_full_one_to_its_mesh_error():
    """The concentric scene's y-plane family on the quadrant y, z >= 0 (u_x = u_z = 0 on y = 0, u_z = 0
    on z = 0; 16 around, 2 rod and 6 matrix layers: 16,731 dofs against 58,707 for the full section):
    scene A, displacement form, f_1 / f_2 measured 10.916390 / 11.032936 against the full section's
    10.916406 / 11.032983 (a different core: axis-aligned against a diamond), 1.5e-6 / 4.3e-6 apart,
    against the section errors of 5.0e-4 / 1.8e-4 both share (the harmonic reference on the same
    axial layers): asserted within 2.5e-3 of it (the full section's bound at 12 around), above it,
    and the pair once, labelled as the harmonic model."""
    geometry, eta = fat_geometry(), 1e3
    mesh = SolidRod3DMesh(n_x=16, n_around=16, n_rod=2, n_r=6, section="quarter")
    model = SolidRod3D(geometry, mesh, formulation="displacement")
    assert model.n_all == mesh.estimated_dofs(mixed=False) == 16731
    result = model.result(eta, "pinned", 2)
    error = result.f / _harmonic_reference(geometry, eta, 16) - 1.0
    assert np.all(error > 0) and np.all(error < 2.5e-3)
    assert [(m.n, m.symmetry, m.plane) for m in result.modes] == [(2, "antisymmetric", "yz"), (3, "symmetric", "yz")]


@pytest.mark.slow
def test_issue_case_against_the_independent_solid_peer():
    """Issue 14's clamped fat rod (L/a = 100, R = 10a, eta = 12732, nu_m = 0.45, sleeve, sliding) on the
    quarter section, 100 axial layers, 16 around, 2 rod and 12 matrix layers (mixed, 175,010 dofs,
    23 s, 2.4 GB at load 1.9): f_1..f_4 against the peer's solid-rod values (tests/test_axisym_solid.py,
    20-node hexahedra in another FE code, converged to 2e-5): measured +2.4e-4, +1.6e-4, +2.6e-4,
    +3.2e-4 (8 around, 1 rod layer: +1.4e-3 ... +0.9e-3; the harmonic solid model on 100 x 4 x 24:
    +1.7e-4 ... +2.9e-4); asserted 1e-3, 3x the largest. Labels n = 4, 5, 3, 6 as the harmonic
    model's where clear (tests/test_axisym_solid.py)."""
    from test_axisym_solid import ISSUE_PEER, issue_geometry

    geometry, eta = issue_geometry()
    mesh = SolidRod3DMesh(n_x=100, n_around=16, n_rod=2, n_r=12, section="quarter")
    result = SolidRod3D(geometry, mesh).result(eta, "clamped", 4)
    np.testing.assert_allclose(result.f[:4], ISSUE_PEER, rtol=1e-3)
    assert [m.n for m in result.modes][:4] == [4, 5, 3, 6]


def test_refusals():
    """One-line ParameterErrors naming the parameter: eta <= 0, a count not a multiple of 4, several rods."""
    with pytest.raises(ParameterError, match="eta"):
        require_solid_eta(0.0)
    with pytest.raises(ParameterError, match="n_around"):
        SolidRod3DMesh(n_around=10)
    rod = fat_geometry().rod
    several = Geometry(rod=rod, matrix=MatrixSpec(radius_m=0.05, rod_positions_m=((0.0, 0.01), (0.0, -0.01))))
    with pytest.raises(ParameterError, match="rod_positions_m"):
        SolidRod3D(several)
    with pytest.raises(ParameterError, match="n_around"):
        SolidRod3DMesh(n_around=12, section="quarter")
    offset = Geometry(rod=rod, matrix=MatrixSpec(radius_m=0.05, rod_offset_m=0.01))
    with pytest.raises(ParameterError, match="section"):
        SolidRod3D(offset, SolidRod3DMesh(section="quarter"))
    with pytest.raises(ParameterError, match="symmetry"):
        solid_rod_mesh(offset, symmetry="on")


def test_the_section_follows_the_scene_and_symmetry():
    """``solid_rod_mesh``: the quarter for the concentric cylinder (symmetry auto), else the full section."""
    rod = fat_geometry().rod
    offset = Geometry(rod=rod, matrix=MatrixSpec(radius_m=0.05, rod_offset_m=0.01))
    assert solid_rod_mesh(fat_geometry(), n_x=30).section == "quarter"
    assert solid_rod_mesh(fat_geometry(), "off").section == "full"
    assert solid_rod_mesh(offset).section == "full"


@pytest.mark.slow
def test_section_mesh_convergence():
    """Scene A in the displacement form, the section refined twice (8 around, 1 rod and 3 matrix
    layers -> 16, 2, 6; 15,147 ->
    58,707 dofs) on 16 axial layers, errors against the harmonic reference on the same layers:
    f_1 +5.35e-3 -> +5.0e-4, observed order 3.4 (asserted > 1.5), from above; the finer within 1e-3."""
    geometry, eta = fat_geometry(), 1e3
    reference = _harmonic_reference(geometry, eta, 16)[0]
    coarse = SolidRod3DMesh(n_x=16, n_around=8, n_rod=1, n_r=3)
    fine = SolidRod3DMesh(n_x=16, n_around=16, n_rod=2, n_r=6)
    errors = [SolidRod3D(geometry, m, formulation="displacement").solve(eta, "pinned", 1)[0] / reference - 1.0
              for m in (coarse, fine)]
    assert errors[0] > errors[1] > 0
    assert np.log2(errors[0] / errors[1]) > 1.5
    assert errors[1] < 1e-3


@pytest.mark.slow
def test_mixed_form_does_not_lock_where_the_displacement_form_does():
    """Scene A with nu_m = 0.49 on 32 axial layers, 12 around, 2 rod and 6 matrix layers (88,131 /
    84,435 dofs) against the harmonic solid rod converged (64 x 16 x 48: within 4e-6 of 128 axial
    layers): the mixed form measured +1.5e-4 / +3.5e-4 (f_1 / f_2), asserted 7e-4 (twice the larger);
    the displacement form +1.1e-3 / +3.4e-3 (locking: its section error at nu_m = 0.45 is
    +1.2e-3 / +3.7e-4), asserted more than 3x the mixed form's on f_1 and f_2 together."""
    geometry, eta = fat_geometry(matrix_poisson=0.49), 1e3
    reference = SolidRodHarmonic(geometry, SolidRodMesh(n_x=64, n_rod=16, n_r=48)).solve(eta, "pinned", 2)
    mesh = SolidRod3DMesh(n_x=32, n_around=12, n_rod=2, n_r=6)
    mixed, displacement = (SolidRod3D(geometry, mesh, formulation=form).solve(eta, "pinned", 2) / reference - 1.0
                           for form in ("mixed", "displacement"))
    assert np.all(np.abs(mixed) < 7e-4)
    assert np.sum(np.abs(displacement)) > 3.0 * np.sum(np.abs(mixed))
