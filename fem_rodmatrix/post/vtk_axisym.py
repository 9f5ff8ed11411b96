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

from . import vtk_files as vf

N_THETA = 48


def _lattice(values, tol=1e-9):
    """Sorted distinct coordinates (rounded to ``tol``)."""
    return np.unique(np.round(values / tol) * tol)


def revolved_grid(discretisation, field: np.ndarray,
                  n_theta: int = N_THETA) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points (axial, radial, angular lattice points, 3) in units of L, displacement (same, 3) and amplitudes (U, V, W) on
    the P2 lattice, at the angles ``2 pi k / n_theta`` (no repeated seam); ``discretisation``: the
    harmonic model (its ``space`` and ``mixed``)."""
    from ..dolfinx_compat import fem as fem_compat

    comps = [fem_compat.all_component_dofs(discretisation.space, discretisation.mixed, c) for c in range(3)]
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


def lattice_hexahedra(n_axial: int, n_radial: int, n_angles: int) -> np.ndarray:
    """VTK hexahedra (m, 8) of a lattice of points indexed ``(i * n_radial + j) * n_angles + k``,
    periodic in k."""
    i, j, k = np.meshgrid(np.arange(n_axial - 1), np.arange(n_radial - 1), np.arange(n_angles), indexing="ij")
    i, j, k = i.ravel(), j.ravel(), k.ravel()
    k1 = (k + 1) % n_angles

    def node(a, b, c):
        return (a * n_radial + b) * n_angles + c

    return np.column_stack([node(i, j, k), node(i, j + 1, k), node(i, j + 1, k1), node(i, j, k1),
                            node(i + 1, j, k), node(i + 1, j + 1, k), node(i + 1, j + 1, k1), node(i + 1, j, k1)])


def _write_matrix(path: Path, pts, u, uvw, length_m: float, meta: dict) -> Path:
    hexes = lattice_hexahedra(*pts.shape[:3])
    return vf.write_matrix(path, pts.reshape(-1, 3) * length_m, hexes.ravel(), 8 * np.arange(1, len(hexes) + 1),
                           np.full(len(hexes), vf.VTK_HEXAHEDRON), u.reshape(-1, 3), meta,
                           {"harmonic_amplitudes_uvw": uvw.reshape(-1, 3)})


def write_revolved_modes(directory, discretisation, result, picks: list, n_theta: int = N_THETA) -> list[Path]:
    """Write ``picks`` ((ModeRecord, rod dofs, harmonic dof vector) each, ascending f) of ``result``
    revolved into 3D; ``discretisation``: the harmonic model (its ``space``, ``mixed``, ``beam``).
    Rank 0 writes (every rank holds the same serial solution); returns the paths."""
    from mpi4py import MPI

    if MPI.COMM_WORLD.rank != 0:
        return []
    out = vf.prepare_directory(directory)
    length = result.rod.length_m
    beam = discretisation.beam
    x = np.linspace(0.0, 1.0, 20 * beam.n_elements + 1)
    paths, metas = [], []
    for j, (mode, q, field) in enumerate(picks):
        scale = 1.0 / max(np.max(np.abs(beam.evaluate(q, x))), np.finfo(float).tiny)
        pts, u, uvw = revolved_grid(discretisation, field * scale, n_theta)
        meta = vf.mode_field_data(result, mode, j)
        paths.append(_write_matrix(out / vf.matrix_name(j), pts, u, uvw, length, meta))
        paths.append(vf.write_rod(out / vf.rod_name(j), x * length, beam.evaluate(q * scale, x), 0 * x, meta))
        metas.append(meta)
    return paths + [vf.write_collection(out, metas)] if metas else paths


def write_axisym_modes(directory, model, solved, n_modes: int = 4, n_theta: int = N_THETA) -> list[Path]:
    """Write the lowest ``n_modes`` modes of ``solved`` (a :class:`~fem_rodmatrix.core.Solution` of the
    prepared harmonic ``model``, or its BucklingResult, then solved again); returns the file paths."""
    result = getattr(solved, "result", solved)
    return write_revolved_modes(directory, model.discretisation, result, model.mode_vectors(solved, n_modes), n_theta)
