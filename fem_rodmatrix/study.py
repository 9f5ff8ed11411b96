"""Study files (``studies/*.toml``): what to sweep, on which models, validated with no unknown keys.

A study is a rod, a matrix, a list of rod end conditions, an eta grid and a list of ``[[case]]``
tables (model + boundary conditions + mesh). Every case runs at every eta (or at its own
``eta_values``) for every end condition. ``--set key=value`` overrides use dotted paths into the
TOML document before validation (``eta.points=5``, ``matrix.radius_m=0.02``, ``case.mesh=coarse``
for all cases, ``case.1.mesh=fine`` for one).

Refused at load, naming the key (``case.N.KEY`` for a case): wrong types (a TOML date, a number as
label), a label or study name that is not a safe file name (:func:`fem_rodmatrix.rundir.safe_name`),
repeated end conditions, eta values equal after the 12-digit rounding of :func:`point_id`, two cases
with the same settings, one label for two different cases, ``case.modes`` beyond
``winkler.MODES_MAX``, eta beyond ``config.ETA_MAX`` and more than ``MAX_POINTS`` points in all.
"""

from __future__ import annotations

import copy
import hashlib
import json
import tomllib
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from .analytic.winkler import MODES_MAX
from .config import COUPLINGS, ETA_MAX, MATRIX_ENDS, OUTER_SURFACE, ROD_ENDS, MatrixSpec, RodSpec, ring_positions
from .errors import ParameterError, require_choice, require_integer_at_least, require_nonnegative, require_positive
from .models import AXISYMMETRIC_MODELS, ROD_THEORIES, model_names
from .later_fields import LATER_FIELDS
from .rundir import safe_name

MODELS = model_names()  # the registry's (fem_rodmatrix.models)
MESH_LEVELS = ("coarse", "default", "fine")
WINKLER_FOUNDATIONS = ("eq7", "eq8", "exact-infinite", "exact-finite")
STUDIES_DIR = Path(__file__).resolve().parent.parent / "studies"
DEFAULT_STUDY = "paper_fe"
#: most points (cases x rod ends x eta values) in one sweep: ~1 day of the harmonic model at 1 s a
#: point; the journal and tables grow linearly (a few kB a point)
MAX_POINTS = 100_000


def eta_key(eta) -> float:
    """eta rounded to 12 significant digits: the value point ids (and duplicate checks) use."""
    return float(f"{float(eta):.12g}")


