"""Eigenproblems and static condensation."""
