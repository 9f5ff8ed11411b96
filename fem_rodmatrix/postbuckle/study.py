"""Post-buckling studies: a TOML file naming the rod, matrix, solver settings and the stiffness
points (k for radial springs, eta for the matrix foundations), with optional reference columns and
fabrication tolerances.

::

    [study]        name, description
    [rod]          youngs_modulus_pa, radius_m, length_m, poisson
    [matrix]       radius_m, poisson
    [postbuckle]   ends (list), foundation, outer, strain, report_strains, seeds, elements,
                   imperfection_amplitude, max_step, fe_level, axial ("auto" | "matrix" | "free"),
                   axial_k (axial springs of radial-springs), torsion ("auto" | "matrix" | "free")
    [points]       k = [...] or eta = [...] or eta = {start, stop, points, spacing = "log"|"linear"};
                   paper_b_over_a = [...], paper_mode = [...] (optional, one per point, reported beside)
    [tolerances]   samples = N (default 1: the nominal parameters only), sample_seed = S (default 0),
                   "rod.length_m" = {rel_tol = 0.05, distribution = "uniform" | "normal"}, likewise
                   rod.youngs_modulus_pa, rod.radius_m, matrix.radius_m, matrix.poisson

Tolerances (docs/postbuckling.md section 6): sample 0 is the nominal rod and matrix, samples
1..N-1 multiply each toleranced parameter by its own factor 1 + delta, delta ~ U(-rel_tol, rel_tol)
(uniform: rel_tol is the half-width) or N(0, rel_tol^2) redrawn beyond 3 rel_tol (normal: rel_tol is
one standard deviation), drawn from ``numpy.random.default_rng(sample_seed)`` in the order
sample, key (sorted). A point keeps its physical stiffness: the nominal eta fixes
E_m = eta E_r I_r / L^4 of the nominal rod, the nominal k the springs K = pi^4 k E_r I_r / L^4, so a
sample rod (E_r', a', L') has eta' = eta (E_r I_r / L^4) / (E_r' I_r' / L'^4), and k' likewise.

Everything is validated (one :class:`~fem_rodmatrix.errors.ParameterError` naming the key) before
any file is written, including every drawn sample.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..config import MatrixSpec, RodSpec
from ..errors import ParameterError, require_integer_at_least, require_nonnegative
from ..rundir import safe_name
from .case import ENDS, PostbuckleSpec

SECTIONS = ("study", "rod", "matrix", "postbuckle", "points", "tolerances")
SETTINGS = ("foundation", "outer", "strain", "report_strains", "seeds", "elements", "imperfection_amplitude",
            "max_step", "fe_level", "ends", "axial", "axial_k", "torsion")
MAX_POINTS = 2000
TOLERANCE_KEYS = ("matrix.poisson", "matrix.radius_m", "rod.length_m", "rod.radius_m", "rod.youngs_modulus_pa")
DISTRIBUTIONS = ("uniform", "normal")
#: a normal draw beyond this many standard deviations is redrawn (a fabrication tolerance is bounded)
NORMAL_TRUNCATION = 3.0
MAX_SAMPLES = 10000


@dataclass(frozen=True)
class Tolerance:
    """A relative tolerance on one parameter (``key`` of :data:`TOLERANCE_KEYS`)."""

    key: str
    rel_tol: float
    distribution: str = "uniform"

    @property
    def half_width(self) -> float:
        """Largest |delta|: rel_tol (uniform) or NORMAL_TRUNCATION rel_tol (normal)."""
        return self.rel_tol * (1.0 if self.distribution == "uniform" else NORMAL_TRUNCATION)

    def draw(self, rng: np.random.Generator) -> float:
        """A factor 1 + delta, delta ~ U(-rel_tol, rel_tol) or N(0, rel_tol^2) truncated at
        NORMAL_TRUNCATION rel_tol (redrawn)."""
        if self.distribution == "uniform":
            return 1.0 + self.rel_tol * float(rng.uniform(-1.0, 1.0))
        while True:
            z = float(rng.standard_normal())
            if abs(z) <= NORMAL_TRUNCATION:
                return 1.0 + self.rel_tol * z


def nominal_values(keys, rod: RodSpec, matrix: MatrixSpec) -> dict:
    """{key: value} of the nominal rod and matrix ("rod.length_m" -> rod.length_m)."""
    return {key: float(getattr(rod if key.startswith("rod.") else matrix, key.split(".", 1)[1])) for key in keys}


def apply_values(rod: RodSpec, matrix: MatrixSpec, values: dict) -> tuple[RodSpec, MatrixSpec]:
    """The rod and matrix with ``values`` ({"rod.length_m": ...}) put in (validated by their classes)."""
    rod_kw = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("rod.")}
    matrix_kw = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("matrix.")}
    return replace(rod, **rod_kw), replace(matrix, **matrix_kw)


def rescaled_stiffness(value: float, nominal_rod: RodSpec, sample_rod: RodSpec) -> float:
    """The stiffness of the same matrix (or springs) for a sample rod:
    eta' = E_m L'^4 / (E_r' I_r') with E_m = eta E_r I_r / L^4, and
    k' = K L'^4 / (pi^4 E_r' I_r') with K = pi^4 k E_r I_r / L^4: both are
    value (E_r I_r / L^4) / (E_r' I_r' / L'^4)."""
    return value * nominal_rod.modulus_unit_pa / sample_rod.modulus_unit_pa


class Run(NamedTuple):
    index: int  # point
    ends: str
    sample: int  # 0: the nominal parameters
    seed: int
    spec: PostbuckleSpec


@dataclass(frozen=True)
class PostbuckleStudy:
    name: str
    description: str
    base: PostbuckleSpec  # the settings; cases() sets ends, seed and the stiffness value
    ends: tuple
    seeds: int
    stiffness_key: str  # "k" or "eta"
    values: tuple
    paper_b_over_a: tuple | None = None
    paper_mode: tuple | None = None
    tolerances: tuple = ()  # of Tolerance; () is a study without sampling
    sample_seed: int = 0
    sample_values: tuple = ()  # one {key: value} per sample, sample 0 the nominal values

    @property
    def sampled(self) -> bool:
        return bool(self.tolerances)

    @property
    def samples(self) -> int:
        return max(1, len(self.sample_values))

    def sample_spec(self, index: int, ends: str, sample: int = 0) -> PostbuckleSpec:
        """The case of point ``index`` for sample ``sample`` (seed 0): the sample's rod and matrix,
        the point's stiffness rescaled to them (:func:`rescaled_stiffness`)."""
        value = self.values[index]
        if sample == 0:
            return replace(self.base, ends=ends, **{self.stiffness_key: value})
        rod, matrix = apply_values(self.base.rod, self.base.matrix, self.sample_values[sample])
        return replace(self.base, ends=ends, rod=rod, matrix=matrix,
                       **{self.stiffness_key: rescaled_stiffness(value, self.base.rod, rod)})

    def cases(self):
        """Every run, sample by sample (so an FE foundation is prepared once per sample geometry)."""
        for sample in range(self.samples):
            for i in range(len(self.values)):
                for ends in self.ends:
                    spec = self.sample_spec(i, ends, sample)
                    for seed in range(self.seeds):
                        yield Run(i, ends, sample, seed, replace(spec, seed=seed))

    def point_id(self, index: int, ends: str, seed: int, sample: int = 0) -> str:
        head = f"{ends}|{self.stiffness_key}={self.values[index]:.12g}"
        return f"{head}|seed={seed}" if sample == 0 else f"{head}|sample={sample}|seed={seed}"

    def resolved(self) -> dict:
        """What a run directory stores as study.json (and compares on resume): with tolerances, also
        the drawn values, so a changed tolerance or seed is another study."""
        from dataclasses import asdict

        base = asdict(self.base)
        base["report_strains"] = list(self.base.report_strains)
        out = {"kind": "postbuckle", "name": self.name, "description": self.description, "base": base,
               "ends": list(self.ends), "seeds": self.seeds, "stiffness_key": self.stiffness_key,
               "values": list(self.values), "paper_b_over_a": list(self.paper_b_over_a or []),
               "paper_mode": list(self.paper_mode or [])}
        if self.sampled:
            out["tolerances"] = {t.key: {"rel_tol": t.rel_tol, "distribution": t.distribution} for t in self.tolerances}
            out.update(samples=self.samples, sample_seed=self.sample_seed,
                       sample_values=[dict(v) for v in self.sample_values])
        return out


def _section(data: dict, name: str) -> dict:
    value = data.get(name, {})
    if not isinstance(value, dict):
        raise ParameterError(name, value, "a TOML table")
    return value


def _spec_class_kwargs(cls, table: dict, section: str) -> dict:
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(table) - names)
    if unknown:
        raise ParameterError(f"{section}.{unknown[0]}", table[unknown[0]], f"one of the keys {', '.join(sorted(names))}")
    return dict(table)


