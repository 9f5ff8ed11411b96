"""pyproject.toml declares the runtime dependencies pinned to what ``make setup`` installed, so
``pip install -e .`` finds every one satisfied (Debian's numpy/scipy/matplotlib/meshio are never
replaced) and the console script is the CLI."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PROJECT = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]


def test_runtime_dependencies_are_pinned_to_the_installed_versions():
    pins = dict(re.fullmatch(r"([A-Za-z0-9_.-]+)==([0-9][0-9A-Za-z.]*)", d).groups() for d in PROJECT["dependencies"])
    assert {"numpy", "scipy", "matplotlib", "pyvista"} <= set(pins)
    for name, version in pins.items():
        assert metadata.version(name) == version, name


def test_debian_pins_agree_with_constraints():
    constraints = dict(line.split("==") for line in (REPO / "constraints.txt").read_text().splitlines()
                       if "==" in line and not line.startswith("#"))
    pins = dict(d.split("==") for d in PROJECT["dependencies"])
    for name, version in constraints.items():
        assert pins[name] == version, name


def test_version_and_entry_point():
    import fem_rodmatrix

    assert PROJECT["version"] == fem_rodmatrix.__version__
    assert PROJECT["scripts"]["fem-rodmatrix"] == "fem_rodmatrix.cli:main"
