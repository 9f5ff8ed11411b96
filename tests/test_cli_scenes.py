"""Scene options on the command line: ``--rod-ring-m N,RADIUS[,ANGLE_DEG]`` is the ring's rod positions.

Parsed only (no solve): the matrix the options describe against the positions written out by hand
(r cos t_k, r sin t_k), t_k = angle + 2 pi k / N. Refusals are in tests/test_bad_input.py."""

from __future__ import annotations

import math

import pytest

from fem_rodmatrix.cli import build_parser
from fem_rodmatrix.commands.common import rod_matrix_from_args


def _matrix(*options):
    args = build_parser().parse_args(["buckle", "--model", "3d", "--eta", "1e4", *options])
    return rod_matrix_from_args(args)[1]


def test_a_ring_is_its_rod_positions():
    ring = _matrix("--rod-ring-m", "3,0.002,30")
    by_hand = [(0.002 * math.cos(math.radians(30 + 120 * k)), 0.002 * math.sin(math.radians(30 + 120 * k)))
               for k in range(3)]
    assert len(ring.rod_positions_m) == 3
    for (y, z), (y0, z0) in zip(ring.rod_positions_m, by_hand):
        assert (y, z) == pytest.approx((y0, z0), abs=1e-15)  # round-off of cos/sin at 2 mm
    neighbours = math.dist(*ring.rod_positions_m[:2])
    assert neighbours == pytest.approx(2 * 0.002 * math.sin(math.pi / 3), rel=1e-12)


def test_a_ring_without_angle_starts_on_plus_y():
    ring = _matrix("--rod-ring-m", "4,0.003")
    assert ring.rod_positions_m[0] == (0.003, 0.0)
    assert ring.rod_positions_m[1] == (0.0, 0.003)  # on the axes exactly, not 1.8e-19
