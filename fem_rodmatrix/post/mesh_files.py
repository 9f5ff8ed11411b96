"""The matrix mesh as files for other tools (``fem-rodmatrix mesh --out``), in metres, each atomic.

The cached mesh is dimensionless (lengths / L); ``OUT.msh`` is gmsh's own writer with
``Mesh.ScalingFactor = L`` (physical groups and names kept), ``OUT.vtu`` is meshio's conversion of
that file (groups in cell data ``gmsh:physical``), ``OUT.xdmf``/``.h5`` dolfinx's (with the tags).
"""

from __future__ import annotations

from pathlib import Path

from ..atomic import atomic_path


def _check_complete(msh: Path) -> None:
    """gmsh does not report a failed write (full disk): a complete file ends with a $End line."""
    try:
        with open(msh, "rb") as fh:
            fh.seek(max(msh.stat().st_size - 64, 0))
            tail = fh.read()
    except FileNotFoundError:
        tail = b""
    if not tail.rstrip().split(b"\n")[-1].startswith(b"$End"):
        raise OSError(f"gmsh wrote an incomplete {msh.name} (disk full?)")


def write_msh_in_metres(cached_msh, out: Path, length_m: float) -> Path:
    """The cached (dimensionless) .msh rewritten with coordinates times ``length_m``."""
    import signal
    import threading

    import gmsh

    sigint = signal.getsignal(signal.SIGINT)  # gmsh installs its own handler
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.merge(str(cached_msh))
        gmsh.option.setNumber("Mesh.ScalingFactor", float(length_m))
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        gmsh.option.setNumber("Mesh.Binary", 1)
        with atomic_path(out, "out", keep_suffix=True) as tmp:
            gmsh.write(str(tmp))
            _check_complete(tmp)
    finally:
        gmsh.finalize()
        if sigint is not None and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, sigint)
    return out


def write_vtu(msh: Path, out: Path) -> Path:
    """meshio's VTU of a .msh file (cell sets dropped: VTU has none; the groups stay in cell data)."""
    import meshio

    converted = meshio.read(msh)
    converted.cell_sets = {}
    with atomic_path(out, "out") as tmp:
        meshio.write(tmp, converted, file_format="vtu")
    return out