@dataclass(frozen=True)
class CaseSpec:
    """One model configuration of a study (all names as in the ``buckle`` CLI)."""

    model: str = "axisym"
    coupling: str = "surface"
    outer: str = "sleeve"
    matrix_ends: str = "sliding"
    mesh: str = "default"
    rod_element_size_m: float | None = None  # overrides the level's rod element size
    matrix_radius_m: float | None = None  # overrides the study's matrix radius for this case
    foundation: str = "exact-finite"  # winkler model only
    modes: int = 6
    eta_values: tuple | None = None  # this case's own eta list (else the study grid)
    label: str = ""
    rod_theory: str = "euler-bernoulli"  # every model (as buckle/winkler --rod-theory; docs/rod_theory.md)
    #: this case's scene (docs/scenes.md): MatrixSpec scene fields (SCENE_KEYS) overriding the study's
    #: [matrix], e.g. ``scene = { rod_offset_m = 0.0025 }``, so a 3D scene and its concentric
    #: reference (a harmonic case) share one study, sweep and report
    scene: dict | None = None
    #: ``buckle --accuracy REL`` for the case (docs/resolution.md, "In studies"): the mesh (and the
    #: harmonic rod theory) the a-priori estimate picks for the case's worst point
    #: (:func:`fem_rodmatrix.backends.case_accuracy_choice`), instead of ``mesh``
    accuracy: float | None = None
    #: a rod shorter than the matrix (``buckle --coupling solid --matrix-length-m ...``; coupling
    #: solid; docs/short_rods.md "In studies"): :class:`fem_rodmatrix.config.RodPlacement`'s fields
    #: and the rod end elements over the rod radius (None: the CLI's default)
    matrix_length_m: float | None = None
    rod_start_m: float | None = None
    rod_end_size_over_a: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "scene", _scene("case.scene", self.scene))
        require_choice("case.model", self.model, MODELS)
        require_choice("case.coupling", self.coupling, CASE_COUPLINGS)
        require_choice("case.outer", self.outer, OUTER_SURFACE)
        require_choice("case.matrix_ends", self.matrix_ends, MATRIX_ENDS)
        require_choice("case.mesh", self.mesh, MESH_LEVELS)
        require_choice("case.foundation", self.foundation, WINKLER_FOUNDATIONS)
        require_choice("case.rod_theory", self.rod_theory, ROD_THEORIES)
        modes = require_integer_at_least("case.modes", self.modes, 2)
        if modes > MODES_MAX:
            raise ParameterError("case.modes", self.modes, f"an integer in 2..{MODES_MAX}")
        object.__setattr__(self, "modes", modes)
        for name in ("rod_element_size_m", "matrix_radius_m"):
            if getattr(self, name) is not None:
                require_positive(f"case.{name}", getattr(self, name))
        if self.model == "axisym" and self.coupling == "line":
            raise ParameterError("case.coupling", self.coupling, "surface or solid for model axisym (the harmonic "
                                 "model resolves the rod radius)")
        self._check_solid_rod()
        self._check_accuracy()
        if self.model == "winkler" and self.foundation == "exact-finite" and self.outer == "fixed":
            raise ParameterError("case.outer", self.outer, "free or sleeve for the exact-finite foundation")
        if self.eta_values is not None:
            object.__setattr__(self, "eta_values", _eta_list("case.eta_values", self.eta_values))
        if not isinstance(self.label, str):
            raise ParameterError("case.label", self.label, "a string (or leave it out for the default label)")
        object.__setattr__(self, "label", safe_name("case.label", self.label or self.default_label()))

    def _check_solid_rod(self) -> None:
        """``coupling = "solid"`` (the solid-rod reference, harmonic or 3D: buckle --coupling solid) and
        the short-rod keys (only with it), as ``buckle`` refuses them (commands/short_rod.py)."""
        short = self.short_rod_keys()
        if short and self.coupling != "solid":
            name = next(iter(short))
            raise ParameterError(f"case.{name}", short[name], "only with coupling solid (the short rod is the "
                                 "solid-rod model, harmonic or 3d)")
        if self.coupling != "solid":
            return
        if self.model == "winkler":
            raise ParameterError("case.coupling", self.coupling, "unset for model winkler (the solid-rod reference "
                                 "is an FE model: axisym or 3d)")
        if self.rod_theory != "euler-bernoulli":
            raise ParameterError("case.rod_theory", self.rod_theory, "left out with coupling solid (the rod is an "
                                 "elastic solid: no beam theory)")
        if self.accuracy is not None:
            raise ParameterError("case.accuracy", self.accuracy, "left out with coupling solid (the solid-rod "
                                 "models have no a-priori estimate)")
        if short:
            self._check_short_rod()

    def _check_short_rod(self) -> None:
        from .config import RodPlacement
        from .fem.axisym_short_static import STATIC_MATRIX_ENDS, STATIC_OUTER

        try:
            RodPlacement(self.matrix_length_m, self.rod_start_m)
        except ParameterError as exc:
            raise ParameterError(f"case.{exc.parameter}", exc.value, exc.allowed) from None
        if self.rod_end_size_over_a is not None:
            require_nonnegative("case.rod_end_size_over_a", self.rod_end_size_over_a)
        require_choice("case.matrix_ends", self.matrix_ends, STATIC_MATRIX_ENDS)
        require_choice("case.outer", self.outer, STATIC_OUTER)

    def _check_accuracy(self) -> None:
        """``accuracy``: in buckle's range, and none of the settings it picks itself."""
        if self.accuracy is None:
            return
        from .solve.accuracy import ACCURACY_RANGE, check_accuracy

        try:
            object.__setattr__(self, "accuracy", check_accuracy(self.accuracy))
        except ParameterError:
            lo, hi = ACCURACY_RANGE
            raise ParameterError("case.accuracy", self.accuracy, f"a relative error in [{lo:g}, {hi:g}] (as buckle "
                                 "--accuracy)") from None
        picked = {"mesh": (self.mesh, "default"), "rod_element_size_m": (self.rod_element_size_m, None),
                  "rod_theory": (self.rod_theory, "euler-bernoulli"), "coupling": (self.coupling, "surface")}
        for name, (value, unset) in picked.items():
            if value != unset:
                raise ParameterError(f"case.{name}", value, f"left out with accuracy = {self.accuracy:g} (it picks the "
                                     "mesh and rod theory; the surface coupling only)")
        if self.model == "winkler":
            raise ParameterError("case.accuracy", self.accuracy, "left out for model winkler (an analytic model: "
                                 "no mesh to pick; for the FE cases alone: --set case.N.accuracy=REL)")

    def short_rod_keys(self) -> dict:
        """The short-rod keys this case sets (name -> value)."""
        return {name: getattr(self, name) for name in SHORT_ROD_KEYS if getattr(self, name) is not None}

    def default_label(self) -> str:
        if self.model == "winkler":
            return f"winkler-{self.foundation}"
        coupling = f"-{self.coupling}" if self.model == "3d" or self.coupling == "solid" else ""
        size = f"-h{self.rod_element_size_m:g}" if self.rod_element_size_m else ""
        mesh = f"acc{self.accuracy:g}" if self.accuracy is not None else self.mesh
        radius = f"-R{self.matrix_radius_m:g}" if self.matrix_radius_m else ""
        theory = "-timoshenko" if self.rod_theory == "timoshenko" else ""
        short = "".join(f"-{tag}{getattr(self, name):g}" for name, tag in zip(SHORT_ROD_KEYS, ("Lm", "x0", "end"))
                        if getattr(self, name) is not None)
        return f"{self.model}{coupling}-{self.outer}-{self.matrix_ends}-{mesh}{size}{radius}{theory}{short}" \
            f"{scene_tag(self.scene)}"


