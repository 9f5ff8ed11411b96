"""``fem-rodmatrix winkler``: the Winkler spectrum for a constant k or for a matrix stiffness eta."""

from __future__ import annotations

from ..analytic.foundation import DEFAULT_FOUNDATION, FOUNDATIONS, OUTER_FOR_FOUNDATION
from ..config import ROD_ENDS
from ..analytic.winkler import MODES_MAX
from ..errors import ParameterError, require_choice
from ..models import ROD_THEORIES
from .common import add_rod_matrix_options, choice_option, print_json, require_count, rod_matrix_from_args


K_MODES = ("per-mode", "critical")


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "winkler",
        help="Winkler-foundation spectrum (pinned or clamped rod)",
        description="Buckling spectrum of the rod on a Winkler foundation. With --k the foundation is "
        "the constant k (as in the paper's theory); with --eta every sine mode n feels its own K_n "
        "from --foundation (default exact-finite: the exact reference with sliding matrix ends). "
        "--foundation, --outer and --k-mode apply to --eta only.",
    )
    choice_option(p, "--ends", ROD_ENDS, "rod ends: pinned (w = 0) or clamped (w = w' = 0)", required=True)
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--k", type=float, help="constant dimensionless spring stiffness K L^4/(pi^4 E_r I_r), "
                        "0 to 1e12")
    source.add_argument("--eta", type=float, help="dimensionless matrix stiffness E_m L^4/(E_r I_r), > 0 and at "
                        "most 1e12")
    choice_option(p, "--foundation", FOUNDATIONS, f"foundation model K_n for --eta (default: {DEFAULT_FOUNDATION})")
    choice_option(p, "--outer", OUTER_FOR_FOUNDATION, "outer surface of the exact-finite foundation, for --eta "
                  "(default: sleeve)")
    choice_option(p, "--k-mode", K_MODES, "for --eta: per-mode (each mode its own K_n) or critical (one k from "
                  "the critical mode, the paper's Fig 6A axis) (default: per-mode)")
    choice_option(p, "--rod-theory", ROD_THEORIES, "rod theory: euler-bernoulli, or timoshenko (shear flexibility "
                  "with Cowper's kappa of a solid circle, 6 (1 + nu_r) / (7 + 6 nu_r), and the geometric stiffness "
                  "of the tilting section; on the exact foundations tied through the section rotation, as the "
                  "harmonic model's; reads --rod-radius-m, --length-m and --rod-poisson also with --k; see "
                  "docs/rod_theory.md)", default="euler-bernoulli")
    p.add_argument("--modes", type=int, default=6, help=f"number of modes to report, 2 to {MODES_MAX}")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    add_rod_matrix_options(p)
    p.set_defaults(func=run)


def _eta_only_options(args) -> tuple[str, str, str]:
    """(foundation, outer, k_mode): defaults filled in; with --k, giving any of them is refused
    (a constant k has no foundation model, outer surface or k per mode)."""
    given = {"foundation": args.foundation, "outer": args.outer, "k_mode": args.k_mode}
    if args.k is not None:
        for name, value in given.items():
            if value is not None:
                raise ParameterError(name, value, "only with --eta (with --k the foundation is the constant k: "
                                     "no foundation model, outer surface or per-mode k)")
    foundation = require_choice("foundation", args.foundation or DEFAULT_FOUNDATION, FOUNDATIONS)
    outer = require_choice("outer", args.outer or "sleeve", OUTER_FOR_FOUNDATION)
    k_mode = require_choice("k_mode", args.k_mode or "per-mode", K_MODES)
    return foundation, outer, k_mode


def run(args) -> int:
    from ..analytic import reference, winkler
    from ..analytic.spectrum import Spectrum
    from ..config import matrix_youngs_modulus_pa, require_eta

    require_choice("ends", args.ends, ROD_ENDS)
    rod_theory = require_choice("rod_theory", args.rod_theory, ROD_THEORIES)
    foundation, outer, k_mode = _eta_only_options(args)
    n_modes = require_count("modes", args.modes, 2, MODES_MAX)
    rod, matrix = rod_matrix_from_args(args)
    if args.k is not None:
        k = winkler.require_k(args.k)
        spectrum: Spectrum = reference.spectrum_for_k(args.ends, k, n_modes, rod, rod_theory)
        eta = None
    else:
        eta = require_eta(args.eta)
        if eta == 0.0:
            raise ParameterError("eta", eta, "> 0 with --eta (use --k 0 for the bare rod)")
        spectrum, k = reference.winkler_spectrum(
            eta, args.ends, rod, matrix, foundation, outer, k_mode, n_modes, rod_theory=rod_theory
        )
    out = {
        "ends": args.ends,
        "rod_theory": rod_theory,
        "k": float(k),
        "eta": eta,
        "f_cr": spectrum.f_cr,
        "delta_f_over_f_cr": spectrum.delta_f_over_f_cr,
        "critical_n": spectrum.critical_n,
        "modes": spectrum.modes(),
    }
    if eta is not None:
        out.update(foundation=foundation, outer=outer, k_mode=k_mode,
                   matrix_youngs_modulus_pa=float(matrix_youngs_modulus_pa(eta, rod)))
    if args.json:
        print_json(out)
        return 0
    print(f"ends={args.ends}  rod={rod_theory}  k={out['k']:.6g}" + (f"  eta={eta:.6g}" if eta is not None else ""))
    print(f"f_cr = {spectrum.f_cr:.8g}  (n = {spectrum.critical_n})   Delta f / f_cr = "
          f"{spectrum.delta_f_over_f_cr:.6g}")
    print("   f            n   family")
    for mode in out["modes"]:
        print(f"   {mode['f']:<12.8g} {mode['n']:<3d} {mode['family']}")
    return 0
