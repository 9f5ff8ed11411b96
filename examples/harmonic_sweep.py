"""Example: the harmonic FE model against the exact reference over an eta sweep, and the condensed
matrix foundation used directly.

    .venv/bin/python examples/harmonic_sweep.py

The paper's rod (Su et al. 2014: Nitinol wire, a = 101.5 um, L = 9.7 cm) in a 1 cm matrix cylinder
whose outer surface is held laterally (sleeve) with sliding end faces: for pinned rod ends the
exact answer is Winkler's f_n = n^2 + k_n / n^2 with the exact finite-R foundation k_n
(docs/theory.md section 2), which the FE model must reproduce to its mesh error. The second part
solves the buckling pencil (K_rod + eta S_1) q = lambda K_G q with the public condensed stiffness,
as a user script would, and compares it with the model's own solve. tests/test_examples.py runs
this file and checks what it returns.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

import fem_rodmatrix as frm

ETAS = (5.4e4, 1e5, 2.69e5)


def fe_against_exact(level: str = "coarse"):
    """DataFrame: f_cr and Delta f/f_cr of the harmonic model and of the exact reference per eta."""
    geometry = frm.Geometry(outer="sleeve", matrix_ends="sliding")
    fe = frm.prepare("axisym", geometry, level=level)  # mesh, assembly, one factorisation
    exact = frm.prepare("winkler", geometry, foundation="exact-finite")
    frame = frm.eta_sweep(fe, ETAS, ends="pinned").to_dataframe()[["eta", "f_cr", "critical_n", "delta_f_over_f_cr"]]
    reference = frm.eta_sweep(exact, ETAS, ends="pinned").to_dataframe()
    frame["f_cr_exact"] = reference["f_cr"].to_numpy()
    frame["critical_n_exact"] = reference["critical_n"].to_numpy()
    frame["relative_error"] = frame["f_cr"] / frame["f_cr_exact"] - 1
    return fe, frame


def own_eigensolve(fe, eta: float, ends: str = "pinned") -> float:
    """The lowest f from the public operator S(eta) = K_rod + eta S_1 (units E_r I_r / L^3) and the
    rod's geometric stiffness, restricted to the free rod dofs; lambda = pi^2 f."""
    free = fe.free_rod_dofs(ends)
    s = fe.condensed_stiffness(eta)[np.ix_(free, free)]
    k_g = fe.k_g.toarray()[np.ix_(free, free)]
    lam = scipy.linalg.eigh(s, k_g, eigvals_only=True, subset_by_index=[0, 0])[0]
    return float(lam / np.pi**2)


def main() -> dict:
    fe, frame = fe_against_exact()
    print(frame.to_string(index=False))
    mine, theirs = own_eigensolve(fe, 1e5), fe.solve(1e5, "pinned").f_cr
    print(f"eta = 1e5: lowest f from K_rod + eta S_1 by scipy: {mine:.10g}; model.solve: {theirs:.10g}")
    return {"frame": frame, "own_f": mine, "model_f": theirs}


if __name__ == "__main__":
    main()
