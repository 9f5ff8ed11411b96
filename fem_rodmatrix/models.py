"""The one model registry: name -> how to prepare it (used by ``buckle``, ``sweep`` and the API).

Each entry names a module, imported on first use (dolfinx and gmsh only for the FE models), with

* ``prepare(geometry, options, defaults=None)`` -> a prepared model whose
  ``solve(eta, ends, n_modes=6, global_threshold=0.5, method=None)`` returns a
  :class:`~fem_rodmatrix.result.BucklingResult` (:class:`~fem_rodmatrix.core.PreparedModel` for the
  FE models);
* for the FE models, ``mesh_spec(geometry, options)``: the mesh the options select, without
  building it (pre-flight checks).

``geometry`` is a :class:`~fem_rodmatrix.solve.case.Geometry`; ``options`` a :class:`ModelOptions`
(discretisation and solver choices, never per-solve values). Importing gmsh (4.8) resets SIGINT to
the default action; the FE modules are loaded with gmsh imported first and Python's handler put back.
"""

from __future__ import annotations

import importlib
import signal
import threading
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING, Any

from .errors import ParameterError

if TYPE_CHECKING:
    from .solve.case import BucklingCase, Geometry


#: rod theories of ``ModelOptions.rod_theory`` (docs/rod_theory.md)
ROD_THEORIES = ("euler-bernoulli", "timoshenko")


@dataclass(frozen=True)
class ModelOptions:
    """Discretisation and solver choices of a prepared model (each model reads the ones it has).

    ``level`` (coarse/default/fine), ``coupling`` (3d: surface/line), ``rod_element_size_m``
    (element length along the rod, m; overrides the level), ``n_x``/``n_r``/``refine``/``cell``
    (axisym meridian overrides: axial and radial element counts, uniform refinements, cell type),
    ``formulation`` (mixed/displacement), ``method`` (condensed/full), ``foundation`` (winkler),
    ``rod_theory`` (euler-bernoulli/timoshenko; axisym and 3d, docs/rod_theory.md), ``symmetry``
    (auto/off; 3d only: solve a scene with mirror planes through the rod axis on a quarter or half of
    its section, docs/symmetry.md), ``mesh_spec`` (3d only: a whole MeshSpec instead of the level and
    its overrides, as ``--accuracy`` picks it)."""

    level: str = "default"
    coupling: str = "surface"
    rod_element_size_m: float | None = None
    n_x: int | None = None
    n_r: int | None = None
    refine: int = 0
    cell: str = "triangle"
    formulation: str = "mixed"
    method: str = "condensed"
    foundation: str = "exact-finite"
    rod_theory: str = "euler-bernoulli"
    symmetry: str = "auto"
    mesh_spec: Any = None


@dataclass(frozen=True)
class ModelEntry:
    """One registered model: its module (see the module docstring) and what it can do."""

    name: str
    summary: str
    module: str
    finite_element: bool
    writes_mode_shapes: bool
    meshes_with_gmsh: bool = False

    def load(self) -> ModuleType:
        """The model's module (gmsh imported first, the SIGINT handler kept, for a model that meshes
        with it; the harmonic model's meridian mesh is built without gmsh, whose import costs 0.1 s)."""
        if self.meshes_with_gmsh:
            _import_gmsh_keeping_sigint()
        return importlib.import_module(self.module)


MODELS: dict[str, ModelEntry] = {
    "winkler": ModelEntry("winkler", "rod on a Winkler foundation (analytic, each sine mode its own K_n)",
                          "fem_rodmatrix.analytic.winkler_model", finite_element=False, writes_mode_shapes=False),
    "axisym": ModelEntry("axisym", "harmonic meridian model (exact 3D physics for this axisymmetric geometry)",
                         "fem_rodmatrix.fem.axisym", finite_element=True, writes_mode_shapes=True),
    "3d": ModelEntry("3d", "gmsh cylinder, 3D elasticity, two-plane beam",
                     "fem_rodmatrix.fem.solid3d", finite_element=True, writes_mode_shapes=True, meshes_with_gmsh=True),
}


