"""VTK files of the mode shapes, shared by the harmonic and the 3D model (ParaView and meshio read them).

Per directory, for each mode ``NN``:

* ``mode_NN.vtu``: the matrix (XML UnstructuredGrid, version 1.0, base64 binary), point data
  ``displacement``;
* ``rod_mode_NN.vtu``: the rod axis as line segments, point data ``displacement`` (0, w_y, w_z);
* ``modes.pvd``: a collection opening every mode (time step = mode index) with the matrix (part 0)
  and the rod (part 1) together.

Coordinates are in metres. The displacement is the dimensionless mode shape scaled to a peak rod
deflection of 1 (field data ``normalisation``): warp by a small factor (e.g. 0.05 L) to see it.
Field data of every file: ``f``, ``f_force_n``, ``n``, ``eta``, ``mode_index``, ``length_m``,
``rod_radius_m``, ``matrix_radius_m``, the scene's ``matrix_half_width_y_m``, ``matrix_half_width_z_m``
(R, R for the cylinder), ``rod_count`` and ``axisymmetric`` (1 for the concentric cylinder, else 0)
(numbers) and ``model``, ``part``, ``plane``, ``kind``, ``ends``, ``outer``, ``matrix_ends``,
``matrix_shape``, ``normalisation`` (text). The rods' centres are the rod file's points (one
polyline per rod, :func:`fem_rodmatrix.fem.solid3d.write_rods`). meshio reads numeric arrays only, so
text is stored as a UInt8 array of its UTF-8 bytes: ``bytes(array).decode()`` (:func:`field_text`).
"""

from __future__ import annotations

import base64
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np

from ..atomic import make_directory, write_text

VTK_LINE, VTK_HEXAHEDRON = 3, 12
DISPLACEMENT = "displacement"
NORMALISATION = "mode shape scaled to max |rod deflection| = 1 (dimensionless; the amplitude is arbitrary)"
COLLECTION = "modes.pvd"
_TYPES = {np.dtype("<f4"): "Float32", np.dtype("<i4"): "Int32", np.dtype("<i8"): "Int64", np.dtype("u1"): "UInt8"}


def matrix_name(index: int) -> str:
    return f"mode_{index:02d}.vtu"


def rod_name(index: int) -> str:
    return f"rod_mode_{index:02d}.vtu"


def field_text(value) -> str:
    """The text of a string field-data array as read back (its UInt8 bytes)."""
    a = np.asarray(value)
    return bytes(a.ravel()).decode("utf-8") if a.dtype == np.uint8 else str(a.ravel()[0] if a.ndim else a)


def mode_field_data(result, mode, index: int) -> dict:
    """Field data of mode ``index`` (a ``ModeRecord`` of the ``BucklingResult``)."""
    rod, matrix = result.rod, result.matrix
    return {"model": result.model, "mode_index": int(index), "f": float(mode.f),
            "f_force_n": float(mode.f * rod.euler_load_n), "n": int(mode.n),
            "plane": mode.plane, "kind": mode.kind, "eta": float(result.eta), "ends": result.ends,
            "outer": result.outer, "matrix_ends": result.matrix_ends, "length_m": rod.length_m,
            "rod_radius_m": rod.radius_m, "matrix_radius_m": matrix.radius_m, **scene_field_data(matrix),
            "normalisation": NORMALISATION}


def scene_field_data(matrix) -> dict:
    """The scene of a :class:`~fem_rodmatrix.config.MatrixSpec` as field data (what a render needs to
    draw the matrix: its shape and half-widths; the rods' centres are in the rod file)."""
    w_y, w_z = matrix.half_widths_m
    return {"matrix_shape": matrix.shape, "matrix_half_width_y_m": float(w_y), "matrix_half_width_z_m": float(w_z),
            "rod_count": len(matrix.rod_centres_m), "axisymmetric": int(matrix.axisymmetric)}


def _binary(array: np.ndarray) -> str:
    raw = np.ascontiguousarray(array).tobytes()
    return base64.b64encode(np.uint64(len(raw)).tobytes() + raw).decode("ascii")


def _data_array(name: str, array: np.ndarray, components: int = 1) -> str:
    """Bulk data: float32 (plenty for pictures), int32 indices where they fit, bytes."""
    array = np.asarray(array)
    wide = array.dtype.kind == "i" and array.size and max(array.max(), -array.min()) >= 2**31
    array = array.astype({"f": "<f4", "i": "<i8" if wide else "<i4", "u": "u1", "b": "u1"}[array.dtype.kind])
    return (f'<DataArray type="{_TYPES[array.dtype]}" Name={quoteattr(name)} NumberOfComponents="{components}" '
            f'format="binary">{_binary(array)}</DataArray>')


