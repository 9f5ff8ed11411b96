r"""VTK output of the harmonic model: each mode revolved into a 3D field, plus the rod axis.

The harmonic is known in theta, so the 3D displacement of a mode is exact at every angle:

.. math::

    u_x = U\cos\theta,\quad u_y = V\cos^2\theta - W\sin^2\theta,\quad u_z = (V + W)\sin\theta\cos\theta

(y = r cos theta is the plane of the mode, e_r = (cos, sin), e_theta = (-sin, cos) in (y, z)).
The meridian mesh is structured, so every P2 dof sits on the lattice of vertices and edge midpoints;
the field is written on that lattice (full P2 nodal resolution) revolved over ``n_theta`` angles as
hexahedra (``mode_NN.vtu``: point data ``displacement`` and the amplitudes ``harmonic_amplitudes_uvw``),
with the rod axis (``rod_mode_NN.vtu``) and ``modes.pvd``: the files of
:mod:`fem_rodmatrix.post.vtk_files` (metres, field data f, n, eta, plane, kind). Each mode is scaled
to max |w| = 1.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ParameterError
from . import vtk_files as vf

N_THETA = 48


def _lattice(values, tol=1e-9):
    """Sorted distinct coordinates (rounded to ``tol``)."""
    return np.unique(np.round(values / tol) * tol)


def revolved_grid(model, field: np.ndarray, n_theta: int = N_THETA):
    """Points (n_x, n_r, n_t, 3) in units of L, displacement (same, 3) and amplitudes (U, V, W) on
    the P2 lattice, at the angles ``2 pi k / n_t`` (no repeated seam)."""
    from ..dolfinx_compat import fem as dfc

    comps = [dfc.all_component_dofs(model.space, model.mixed, c) for c in range(3)]
    coords = comps[0][1]
    xs, rs = _lattice(coords[:, 0]), _lattice(coords[:, 1])
    amp = np.zeros((3, xs.size, rs.size))
    for c, (dofs, xy) in enumerate(comps):
        i = np.clip(np.searchsorted(xs, xy[:, 0] - 1e-9), 0, xs.size - 1)
        j = np.clip(np.searchsorted(rs, xy[:, 1] - 1e-9), 0, rs.size - 1)
        amp[c, i, j] = field[dofs]
    theta = 2 * np.pi * np.arange(n_theta) / n_theta
    ct, st = np.cos(theta), np.sin(theta)
    X = np.broadcast_to(xs[:, None, None], (xs.size, rs.size, theta.size))
    pts = np.stack(np.broadcast_arrays(X, rs[None, :, None] * ct, rs[None, :, None] * st), axis=-1)
    U, V, W = (a[:, :, None] for a in amp)
    u = np.stack(np.broadcast_arrays(U * ct, V * ct**2 - W * st**2, (V + W) * st * ct), axis=-1)
    uvw = np.stack(np.broadcast_arrays(U + 0 * ct, V + 0 * ct, W + 0 * ct), axis=-1)
    return pts, u, uvw


def lattice_hexahedra(n_x: int, n_r: int, n_t: int) -> np.ndarray:
    """VTK hexahedra (m, 8) of a lattice indexed ``(i * n_r + j) * n_t + k``, periodic in k."""
    i, j, k = np.meshgrid(np.arange(n_x - 1), np.arange(n_r - 1), np.arange(n_t), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    k1 = (k + 1) % n_t

    def node(a, b, c):
        return (a * n_r + b) * n_t + c

    return np.column_stack([node(i, j, k), node(i, j + 1, k), node(i, j + 1, k1), node(i, j, k1),
                            node(i + 1, j, k), node(i + 1, j + 1, k), node(i + 1, j + 1, k1), node(i + 1, j, k1)])


def _write_matrix(path: Path, pts, u, uvw, length_m: float, meta: dict) -> Path:
    hexes = lattice_hexahedra(*pts.shape[:3])
    return vf.write_matrix(path, pts.reshape(-1, 3) * length_m, hexes.ravel(), 8 * np.arange(1, len(hexes) + 1),
                           np.full(len(hexes), vf.VTK_HEXAHEDRON), u.reshape(-1, 3), meta,
                           {"harmonic_amplitudes_uvw": uvw.reshape(-1, 3)})


def write_axisym_modes(directory, model, result, n_modes: int = 4, n_theta: int = N_THETA) -> list:
    """Write the lowest ``n_modes`` modes of the model's last solve; returns the file paths."""
    from mpi4py import MPI

    if getattr(model, "last_rod", None) is None:
        raise ParameterError("vtk", str(directory), "a model that has been solved first")
    if MPI.COMM_WORLD.rank != 0:  # every rank holds the same serial solution
        return []
    out = vf.prepare_directory(directory)
    modes = sorted(result.modes, key=lambda m: m.f)  # = the order of the model's eigenvectors (ascending)
    length = result.rod.length_m
    x = np.linspace(0.0, 1.0, 20 * model.beam.n_elements + 1)
    paths, metas = [], []
    for j, field in enumerate(model.mode_fields(min(n_modes, len(modes)))):
        q = model.last_rod[:, j]
        scale = 1.0 / max(np.max(np.abs(model.beam.evaluate(q, x))), np.finfo(float).tiny)
        pts, u, uvw = revolved_grid(model, field * scale, n_theta)
        meta = vf.mode_field_data(result, modes[j], j)
        paths.append(_write_matrix(out / vf.matrix_name(j), pts, u, uvw, length, meta))
        paths.append(vf.write_rod(out / vf.rod_name(j), x * length, model.beam.evaluate(q * scale, x), 0 * x, meta))
        metas.append(meta)
    return paths + [vf.write_collection(out, metas)] if metas else paths
