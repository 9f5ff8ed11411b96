"""The result of one buckling computation, shared by every model (``winkler``, ``axisym``, ``3d``).

One schema (``docs/results.md``, version :data:`SCHEMA_VERSION`): :meth:`BucklingResult.point_fields`
are the per-point fields that ``buckle --json``, every sweep row (``results.jsonl/json/csv``) and the
Python API share; ``buckle --json`` adds the rod, the matrix and the software versions, a sweep row
adds its study context (``sweep.py``).

Units: ``f`` in ``pi^2 E_r I_r / L^2`` (Su et al. 2014, eq 3; docs/theory.md section 1); ``k`` in
``pi^4 E_r I_r / L^4``; ``K/G_m`` dimensionless; SI quantities carry their unit in the key.
``modes`` lists all distinct mode shapes (twins in the two lateral planes merged), local and global,
each with its ``kind``, sorted by f; ``global_modes`` repeats the global ones. ``f_cr`` and
``delta_f_over_f_cr`` are over local modes only (docs/theory.md section 3, "Global modes").
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from .config import MatrixSpec, RodSpec, matrix_youngs_modulus_pa
from .post.modes import (GLOBAL, LOCAL, PLANE_BOTH, classify_kind, label_modes, merge_plane_twins,
                         plane_of, spectrum_summary)
from .versions import software_versions


#: version of the result schema (docs/results.md). 2: ``modes`` lists every distinct mode (local and
#: global, each with its ``kind``) in ``buckle --json``, sweep rows and the API alike (sweep rows had
#: only the local ones), ``k_eff`` is a list of objects everywhere, sweep rows name the mesh level
#: ``mesh_level`` (``mesh`` is the mesh description)
SCHEMA_VERSION = 2


@dataclass(frozen=True)
class ModeRecord:
    """One distinct mode shape.

    ``participation``: least-squares co-motion of the outer surface with the rod deflection
    (``sum u_lat w / sum w^2`` over the outer-surface dofs), the global/local criterion; ``purity``: share of ``int w'^2`` in the sine of the label n;
    ``residual``: backward error of the eigenpair.
    """

    f: float
    n: int
    plane: str
    kind: str
    symmetry: str = ""
    purity: float = float("nan")
    participation: float = float("nan")
    residual: float = float("nan")

    def to_json(self) -> dict:
        return {"n": self.n, "f": self.f, "plane": self.plane, "kind": self.kind,
                "symmetry": self.symmetry, "purity": _num(self.purity),
                "participation": _num(self.participation), "residual": _num(self.residual)}


@dataclass(frozen=True)
class FoundationStiffness:
    """K_eff(n): condensed matrix energy of the unit deflection sin(n pi x/L) over int sin^2.

    ``k`` in Su et al. (2014) units (``K L^4 / (pi^4 E_r I_r)``, at this eta), ``k_over_eta`` the same per
    unit eta, ``K_over_G`` = K / G_m (independent of eta and the rod's stiffness).
    """

    n: int
    k: float
    k_over_eta: float
    K_over_G: float

    def to_json(self, rod: RodSpec | None = None, eta: float | None = None) -> dict:
        out = {"n": self.n, "k": self.k, "k_over_eta": self.k_over_eta, "K_over_G": self.K_over_G}
        if rod is not None and eta is not None:
            out["K_n_per_m2"] = self.k * math.pi**4 * rod.bending_stiffness_nm2 / rod.length_m**4
        return out


@dataclass(frozen=True)
class BucklingResult:
    """Frozen result of one buckling solve (see module docstring for units)."""

    model: str
    coupling: str
    eta: float
    ends: str
    outer: str
    matrix_ends: str
    modes: tuple
    dofs: int
    wall_time_s: float
    residual_max: float
    k_eff: tuple = ()
    solver: str = "condensed"
    rod: RodSpec = field(default_factory=RodSpec)
    matrix: MatrixSpec = field(default_factory=MatrixSpec)
    mesh: tuple = ()  # ((key, value), ...)
    timings_s: tuple = ()  # ((stage, seconds), ...)
    prepare_time_s: float = 0.0  # the model's one-off preparation (mesh .. condensation)
    warnings: tuple = ()

    def __post_init__(self):
        modes = tuple(sorted(self.modes, key=lambda m: m.f))
        object.__setattr__(self, "modes", modes)
        if not self.warnings:
            object.__setattr__(self, "warnings", tuple(_global_warnings(modes)))

    # -- derived from eigenvalues (never from labels) -----------------------------------------
    @property
    def local_modes(self) -> tuple:
        return tuple(m for m in self.modes if m.kind == LOCAL)

    @property
    def global_modes(self) -> tuple:
        return tuple(m for m in self.modes if m.kind == GLOBAL)

    @property
    def f(self) -> np.ndarray:
        """Eigenvalues of all distinct modes, ascending."""
        return np.array([m.f for m in self.modes])

    @property
    def f_cr(self) -> float:
        return spectrum_summary(self.f, [m.kind for m in self.modes])[0]

    @property
    def delta_f_over_f_cr(self) -> float:
        return spectrum_summary(self.f, [m.kind for m in self.modes])[1]

    @property
    def critical_n(self):
        i = spectrum_summary(self.f, [m.kind for m in self.modes])[2]
        return None if i is None else self.modes[i].n

    @property
    def global_critical(self) -> bool:
        """True when a global (whole-column) mode lies below the lowest local mode."""
        return bool(self.modes) and self.modes[0].kind == GLOBAL

    # -- output --------------------------------------------------------------------------------
    def to_json(self) -> dict:
        """The ``buckle --json`` object: :meth:`point_fields` with the schema version, the rod, the
        matrix and the software versions."""
        return with_null_warning({"schema_version": SCHEMA_VERSION, **self.point_fields(),
                                  "rod": asdict(self.rod), "matrix": asdict(self.matrix),
                                  "versions": software_versions()})

    def point_fields(self) -> dict:
        """The per-point fields of the result schema (docs/results.md), as plain JSON data."""
        return {
            "eta": self.eta,
            "ends": self.ends,
            "model": self.model,
            "coupling": self.coupling,
            "outer": self.outer,
            "matrix_ends": self.matrix_ends,
            "solver": self.solver,
            "f_cr": _num(self.f_cr),
            "f_cr_force_n": _num(self.f_cr * self.rod.euler_load_n),
            "delta_f_over_f_cr": _num(self.delta_f_over_f_cr),
            "critical_n": self.critical_n,
            "global_critical": self.global_critical,
            "modes": [m.to_json() for m in self.modes],
            "global_modes": [m.to_json() for m in self.global_modes],
            "k_eff": [k.to_json(self.rod, self.eta) for k in self.k_eff],
            "matrix_youngs_modulus_pa": matrix_youngs_modulus_pa(self.eta, self.rod),
            "dofs": self.dofs,
            "residual_max": _num(self.residual_max),
            "wall_time_s": self.wall_time_s,
            "prepare_time_s": self.prepare_time_s,
            "mesh": dict(self.mesh),
            "timings_s": dict(self.timings_s),
            "warnings": list(self.warnings),
        }

    def to_dataframe(self):
        """One row per mode, with the point's eta, ends and model (pandas;
        :func:`fem_rodmatrix.frames.modes_frame`)."""
        from .frames import modes_frame

        return modes_frame(self)

    def dumps(self) -> str:
        return json.dumps(self.to_json(), indent=2, allow_nan=False)


def mode_records(beam, ends: str, f, q, participation, residuals, *, planes: int = 1,
                 threshold: float = 0.5, twin_tol: float = 1e-3, span_tol: float = 1e-2,
                 return_split: bool = False):
    """Distinct, labelled modes from eigenvalues and rod eigenvectors (shared by all models).

    Parameters
    ----------
    beam : HermiteBeam
        The rod discretisation of one lateral plane.
    ends : {"pinned", "clamped"}
    f : array_like, shape (m,)
        Dimensionless forces, ascending.
    q : ndarray, shape (planes * beam.ndofs, m)
        Rod dofs of each eigenvector; with ``planes=2`` ordered ``[y-plane, z-plane]``
        (:func:`fem_rodmatrix.rod.two_planes`).
    participation : array_like, shape (m,)
        Outer-surface lateral displacement relative to the rod's (global/local criterion).
    residuals : array_like, shape (m,)
        Backward errors of the pairs.
    planes : {1, 2}
        1 for a model that solves one plane of an exactly degenerate pair (harmonic model: plane
        ``"yz"``); 2 for a model with both lateral directions (twins merged here).
    twin_tol, span_tol : float
        Eigenvalue and span tolerances of :func:`fem_rodmatrix.post.modes.merge_plane_twins`
        (loosen both on meshes without the 90-degree symmetry, which split the twins).
    return_split : bool
        Also return the largest relative eigenvalue split of a merged twin pair (0 for planes=1).

    Returns
    -------
    tuple of ModeRecord, or (records, split) with ``return_split``
    """
    f = np.asarray(f, dtype=float)
    q = np.asarray(q, dtype=float)
    participation = np.asarray(participation, dtype=float)
    residuals = np.asarray(residuals, dtype=float)
    kinds = classify_kind(participation, threshold)
    n_r = beam.ndofs
    if planes == 1:
        labels = label_modes(beam, q, ends)
        records = tuple(ModeRecord(float(f[j]), lab.n, PLANE_BOTH, kinds[j], lab.symmetry, lab.purity,
                                   float(participation[j]), float(residuals[j]))
                        for j, lab in enumerate(labels))
        return (records, 0.0) if return_split else records
    gram = beam.geometric_stiffness()
    qy, qz = q[:n_r], q[n_r:]
    records, split = [], 0.0
    for group in merge_plane_twins(f, qy, qz, gram, rel_tol=twin_tol, span_tol=span_tol):
        j = group[0]
        if len(group) == 2:
            split = max(split, abs(f[group[1]] - f[group[0]]) / abs(f[group[0]]))
        ey, ez = qy[:, j] @ (gram @ qy[:, j]), qz[:, j] @ (gram @ qz[:, j])
        lab = label_modes(beam, qy[:, j] if ey >= ez else qz[:, j], ends)[0]
        plane = PLANE_BOTH if len(group) == 2 else plane_of(qy[:, j], qz[:, j], gram)
        kind = GLOBAL if any(kinds[i] == GLOBAL for i in group) else LOCAL
        records.append(ModeRecord(float(f[j]), lab.n, plane, kind, lab.symmetry, lab.purity,
                                  float(max(participation[i] for i in group)),
                                  float(max(residuals[i] for i in group))))
    return (tuple(records), float(split)) if return_split else tuple(records)


def _num(x):
    """JSON has no NaN: None instead."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def json_safe(obj, path: str = "") -> tuple:
    """``(copy, replaced)``: ``obj`` (dicts, lists, tuples, numbers, numpy scalars) with every
    non-finite float replaced by None, and the paths (``k_eff[0].K_n_per_m2``) of the replaced ones."""
    replaced: list[str] = []

    def walk(x, where):
        if isinstance(x, dict):
            return {k: walk(v, f"{where}.{k}" if where else str(k)) for k, v in x.items()}
        if isinstance(x, (list, tuple)):
            return [walk(v, f"{where}[{i}]") for i, v in enumerate(x)]
        if isinstance(x, (bool, np.bool_)):
            return bool(x)
        if isinstance(x, (int, np.integer)):
            return int(x)
        if isinstance(x, (float, np.floating)):
            if math.isfinite(x):
                return float(x)
            replaced.append(where)
            return None
        return x

    return walk(obj, path), replaced


def with_null_warning(fields: dict) -> dict:
    """``fields`` as JSON data: every non-finite number becomes null and is named in ``warnings``
    (JSON has no NaN or Infinity)."""
    out, replaced = json_safe(fields)
    if replaced:
        out["warnings"] = list(out.get("warnings") or []) + [
            f"non-finite values written as null: {', '.join(replaced[:8])}"
            + (f" and {len(replaced) - 8} more" if len(replaced) > 8 else "")]
    return out


def _global_warnings(modes) -> list[str]:
    out = []
    if modes and modes[0].kind == GLOBAL:
        local = [m for m in modes if m.kind == LOCAL]
        tail = f" below the lowest local mode (f = {local[0].f:.6g})" if local else " and no local mode was found"
        out.append(f"a global mode (matrix column bending with the rod, n = {modes[0].n}) is critical: "
                   f"f = {modes[0].f:.6g}{tail}; f_cr and delta_f_over_f_cr are over local modes")
    return out