#: the couplings a case may name: the registry's and the harmonic solid-rod reference (buckle's)
CASE_COUPLINGS = (*COUPLINGS, "solid")
#: the short-rod keys of a case (buckle's --matrix-length-m, --rod-start-m, --rod-end-size-over-a)
SHORT_ROD_KEYS = ("matrix_length_m", "rod_start_m", "rod_end_size_over_a")
#: case fields added after studies were first run (with accuracy and the short rod), at the default
#: that reproduces earlier studies: left out of point ids and of the resolved study at that default,
#: so earlier run directories resume with their points (as later_fields.LATER_FIELDS for the others)
CASE_LATER_FIELDS = {"accuracy": None, **{name: None for name in SHORT_ROD_KEYS}}


#: the MatrixSpec fields a case's ``scene`` may set (where the rods lie and the section's shape), and
#: ``ring`` (rods on a circle about the axis, :func:`fem_rodmatrix.config.ring_positions`; stored as its rod_positions_m)
SCENE_KEYS = ("rod_offset_m", "shape", "block_half_width_m", "block_half_width_z_m", "rod_positions_m", "ring")
RING_KEYS = ("rods", "radius_m", "angle_deg")


def _ring(name: str, ring) -> list:
    """A scene's ``ring = { rods = N, radius_m = r, angle_deg = 0 }`` as rod positions."""
    from .config import MAX_RODS

    if not isinstance(ring, dict) or not {"rods", "radius_m"} <= set(ring) or set(ring) - set(RING_KEYS):
        raise ParameterError(name, ring, "a table { rods = N, radius_m = R_RING } (and optionally angle_deg, "
                             "the first rod's angle from +y)")
    rods = require_integer_at_least(f"{name}.rods", ring["rods"], 2)
    if rods > MAX_RODS:
        raise ParameterError(f"{name}.rods", ring["rods"], f"an integer in 2..{MAX_RODS}")
    angle = ring.get("angle_deg", 0.0)
    if isinstance(angle, bool) or not isinstance(angle, (int, float)) or not np.isfinite(angle):
        raise ParameterError(f"{name}.angle_deg", angle, "a finite angle in degrees")
    return ring_positions(rods, require_positive(f"{name}.radius_m", ring["radius_m"]), float(angle))


