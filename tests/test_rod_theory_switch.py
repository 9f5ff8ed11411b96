"""Switching the rod theory of a prepared harmonic model keeps the matrix's factorisation (issue 14):
the switched model gives the directly prepared one's forces, with the same factorisation object."""

from __future__ import annotations

import numpy as np
import pytest

from fem_rodmatrix import models
from fem_rodmatrix.config import MatrixSpec, RodSpec
from fem_rodmatrix.errors import ParameterError
from fem_rodmatrix.solve.case import Geometry

#: a fat rod (L/a = 100, issue 14's) where the two theories differ by 1-3 %
FAT = Geometry(outer="sleeve", rod=RodSpec(youngs_modulus_pa=1e9, radius_m=1e-3, length_m=0.1, poisson=0.3),
               matrix=MatrixSpec(radius_m=0.01, poisson=0.45))


@pytest.mark.parametrize("ends", ["pinned", "clamped"])
def test_switched_rod_theory_equals_a_fresh_model(ends):
    """Same f_1..f_4 as a Timoshenko model prepared from scratch to 1e-10 (the same K_ff, K_fr, K_rr up
    to the factorisation's round-off; measured <= 1e-13), the factorisation object shared, and the
    switch back to Euler-Bernoulli reproduces the first model."""
    options = models.ModelOptions(level="coarse")
    eb = models.prepare("axisym", FAT, options)
    switched = eb.with_rod_theory("timoshenko")
    fresh = models.prepare("axisym", FAT, models.ModelOptions(level="coarse", rod_theory="timoshenko"))
    assert switched.condensation.ksp is eb.condensation.ksp
    forces = {name: np.array([m.f for m in p.solve(12732.0, ends, n_modes=4).modes][:4])
              for name, p in (("eb", eb), ("switched", switched), ("fresh", fresh))}
    np.testing.assert_allclose(forces["switched"], forces["fresh"], rtol=1e-10)
    assert abs(forces["switched"][0] / forces["eb"][0] - 1) > 5e-3  # the theories do differ here
    back = np.array([m.f for m in switched.with_rod_theory("euler-bernoulli").solve(12732.0, ends, n_modes=4).modes][:4])
    np.testing.assert_allclose(back, forces["eb"], rtol=1e-10)


def test_unknown_rod_theory_refused():
    eb = models.prepare("axisym", FAT, models.ModelOptions(level="coarse"))
    with pytest.raises(ParameterError) as err:
        eb.with_rod_theory("shear")
    assert err.value.parameter == "rod_theory"
