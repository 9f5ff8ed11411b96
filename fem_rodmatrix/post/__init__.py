"""Post-processing: mode labels, VTK, plots, reports."""