def _scene(name: str, scene) -> dict | None:
    """A case's scene table, validated (known keys, each value as MatrixSpec takes it) and made
    canonical (keys sorted, numbers as floats, positions as [[y, z], ...], a ring as its positions);
    None for an empty one."""
    if scene is None:
        return None
    if not isinstance(scene, dict):
        raise ParameterError(name, scene, "a table of " + ", ".join(SCENE_KEYS) + " (e.g. { rod_offset_m = 0.0025 })")
    unknown = sorted(set(scene) - set(SCENE_KEYS))
    if unknown:
        raise ParameterError(f"{name}.{unknown[0]}", scene[unknown[0]], "a scene key: " + ", ".join(SCENE_KEYS))
    if "ring" in scene:
        if "rod_positions_m" in scene:
            raise ParameterError(f"{name}.ring", scene["ring"], "unset with rod_positions_m (a ring gives the positions)")
        scene = {**{k: v for k, v in scene.items() if k != "ring"},
                 "rod_positions_m": _ring(f"{name}.ring", scene["ring"])}
    widths = {"block_half_width_m", "block_half_width_z_m"} & set(scene)
    try:  # the values alone (a block's widths as a block's); the study's matrix and rod check the rest
        spec = MatrixSpec(**({"shape": "block"} if widths and "shape" not in scene else {}), **scene)
    except TypeError as exc:
        raise ParameterError(name, scene, str(exc)) from None
    except ParameterError as exc:
        raise ParameterError(f"{name}.{exc.parameter.removeprefix('matrix_')}", exc.value, exc.allowed) from None
    out = {key: getattr(spec, key) for key in sorted(scene)}
    if out.get("rod_positions_m") is not None:
        out["rod_positions_m"] = [list(p) for p in out["rod_positions_m"]]
    return out or None


def scene_tag(scene: dict | None) -> str:
    """The part of a generated case label that names its scene ("" for none)."""
    if not scene:
        return ""
    parts = []
    if scene.get("shape") == "block":
        parts.append("block")
    if scene.get("rod_offset_m"):
        parts.append(f"offset{scene['rod_offset_m']:g}")
    if scene.get("rod_positions_m"):
        parts.append(f"rods{len(scene['rod_positions_m'])}")
    return "-" + "-".join(parts or ["scene"])


def _eta_list(name, values) -> tuple:
    if not isinstance(values, (list, tuple)) or not values:
        raise ParameterError(name, values, "a non-empty list of eta values >= 0")
    if len(values) > MAX_POINTS:
        raise ParameterError(name, f"{len(values)} values", f"at most {MAX_POINTS} values (MAX_POINTS)")
    etas = tuple(require_nonnegative(name, v) for v in values)
    for v in etas:
        if v > ETA_MAX:
            raise ParameterError(name, v, f"eta values <= {ETA_MAX:g} (config.ETA_MAX)")
    _refuse_repeats(name, etas)
    return etas


def _refuse_repeats(name: str, etas, shown=None) -> None:
    """Refuse eta values that are equal after :func:`eta_key` rounding (they would be one point)."""
    seen = {}
    for index, v in enumerate(etas):
        key = eta_key(v)
        if key in seen:
            raise ParameterError(name, v if shown is None else shown, f"distinct eta values (entries {seen[key]} "
                                 f"and {index} are both {key:.12g} to 12 digits)")
        seen[key] = index


@dataclass(frozen=True)
class EtaGrid:
    """``points`` values of eta from ``start`` to ``stop`` (linear or log spacing)."""

    start: float = 0.54e5
    stop: float = 2.69e5
    points: int = 50
    spacing: str = "linear"

    def __post_init__(self):
        require_positive("eta.start", self.start)
        require_positive("eta.stop", self.stop)
        points = require_integer_at_least("eta.points", self.points, 1)
        if points > MAX_POINTS:
            raise ParameterError("eta.points", self.points, f"an integer in 1..{MAX_POINTS} (MAX_POINTS, the cap "
                                 "on the points of one sweep)")
        object.__setattr__(self, "points", points)
        require_choice("eta.spacing", self.spacing, ("linear", "log"))
        if self.stop < self.start or (self.stop == self.start and self.points > 1):
            raise ParameterError("eta.stop", self.stop, f"> eta.start = {self.start} (a non-empty, "
                                 "increasing range)")
        if self.stop > ETA_MAX:
            raise ParameterError("eta.stop", self.stop, f"<= {ETA_MAX:g} (config.ETA_MAX)")
        _refuse_repeats("eta.points", self.values(), self.points)

    def values(self) -> np.ndarray:
        space = np.geomspace if self.spacing == "log" else np.linspace
        return space(self.start, self.stop, self.points)


