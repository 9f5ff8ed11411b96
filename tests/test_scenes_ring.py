"""Rings of rods (issue 16, docs/scenes.md): N rods equally spaced on a circle about the axis of the
concentric cylinder. The scene has the symmetry D_N (turns by 2 pi / N about the axis, mirrors through
the rods), so its modes are those of D_N's irreducible representations.

Which multiplicities (group theory, e.g. Tinkham, *Group theory and quantum mechanics*, ch. 3-4): per
half-wave count n the rods' lateral deflections are 2N numbers (w_y, w_z of each rod), which transform
as the permutation representation of the N rods times the vector (the in-plane deflection). For N = 3
that is (A1 + E) x E = 2 E + A1 + A2: two degenerate pairs and two singlets; for N = 4, 2 E + A1 + A2
+ B1 + B2: two pairs and four singlets. A singlet is mapped onto +-itself by the turn, so every rod
moves with the same amplitude, and for N = 3 (its turn by 120 degrees maps a rod's direction e_k onto
the next's) rod k's deflection is that of rod 0 turned by theta_k: the correlation of two rods is
cos(theta_k - theta_j) (the radial "breathing" A1 and the tangential "twist" A2). A pair's vectors are
any basis of its plane, so their rod amplitudes are not unique; what is: each rod's share of the pair
(the K_G-orthogonal projector's diagonal blocks), 1/N by symmetry, and the share of the bundle's
common translation, trace(M^-1 T) / 2N (1 when all rods move alike, 0 for no mean translation).

Mesh: the sector about one rod in transfinite patches, turned N times (C_N-symmetric to round-off,
fem_rodmatrix.mesh.geometry.add_surface_ring_model), 10 rod elements, eta = 1e4 (critical n = 3),
R = 1 cm sleeve, pinned. The pairs are degenerate to round-off (measured splits <= 3.3e-14), so the
checks of symmetry hold to ~1e-9, far above round-off and far below any physical split.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.solve.case import BucklingCase

ROD = RodSpec()
RADIUS_M = 0.01
ETA = 1e4
SPACING_M = 10 * ROD.radius_m  # neighbours 10 a apart, as the two-rod scene
#: relative split allowed inside a degenerate pair: the mesh is C_N-symmetric, so pairs split by
#: round-off and the eigensolver's residual (measured <= 3.3e-14 for N = 3 and 4); 1e-9 leaves 3e4 of
#: margin. Distinct neighbours must lie > 2 PAIR_TOL apart (measured >= 3.3e-3 among the lowest 40
#: modes of N = 3)
PAIR_TOL = 1e-9
#: a symmetric quantity's allowed deviation (rod shares, singlet amplitudes and correlations): the
#: eigenvectors' round-off (measured <= 1e-6: the reported amplitudes are rounded to 6 digits)
SYM_TOL = 1e-5
#: modes solved for: enough for all 2 N modes of the critical n = 3 (the radial/tangential singlets
#: of N rods lie far up: the last of n = 3 above f = 41 for N = 3)
N_MODES = {3: 40, 4: 56}


def ring_positions(count: int, spacing_m: float = SPACING_M) -> list:
    """``count`` rod centres on a circle of radius spacing / (2 sin(pi / count)) about the axis, rod 0 on +y."""
    radius = spacing_m / (2 * math.sin(math.pi / count))
    return [[radius * math.cos(2 * math.pi * k / count), radius * math.sin(2 * math.pi * k / count)]
            for k in range(count)]


def small_spec(matrix: MatrixSpec):
    """The mesh family of tests/test_scenes.py: 10 rod elements, far field L/10, grading 2."""
    from fem_rodmatrix.fem.solid3d import mesh_spec_3d

    h = ROD.length_m / 10
    return mesh_spec_3d("coarse", "surface", matrix, rod_element_size_m=h, far_field_size_m=h, n_max=3,
                        elements_per_half_wavelength=3, grading=2.0)


def ring_solution(count: int, n_modes: int):
    """(model, solution) of the ring of ``count`` rods at ETA, pinned."""
    from fem_rodmatrix.fem.solid3d import Solid3DModel

    matrix = MatrixSpec(radius_m=RADIUS_M, rod_positions_m=ring_positions(count))
    model = Solid3DModel(BucklingCase(eta=ETA, matrix=matrix), small_spec(matrix))
    return model, model.solve_with_vectors(ETA, "pinned", n_modes=n_modes)


def clusters(f: np.ndarray, tol: float = PAIR_TOL) -> list[list[int]]:
    """Indices of ascending ``f`` grouped where neighbours are within ``tol`` relative."""
    groups = [[0]]
    for j in range(1, len(f)):
        if f[j] / f[j - 1] - 1.0 < tol:
            groups[-1].append(j)
        else:
            groups.append([j])
    return groups


def rod_blocks(model, q: np.ndarray) -> list[np.ndarray]:
    nb = model.discretisation.beam.ndofs
    return [q[2 * nb * k:2 * nb * (k + 1)] for k in range(model.discretisation.n_rods)]


def shares(model, q: np.ndarray) -> tuple[np.ndarray, float]:
    """(each rod's share, the common translation's share) of the span of the columns ``q`` (a pair or a
    singlet), in the K_G inner product; basis-independent (the span's K_G-orthogonal projector)."""
    from fem_rodmatrix.rod.beam import two_planes

    g = two_planes(model.discretisation.beam.geometric_stiffness()).toarray()
    blocks = rod_blocks(model, q)
    gram = sum(b.T @ g @ b for b in blocks)
    per_rod = np.array([np.trace(np.linalg.solve(gram, b.T @ g @ b)) for b in blocks]) / q.shape[1]
    total = sum(blocks)
    translation = np.trace(np.linalg.solve(gram, total.T @ g @ total)) / (len(blocks) * q.shape[1])
    return per_rod, float(translation)


def family(model, solution, n_modes: int):
    """The lowest ``n_modes`` eigenpairs grouped into degenerate clusters by their values alone: a list
    of (f, columns, n), without the last cluster (a pair may be cut there by the mode count); n is the
    reported mode's of equal f (a merged pair is one reported mode)."""
    f = np.asarray(solution.f)[:n_modes]
    q = np.asarray(solution.rod_vectors)[:, :n_modes]
    reported = solution.result.modes
    labels = [min(reported, key=lambda m: abs(m.f - x)).n for x in f]
    return [(f[c], q[:, c], labels[c[0]]) for c in clusters(f)[:-1]], labels


def describe(model, solution, groups) -> str:
    """Per cluster: f, n, size, the split, each rod's share, the translation share, and the reported
    rod amplitudes (signed by phase) of its modes (printed with ``pytest -s``: docs/scenes.md)."""
    mesh = dict(solution.result.mesh)
    lines, start = [], 0
    for f, q, n in groups:
        per_rod, translation = shares(model, q)
        phases = ["[" + " ".join(f"{a if c >= 0 else -a:+.3f}" for a, c in zip(mesh["mode_rod_amplitudes"][j],
                                                                          mesh["mode_rod_correlations"][j])) + "]"
                  for j in range(start, start + len(f))]
        lines.append(f"f = {', '.join(f'{x:.6f}' for x in f)} (n = {n}, split {f[-1] / f[0] - 1:.1e}); rod shares "
                     f"{np.round(per_rod, 5).tolist()}, translation {translation:.4f}; rods {' '.join(phases)}")
        start += len(f)
    return "\n".join(lines)


@pytest.fixture(scope="module")
def ring3():
    model, solution = ring_solution(3, N_MODES[3])
    print("\nring of 3:\n" + describe(model, solution, family(model, solution, N_MODES[3])[0]))
    return model, solution


def test_ring_of_three_modes_come_as_its_symmetry_demands(ring3):
    """Per n: two degenerate pairs (E) and two singlets (A1, A2), nothing else (the module docstring).
    Checked on the critical n = 3, whose 6 modes are all among the lowest 40: clusters of sizes
    {2, 2, 1, 1}, pairs split < PAIR_TOL, distinct clusters > 2 PAIR_TOL apart. Measured (f): pairs
    14.9515 (the bundle bending together) and 30.3422, singlets 23.8191 and 44.6879."""
    model, solution = ring3
    groups, labels = family(model, solution, N_MODES[3])
    n_cr = solution.result.critical_n
    mine = [g for g in groups if g[2] == n_cr]
    assert sorted(len(g[0]) for g in mine) == [1, 1, 2, 2], [(g[0], g[2]) for g in groups]
    lows = [g[0][0] for g in groups]
    assert min(b / a - 1 for a, b in zip(lows, lows[1:])) > 2 * PAIR_TOL, lows


def test_ring_of_three_rods_share_every_mode_equally(ring3):
    """Each rod holds 1/3 of every singlet and of every pair's plane (symmetry: SYM_TOL); the lowest
    pair is the bundle bending together (translation share 0.994 measured), the singlets have no
    common translation (share 0 by symmetry: SYM_TOL)."""
    model, solution = ring3
    groups, _ = family(model, solution, N_MODES[3])
    for f, q, n in groups:
        per_rod, translation = shares(model, q)
        np.testing.assert_allclose(per_rod, 1 / 3, atol=SYM_TOL, err_msg=f"f = {f}, n = {n}")
        if len(f) == 1:
            assert translation < SYM_TOL, (f, translation)
    lowest = shares(model, groups[0][1])[1]
    assert len(groups[0][0]) == 2 and lowest > 0.9, (groups[0][0], lowest)


def test_ring_of_three_singlets_turn_with_the_rods(ring3):
    """A singlet's rods move alike turned by their angle: amplitudes equal (SYM_TOL) and the
    correlation of rod k with the reference rod j (the most deflected) is cos(theta_k - theta_j) (-1/2 for N = 3;
    SYM_TOL); read from the result's per-mode fields (mesh.mode_rod_amplitudes/_correlations)."""
    model, solution = ring3
    mesh = dict(solution.result.mesh)
    groups, _ = family(model, solution, N_MODES[3])
    index = {float(m.f): k for k, m in enumerate(solution.result.modes)}
    singlets = [g for g in groups if len(g[0]) == 1]
    assert singlets
    for f, _, _ in singlets:
        k = min(index, key=lambda v: abs(v - f[0]))
        amplitudes, correlations = mesh["mode_rod_amplitudes"][index[k]], mesh["mode_rod_correlations"][index[k]]
        assert min(amplitudes) > 1 - SYM_TOL, amplitudes
        top = int(np.argmax(correlations))  # the reference rod (correlation 1 with itself)
        expected = [math.cos(2 * math.pi * (j - top) / 3) for j in range(3)]
        np.testing.assert_allclose(correlations, expected, atol=SYM_TOL)


@pytest.mark.slow
def test_ring_of_four_modes_come_as_its_symmetry_demands():
    """N = 4: per n two pairs (E) and four singlets (A1, A2, B1, B2); every rod 1/4 of each. Measured
    for n = 3: pairs 14.0113 (bundle) and 33.9129, singlets 20.927, 24.395, 31.547 and a fourth
    higher."""
    model, solution = ring_solution(4, N_MODES[4])
    groups, _ = family(model, solution, N_MODES[4])
    print("\nring of 4:\n" + describe(model, solution, groups))
    n_cr = solution.result.critical_n
    mine = [g for g in groups if g[2] == n_cr]
    assert sorted(len(g[0]) for g in mine) == [1, 1, 1, 1, 2, 2], [(g[0], g[2]) for g in groups]
    for f, q, n in groups:
        per_rod, _ = shares(model, q)
        np.testing.assert_allclose(per_rod, 1 / 4, atol=SYM_TOL, err_msg=f"f = {f}, n = {n}")


def test_ring_reports_each_pair_once_and_its_gap(ring3):
    """The ring's C_N pairs are merged (fem_rodmatrix.post.ring_modes): each cluster of two eigenpairs
    above is one reported mode (plane "yz"), each singlet one mode, in the same order, so Delta f/f_cr
    is the gap from the bundle's pair to the next distinct mode (measured 0.239: the pair at n = 2),
    not the pair's split, and the split-pair warning is gone. A pair's rod amplitudes come from its
    span: 1 for every rod (1e-5)."""
    model, solution = ring3
    groups, _ = family(model, solution, N_MODES[3])
    result = solution.result
    reported = result.modes[:len(groups)]
    np.testing.assert_allclose([m.f for m in reported], [g[0][0] for g in groups], rtol=1e-12)
    assert all(m.plane == "yz" for m, g in zip(reported, groups) if len(g[0]) == 2)
    assert result.delta_f_over_f_cr == pytest.approx(groups[1][0][0] / groups[0][0][0] - 1, rel=1e-12)
    assert result.delta_f_over_f_cr > 0.2
    assert not any("degenerate pair" in w for w in result.warnings), result.warnings
    amplitudes = dict(result.mesh)["mode_rod_amplitudes"]
    for g, a in zip(groups, amplitudes):
        if len(g[0]) == 2:
            np.testing.assert_allclose(a, 1.0, atol=SYM_TOL)


@pytest.mark.parametrize("count", [3, 5])
def test_ring_mesh_is_turned_onto_itself(count):
    """The ring's mesh (add_surface_ring_model) maps onto itself under the turn by 2 pi / N: every
    node's turned image is a node to 1e-12 L (round-off of the turn: ~1e-14 measured), every cell
    positively oriented (scaled Jacobian > 0.2; 0.37 measured for N = 5), N sectors of equal cells."""
    from scipy.spatial import cKDTree

    from fem_rodmatrix.mesh import geometry
    from fem_rodmatrix.mesh.quality import hex_scaled_jacobian
    from fem_rodmatrix.mesh.spec import resolve_sizes, ring_order
    from helpers import gmsh_cells

    matrix = MatrixSpec(radius_m=RADIUS_M, rod_positions_m=ring_positions(count))
    spec = small_spec(matrix)
    sizes = resolve_sizes(ROD, matrix, spec, warn=False)
    assert ring_order(sizes, spec) == count
    conn, points = gmsh_cells(sizes, spec)
    used = points[np.unique(conn)]
    turned = used @ geometry._turn_matrix(2 * math.pi / count).T
    assert cKDTree(used).query(turned)[0].max() < 1e-12
    assert hex_scaled_jacobian(points[conn]).min() > 0.2
    assert len(conn) % count == 0


def test_ring_order_needs_a_ring_about_the_axis():
    """Three rods on a circle 120 degrees apart are a ring (3); moved by 1e-6 of the radius, or with
    one rod closer to the axis, or meshed in split prisms, they are not (0): the whole section is
    meshed as before."""
    from dataclasses import replace

    from fem_rodmatrix.mesh.spec import resolve_sizes, ring_order

    def order(positions, **changes):
        matrix = MatrixSpec(radius_m=RADIUS_M, rod_positions_m=positions)
        spec = replace(small_spec(matrix), **changes)
        return ring_order(resolve_sizes(ROD, matrix, spec, warn=False), spec)

    ring = ring_positions(3)
    assert order(ring) == 3
    assert order([ring[0], ring[1], [ring[2][0] * (1 + 1e-6), ring[2][1]]]) == 0
    assert order([ring[0], ring[1], [0.5 * ring[2][0], 0.5 * ring[2][1]]]) == 0
    assert order(ring, structured_cell="tetrahedron") == 0
