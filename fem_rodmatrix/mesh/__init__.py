"""Meshes: gmsh geometry of the matrix cylinder with the rod, physical groups, cache."""