@dataclass(frozen=True)
class StudySpec:
    name: str
    description: str
    rod: RodSpec
    matrix: MatrixSpec
    ends: tuple
    eta: EtaGrid
    cases: tuple = field(default_factory=tuple)

    def __post_init__(self):
        safe_name("study.name", self.name)
        if not isinstance(self.description, str):
            raise ParameterError("study.description", self.description, "a string")
        if not self.cases:
            raise ParameterError("case", [], "at least one [[case]] table")
        for index, e in enumerate(self.ends):
            require_choice("study.ends", e, ROD_ENDS)
            if e in self.ends[:index]:
                raise ParameterError("study.ends", list(self.ends), f"each end condition once ({e} is repeated)")
        for index, case in enumerate(self.cases):
            matrix = self.matrix_for(case)
            try:
                matrix.check_contains(self.rod)
            except ParameterError as exc:
                if not case.scene:
                    raise
                raise ParameterError(f"case.{index}.scene.{exc.parameter}", exc.value, exc.allowed) from None
            where = f"case.{index}.scene." if case.scene else "matrix."
            if case.model in AXISYMMETRIC_MODELS and not matrix.axisymmetric:
                raise ParameterError(f"case.{index}.model", case.model, f"3d for this scene ({where}rod_offset_m = "
                                     f"{matrix.rod_offset_m:g} m, {where}shape = {matrix.shape}, "
                                     f"{len(matrix.rod_centres_m)} rod(s); the harmonic and Winkler models solve "
                                     "the concentric cylinder only)")
        _refuse_duplicate_cases(self.cases)
        self.check_case_placements()
        total = len(self.ends) * sum(len(self.eta_values(c)) for c in self.cases)
        if total > MAX_POINTS:
            raise ParameterError("eta.points", self.eta.points, f"a study of at most {MAX_POINTS} points (MAX_POINTS; "
                                 f"cases x ends x eta values = {total})")

    def matrix_for(self, case: CaseSpec) -> MatrixSpec:
        """The study's matrix with the case's radius and scene overrides applied (a case scene with
        shape "cylinder" drops the study block's half-widths)."""
        try:
            return case_matrix(self.matrix, case)
        except ParameterError as exc:
            where = next((f"case.{i}.scene" for i, c in enumerate(self.cases) if c is case), "case.scene")
            raise ParameterError(where, case.scene, f"a scene this study's "
                                 f"[matrix] admits ({exc.parameter} = {exc.value}: allowed {exc.allowed})") from None

    def eta_values(self, case: CaseSpec) -> np.ndarray:
        return np.asarray(case.eta_values if case.eta_values is not None else self.eta.values(), dtype=float)

    def resolved(self) -> dict:
        """The fully resolved study as plain data (written beside the results)."""
        return {
            "name": self.name, "description": self.description, "rod": asdict(self.rod),
            "matrix": asdict(self.matrix), "ends": list(self.ends), "eta": asdict(self.eta),
            "cases": [_without_later_defaults(asdict(c)) for c in self.cases],
        }

    def check_case_placements(self) -> None:
        """A short-rod case's rod fits inside its matrix and its eta values are > 0 (buckle refuses
        both before meshing); the names are the case's."""
        from .fem.axisym_short import require_matrix_eta

        for index, case in enumerate(self.cases):
            if not case.short_rod_keys():
                continue
            from .config import RodPlacement

            try:
                RodPlacement(case.matrix_length_m, case.rod_start_m).resolve(self.rod)
            except ParameterError as exc:
                raise ParameterError(f"case.{index}.{exc.parameter}", exc.value, exc.allowed) from None
            for eta in self.eta_values(case):
                try:
                    require_matrix_eta(eta)
                except ParameterError as exc:
                    name = f"case.{index}.eta_values" if case.eta_values is not None else "eta.start"
                    raise ParameterError(name, eta, exc.allowed) from None


