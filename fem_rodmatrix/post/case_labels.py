"""Readable names of a study's cases for legends and tables.

A label the user chose is kept as it is. A generated label (``3d-surface-sleeve-sliding-coarse``) is
spelled out from the case settings in study.json ("3D FE, surface coupling, outer sleeve, sliding
matrix ends, coarse mesh"); settings every FE case shares are left out of the legend and returned
once, for the figure title.
"""

from __future__ import annotations

FOUNDATIONS = {"eq7": "Winkler, eq 7 foundation", "eq8": "Winkler, eq 8 foundation",
               "exact-infinite": "Winkler, exact foundation (R = ∞)",
               "exact-finite": "Winkler, exact finite-R foundation"}
MODELS = {"axisym": "harmonic FE", "3d": "3D FE"}


def _is_generated(case: dict) -> bool:
    from ..study import CaseSpec

    names = set(CaseSpec.__dataclass_fields__)
    settings = {k: tuple(v) if isinstance(v, list) else v for k, v in case.items() if k in names and k != "label"}
    try:
        return CaseSpec(**settings).default_label() == case.get("label")
    except (TypeError, ValueError):
        return False


def _parts(case: dict) -> list[str]:
    if case.get("model") == "winkler":
        found = case.get("foundation", "")
        name = FOUNDATIONS.get(found, f"Winkler, {found} foundation")
        return [name + (f", outer {case.get('outer')}" if found == "exact-finite" else "")]
    parts = [MODELS.get(case.get("model"), str(case.get("model")))]
    if case.get("model") == "3d":
        parts.append(f"{case.get('coupling')} coupling")
    elif case.get("coupling") == "solid":
        parts.append("solid rod")
    mesh = f"mesh for accuracy {case['accuracy']:g}" if case.get("accuracy") else f"{case.get('mesh')} mesh"
    parts += [f"outer {case.get('outer')}", f"{case.get('matrix_ends')} matrix ends", mesh]
    if case.get("rod_theory") == "timoshenko":
        parts.append("Timoshenko rod")
    if case.get("matrix_length_m"):
        parts.append(f"matrix {case['matrix_length_m'] * 1e3:g} mm long, rod from x = "
                     f"{(case.get('rod_start_m') or 0.0) * 1e3:g} mm")
    if case.get("rod_element_size_m"):
        parts.append(f"rod elements {case['rod_element_size_m'] * 1e3:g} mm")
    if case.get("matrix_radius_m"):
        parts.append(f"R = {case['matrix_radius_m'] * 1e3:g} mm")
    if case.get("scene"):
        parts.append(scene_text(case["scene"]))
    return parts


def scene_text(scene: dict) -> str:
    """A scene table (a case's ``scene`` or the study's matrix fields) in words, lengths in mm
    ("" for the concentric cylinder)."""
    parts = []
    if scene.get("shape") == "block":
        w_y, w_z = scene.get("block_half_width_m"), scene.get("block_half_width_z_m")
        parts.append("block" + (f" {2e3 * w_y:g} x {2e3 * (w_z or w_y):g} mm" if w_y else ""))
    if scene.get("rod_offset_m"):
        parts.append(f"rod offset {scene['rod_offset_m'] * 1e3:g} mm")
    positions = scene.get("rod_positions_m")
    if positions:
        centres = "; ".join(f"({y * 1e3:.4g}, {z * 1e3:.4g})" for y, z in positions)
        parts.append(f"{len(positions)} rod{'s' if len(positions) > 1 else ''} at (y, z) = {centres} mm")
    return ", ".join(parts)


def describe_cases(study: dict, labels) -> tuple[dict, dict, str]:
    """``(short, full, shared)``: per label the legend text (without the shared settings) and the
    full description, and the settings every FE case shares ("" if none or one FE case)."""
    cases = {c.get("label"): c for c in study.get("cases", []) if isinstance(c, dict)} \
        if isinstance(study.get("cases"), list) else {}
    parts = {label: _parts(cases[label]) if label in cases and _is_generated(cases[label]) else None
             for label in labels}
    fe = [p for label, p in parts.items() if p and cases[label].get("model") != "winkler"]
    shared = [x for x in fe[0][1:] if all(x in p for p in fe)] if len(fe) > 1 else []
    # the settings column names every case's settings, also under a label the user chose
    full = {label: ", ".join(p) if p else ", ".join(_parts(cases[label])) if label in cases else label
            for label, p in parts.items()}
    short = {label: ", ".join(x for x in p if x not in shared) if p else label for label, p in parts.items()}
    return short, full, ", ".join(shared)