def _field_array(name: str, value) -> str:
    if isinstance(value, str):
        data = np.frombuffer(value.encode("utf-8"), dtype=np.uint8)
        kind = "UInt8"
        text = " ".join(map(str, data))
    elif isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        kind, text, data = "Int64", str(int(value)), [value]
    else:
        kind, text, data = "Float64", repr(float(value)), [value]
    return (f'<DataArray type="{kind}" Name={quoteattr(name)} NumberOfTuples="{len(data)}" format="ascii">'
            f"{text}</DataArray>")


def vtu_text(points_m, connectivity, offsets, types, point_data: dict, field_data: dict) -> str:
    """An XML UnstructuredGrid (version 1.0, UInt64 headers, inline base64, uncompressed)."""
    points_m = np.asarray(points_m, dtype=float).reshape(-1, 3)
    arrays = {k: np.asarray(v).reshape(points_m.shape[0], -1) for k, v in point_data.items()}
    vectors = "".join(_data_array(k, v, v.shape[1]) for k, v in arrays.items())
    fields = "".join(_field_array(k, v) for k, v in field_data.items())
    return ('<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">\n<UnstructuredGrid>\n'
            f"<FieldData>{fields}</FieldData>\n"
            f'<Piece NumberOfPoints="{points_m.shape[0]}" NumberOfCells="{len(offsets)}">\n'
            f'<Points>{_data_array("Points", points_m, 3)}</Points>\n'
            f'<Cells>{_data_array("connectivity", np.asarray(connectivity, dtype=np.int64))}'
            f'{_data_array("offsets", np.asarray(offsets, dtype=np.int64))}'
            f'{_data_array("types", np.asarray(types, dtype=np.uint8))}</Cells>\n'
            f'<PointData Vectors="{DISPLACEMENT}">{vectors}</PointData>\n'
            "</Piece>\n</UnstructuredGrid>\n</VTKFile>\n")


def write_matrix(path, points_m, connectivity, offsets, types, displacement, field_data: dict,
                 extra: dict | None = None) -> Path:
    """The matrix field of one mode (``extra``: more point data arrays)."""
    data = {DISPLACEMENT: displacement, **(extra or {})}
    text = vtu_text(points_m, connectivity, offsets, types, data, {**field_data, "part": "matrix"})
    return write_text(path, text, "vtk")


def write_rod(path, x_m, w_y, w_z, field_data: dict) -> Path:
    """The rod axis (points on the undeformed axis, displacement (0, w_y, w_z)) as line segments."""
    x_m = np.asarray(x_m, dtype=float)
    n = x_m.size
    points = np.column_stack([x_m, np.zeros(n), np.zeros(n)])
    disp = np.column_stack([np.zeros(n), np.asarray(w_y, float), np.asarray(w_z, float)])
    conn = np.column_stack([np.arange(n - 1), np.arange(1, n)]).ravel()
    offsets = 2 * np.arange(1, n)
    text = vtu_text(points, conn, offsets, np.full(n - 1, VTK_LINE), {DISPLACEMENT: disp},
                    {**field_data, "part": "rod"})
    return write_text(path, text, "vtk")


def write_collection(directory, modes: list[dict]) -> Path:
    """``modes.pvd``: every mode (time step = index) with its matrix (part 0) and rod (part 1)."""
    rows = []
    for meta in modes:
        j = meta["mode_index"]
        name = quoteattr(f"mode {j}: f = {meta['f']:.6g}, n = {meta['n']}, {meta['kind']}, plane {meta['plane']}")
        for part, file in ((0, matrix_name(j)), (1, rod_name(j))):
            rows.append(f'<DataSet timestep="{j}" group="" part="{part}" file="{file}" name={name}/>')
    text = ('<?xml version="1.0"?>\n<VTKFile type="Collection" version="1.0" byte_order="LittleEndian">\n'
            "<Collection>\n" + "\n".join(rows) + "\n</Collection>\n</VTKFile>\n")
    return write_text(Path(directory) / COLLECTION, text, "vtk")


def prepare_directory(directory, comm=None) -> Path:
    """Create the output directory on rank 0 (collective when ``comm`` is given)."""
    out = Path(directory)
    if comm is None or comm.rank == 0:
        make_directory(out, "vtk")
    if comm is not None:
        comm.barrier()
    return out


def gather_pieces(comm, points, connectivity, offsets, types, values):
    """Concatenate the local pieces of every rank on rank 0 (others get None); indices are shifted."""
    pieces = comm.gather((points, connectivity, offsets, types, values), root=0)
    if comm.rank != 0:
        return None
    pts, conn, offs, typ, vals = [], [], [], [], []
    n_points = n_conn = 0
    for p, c, o, t, v in pieces:
        pts.append(p)
        conn.append(np.asarray(c, dtype=np.int64) + n_points)
        offs.append(np.asarray(o, dtype=np.int64) + n_conn)
        typ.append(t)
        vals.append(v)
        n_points += len(p)
        n_conn += len(c)
    return (np.concatenate(pts), np.concatenate(conn), np.concatenate(offs), np.concatenate(typ),
            np.concatenate(vals))
