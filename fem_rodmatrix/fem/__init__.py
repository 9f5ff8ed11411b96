"""Finite-element models of the matrix coupled to the rod (dolfinx)."""
