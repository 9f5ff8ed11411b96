r"""Stable equilibria of the rod on its foundation at a given end shortening: total energy
``Pi(X) = E_rod(X) + (y^T K y + z^T K z) / 2 - F_imp . q`` minimised over the free node coordinates
(end nodes held on the axis, the far end at ``x = 1 - Delta``) by Newton's method with an energy line
search; a converged point whose Hessian is not positive definite is left along its most unstable
eigenvector (a branch switch) and minimised again, so only stable equilibria are returned.

With an axisymmetric foundation a rotation of the whole rod about the axis changes no energy (only
the tiny imperfection load breaks it). That neutral direction is gauged out: each Newton iteration
works in the frame rotated about x that puts the node farthest from the axis on the y axis, and holds
that node's z there (the rotation is exact for the rod and an isotropic foundation; the load is
rotated with the frame). So the stability test and the Newton step act on the shape only.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy import linalg

from .foundation import Foundation
from .kirchhoff import Hessian, RodEnergy
from .tangent import Tangent


#: first trust radius of each minimisation, in units of L (the ratio test shrinks it where needed)
INITIAL_RADIUS = 0.05
#: steps longer than this (units of L) have their edge lengths restored before the energy test
SMALL_STEP = 1e-4


class NotConverged(RuntimeError):
    """Newton did not reach the tolerance within its iteration budget."""


@dataclass
class Problem:
    """The rod, its foundation and the imperfection dead load ``load`` (N + 1, 2) on the lateral
    node coordinates (y, z)."""

    rod: RodEnergy
    foundation: Foundation
    load: np.ndarray
    rtol: float = 1e-9
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))

    @property
    def n_nodes(self) -> int:
        return self.rod.props.n_elements + 1

    @property
    def free_block(self) -> tuple[int, int]:
        """The free dofs, every coordinate of the interior nodes: ``first .. stop - 1`` of ``X.ravel()``."""
        return 3, 3 * (self.n_nodes - 1)

    def straight(self, shortening: float) -> np.ndarray:
        """Nodes of the uniformly compressed straight rod."""
        x = np.zeros((self.n_nodes, 3))
        x[:, 0] = np.linspace(0.0, 1.0 - shortening, self.n_nodes)
        return x

    def slips(self, x: np.ndarray) -> np.ndarray:
        """Axial slips ``d_i = x_i - (1 - Delta) s_i`` of the nodes against the compressed matrix
        (``1 - Delta`` is the held far end's x)."""
        return x[:, 0] - x[-1, 0] * np.linspace(0.0, 1.0, self.n_nodes)

    def energy(self, x: np.ndarray, load: np.ndarray | None = None) -> float:
        lateral = x[:, 1:]
        load = self.load if load is None else load
        foundation = self.foundation.energy(lateral) + self.foundation.axial_energy(self.slips(x))
        return self.rod.energy(x) + foundation - float(np.sum(load * lateral))

    def gradient_hessian(self, x: np.ndarray, load: np.ndarray | None = None) -> tuple[np.ndarray, Hessian]:
        """Gradient and Hessian in the node coordinates. The matrix's compression ``1 - Delta`` is
        the loading's, not a rod dof: the axial term differentiates the slips at fixed Delta, so the
        end force carries the matrix's pull on the end node and nothing of the matrix's own load."""
        load = self.load if load is None else load
        g, h = self.rod.gradient_hessian(x)
        f = self.foundation
        parts = [(plane, f.matrix, f.diagonal, x[:, plane], load[:, plane - 1]) for plane in (1, 2)]
        if f.axial is not None:
            parts.append((0, f.axial, f.axial_diagonal, self.slips(x), 0.0))
        for component, k, diagonal, values, dead_load in parts:
            idx = np.arange(component, 3 * self.n_nodes, 3)
            g[idx] += k @ values - dead_load
            if diagonal is not None:
                h.add_diagonal(idx, diagonal)
            else:
                h.dense_parts.append((idx, k))
        return g, h

    def tolerance(self, force: float) -> float:
        """Newton's bound on the largest residual: ``rtol`` of the end force, and above the round-off
        of the stretching forces, ``(EA / l_0) eps`` per unit of |X| (edges are differences of
        coordinates of order 1), times 30."""
        p = self.rod.props
        floor = 30.0 * np.finfo(float).eps * p.stretch / p.rest_length
        return max(self.rtol * max(1.0, abs(force)), floor)

    def end_force(self, g: np.ndarray) -> float:
        """Compressive force on the moving end, ``-dPi/dx_N`` (E_r I_r / L^2)."""
        return -float(g[3 * (self.n_nodes - 1)])


@dataclass
class Converged:
    """A stable equilibrium: nodes, end force, Newton iterations, branch switches made (strain-free:
    the caller knows the shortening) and the lowest eigenvalue of the (projected) Hessian."""

    x: np.ndarray
    force: float
    iterations: int
    switches: int
    lowest_eigenvalue: float | None = None


def rotation_about_axis(angle: float) -> np.ndarray:
    """3x3 rotation by ``angle`` about x (acting on row vectors: ``x @ R.T``)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


class _Gauge:
    """The frame of the module docstring: rotation by -phi about x, phi the polar angle of the node
    farthest from the axis (none while the rod is numerically straight)."""

    def __init__(self, x: np.ndarray, active: bool):
        radius = np.hypot(x[:, 1], x[:, 2])
        self.node = int(np.argmax(radius))
        self.active = active and radius[self.node] > 1e-12
        phi = float(np.arctan2(x[self.node, 2], x[self.node, 1])) if self.active else 0.0
        self.to_frame = rotation_about_axis(-phi)

    def frame(self, v: np.ndarray) -> np.ndarray:
        return v @ self.to_frame.T

    def frame_load(self, load: np.ndarray) -> np.ndarray:
        return load @ self.to_frame[1:, 1:].T

    def back(self, v: np.ndarray) -> np.ndarray:
        return v @ self.to_frame

    def fixed_dofs(self, first: int) -> list[int]:
        return [3 * self.node + 2 - first] if self.active else []


def minimise(problem: Problem, x0: np.ndarray, shortening: float, max_iterations: int = 40,
             allow_switch: bool = True) -> Converged:
    """A stable equilibrium at ``shortening`` from the start ``x0`` (see the module docstring).
    ``allow_switch=False`` returns a converged unstable point instead of leaving it."""
    x = x0.copy()
    n = problem.n_nodes
    if x[n - 1, 0] > 0.0:  # spread a moved end over the rod (an affine axial predictor)
        x[:, 0] *= (1.0 - shortening) / x[n - 1, 0]
    x[0], x[n - 1] = 0.0, (1.0 - shortening, 0.0, 0.0)
    first, stop = problem.free_block
    switches = 0
    radius = INITIAL_RADIUS
    for iteration in range(1, max_iterations + 1):
        gauge = _Gauge(x, problem.foundation.axisymmetric)
        xf, load = gauge.frame(x), gauge.frame_load(problem.load)
        g_full, hess = problem.gradient_hessian(xf, load)
        tangent = Tangent(hess, first, stop, gauge.fixed_dofs(first))
        g = tangent.cut(g_full)
        pd = tangent.factor()
        small = np.max(np.abs(g)) < problem.tolerance(problem.end_force(g_full))
        if small and (pd or not allow_switch):
            lowest = None if pd else float(tangent.lowest()[0][0])
            return Converged(x, problem.end_force(g_full), iteration, switches, lowest)
        if small:  # converged to an unstable point: leave it along the most unstable direction
            step = _unstable_direction(tangent, xf, problem.rng)
            switches += 1
            xf = _leave_along(problem, xf, load, (first, stop), step)
        elif not pd and not allow_switch:  # plain Newton: converge to the nearby (unstable) equilibrium
            xf.ravel()[first:stop] -= linalg.solve(tangent.dense(), g, assume_a="sym")
        else:
            xf, radius = _trust_region(problem, tangent, pd, xf, load, (first, stop), g, radius)
        x = gauge.back(xf)
    raise NotConverged(f"no equilibrium at end shortening {shortening:.6g} L after {max_iterations} Newton iterations")


def restore_lengths(x: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """``x`` with its axial coordinates reset so that the edges get the ``lengths`` (those before a
    step) times the one factor c that keeps the end at its place:
    ``sum_i sqrt(c^2 l_i^2 - dy_i^2 - dz_i^2) = x_N - x_0`` (Newton in c). A lateral step then costs no
    spurious stretching (its second-order axial shortening is given back) while the rod's own axial
    strain distribution stays, which keeps the Newton model of the stiff rod honest on large steps."""
    d2 = np.sum(np.diff(x[:, 1:], axis=0) ** 2, axis=1)
    l2 = lengths ** 2
    chord = x[-1, 0] - x[0, 0]
    c = 1.0
    c_min = np.sqrt(np.max(d2 / l2)) * (1 + 1e-12)
    for _ in range(50):
        root = np.sqrt(np.maximum(c * c * l2 - d2, 1e-300))
        c_new = max(c - (np.sum(root) - chord) / np.sum(c * l2 / root), c_min)
        done = abs(c_new - c) <= 1e-15 * c
        c = c_new
        if done:
            break
    out = x.copy()
    out[1:, 0] = x[0, 0] + np.cumsum(np.sqrt(np.maximum(c * c * l2 - d2, 0.0)))
    out[-1, 0] = x[-1, 0]
    return out


def _trust(x: np.ndarray) -> float:
    """Length of a step along an unstable direction: 5 % of the current lateral amplitude, at least 1e-4 L."""
    return max(0.05 * float(np.max(np.abs(x[:, 1:]))), 1e-4)


def _unstable_direction(tangent: Tangent, x: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """The most unstable eigenvector, random sign, scaled to :func:`_trust`."""
    _, vec = tangent.lowest()
    v = vec[:, 0] / np.max(np.abs(vec[:, 0]))
    return _trust(x) * v * rng.choice((-1.0, 1.0))


def _trust_region(problem: Problem, tangent: Tangent, pd: bool, x, load, block, g, radius: float):
    """One trust-region Newton iteration (:meth:`Tangent.trust_step`). A positive-definite Newton step
    that fits the radius and is small (< ``SMALL_STEP``) is taken as it is: the energy change is then
    near its round-off and Newton is in its quadratic range. Any other step is accepted if the energy
    falls, as it is or, failing that, with its edges' lengths given back (:func:`restore_lengths`);
    the radius doubles where the model predicted the fall well (ratio > 0.75) and shrinks fourfold
    where it did not (ratio < 0.25)."""
    first, stop = block
    step = tangent.trust_step(g, radius, pd)
    size = float(np.linalg.norm(step))
    trial = x.copy()
    trial.ravel()[first:stop] += step
    if pd and size < min(radius, SMALL_STEP):
        return trial, radius
    e0 = problem.energy(x, load)
    actual = problem.energy(trial, load) - e0
    if actual >= 0 and size > SMALL_STEP:  # the stiff stretching may be what spoils it
        restored = restore_lengths(trial, np.linalg.norm(np.diff(x, axis=0), axis=1))
        change = problem.energy(restored, load) - e0
        if change < actual:
            trial, actual = restored, change
    predicted = float(g @ step + 0.5 * step @ tangent.matvec(step))
    ratio = actual / predicted if predicted < 0 else -1.0
    if ratio > 0.75 and size > 0.99 * radius:
        radius *= 2.0
    elif ratio < 0.25:
        radius = 0.25 * size
    return (trial if actual < 0 else x), max(radius, 1e-14)


def _leave_along(problem: Problem, x, load, block, step):
    """``x + t step`` for the first t = 1, 1/2, 1/4, ... at which the energy falls below its round-off
    slack (leaving an unstable point along a direction of negative curvature)."""
    first, stop = block
    e0 = problem.energy(x, load)
    slack = 1e-13 * (abs(e0) + 1.0)
    t = 1.0
    for _ in range(30):
        trial = x.copy()
        trial.ravel()[first:stop] += t * step
        if problem.energy(trial, load) < e0 - slack:
            return trial
        t *= 0.5
    return trial