def case_matrix(matrix: MatrixSpec, case: CaseSpec) -> MatrixSpec:
    """``matrix`` with the case's radius and scene overrides applied (:meth:`StudySpec.matrix_for`,
    which names the case in a refusal)."""
    changes = dict(case.scene or {})
    if case.matrix_radius_m is not None:
        changes["radius_m"] = case.matrix_radius_m
    if changes.get("shape") == "cylinder":
        changes = {"block_half_width_m": None, "block_half_width_z_m": None, **changes}
    if "rod_positions_m" in changes and changes["rod_positions_m"] is not None and "rod_offset_m" not in changes:
        changes["rod_offset_m"] = 0.0
    return replace(matrix, **changes) if changes else matrix


def _without_later_defaults(table: dict) -> dict:
    """A case's fields without those of :data:`CASE_LATER_FIELDS` at their default."""
    return {k: v for k, v in table.items() if k not in CASE_LATER_FIELDS or v != CASE_LATER_FIELDS[k]}


def _key_fields(spec) -> dict:
    """``asdict(spec)`` without the later fields (:mod:`fem_rodmatrix.later_fields`) that hold their
    default: point ids of earlier runs stay the same."""
    return {k: v for k, v in asdict(spec).items() if k not in LATER_FIELDS or v != LATER_FIELDS[k]}


def _settings(case: CaseSpec) -> dict:
    """What a case computes: everything but its label and eta list."""
    return {k: v for k, v in asdict(case).items() if k not in ("label", "eta_values")}


def _refuse_duplicate_cases(cases) -> None:
    """Two cases with the same settings, or one label for two different cases, are refused."""
    for j, case in enumerate(cases):
        for i, other in enumerate(cases[:j]):
            if _settings(case) == _settings(other):
                raise ParameterError(f"case.{j}", case.label, f"a case whose settings differ from every other "
                                     f"case (case.{j} repeats case.{i}, {other.label}: give one case all the eta "
                                     "values)")
            if case.label == other.label:
                diff = ", ".join(f"{k} {v!r} vs {_settings(case)[k]!r}" for k, v in _settings(other).items()
                                 if _settings(case)[k] != v)
                raise ParameterError(f"case.{j}.label", case.label, f"a label no other case has (case.{i} has it "
                                     f"too, with other settings: {diff}; set label = \"...\" in one of them)")


def point_id(study: StudySpec, case: CaseSpec, ends: str, eta: float) -> str:
    """Hash of everything that determines one result: resumable sweeps skip ids already stored."""
    key = {"rod": asdict(study.rod), "matrix": _key_fields(study.matrix),
           "case": _without_later_defaults(_key_fields(case)) | {"eta_values": None},
           "ends": ends, "eta": eta_key(eta)}
    return hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]


# ------------------------------------------------------------------------------------------- loading
_TOP_KEYS = {"study", "rod", "matrix", "eta", "case"}
_STUDY_KEYS = {"name", "description", "ends"}


def _only_known(table: dict, allowed, where: str) -> None:
    unknown = sorted(set(table) - set(allowed))
    if unknown:
        raise ParameterError(f"{where}.{unknown[0]}", table[unknown[0]], "a known key: " + ", ".join(sorted(allowed)))


def _table(document: dict, section: str) -> dict:
    """The ``[section]`` table of a study document ({} if absent)."""
    table = document.get(section, {})
    if not isinstance(table, dict):
        raise ParameterError(section, table, f"a table ([{section}])")
    return table


def _cases(document: dict) -> list:
    """The ``[[case]]`` tables of a study document ([] if absent)."""
    cases = document.get("case", [])
    if not isinstance(cases, list) or not all(isinstance(c, dict) for c in cases):
        raise ParameterError("case", cases, "an array of tables ([[case]])")
    return cases


