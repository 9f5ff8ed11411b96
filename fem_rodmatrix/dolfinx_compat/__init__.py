"""Every dolfinx-version-specific call lives in this package (currently dolfinx 0.5.2), so a move to dolfinx 0.9+ is a local change."""
