"""The coupled-model core and the model registry (issue 12): the public condensed operator is the one
the solver uses, preparation needs no eta, one solve envelope, explicit solutions (no hidden state),
no dolfinx behind the registry's import, no import cycles."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg

from fem_rodmatrix import models
from fem_rodmatrix.core.envelope import Attempt, initial_pair_count, run_envelope
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.case import BucklingCase, Geometry

REPO = Path(__file__).resolve().parents[1]
ETA = 1e5
COARSE = models.ModelOptions(level="coarse")


@pytest.fixture(scope="module")
def prepared():
    """The coarse harmonic model of the default geometry, prepared without any eta."""
    return models.prepare("axisym", Geometry(), COARSE)


def test_condensed_stiffness_is_the_operator_the_solver_uses(prepared):
    """The documented operator K_rod + eta S_1 on the rod dofs, restricted to the free dofs of the
    rod ends, has the eigenvalues pi^2 f of the solve (dense LAPACK on the same 48 x 48 pencil: the
    two agree to round-off, 1e-10 leaves > 1e4 margin; a wrong eta scaling, dof order or unit is
    O(1) off)."""
    s = prepared.condensed_stiffness(ETA)
    np.testing.assert_array_equal(s, prepared.k_rod.toarray() + ETA * prepared.foundation_s1)
    for ends in ("pinned", "clamped"):
        free = prepared.free_rod_dofs(ends)
        kg = prepared.k_g.toarray()[np.ix_(free, free)]
        lam = scipy.linalg.eigh(s[np.ix_(free, free)], kg, eigvals_only=True)[:4]
        res = prepared.solve(ETA, ends, n_modes=4)
        np.testing.assert_allclose(res.f[:4], lam / np.pi**2, rtol=1e-10)
    assert prepared.foundation_s1.shape == (prepared.n_rod_dofs, prepared.n_rod_dofs) == (50, 50)


def test_geometry_preparation_equals_the_case_convenience(prepared):
    from fem_rodmatrix.fem.axisym import AxisymModel
    from fem_rodmatrix.mesh.meridian import MeridianMeshSpec

    by_case = AxisymModel(BucklingCase(eta=ETA, ends="clamped"), MeridianMeshSpec(level="coarse")).solve(n_modes=4)
    by_geometry = prepared.solve(ETA, "clamped", n_modes=4)
    np.testing.assert_array_equal(by_case.f, by_geometry.f)  # the same computation: bit-identical
    with pytest.raises(ParameterError, match="eta"):
        prepared.solve()  # a geometry has no default eta


def test_a_solution_carries_its_own_vectors(prepared):
    """No hidden 'last solve': the writer's vectors come from the solution it is given."""
    first = prepared.solve_with_vectors(ETA, "pinned", n_modes=2)
    prepared.solve_with_vectors(4 * ETA, "clamped", n_modes=2)
    mode, q, field = prepared.mode_vectors(first, 1)[0]
    assert mode == first.result.modes[0]
    np.testing.assert_array_equal(q, first.rod_vectors[:, 0])
    assert field.shape == (prepared.discretisation.n_all,)
    assert not hasattr(prepared, "last_rod")


class _Mode:
    def __init__(self, kind):
        self.kind = kind


def _fake_solver(local_from: int, asked: list):
    """Attempts whose first ``local_from`` modes (one per pair) are global."""
    def attempt(n_pairs):
        asked.append(n_pairs)
        modes = tuple(_Mode("global" if j < local_from else "local") for j in range(n_pairs))
        return Attempt(np.arange(n_pairs, dtype=float), np.zeros((4, n_pairs)), np.zeros(n_pairs), None, modes,
                       0.0, n_pairs)
    return attempt


@pytest.mark.parametrize("planes, local_from, expect_asked, expect_reported", [
    (1, 0, [6], 6),  # local modes at once: n_modes pairs, n_modes reported
    (2, 0, [14], 6),  # two planes: 2 n + 2 pairs, n_modes distinct reported
    (1, 6, [6, 12], 12),  # globals hide the local modes: doubled, everything computed reported
    (2, 100, [14, 28, 56], 56),  # never two local modes: capped at 4x the first count
])
def test_one_envelope_for_both_models(planes, local_from, expect_asked, expect_reported):
    asked = []
    attempt, reported = run_envelope(_fake_solver(local_from, asked), 6, planes)
    assert initial_pair_count(6, planes) == expect_asked[0]
    assert asked == expect_asked and len(reported) == expect_reported


def test_registry_names_winkler_and_refuses_unknown_models():
    assert models.model_names() == ("winkler", "axisym", "3d")
    assert models.model_names(finite_element=True) == ("axisym", "3d")
    with pytest.raises(ParameterError, match="model.*one of 3d, axisym, winkler"):
        models.prepare("abaqus", Geometry())
    from fem_rodmatrix.analytic.reference import winkler_spectrum

    g = Geometry(outer="free")
    res = models.prepare("winkler", g, models.ModelOptions(foundation="eq7")).solve(ETA, "clamped", n_modes=4)
    direct, _ = winkler_spectrum(ETA, "clamped", g.rod, g.matrix, "eq7", "free", "per-mode", 4)
    np.testing.assert_array_equal(res.f, [float(m["f"]) for m in direct.modes()])
    assert res.model == "winkler" and len(res.modes) == 4


def test_registry_and_commands_import_without_the_fe_stack():
    code = ("import sys; import fem_rodmatrix.models, fem_rodmatrix.backends, fem_rodmatrix.commands.buckle; "
            "print(sorted(m for m in ('dolfinx', 'petsc4py', 'gmsh', 'ufl') if m in sys.modules))")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=60)
    assert proc.stdout.strip() == "[]", proc.stderr[-2000:]


def test_the_package_has_no_import_cycles():
    proc = subprocess.run([sys.executable, "tools/import_graph.py", "fem_rodmatrix"], capture_output=True,
                          text=True, cwd=REPO, timeout=60)
    assert proc.stdout.strip().splitlines()[-1] == "no import cycles", proc.stdout[-2000:]