def _parse_value(text: str):
    """A --set value: TOML scalar/array syntax (numbers, true/false, [..]) else a bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def apply_overrides(document: dict, overrides) -> dict:
    """Apply ``key=value`` overrides (dotted paths) to a parsed study document (returns a copy)."""
    doc = copy.deepcopy(document)
    for item in overrides or ():
        if "=" not in item:
            raise ParameterError("--set", item, "key=value with a dotted key, e.g. eta.points=5")
        key, text = (s.strip() for s in item.split("=", 1))
        parts = key.split(".")
        value = _parse_value(text)
        if parts[0] == "case":
            cases = _cases(doc)
            if len(parts) == 3 and parts[1].isdigit():
                index = int(parts[1])
                if index >= len(cases):
                    raise ParameterError("--set", item, f"a case index < {len(cases)}")
                cases[index][parts[2]] = value
            elif len(parts) == 2:
                for case in cases:
                    case[parts[1]] = value
            else:
                raise ParameterError("--set", item, "case.KEY=value or case.N.KEY=value")
            continue
        if parts[0] not in _TOP_KEYS or len(parts) != 2:
            raise ParameterError("--set", item, "SECTION.KEY=value with SECTION in study, rod, matrix, eta, case")
        doc[parts[0]] = {**_table(doc, parts[0]), parts[1]: value}
    return doc


def _build(cls, table: dict, where: str):
    _only_known(table, {f.name for f in fields(cls)}, where)
    try:
        return cls(**table)
    except TypeError as exc:  # e.g. a string where a number belongs, caught by a require_* first
        raise ParameterError(where, table, str(exc)) from None
    except ParameterError as exc:  # case.modes -> case.3.modes: which case it is
        if where.startswith("case.") and exc.parameter.startswith("case."):
            raise ParameterError(where + exc.parameter[4:], exc.value, exc.allowed) from None
        raise


def study_from_document(document: dict, name: str) -> StudySpec:
    _only_known(document, _TOP_KEYS, "study file")
    head = _table(document, "study")
    _only_known(head, _STUDY_KEYS, "study")
    ends = head.get("ends", list(ROD_ENDS))
    if isinstance(ends, str) or not isinstance(ends, list) or not ends:
        raise ParameterError("study.ends", ends, "a non-empty list of pinned, clamped")
    matrix = _build(MatrixSpec, _table(document, "matrix"), "matrix")
    return StudySpec(
        name=head.get("name", name),
        description=head.get("description", ""),
        rod=_build(RodSpec, _table(document, "rod"), "rod"),
        matrix=matrix,
        ends=tuple(ends),
        eta=_build(EtaGrid, _table(document, "eta"), "eta"),
        cases=tuple(_build_case(c, f"case.{i}", matrix) for i, c in enumerate(_cases(document))),
    )


def _build_case(table: dict, where: str, matrix: MatrixSpec) -> CaseSpec:
    """A ``[[case]]`` table as a CaseSpec. With ``accuracy`` and no ``model`` the scene picks the model
    as ``buckle --accuracy`` does: the harmonic one for the concentric cylinder, 3d otherwise."""
    case = _build(CaseSpec, table, where)
    if case.accuracy is None or "model" in table:
        return case
    try:
        axisymmetric = case_matrix(matrix, case).axisymmetric
    except ParameterError:  # refused by StudySpec, naming the case
        return case
    return case if axisymmetric else _build(CaseSpec, {**table, "model": "3d"}, where)


def resolve_study_path(study) -> Path:
    """A study name (``paper_fe``) or a path to a TOML file."""
    path = Path(study)
    if path.suffix != ".toml":
        path = STUDIES_DIR / f"{study}.toml"
    if not path.is_file():
        available = ", ".join(sorted(p.stem for p in STUDIES_DIR.glob("*.toml")))
        raise ParameterError("--study", str(study), f"an existing study file or one of: {available}")
    return path


def load_study(study=DEFAULT_STUDY, overrides=()) -> StudySpec:
    """Parse, override and validate a study file."""
    path = resolve_study_path(study)
    try:
        document = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("--study", str(path), f"valid TOML ({exc})") from None
    except UnicodeDecodeError:
        raise ParameterError("--study", str(path), "a UTF-8 encoded TOML file") from None
    return study_from_document(apply_overrides(document, overrides), path.stem)
