"""Pairs of a ring's C_N symmetry (fem_rodmatrix.post.ring_modes) on synthetic rod vectors whose
symmetry is known by construction: the orbit of a random deflection under the turn T, projected onto
T's irreducible subspaces (the singlet: sum_k T^k v; a pair: the real and imaginary parts of
sum_k omega^-k T^k v, omega = exp(2 pi i / N))."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix.post.ring_modes import merge_pair_records, ring_pair_groups, ring_permutation, turn_rod_vectors
from fem_rodmatrix.result import ModeRecord

N_BEAM = 6  # dofs per plane of one rod


def ring(count: int):
    """(centres, T as a function, the K_G-like SPD gram of all rods' dofs) of a ring of ``count``."""
    t = 2 * np.pi * np.arange(count) / count
    centres = np.column_stack([np.cos(t), np.sin(t)])
    perm = ring_permutation(centres, count)
    rng = np.random.default_rng(7)
    a = rng.standard_normal((N_BEAM, N_BEAM))
    plane = a @ a.T + N_BEAM * np.eye(N_BEAM)  # one plane's norm, the same for y and z and every rod
    gram = np.kron(np.eye(2 * count), plane)
    return centres, (lambda q: turn_rod_vectors(q, N_BEAM, perm, count)), gram


def irreducible(turn, count: int, harmonic: int, seed: int) -> np.ndarray:
    """Columns spanning the T-invariant subspace of ``harmonic`` k of a random vector's orbit."""
    v = np.random.default_rng(seed).standard_normal((2 * N_BEAM * count, 1))
    orbit = [v]
    for _ in range(count - 1):
        orbit.append(turn(orbit[-1]))
    omega = np.exp(-2j * np.pi * harmonic / count)
    z = sum(omega**k * orbit[k] for k in range(count))[:, 0]
    return z.real[:, None] if harmonic == 0 else np.column_stack([z.real, z.imag])


def test_permutation_and_turn_are_the_ring_symmetry():
    """T^N = identity, and T moves rod 0's deflection to rod 1 (the next centre counter-clockwise)."""
    centres, turn, _ = ring(5)
    assert ring_permutation(centres, 5).tolist() == [1, 2, 3, 4, 0]
    q = np.random.default_rng(1).standard_normal((2 * N_BEAM * 5, 3))
    t = q
    for _ in range(5):
        t = turn(t)
    np.testing.assert_allclose(t, q, atol=1e-12)


@pytest.mark.parametrize("count", [3, 4, 6])
def test_pairs_merge_and_singlets_stay_alone(count):
    """Eigenpairs [pair, pair, singlet, singlet] with equal values inside each group (split 1e-12):
    the pair merges, the singlets (T q = +-q) stay alone even at the same value, and a pair's member
    next to a singlet of equal value does not take it."""
    _, turn, gram = ring(count)
    pair = irreducible(turn, count, 1, seed=3)
    singlet_a, singlet_b = irreducible(turn, count, 0, seed=4), irreducible(turn, count, 0, seed=5)
    q = np.column_stack([pair, singlet_a, singlet_b])
    values = [2.0, 2.0 * (1 + 1e-12), 2.0 * (1 + 2e-12), 2.0 * (1 + 3e-12)]
    assert ring_pair_groups(values, q, gram, turn) == [(0, 1), (2,), (3,)]


def test_a_pair_is_not_merged_across_a_gap():
    """The same pair with its members 1e-6 apart (above rel_tol = 1e-8): two groups."""
    _, turn, gram = ring(3)
    pair = irreducible(turn, 3, 1, seed=3)
    assert ring_pair_groups([1.0, 1.0 + 1e-6], pair, gram, turn) == [(0,), (1,)]


def test_two_modes_of_different_pairs_are_not_one_pair():
    """One member each of two different pairs (harmonics 1 and 2 of the ring of 6), at equal
    values: neither's turned image lies in the span of the two, so they stay apart."""
    _, turn, gram = ring(6)
    first, second = irreducible(turn, 6, 1, seed=3), irreducible(turn, 6, 2, seed=8)
    q = np.column_stack([first[:, 0], second[:, 0]])
    assert ring_pair_groups([1.0, 1.0], q, gram, turn) == [(0,), (1,)]


def test_merged_records_keep_the_first_with_both_planes():
    records = [ModeRecord(1.0, 3, "y", "local", participation=0.1, residual=1e-10),
               ModeRecord(1.0 + 1e-13, 3, "z", "global", participation=0.7, residual=3e-10),
               ModeRecord(1.5, 2, "y", "local")]
    merged, split = merge_pair_records(records, [(0, 1), (2,)])
    assert [m.plane for m in merged] == ["yz", "y"] and merged[0].kind == "global"
    assert merged[0].participation == 0.7 and merged[0].residual == 3e-10 and split == pytest.approx(1e-13)


def test_a_pairs_rod_amplitudes_do_not_depend_on_its_basis():
    """A ring's pair: every rod's amplitude 1 (its share 1/N), for the pair's basis and for a turned
    and scaled basis of the same plane; a vector on one rod only: amplitudes (1, 0, 0)."""
    from fem_rodmatrix.post.ring_modes import span_rod_amplitudes

    _, turn, gram = ring(3)
    g = gram[:2 * N_BEAM, :2 * N_BEAM]
    pair = irreducible(turn, 3, 1, seed=3)
    mixed = pair @ np.array([[0.3, -2.0], [1.1, 0.4]])
    for basis in (pair, mixed):
        np.testing.assert_allclose(span_rod_amplitudes(basis, g, 3), 1.0, atol=1e-12)
    one = np.zeros((6 * N_BEAM, 1))
    one[:2 * N_BEAM, 0] = 1.0
    np.testing.assert_allclose(span_rod_amplitudes(one, g, 3), [1.0, 0.0, 0.0], atol=1e-12)