def model_names(finite_element: bool | None = None) -> tuple[str, ...]:
    """Registered names (only the FE ones, or only the others, when asked)."""
    return tuple(n for n, e in MODELS.items() if finite_element is None or e.finite_element == finite_element)


def model_entry(name: str, parameter: str = "model") -> ModelEntry:
    """The entry of ``name`` (ParameterError naming ``parameter`` for an unknown model)."""
    try:
        return MODELS[name]
    except KeyError:
        raise ParameterError(parameter, name, "one of " + ", ".join(sorted(MODELS))) from None


def prepare(name: str, geometry: Geometry, options: ModelOptions | None = None, defaults: BucklingCase | None = None,
            parameter: str = "model") -> Any:
    """Prepare model ``name`` for ``geometry`` (``defaults``: a BucklingCase giving default eta/ends);
    an option the model would ignore is refused first (:func:`check_options`)."""
    entry = model_entry(name, parameter)
    options = options or ModelOptions()
    check_options(name, options)
    check_scene(name, geometry)
    return entry.load().prepare(geometry, options, defaults)


#: models that solve the concentric, axisymmetric scene only (the 3D model solves every scene)
AXISYMMETRIC_MODELS = ("axisym", "winkler")


def check_scene(name: str, geometry: Geometry) -> None:
    """Refuse (ParameterError naming the scene field) a scene model ``name`` cannot represent: the
    harmonic and Winkler models are axisymmetric, so a block or an off-axis rod needs the 3D model."""
    matrix = geometry.matrix
    if name not in AXISYMMETRIC_MODELS:
        return
    if matrix.shape != "cylinder":
        raise ParameterError("matrix_shape", matrix.shape, f"cylinder for model {name} (it solves the concentric, "
                             "axisymmetric scene; a block needs model 3d)")
    if matrix.rod_positions_m is not None:
        raise ParameterError("rod_positions_m", [list(c) for c in matrix.rod_positions_m], f"unset for model {name} "
                             "(it solves one concentric rod; rods at given positions need model 3d)")
    if matrix.rod_offset_m != 0.0:
        raise ParameterError("rod_offset_m", matrix.rod_offset_m, f"0 for model {name} (it solves the concentric, "
                             "axisymmetric scene; an off-axis rod needs model 3d)")


#: options an FE model does not read, with what it would silently do instead (the defaults pass)
_FOREIGN_OPTIONS = {
    "axisym": {"coupling": "surface for model axisym (the harmonic model resolves the rod radius)",
               "symmetry": "auto for model axisym (the harmonic model is already one Fourier harmonic)",
               "mesh_spec": "None for model axisym (a 3D MeshSpec)"},
    "3d": {name: "unset for model 3d (a meridian-mesh option of the harmonic model)"
           for name in ("n_x", "n_r", "refine", "cell")},
}


def check_options(name: str, options: ModelOptions) -> None:
    """Refuse (ParameterError naming the option) a non-default option the model ``name`` ignores."""
    defaults = ModelOptions()
    for option, allowed in _FOREIGN_OPTIONS.get(name, {}).items():
        if getattr(options, option) != getattr(defaults, option):
            raise ParameterError(option, getattr(options, option), allowed)


def mesh_spec(name: str, geometry: Geometry, options: ModelOptions | None = None) -> Any:
    """The mesh spec an FE model would build for ``options`` (nothing is meshed)."""
    entry = model_entry(name)
    if not entry.finite_element:
        raise ParameterError("model", name, "an FE model (" + ", ".join(model_names(True)) + ")")
    check_scene(name, geometry)
    return importlib.import_module(entry.module).mesh_spec(geometry, options or ModelOptions())


def _import_gmsh_keeping_sigint() -> None:
    """Import gmsh and put back the SIGINT handler its import replaces."""
    try:
        import gmsh  # noqa: F401
    except ImportError:  # the FE models say so when they need it
        pass
    restore_sigint()


def restore_sigint() -> None:
    """Ctrl-C raises KeyboardInterrupt again (gmsh's import, and gmsh.initialize, set SIGINT to
    SIG_DFL, which kills the process without letting a sweep save its tables)."""
    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is signal.SIG_DFL:
        signal.signal(signal.SIGINT, signal.default_int_handler)
