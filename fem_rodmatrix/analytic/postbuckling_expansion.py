r"""Initial post-buckling of a pinned inextensible rod on a Winkler foundation, one planar mode.

Units: length L = 1, bending stiffness E I = 1; force P in E I / L^2 (compression positive),
foundation stiffness K in E I / L^4 (energy K w^2 / 2 per unit arc length), end shortening in L.
In the Winkler module's units (``winkler.py``, y'''' + pi^2 f y'' + pi^4 k y = 0): f = P / pi^2,
k = K / pi^4.

Kinematics: w(s) is the lateral displacement of the material point at arc length s; inextensibility
gives sin(theta) = w' and the axial displacement u' = sqrt(1 - w'^2) - 1 exactly, so the curvature
is theta' = w'' / sqrt(1 - w'^2) and the energy is a functional of w alone::

    Pi[w] = int_0^1 [ w''^2 / (2 (1 - w'^2)) + K w^2 / 2 ] ds - P Delta[w],
    Delta[w] = int_0^1 (1 - sqrt(1 - w'^2)) ds,           w(0) = w(1) = 0 (w'' = 0 natural).

Mode w = A sin(a s), a = n pi (the exact linear mode; integrals int sin^2 = 1/2,
int sin^2 cos^2 = 1/8, int cos^4 = 3/8)::

    Pi = (a^4 + K) A^2 / 4 + a^6 A^4 / 16 - P (a^2 A^2 / 4 + 3 a^4 A^4 / 64) + O(A^6)
    dPi/dA = 0:  P(A) = P_c + P_2 A^2 + O(A^4),   P_c = a^2 + K / a^2,   P_2 = (a^4 - 3 K) / 8
    Delta(A) = Delta_2 A^2 + O(A^4),   Delta_2 = a^2 / 4
    dP/dDelta at the bifurcation = P_2 / Delta_2 = a^2 / 2 - 3 K / (2 a^2).

(Koiter's expansion; tests/test_postbuckling_expansion.py re-derives it with sympy.) K = 0 gives the
elastica's a^2 / 2 (pi^2 / 2 for n = 1, elastica.py); the slope is negative (unstable, subcritical)
for K > a^4 / 3, e.g. -a^2 at the K = a^4 that makes n critical for a continuous n.

Why one mode gives the exact coefficients: write w = A w1 + A^2 w2 + A^3 w3 + ... with
w1 = sin(a s) and the w_j orthogonal to w1, and Pi = Pi_2 + Pi_4 + ... (Pi is even in w: every term
depends on w^2, w'^2, w''^2, so there is no cubic term). At order A^2 the equation for w2 has no
source, and Pi_2 at P_c is non-singular on the complement of w1 when P_c is a simple critical value,
so w2 = 0. w3 enters Pi at order A^4 only through the bilinear term Pi_2(P_c)[w1, w3], which vanishes
because w1 is the critical mode; so the A^4 coefficient, and with it P_2, comes from w1 alone, and
Delta_2 = int w1'^2 / 2 exactly. The axial field is no unknown (inextensibility eliminates it). The
amplitude A is the sin(a s) coefficient; any measure A (1 + O(A^2)) (e.g. the crest deflection)
gives the same P_2. Valid for a simple critical value: K != (n j pi^2)^2 for every j != n, where
P_c(n) = P_c(j) and the two modes interact at this order.
"""

from __future__ import annotations

import numpy as np

from ..errors import require_integer_at_least, require_nonnegative_array


def pinned_winkler_postbuckling(n, K, K_axial=0.0):
    """(P_c, P_2, Delta_2, slope) of the n-half-wave branch of the pinned inextensible rod on a
    Winkler foundation K (module docstring; Koiter's single-mode expansion, exact to this order):

        P_c = a^2 + K / a^2,  P_2 = (a^4 - 3 K) / 8 + K_a / 32,  Delta_2 = a^2 / 4,
        slope = dP/dDelta = a^2 / 2 - 3 K / (2 a^2) + K_a / (8 a^2),   a = n pi,

    so that P = P_c + P_2 A^2 and Delta = Delta_2 A^2 to leading order in the amplitude A of
    sin(n pi s). ``K_axial`` (K_a >= 0, a scalar): axial springs on the slip of the material point
    against the uniformly compressed matrix, ``d(s) = Delta s - int_0^s (1 - cos theta)
    = -A^2 a sin(2 a s) / 8 + O(A^4)``, which adds ``K_a int d^2 / 2 = K_a a^2 A^4 / 256`` to Pi.
    ``K`` >= 0, scalar (floats returned) or array (arrays of its shape).
    """
    n = require_integer_at_least("n", n, 1)
    k = require_nonnegative_array("K", K)
    k_axial = float(require_nonnegative_array("K_axial", K_axial))
    a2 = (n * np.pi) ** 2
    p_c = a2 + k / a2
    p_2 = (a2 * a2 - 3.0 * k) / 8.0 + k_axial / 32.0
    delta_2 = np.full_like(k, a2 / 4.0)
    slope = p_2 / delta_2
    if k.ndim == 0:
        return float(p_c), float(p_2), float(delta_2), float(slope)
    return p_c, p_2, delta_2, slope


def rod_end_force_slope(n, K, K_axial):
    """dF/dDelta at the bifurcation of the force F on the rod's end alone, with axial springs K_a.

    P of :func:`pinned_winkler_postbuckling` is conjugate to Delta with the matrix moving with the
    loading (x = (1 - Delta) s), so it also holds the matrix platens' share,
    ``dPi/dDelta_m = int K_a d s ds = K_a A^2 / 16`` (with ``int_0^1 s sin(2 a s) ds = -1 / (2 a)``);
    the rod's end carries ``F = P - K_a A^2 / 16``, slope ``a^2 / 2 - 3 K / (2 a^2) - K_a / (8 a^2)``:
    the axial foundation steepens the total load but softens the rod's."""
    _, _, delta_2, slope = pinned_winkler_postbuckling(n, K, K_axial)
    return slope - K_axial / 16.0 / delta_2
