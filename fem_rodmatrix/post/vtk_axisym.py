r"""VTK output of the harmonic model: each mode revolved into a 3D field, plus the rod centreline.

The harmonic is known in theta, so the 3D displacement of a mode is exact at every angle:

.. math::

    u_x = U\cos\theta,\quad u_y = V\cos^2\theta - W\sin^2\theta,\quad u_z = (V + W)\sin\theta\cos\theta

(y = r cos theta is the plane of the mode, e_r = (cos, sin), e_theta = (-sin, cos) in (y, z)).
The meridian mesh is structured, so every P2 dof sits on the lattice of vertices and edge midpoints;
the field is written on that lattice (full P2 nodal resolution) revolved over ``n_theta`` angles as
a legacy binary VTK ``STRUCTURED_GRID`` (``mode_NN.vtk``, coordinates x/L, y/L, z/L; point data
``u`` and the amplitudes ``UVW``), and the deflected rod axis as a polyline (``rod_mode_NN.vtk``,
the 3D model's writer). Each mode is scaled to max |w| = 1. Openable in ParaView.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError

N_THETA = 48


def _lattice(values, tol=1e-9):
    """Sorted distinct coordinates (rounded to ``tol``)."""
    return np.unique(np.round(values / tol) * tol)


def revolved_grid(model, field: np.ndarray, n_theta: int = N_THETA):
    """Points (n_x, n_r, n_t, 3), displacement (same, 3) and amplitudes (U, V, W) on the P2 lattice."""
    from ..dolfinx_compat import fem as dfc

    comps = []
    coords = None
    for c in range(3):
        dofs, xy = dfc.all_component_dofs(model.space, model.mixed, c)
        comps.append((dofs, xy))
        coords = xy if coords is None else coords
    xs = _lattice(coords[:, 0])
    rs = _lattice(coords[:, 1])
    amp = np.zeros((3, xs.size, rs.size))
    for c, (dofs, xy) in enumerate(comps):
        i = np.clip(np.searchsorted(xs, xy[:, 0] - 1e-9), 0, xs.size - 1)
        j = np.clip(np.searchsorted(rs, xy[:, 1] - 1e-9), 0, rs.size - 1)
        amp[c, i, j] = field[dofs]
    theta = np.linspace(0.0, 2 * np.pi, n_theta + 1)
    ct, st = np.cos(theta), np.sin(theta)
    X = np.broadcast_to(xs[:, None, None], (xs.size, rs.size, theta.size))
    Y = rs[None, :, None] * ct[None, None, :]
    Z = rs[None, :, None] * st[None, None, :]
    pts = np.stack(np.broadcast_arrays(X, Y, Z), axis=-1)
    U, V, W = (a[:, :, None] for a in amp)
    u = np.stack(np.broadcast_arrays(U * ct, V * ct**2 - W * st**2, (V + W) * st * ct), axis=-1)
    uvw = np.stack(np.broadcast_arrays(U + 0 * ct, V + 0 * ct, W + 0 * ct), axis=-1)
    return pts, u, uvw


def write_structured_vtk(path, points: np.ndarray, vectors: dict, title: str) -> None:
    """Legacy binary VTK structured grid; ``points`` (ni, nj, nk, 3), ``vectors`` {name: same shape}."""
    ni, nj, nk, _ = points.shape

    def flat(a):  # VTK order: i fastest, then j, then k
        return np.ascontiguousarray(np.transpose(a, (2, 1, 0, 3)).reshape(-1, 3), dtype=">f4")

    n = ni * nj * nk
    with open(path, "wb") as fh:
        fh.write(f"# vtk DataFile Version 3.0\n{title[:250]}\nBINARY\nDATASET STRUCTURED_GRID\n"
                 f"DIMENSIONS {ni} {nj} {nk}\nPOINTS {n} float\n".encode())
        fh.write(flat(points).tobytes())
        fh.write(f"\nPOINT_DATA {n}\n".encode())
        for name, v in vectors.items():
            fh.write(f"VECTORS {name} float\n".encode())
            fh.write(flat(v).tobytes())
            fh.write(b"\n")


def write_axisym_modes(directory, model, result, n_modes: int = 4, n_theta: int = N_THETA) -> list:
    """Write the lowest ``n_modes`` modes of the model's last solve; returns the file paths."""
    from mpi4py import MPI

    from ..fem.solid3d import _write_polyline  # the rod polyline writer of the 3D model (one copy)

    if getattr(model, "last_rod", None) is None:
        raise ParameterError("vtk", str(directory), "a model that has been solved first")
    if MPI.COMM_WORLD.rank != 0:  # every rank holds the same serial solution
        return []
    out = Path(directory)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    x = np.linspace(0.0, 1.0, 20 * model.beam.n_elements + 1)
    f_sorted = sorted(m.f for m in result.modes)  # = the order of the model's eigenvectors (ascending)
    fields = model.mode_fields(n_modes)
    for j in range(len(fields)):
        q = model.last_rod[:, j]
        scale = 1.0 / max(np.max(np.abs(model.beam.evaluate(q, x))), np.finfo(float).tiny)
        pts, u, uvw = revolved_grid(model, fields[j] * scale, n_theta)
        f = f_sorted[j] if j < len(f_sorted) else float("nan")
        p = out / f"mode_{j:02d}.vtk"
        write_structured_vtk(p, pts, {"u": u, "UVW": uvw},
                             f"axisym harmonic mode {j}, f = {f:.8g}, eta = {result.eta:g}, ends {result.ends}")
        paths.append(p)
        rp = out / f"rod_mode_{j:02d}.vtk"
        w = model.beam.evaluate(q * scale, x)
        _write_polyline(rp, np.column_stack([x, w, 0 * x]), f"rod centreline, mode {j}, f = {f:.8g}")
        paths.append(rp)
    return paths
