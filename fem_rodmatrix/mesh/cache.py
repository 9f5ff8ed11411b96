"""Mesh cache under ``meshes/``: files keyed by a hash of everything that shapes the mesh.

A cached mesh is ``<variant>-<key>.msh`` (gmsh MSH 4.1, dimensionless coordinates) plus
``<variant>-<key>.json`` (the parameters, resolved sizes, statistics and versions). Both are written
to a temporary name in the same directory and renamed into place, so an interrupted build leaves no
half-written cache entry; the entry counts only when the JSON exists and names the same key.
Only the geometry (a, L, R) and the ``MeshSpec`` enter the key, not the moduli or the Poisson ratio.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from ..atomic import atomic_path

#: bump when the builders change in a way that changes the meshes for the same parameters
MESH_FORMAT_VERSION = 1
CACHE_ENV = "FEM_RODMATRIX_MESH_DIR"


def default_cache_dir() -> Path:
    """``$FEM_RODMATRIX_MESH_DIR``, else the repository's ``meshes/``, else ``./meshes``."""
    env = os.environ.get(CACHE_ENV)
    if env:
        return Path(env)
    repo = Path(__file__).resolve().parents[2]
    if (repo / "pyproject.toml").is_file():
        return repo / "meshes"
    return Path.cwd() / "meshes"


def cache_key(parameters: dict) -> str:
    """First 16 hex digits of the SHA-256 of the canonical JSON of ``parameters``."""
    text = json.dumps({"format": MESH_FORMAT_VERSION, **parameters}, sort_keys=True, default=float)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def entry_paths(cache_dir: Path, variant: str, key: str) -> tuple[Path, Path]:
    stem = Path(cache_dir) / f"{variant}-{key}"
    return stem.with_suffix(".msh"), stem.with_suffix(".json")


def load_entry(cache_dir: Path, variant: str, key: str):
    """The cached JSON record if both files exist and the record names ``key``, else None."""
    msh, meta = entry_paths(cache_dir, variant, key)
    if not (msh.is_file() and meta.is_file()):
        return None
    try:
        record = json.loads(meta.read_text())
    except (OSError, ValueError):
        return None
    return record if record.get("key") == key else None


def write_json_atomic(path: Path, record: dict) -> None:
    """The cache record, under a name no concurrent process uses (:mod:`fem_rodmatrix.atomic`)."""
    with atomic_path(path, "mesh cache", unique=True) as tmp:
        tmp.write_text(json.dumps(record, indent=2, sort_keys=True) + "\n")
