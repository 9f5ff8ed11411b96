"""The one version collector: what every result and run directory records of the software stack.

Package versions are read from the installed metadata without importing anything (importing
dolfinx on one MPI rank alone would start PETSc there, gmsh's import resets SIGINT, and importing
gmsh costs 0.4 s); the PETSc and SLEPc library versions are added when this process has loaded them,
and the linear solver of K_ff (``linear_solver``: ``pardiso`` or ``mumps``, ``linear_solver_threads``)
once the solver module is loaded: the last factorisation's, or the configured choice before any.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

PACKAGES = ("fem_rodmatrix", "numpy", "scipy", "dolfinx", "petsc4py", "slepc4py", "gmsh", "pypardiso", "mkl",
            "threadpoolctl")


def software_versions() -> dict:
    """``{package: version}`` for :data:`PACKAGES`, plus ``petsc``/``slepc`` (the C libraries) when
    loaded and the linear solver of K_ff (see the module docstring); "not installed" for a missing package."""
    out = {name: _version(name) for name in PACKAGES}
    for key, module, attribute in (("petsc", "petsc4py.PETSc", "PETSc"), ("slepc", "slepc4py.SLEPc", "SLEPc")):
        if module in sys.modules:
            out[key] = ".".join(map(str, sys.modules[module].Sys.getVersion()))
    factorize = sys.modules.get("fem_rodmatrix.solve.factorize")
    if factorize is not None:
        out.update(factorize.linear_solver_record())
    return out


def _version(name: str) -> str:
    import importlib.metadata
    import importlib.util

    if name in sys.modules:
        return str(getattr(sys.modules[name], "__version__", "unknown"))
    for dist in (name, f"fenics-{name}"):
        try:
            return importlib.metadata.version(dist)
        except importlib.metadata.PackageNotFoundError:
            pass
    spec = importlib.util.find_spec(name)
    if spec is None:
        return "not installed"
    try:  # a single-module package (gmsh.py): its version assignment
        found = re.search(r'(?:__version__|GMSH_API_VERSION)\s*=\s*"([^"]+)"', Path(spec.origin).read_text())
    except (OSError, TypeError, UnicodeDecodeError):
        found = None
    return found.group(1) if found else "unknown"
