"""The sweep report's section on scenes without axial symmetry (docs/scenes.md): per 3D scene case and
rod end, the lowest modes at the eta of its smallest Delta f/f_cr, each with its deflection's angle to
+y and, with several rods, each rod's amplitude signed by its phase (``+1.00 -1.00``: the two rods
move alike, in opposition). Read from the rows' ``mesh`` fields (``mode_plane_angles_deg``,
``mode_rod_amplitudes``, ``mode_rod_correlations``); a row without them is left out."""

from __future__ import annotations

import math

SHOWN_MODES = 4  # modes listed per case and rod end


def _number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def rod_phases(amplitudes, correlations) -> str:
    """Each rod's amplitude (over the largest) signed by its correlation with the most deflected rod."""
    return " ".join(f"{a if c >= 0 else -a:+.2f}" for a, c in zip(amplitudes, correlations))


def _scene_rows(rows, label, ends):
    """The rows of one case and rod end that carry the scene's per-mode fields."""
    out = []
    for r in rows:
        mesh = r.get("mesh")
        if r["label"] != label or r["ends"] != ends or not isinstance(mesh, dict):
            continue
        angles = mesh.get("mode_plane_angles_deg")
        if isinstance(angles, list) and len(angles) >= len(r["modes"]) and all(map(_number, angles)):
            out.append(r)
    return out


def _mode_line(label, ends, row, k) -> str:
    mode, mesh = row["modes"][k], row["mesh"]
    amplitudes, correlations = mesh.get("mode_rod_amplitudes"), mesh.get("mode_rod_correlations")
    phases = rod_phases(amplitudes[k], correlations[k]) if isinstance(amplitudes, list) and \
        isinstance(correlations, list) and k < min(len(amplitudes), len(correlations)) else "one rod"
    return (f"| {label} | {ends} | {row['eta']:.4g} | {k + 1} | {mode['f']:.5g} | {mode.get('n')} | "
            f"{mesh['mode_plane_angles_deg'][k]:.1f} | {mode.get('kind')} | {phases} |")


def scene_section(rows, labels, ends_list) -> list[str]:
    """The report lines ([] when no case is a scene without axial symmetry)."""
    lines = []
    for label in labels:
        for ends in ends_list:
            mine = [r for r in _scene_rows(rows, label, ends) if r.get("delta_f_over_f_cr") is not None] \
                or _scene_rows(rows, label, ends)
            if not mine:
                continue
            row = min(mine, key=lambda r: r["delta_f_over_f_cr"] if r.get("delta_f_over_f_cr") is not None else 0)
            lines += [_mode_line(label, ends, row, k) for k in range(min(SHOWN_MODES, len(row["modes"])))]
    if not lines:
        return []
    return ["", "## Scene modes (off-axis rod, block, several rods)", "",
            "At the eta of each case's smallest Delta f/f_cr: the lowest modes, the angle of each mode's "
            "deflection to +y (0 along the offset or the block's y axis or the line of the rods' first "
            "coordinate, 90 across it) and, with several rods, each rod's amplitude over the largest, "
            "signed by its phase with the most deflected rod (- in opposition).", "",
            "| case | ends | eta | mode | f | n | angle to +y (deg) | kind | rods (amplitude, phase) |",
            "|---|---|---|---|---|---|---|---|---|", *lines]