def _grid(value) -> tuple:
    """A list of values or ``{start, stop, points, spacing}``."""
    if isinstance(value, list):
        return tuple(float(v) for v in value)
    if isinstance(value, dict):
        n = require_integer_at_least("points.eta.points", value.get("points", 10), 1)
        start, stop = float(value["start"]), float(value["stop"])
        spacing = value.get("spacing", "log")
        if spacing not in ("log", "linear"):
            raise ParameterError("points.eta.spacing", spacing, "log or linear")
        grid = np.geomspace(start, stop, n) if spacing == "log" else np.linspace(start, stop, n)
        return tuple(float(v) for v in grid)
    raise ParameterError("points", value, "a list of values or a table {start, stop, points, spacing}")


def _points(table: dict) -> tuple[str, tuple, tuple | None, tuple | None]:
    keys = [k for k in ("k", "eta") if k in table]
    if len(keys) != 1:
        raise ParameterError("points", sorted(table), "exactly one of k and eta")
    values = _grid(table[keys[0]])
    if not 1 <= len(values) <= MAX_POINTS:
        raise ParameterError(f"points.{keys[0]}", len(values), f"1..{MAX_POINTS} values")
    extra = []
    for name in ("paper_b_over_a", "paper_mode"):
        column = table.get(name)
        if column is not None and (not isinstance(column, list) or len(column) != len(values)):
            raise ParameterError(f"points.{name}", column, f"a list of {len(values)} entries (one per point)")
        extra.append(tuple(column) if column is not None else None)
    return keys[0], values, extra[0], extra[1]


