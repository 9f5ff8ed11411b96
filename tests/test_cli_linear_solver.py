"""--linear-solver / --threads on the command line reach the factorisation and are recorded in the
result's versions (fem_rodmatrix.solve.factorize); both solvers give the same f_n."""

from __future__ import annotations

import json

import pytest

from fem_rodmatrix.cli import main
from fem_rodmatrix.solve import factorize


@pytest.fixture(autouse=True)
def _restore_choice():
    yield
    factorize.configure(None, None)  # later tests see the environment's choice again


def _buckle(capsys, *options) -> dict:
    assert main(["-q", "buckle", "--eta", "1e5", "--level", "coarse", "--json", *options]) == 0
    return json.loads(capsys.readouterr().out)


def test_the_chosen_solver_is_used_and_recorded(capsys):
    """MUMPS and PARDISO factorise the same K_ff: f_cr equal to 1e-9 (measured 1e-14: both direct,
    residual-checked), the versions name the solver and its threads."""
    mumps = _buckle(capsys, "--linear-solver", "mumps", "--threads", "1")
    assert mumps["versions"]["linear_solver"] == "mumps" and mumps["versions"]["linear_solver_threads"] == "1"
    from fem_rodmatrix.solve.pardiso import unavailable_reason

    if unavailable_reason() is not None:
        pytest.skip(f"PARDISO not installed here: {unavailable_reason()}")
    pardiso = _buckle(capsys, "--linear-solver", "pardiso", "--threads", "2")
    assert pardiso["versions"]["linear_solver"] == "pardiso"
    assert pardiso["f_cr"] == pytest.approx(mumps["f_cr"], rel=1e-9)
