r"""Mode labels of the solid-rod 3D model (:mod:`fem_rodmatrix.fem.solid3d_solidrod`): the rod's
deflection read off the solid, then labelled as the beam models label theirs.

The rod's lateral deflection in each plane, ``w_y(x_i)``, ``w_z(x_i)``, is the mean of u_y, u_z over
the rod's Q2 nodes in each node plane x_i of the rod's span (``model.node_planes()`` within
``model.rod_span``, from the rod's start: i = 0 .. 2 n_x when the rod spans the matrix; the
section's nodes are symmetric about its centre, so a rigid section's mean is its centre's motion),
fitted by least squares with the
Hermite rod of the n_x axial layers; :func:`fem_rodmatrix.result.mode_records` then labels n,
symmetry and purity and merges the y/z twins of a quarter-turn symmetric scene. Participation (the
global/local criterion): ``|sum u_lat . w| / sum |w|^2`` over the outer surface's nodes, as the
other models (the outer surface's nodes along the rod's span). On the quarter section (the y-plane
family) the modes are labelled from w_y alone, as the harmonic model's, in the plane ``yz`` of a degenerate pair.
"""

from __future__ import annotations

import numpy as np

X_, Y_, Z_ = 0, 1, 2


def rod_plane_means(model, fields: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(x_i, w_y (planes, m), w_z (planes, m)): the mean lateral displacement of the rod's nodes in
    each node plane (collective: sums and counts reduced over the ranks)."""
    x0, x1 = model.rod_span
    planes = model.node_planes()
    planes = planes[(planes >= x0 - 1e-12) & (planes <= x1 + 1e-12)]
    n_bins = planes.size
    a, (yc, zc) = model.a, model.mesh_data.hole_centre
    out = []
    for c in (Y_, Z_):
        dofs, xyz = model.all_dofs[c]
        inside = (np.hypot(xyz[:, 1] - yc, xyz[:, 2] - zc) <= a * (1 + 1e-6)) & (xyz[:, 0] >= x0 - 1e-9) \
            & (xyz[:, 0] <= x1 + 1e-9)
        bins = np.clip(np.searchsorted(planes, xyz[inside, 0] - 1e-9), 0, n_bins - 1)
        sums = np.zeros((n_bins, fields.shape[1]))
        np.add.at(sums, bins, fields[dofs[inside]])
        counts = np.bincount(bins, minlength=n_bins).astype(float)
        sums, counts = model.comm.allreduce(sums), model.comm.allreduce(counts)
        out.append(sums / counts[:, None])
    return planes - x0, out[0], out[1]


def rod_dofs(model, fields: np.ndarray):
    """(beam, q (2 ndofs, m)): the Hermite rod of the axial layers and each field's fitted
    ``[w_y | w_z]`` dofs."""
    from ..rod.beam import HermiteBeam

    beam = HermiteBeam.uniform(model.mesh_spec.n_x)
    x, w_y, w_z = rod_plane_means(model, fields)
    fit = beam.interpolation_matrix(x).toarray()
    q_y, q_z = (np.linalg.lstsq(fit, w, rcond=None)[0] for w in (w_y, w_z))
    return beam, np.vstack([q_y, q_z])


def participation(model, beam, q: np.ndarray, fields: np.ndarray) -> np.ndarray:
    """``|sum_outer (u_y w_y + u_z w_z)| / sum_outer (w_y^2 + w_z^2)`` per field (collective)."""
    from ..mesh.groups import Group

    nb = beam.ndofs
    num, den = np.zeros(fields.shape[1]), np.zeros(fields.shape[1])
    for c, block in ((Y_, q[:nb]), (Z_, q[nb:])):
        dofs, xyz = model.dofs_on[int(Group.OUTER), c]
        on = (xyz[:, 0] >= model.rod_span[0] - 1e-12) & (xyz[:, 0] <= model.rod_span[1] + 1e-12)
        dofs, x = dofs[on], xyz[on, 0] - model.rod_span[0]
        w = beam.interpolation_matrix(np.clip(x, 0.0, 1.0)) @ block
        num += np.sum(fields[dofs] * w, axis=0)
        den += np.sum(w * w, axis=0)
    num, den = model.comm.allreduce(num), model.comm.allreduce(den)
    return np.abs(num) / np.maximum(den, np.finfo(float).tiny)


def mode_records(model, values: np.ndarray, fields: np.ndarray, residuals: np.ndarray, groups: list,
                 ends: str, twin_gap: float) -> tuple:
    """ModeRecords of the distinct modes ``groups`` (index lists into the eigenpairs, from
    :meth:`SolidRod3D.distinct_groups`), labelled by :func:`fem_rodmatrix.result.mode_records`
    (twins within the relative gap ``twin_gap`` merged in a quarter-turn symmetric scene)."""
    from ..result import mode_records as label

    used = sorted(i for g in groups for i in g)
    beam, q = rod_dofs(model, fields[:, used])
    part = participation(model, beam, q, fields[:, used])
    if model.quarter:  # one member of every y/z pair, in the y plane: labelled as the harmonic model's
        return label(beam, ends, values[used] / np.pi ** 2, q[:beam.ndofs], part, residuals[used])
    twins = model.twins
    return label(beam, ends, values[used] / np.pi ** 2, q, part, residuals[used], planes=2,
                 twin_tol=twin_gap if twins else 0.0, span_tol=1e-2 if twins else 0.0)