def _flat_tolerance_entries(table: dict) -> dict:
    """{"rod.length_m": entry}: TOML's dotted keys (``rod.length_m = {...}`` is the nested table
    {"rod": {"length_m": {...}}}) and quoted ones (``"rod.length_m" = {...}``) alike."""
    flat = {}
    for name, value in table.items():
        if name in ("samples", "sample_seed"):
            continue
        if name in ("rod", "matrix") and isinstance(value, dict) and not {"rel_tol", "distribution"} & set(value):
            flat.update({f"{name}.{sub}": entry for sub, entry in value.items()})
        else:
            flat[name] = value
    return flat


def _tolerance(key: str, entry, foundation: str) -> Tolerance:
    """One ``[tolerances]`` entry, validated (the ParameterError names ``tolerances.KEY``)."""
    where = f"tolerances.{key}"
    if key not in TOLERANCE_KEYS:
        raise ParameterError(where, entry, "one of the keys " + ", ".join(TOLERANCE_KEYS))
    if key.startswith("matrix.") and foundation == "radial-springs":
        raise ParameterError(where, entry, "a rod.* key: on radial springs k fixes the springs, there is no matrix")
    if not isinstance(entry, dict):
        raise ParameterError(where, entry, 'a table {rel_tol = 0.05, distribution = "uniform" | "normal"}')
    unknown = sorted(set(entry) - {"rel_tol", "distribution"})
    if unknown:
        raise ParameterError(f"{where}.{unknown[0]}", entry[unknown[0]],
                             "rel_tol or distribution (the nominal value is the one in [rod] / [matrix])")
    if "rel_tol" not in entry:
        raise ParameterError(f"{where}.rel_tol", None, "a relative tolerance >= 0 (required)")
    distribution = entry.get("distribution", "uniform")
    if distribution not in DISTRIBUTIONS:
        raise ParameterError(f"{where}.distribution", distribution, " or ".join(DISTRIBUTIONS))
    tolerance = Tolerance(key, require_nonnegative(f"{where}.rel_tol", entry["rel_tol"]), distribution)
    if tolerance.half_width >= 1.0:
        raise ParameterError(f"{where}.rel_tol", tolerance.rel_tol, f"< 1 for uniform, < 1/{NORMAL_TRUNCATION:g} for "
                             f"normal (truncated at {NORMAL_TRUNCATION:g} standard deviations): values stay > 0")
    return tolerance


def _check_sample(study: PostbuckleStudy, values: dict) -> None:
    """The rod, matrix and the smallest and largest point's case of one set of sampled values."""
    rod, matrix = apply_values(study.base.rod, study.base.matrix, values)
    if study.base.foundation != "radial-springs":
        matrix.check_contains(rod)
    for value in (min(study.values), max(study.values)):
        replace(study.base, rod=rod, matrix=matrix,
                **{study.stiffness_key: rescaled_stiffness(value, study.base.rod, rod)})


def _draw(tolerances: tuple, samples: int, seed: int, nominal: dict) -> tuple:
    """Sample 0 = ``nominal``; samples 1.. each key's nominal times its factor (module docstring)."""
    rng = np.random.default_rng(seed)
    drawn = [dict(nominal)]
    for _ in range(1, samples):
        drawn.append({t.key: nominal[t.key] * t.draw(rng) for t in tolerances})
    return tuple(drawn)


