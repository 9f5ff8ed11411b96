"""The rod: Euler-Bernoulli beam (Hermite cubic) in dimensionless units, boundary conditions."""

from .beam import DOFS_PER_NODE, HermiteBeam, hermite_basis, two_plane_dofs, two_planes

__all__ = ["DOFS_PER_NODE", "HermiteBeam", "hermite_basis", "two_plane_dofs", "two_planes"]
