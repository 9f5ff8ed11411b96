"""``fem-rodmatrix winkler``: the Winkler spectrum for a constant k or for a matrix stiffness eta."""

from __future__ import annotations

from ..analytic.foundation import DEFAULT_FOUNDATION, FOUNDATIONS, OUTER_FOR_FOUNDATION
from ..config import ROD_ENDS
from ..errors import ParameterError, require_choice, require_integer_at_least
from .common import add_rod_matrix_options, print_json, rod_matrix_from_args


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "winkler",
        help="Winkler-foundation spectrum (pinned or clamped rod)",
        description="Buckling spectrum of the rod on a Winkler foundation. With --k the foundation is "
        "the constant k (as in the paper's theory); with --eta every sine mode n feels its own K_n "
        "from --foundation (default exact-finite: the exact reference with sliding matrix ends).",
    )
    p.add_argument("--ends", required=True, help="rod ends: pinned or clamped")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--k", type=float, help="constant dimensionless spring stiffness K L^4/(pi^4 E_r I_r), "
                        "at most 1e12")
    source.add_argument("--eta", type=float, help="dimensionless matrix stiffness E_m L^4/(E_r I_r), at most 1e12")
    p.add_argument("--foundation", default=DEFAULT_FOUNDATION, help="one of " + ", ".join(FOUNDATIONS))
    p.add_argument("--outer", default="sleeve", help="outer surface for exact-finite: free or sleeve")
    p.add_argument("--k-mode", default="per-mode", help="per-mode (each mode its own K_n, default) or "
                   "critical (one k from the critical mode, the paper's Fig 6A axis)")
    p.add_argument("--modes", type=int, default=6, help="number of modes to report (2 to 200)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_rod_matrix_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..analytic import reference, winkler
    from ..analytic.spectrum import Spectrum
    from ..config import matrix_youngs_modulus_pa, require_eta

    require_choice("ends", args.ends, ROD_ENDS)
    require_choice("foundation", args.foundation, FOUNDATIONS)
    require_choice("outer", args.outer, OUTER_FOR_FOUNDATION)
    n_modes = winkler.require_n_modes(require_integer_at_least("modes", args.modes, 2), "modes")
    rod, matrix = rod_matrix_from_args(args)
    if args.k is not None:
        k = winkler.require_k(args.k)
        spectrum: Spectrum = reference.spectrum_for_k(args.ends, k, n_modes)
        eta = None
    else:
        eta = require_eta(args.eta)
        if eta == 0.0:
            raise ParameterError("eta", eta, "> 0 with --eta (use --k 0 for the bare rod)")
        spectrum, k = reference.winkler_spectrum(
            eta, args.ends, rod, matrix, args.foundation, args.outer, args.k_mode, n_modes
        )
    out = {
        "ends": args.ends,
        "k": float(k),
        "eta": eta,
        "f_cr": spectrum.f_cr,
        "delta_f_over_f_cr": spectrum.delta_f_over_f_cr,
        "critical_n": spectrum.critical_n,
        "modes": spectrum.modes(),
    }
    if eta is not None:
        out.update(foundation=args.foundation, outer=args.outer, k_mode=args.k_mode,
                   matrix_youngs_modulus_pa=float(matrix_youngs_modulus_pa(eta, rod)))
    if args.json:
        print_json(out)
        return 0
    print(f"ends={args.ends}  k={out['k']:.6g}" + (f"  eta={eta:.6g}" if eta is not None else ""))
    print(f"f_cr = {spectrum.f_cr:.8g}  (n = {spectrum.critical_n})   Delta f / f_cr = "
          f"{spectrum.delta_f_over_f_cr:.6g}")
    print("   f            n   family")
    for mode in out["modes"]:
        print(f"   {mode['f']:<12.8g} {mode['n']:<3d} {mode['family']}")
    return 0