def with_tolerances(study: PostbuckleStudy, table: dict) -> PostbuckleStudy:
    """``study`` with the ``[tolerances]`` table applied: parsed, each tolerance's extreme values
    checked alone (naming its key), then the samples drawn and each checked."""
    samples = require_integer_at_least("tolerances.samples", table.get("samples", 1), 1)
    if samples > MAX_SAMPLES:
        raise ParameterError("tolerances.samples", samples, f"an integer in 1..{MAX_SAMPLES}")
    seed = require_integer_at_least("tolerances.sample_seed", table.get("sample_seed", 0), 0)
    entries = _flat_tolerance_entries(table)
    tolerances = tuple(_tolerance(key, entries[key], study.base.foundation) for key in sorted(entries))
    if not tolerances:
        if samples > 1:
            raise ParameterError("tolerances.samples", samples, "1 unless a tolerance is given (e.g. "
                                 '"rod.length_m" = {rel_tol = 0.05}): samples of the nominal values are all alike')
        return study
    nominal = nominal_values([t.key for t in tolerances], study.base.rod, study.base.matrix)
    for t in tolerances:
        for factor in (1.0 - t.half_width, 1.0 + t.half_width):
            try:
                _check_sample(study, {t.key: nominal[t.key] * factor})
            except ParameterError as exc:
                raise ParameterError(f"tolerances.{t.key}", {"rel_tol": t.rel_tol, "distribution": t.distribution},
                                     f"a tolerance whose extreme value {nominal[t.key] * factor:.6g} is valid "
                                     f"({exc})") from None
    drawn = _draw(tolerances, samples, seed, nominal)
    for j, values in enumerate(drawn):
        try:
            _check_sample(study, values)
        except ParameterError as exc:
            raise ParameterError("tolerances", f"sample {j}: {values}", f"samples that are valid cases ({exc})") from None
    return replace(study, tolerances=tolerances, sample_seed=seed, sample_values=drawn)


#: where ``--study NAME`` (no path, no suffix) is looked up
STUDIES_DIR = Path(__file__).resolve().parents[2] / "studies" / "postbuckle"


def study_path(name_or_path) -> Path:
    """A study file: ``studies/postbuckle/NAME.toml`` for a bare name, else the path as given."""
    text = str(name_or_path)
    if "/" not in text and not text.endswith(".toml") and (STUDIES_DIR / f"{text}.toml").is_file():
        return STUDIES_DIR / f"{text}.toml"
    return Path(text)


def load_study(path) -> PostbuckleStudy:
    """Read and validate a post-buckling study file (or the shipped study of that name)."""
    path = study_path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ParameterError("study", str(path), f"a readable TOML file ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError("study", str(path), f"valid TOML ({exc})") from None
    return study_from_dict(data)


def study_from_dict(data: dict) -> PostbuckleStudy:
    unknown = sorted(set(data) - set(SECTIONS))
    if unknown:
        raise ParameterError(unknown[0], "", f"one of the sections {', '.join(SECTIONS)}")
    head = _section(data, "study")
    name = safe_name("study.name", head.get("name", "postbuckle"))
    rod = RodSpec(**_spec_class_kwargs(RodSpec, _section(data, "rod"), "rod"))
    matrix = MatrixSpec(**_spec_class_kwargs(MatrixSpec, _section(data, "matrix"), "matrix"))
    settings = _section(data, "postbuckle")
    unknown = sorted(set(settings) - set(SETTINGS))
    if unknown:
        raise ParameterError(f"postbuckle.{unknown[0]}", settings[unknown[0]], f"one of {', '.join(SETTINGS)}")
    ends = tuple(settings.get("ends", ["pinned"]))
    for e in ends:
        if e not in ENDS:
            raise ParameterError("postbuckle.ends", e, f"a list of {', '.join(ENDS)}")
    seeds = require_integer_at_least("postbuckle.seeds", settings.get("seeds", 1), 1)
    key, values, paper_ba, paper_mode = _points(_section(data, "points"))
    kwargs = {"foundation": settings.get("foundation", "radial-springs" if key == "k" else "exact-finite"),
              "rod": rod, "matrix": matrix}
    renames = {"strain": "max_strain", "elements": "n_elements"}
    for option in ("outer", "strain", "report_strains", "elements", "imperfection_amplitude", "max_step", "fe_level",
                   "axial", "axial_k", "torsion"):
        if option in settings:
            value = settings[option]
            kwargs[renames.get(option, option)] = tuple(value) if option == "report_strains" else value
    base = PostbuckleSpec(ends=ends[0], **{key: values[0]}, **kwargs)  # validates the settings once
    for v in values:
        replace(base, **{key: v})  # and every stiffness value
    study = PostbuckleStudy(name, str(head.get("description", "")), base, ends, seeds, key, values, paper_ba,
                            paper_mode)
    return with_tolerances(study, _section(data, "tolerances")) if "tolerances" in data else study
