r"""Exact foundation stiffness of a bonded rigid rod section in an elastic matrix cylinder.

Problem (docs/theory.md section 2, refinements (a) and (b)). An isotropic linear elastic matrix (shear
modulus ``G``, Poisson ratio ``nu``, ``-1 < nu < 1/2``) fills ``a <= r <= R`` around the x axis
(``R = inf`` for the unbounded medium). A rod of radius ``a`` is perfectly bonded to the hole
surface and each of its cross-sections moves rigidly as an Euler--Bernoulli section: lateral
translation ``w(x) = sin(q x)`` in y plus the rotation that keeps the section normal to the
deflected axis. On ``r = a`` (``y = r cos(theta)``, ``z = r sin(theta)``)::

    u_y = sin(qx),   u_z = 0,   u_x = -y w'(x) = -a q cos(theta) cos(qx),

i.e. ``u_r = sin(qx) cos(theta)``, ``u_theta = -sin(qx) sin(theta)``,
``u_x = -q a cos(qx) cos(theta)``. The matrix field is one angular/axial Fourier mode::

    u_r = V(r) sin(qx) cos(theta),  u_theta = W(r) sin(qx) sin(theta),  u_x = U(r) cos(qx) cos(theta).

Outer surface ``r = R``: ``"free"`` (``sigma_rr = sigma_rtheta = sigma_rx = 0``) or ``"sleeve"``
(``u_r = u_theta = 0`` and ``sigma_rx = 0``: held laterally, free to slide axially). For
``R = inf`` the field decays.

Definition of the foundation modulus (Winkler-equivalent, by energy). With ``<.>`` the average
over x and ``E_len`` the matrix strain energy per unit length,

    K = 2 <E_len> / <w^2> = 4 <E_len>   (unit amplitude, <sin^2> = 1/2),

so that the matrix energy equals ``integral K w^2 / 2 dx``. This is what an FE Schur complement
gives: ``(d^T S d) / integral(sin^2)`` with ``d^T S d`` the condensed quadratic form
(twice the energy) of a unit sine deflection. The energy includes the axial (section-rotation)
part of the surface motion. By Clapeyron's theorem ``2 E`` = work of the hole tractions on the
prescribed motion (the outer surface does no work for either outer condition), which gives the
formula evaluated here (lengths scaled by ``1/q``, ``rho = q r``, ``A = q a``)::

    K / G = -pi A [ S_rr V + S_rtheta W + S_rx U ]_{rho = A}
          = -pi A [ S_rr - S_rtheta - A S_rx ]_{rho = A},

where ``sigma_rr = G q S_rr(rho) sin(qx) cos(theta)``, ``sigma_rtheta = G q S_rtheta sin(qx)
sin(theta)``, ``sigma_rx = G q S_rx cos(qx) cos(theta)`` for unit amplitude (the minus sign: the
matrix's outward normal on the hole is ``-e_r``). K/G depends only on ``q a``, ``q R`` and ``nu``.

For ``outer="free"`` the same energy is evaluated by an equivalent volume identity, because the
hole-traction sum cancels catastrophically as ``qR -> 0`` (K ~ (qR)^4 from O(1) tractions).
Let ``u_b`` be the Euler--Bernoulli beam field ``u_y = sin(qx)``, ``u_x = -y q cos(qx)`` extended
over the whole cross-section; it equals the hole motion and its only strain is
``eps_xx = q^2 y sin(qx)``. With ``div sigma = 0``, zero outer traction and Clapeyron,
``2 E = integral sigma : eps(u_b) dV``, i.e.::

    K / G = pi * integral_{qa}^{qR} rho^2 S_xx(rho) d rho,   sigma_xx = G q S_xx sin(qx) cos(theta),

with ``S_xx = 4 nu div B + 2 F`` and the Bessel antiderivatives ``int rho^2 Z_1``,
``int rho^3 Z_0``, ``int rho^3 Z_2`` in closed form (``d(rho^m K_m)/d rho = -rho^m K_{m-1}``,
``d(rho^m I_m)/d rho = rho^m I_{m-1}``). Both forms agree to ~1e-14 for ``qR >~ 0.1``; the volume
form stays accurate (~1e-10 relative at qR = 1e-3) where the traction form loses everything.

Solution (Papkovich--Neuber). ``2 G u = 4 (1 - nu) B - grad(y B_y + z B_z + B_0)`` with harmonic
``B = B_y e_y + B_z e_z`` and ``B_0`` (the axial component ``B_x`` can be dropped: the domain is
convex in x). The Fourier form above is produced by three harmonic families per Bessel kind
``Z = K`` (decaying) or ``Z = I`` (growing)::

    alpha:  B_y = Z_0(rho) sin(qx)                          -> B_r = Z_0 s c_t, B_theta = -Z_0 s s_t
    beta:   B_y + i B_z = Z_2(rho) e^{2 i theta} sin(qx)    -> B_r = Z_2 s c_t, B_theta = +Z_2 s s_t
    gamma:  B_0 = Z_1(rho) cos(theta) sin(qx)

(``s = sin(qx)``, ``c_t = cos(theta)``, ``s_t = sin(theta)``). With ``F`` the amplitude of
``y B_y + z B_z + B_0 = F(rho) cos(theta) sin(qx)`` (``F = rho Z_0``, ``rho Z_2``, ``Z_1``) and
``b_r, b_theta`` the amplitudes of ``B_r, B_theta``::

    V = 4 (1 - nu) b_r - F',   W = 4 (1 - nu) b_theta + F / rho,   U = -F,
    div u amplitude = 2 (1 - 2 nu) div B,   div B = -(Z_1) (K kind),  +(I_1) (I kind),
    S_rr = 4 nu div B + 2 V',  S_rtheta = W' - (V + W) / rho,  S_rx = V + U'.

(``lambda div u / G = 4 nu div B`` exactly, so the limit ``nu -> 1/2`` is regular.)

Linear system per q: unknown coefficients ``c = (alpha, beta, gamma)_K`` for ``R = inf``
(3x3: ``V = 1, W = -1, U = -A`` at ``rho = A``), and additionally ``(alpha, beta, gamma)_I`` for
finite R (6x6: the three hole conditions plus three outer conditions, ``S_rr = S_rtheta =
S_rx = 0`` for ``free`` or ``V = W = S_rx = 0`` for ``sleeve``).

Scaling. Exponentially scaled Bessel functions are used: the K family is normalised by
``e^{-A}`` (``K_m(rho) e^{A} = kve(m, rho) e^{A - rho}``), the I family by ``e^{qR}``
(``I_m(rho) e^{-qR} = ive(m, rho) e^{rho - qR}``); then rows and columns of the system are
equilibrated. No switch to the infinite formula is needed: when ``q (R - a)`` is so large that
``e^{-(qR - qA)}`` underflows, the coupling blocks of the 6x6 system vanish exactly and the hole
rows reduce to the 3x3 infinite system, so the finite result tends smoothly to the infinite one.
Tested for ``1e-5 <= qa <= 10`` and ``qR`` up to ``1e3`` (and beyond). Outside ``QA_MIN <= qa``,
``qa, qR <= Q_MAX`` (and ``qR >= FREE_QR_MIN`` for ``free``) the arithmetic overflows or the result
loses its digits: refused with ParameterError.

Verification lives in ``tests/test_foundation_exact.py``: an independent Chebyshev collocation of
the Navier ODEs for (U, V, W) with the energy computed as a volume integral, the beam-theory limit
(free outer surface, ``q -> 0``), the plane-strain annulus limit (sleeve, ``q -> 0``), the
``R -> inf`` limit and the small-``qa`` limit against paper eq 7.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from fem_rodmatrix.errors import ParameterError, require_choice, require_open_interval

__all__ = [
    "OUTER_CONDITIONS",
    "stiffness_over_shear_exact_infinite",
    "stiffness_over_shear_exact_finite",
]

OUTER_CONDITIONS = ("free", "sleeve")
#: smallest q a: K_m(q a) ~ (q a)^-m (m <= 3) overflows in the products of the system below ~3e-77
QA_MIN = 1e-50
#: largest q a and q R: the equilibrated solve returns inf / NaN from q R ~ 2e9 (q a ~ 3e10 unbounded) on
Q_MAX = 1e8
#: smallest q R with a free outer surface: K ~ (q R)^4 from O(1) coefficients; relative error against
#: tube bending measured 2e-5 at q R = 1e-5, 3e-2 at 1e-6 (nu = -0.9), K <= 0 below ~1e-8
FREE_QR_MIN = 1e-5


# --------------------------------------------------------------------------------------------
# input checks
# --------------------------------------------------------------------------------------------
def _positive_array(name: str, value) -> np.ndarray:
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, "a real number or array of real numbers > 0") from None
    if x.size == 0:
        raise ParameterError(name, "an empty array", "finite and > 0 (every element)")
    _require_range(name, x, 0.0, np.inf, "finite and > 0 (every element)", open_low=True)
    return x


def _require_range(name: str, x: np.ndarray, low: float, high: float, allowed: str, open_low=False) -> None:
    """Every element of x finite and in [low, high] (or (low, high]); the first one outside is named."""
    ok = np.isfinite(x) & (x > low if open_low else x >= low) & (x <= high)
    if not np.all(ok):
        raise ParameterError(name, float(x[~ok].flat[0]), allowed)


def _nu(nu) -> float:
    return require_open_interval("nu", nu, -1.0, 0.5)


# --------------------------------------------------------------------------------------------
# Papkovich--Neuber basis fields
# --------------------------------------------------------------------------------------------
def _basis_fields(rho: np.ndarray, nu: float, kind: str, shift: np.ndarray) -> np.ndarray:
    """Displacement and traction amplitudes of the three basis fields at ``rho``.

    Parameters
    ----------
    rho : ndarray, shape (N,)
        Scaled radius ``q r``.
    nu : float
        Poisson ratio.
    kind : {"K", "I"}
        Bessel kind. ``"K"``: ``Z_m = K_m(rho) exp(shift)``; ``"I"``: ``Z_m = I_m(rho) exp(-shift)``.
    shift : ndarray, shape (N,)
        Normalising exponent (see ``kind``).

    Returns
    -------
    ndarray, shape (N, 6, 3)
        Rows ``(V, W, U, S_rr, S_rtheta, S_rx)``, columns the families ``(alpha, beta, gamma)``.
    """
    rho = np.asarray(rho, dtype=float)
    if kind == "K":
        factor = np.exp(shift - rho)
        z = [special.kve(m, rho) * factor for m in range(4)]
        dz = [-z[1], -0.5 * (z[0] + z[2]), -0.5 * (z[1] + z[3])]
        div_b = -z[1]  # div B for alpha and beta: K_0' = -K_1, K_2' + 2 K_2 / rho = -K_1
    elif kind == "I":
        factor = np.exp(rho - shift)
        z = [special.ive(m, rho) * factor for m in range(4)]
        dz = [z[1], 0.5 * (z[0] + z[2]), 0.5 * (z[1] + z[3])]
        div_b = z[1]  # I_0' = I_1, I_2' + 2 I_2 / rho = I_1
    else:  # pragma: no cover - internal
        raise ValueError(kind)
    # second derivatives from Bessel's modified equation Z'' = -Z'/rho + (1 + m^2/rho^2) Z
    d2z = [-dz[m] / rho + (1.0 + m * m / rho**2) * z[m] for m in range(3)]

    c = 4.0 * (1.0 - nu)
    out = np.empty(rho.shape + (6, 3))
    zero = np.zeros_like(rho)
    # (F, F', F'', b_r, b_r', b_theta, b_theta', div B) per family
    families = (
        (rho * z[0], z[0] + rho * dz[0], 2 * dz[0] + rho * d2z[0], z[0], dz[0], -z[0], -dz[0], div_b),
        (rho * z[2], z[2] + rho * dz[2], 2 * dz[2] + rho * d2z[2], z[2], dz[2], z[2], dz[2], div_b),
        (z[1], dz[1], d2z[1], zero, zero, zero, zero, zero),
    )
    for j, (f, df, d2f, br, dbr, bt, dbt, divb) in enumerate(families):
        v = c * br - df
        dv = c * dbr - d2f
        w = c * bt + f / rho
        dw = c * dbt + df / rho - f / rho**2
        u = -f
        du = -df
        out[..., 0, j] = v
        out[..., 1, j] = w
        out[..., 2, j] = u
        out[..., 3, j] = 4.0 * nu * divb + 2.0 * dv
        out[..., 4, j] = dw - (v + w) / rho
        out[..., 5, j] = v + du
    return out


def _beam_work_primitive(rho: np.ndarray, nu: float, kind: str, shift: np.ndarray) -> np.ndarray:
    """Antiderivative ``P_j(rho)`` with ``P_j' = rho^2 S_xx,j`` for the three basis families.

    ``S_xx = 4 nu div B + 2 F`` (amplitude of ``sigma_xx / (G q)`` on ``sin(qx) cos(theta)``).
    K kind: ``alpha: rho^2(-4 nu K_1 + 2 rho K_0)``, ``beta: rho^2(-4 nu K_1 + 2 rho K_2)``,
    ``gamma: 2 rho^2 K_1``; I kind with ``+4 nu I_1``. Same normalisation as :func:`_basis_fields`.

    Returns
    -------
    ndarray, shape (N, 3)
    """
    rho = np.asarray(rho, dtype=float)
    r2, r3 = rho**2, rho**3
    if kind == "K":
        factor = np.exp(shift - rho)
        z = [special.kve(m, rho) * factor for m in range(4)]
        cols = (
            -2.0 * r3 * z[1] - 4.0 * (1.0 - nu) * r2 * z[2],
            4.0 * nu * r2 * z[2] - 2.0 * r3 * z[3],
            -2.0 * r2 * z[2],
        )
    else:
        factor = np.exp(rho - shift)
        z = [special.ive(m, rho) * factor for m in range(4)]
        cols = (
            2.0 * r3 * z[1] - 4.0 * (1.0 - nu) * r2 * z[2],
            4.0 * nu * r2 * z[2] + 2.0 * r3 * z[3],
            2.0 * r2 * z[2],
        )
    return np.stack(cols, axis=-1)


def _solve_equilibrated(m: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Batched solve of ``m c = rhs`` after row and column equilibration."""
    col = np.max(np.abs(m), axis=-2, keepdims=True)
    col[col == 0.0] = 1.0
    ms = m / col
    row = np.max(np.abs(ms), axis=-1, keepdims=True)
    row[row == 0.0] = 1.0
    ms = ms / row
    y = np.linalg.solve(ms, (rhs / row[..., 0])[..., None])[..., 0]
    return y / col[..., 0, :]


def _hole_stiffness(hole: np.ndarray, coef: np.ndarray, qa: np.ndarray) -> np.ndarray:
    """``K/G = -pi A [S_rr V + S_rtheta W + S_rx U]`` at the hole with V=1, W=-1, U=-A."""
    s = np.einsum("nij,nj->ni", hole[:, 3:6, :], coef)
    return -np.pi * qa * (s[:, 0] - s[:, 1] - qa * s[:, 2])


# --------------------------------------------------------------------------------------------
# finite R: input checks, 6x6 system, the two energy forms
# --------------------------------------------------------------------------------------------
def _q_times_R_array(q_times_R) -> np.ndarray:
    """``q_times_R`` as a non-empty float array (range checks come later)."""
    try:
        qr_in = np.asarray(q_times_R, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("q_times_R", q_times_R, "a real number > q_times_a") from None
    if qr_in.size == 0:
        raise ParameterError("q_times_R", "an empty array", "a real number > q_times_a (or inf)")
    return qr_in


def _broadcast_radii(qa: np.ndarray, qr_in: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``q a`` and ``q R`` broadcast against each other, with ``q R > q a`` everywhere."""
    try:
        qa_b, qr_b = np.broadcast_arrays(qa, qr_in)
    except ValueError:
        raise ParameterError("q_times_R", f"shape {qr_in.shape}", f"an array broadcastable with q_times_a "
                             f"(shape {qa.shape})") from None
    if not np.all(qr_b > qa_b):
        raise ParameterError("q_times_R", float(qr_b[~(qr_b > qa_b)].flat[0]),
                             "> q_times_a (outer radius beyond the rod)")
    return qa_b, qr_b


def _checked_finite_inputs(q_times_a, q_times_R, nu, outer) -> tuple[np.ndarray, np.ndarray, float]:
    """Validated, broadcast ``(q a, q R, nu)`` of :func:`stiffness_over_shear_exact_finite`."""
    qa = _positive_array("q_times_a", q_times_a)
    _require_range("q_times_a", qa, QA_MIN, Q_MAX, f"in [{QA_MIN:g}, {Q_MAX:g}] (overflow outside)")
    qr_in = _q_times_R_array(q_times_R)
    nu = _nu(nu)
    require_choice("outer", outer, OUTER_CONDITIONS)
    low = FREE_QR_MIN if outer == "free" else 0.0
    _require_range("q_times_R", np.where(np.isposinf(qr_in), Q_MAX, qr_in), low, Q_MAX,
                   f"in [{low:g}, {Q_MAX:g}] or inf (outer {outer}: overflow or lost digits outside)")
    qa_b, qr_b = _broadcast_radii(qa, qr_in)
    return qa_b, qr_b, nu


def _finite_system(a, b, nu, outer):
    """6x6 system ``m c = rhs`` and the hole basis values ``(K, I)`` for finite ``q R = b``.

    Rows 0-2: ``V = 1, W = -1, U = -q a`` at ``rho = a``; rows 3-5 at ``rho = b``:
    ``S_rr = S_rtheta = S_rx = 0`` (free) or ``V = W = S_rx = 0`` (sleeve).
    Columns: K families normalised by ``e^{-a}``, I families by ``e^{b}``.
    """
    k_in = _basis_fields(a, nu, "K", a)
    i_in = _basis_fields(a, nu, "I", b)
    k_out = _basis_fields(b, nu, "K", a)
    i_out = _basis_fields(b, nu, "I", b)
    out_rows = [3, 4, 5] if outer == "free" else [0, 1, 5]
    m = np.zeros((a.size, 6, 6))
    m[:, 0:3, 0:3] = k_in[:, 0:3, :]
    m[:, 0:3, 3:6] = i_in[:, 0:3, :]
    m[:, 3:6, 0:3] = k_out[:, out_rows, :]
    m[:, 3:6, 3:6] = i_out[:, out_rows, :]
    rhs = np.zeros((a.size, 6))
    rhs[:, 0] = 1.0
    rhs[:, 1] = -1.0
    rhs[:, 2] = -a
    return m, rhs, k_in, i_in


def _volume_stiffness(a, b, nu, coef) -> np.ndarray:
    """Free outer surface: ``K/G = pi int_a^b rho^2 S_xx d rho`` (no cancellation as ``qR -> 0``)."""
    prim = np.concatenate(
        [
            _beam_work_primitive(b, nu, "K", a) - _beam_work_primitive(a, nu, "K", a),
            _beam_work_primitive(b, nu, "I", b) - _beam_work_primitive(a, nu, "I", b),
        ],
        axis=-1,
    )
    return np.pi * np.einsum("nj,nj->n", prim, coef)


def _finite_stiffness(a, b, nu, outer, force_hole_traction: bool) -> np.ndarray:
    """K/G for flat arrays ``q a = a < q R = b < inf``: volume form (free) or hole-traction work."""
    m, rhs, k_in, i_in = _finite_system(a, b, nu, outer)
    coef = _solve_equilibrated(m, rhs)
    if outer == "free" and not force_hole_traction:
        return _volume_stiffness(a, b, nu, coef)
    hole = np.concatenate([k_in, i_in], axis=-1)  # (N, 6, 6)
    return _hole_stiffness(hole, coef, a)


# --------------------------------------------------------------------------------------------
# public API
# --------------------------------------------------------------------------------------------
def stiffness_over_shear_exact_infinite(q_times_a, nu) -> np.ndarray:
    r"""Exact K/G of a bonded rigid rod section in an unbounded matrix.

    Solves the 3x3 Papkovich--Neuber system (K-kind Bessel families ``alpha, beta, gamma``,
    see the module docstring) with hole conditions ``V = 1, W = -1, U = -q a`` and evaluates

    .. math:: K/G = -\pi\,qa\,[S_{rr} - S_{r\theta} - qa\,S_{rx}]_{qr = qa},

    i.e. ``K = 2 <E_len> / <w^2>`` (Winkler-equivalent modulus by energy, section rotation
    included).

    Parameters
    ----------
    q_times_a : float or array_like
        ``QA_MIN <= q a <= Q_MAX`` (``q`` the axial wavenumber, ``a`` the rod radius). Any shape.
    nu : float
        Poisson ratio of the matrix, ``-1 < nu < 0.5``.

    Returns
    -------
    ndarray
        K/G, same shape as ``q_times_a``.

    Raises
    ------
    ParameterError
        If ``q_times_a`` is outside [QA_MIN, Q_MAX] or ``nu`` outside (-1, 0.5).
    """
    qa = _positive_array("q_times_a", q_times_a)
    _require_range("q_times_a", qa, QA_MIN, Q_MAX, f"in [{QA_MIN:g}, {Q_MAX:g}] (overflow outside)")
    nu = _nu(nu)
    shape = qa.shape
    A = qa.ravel()
    hole = _basis_fields(A, nu, "K", A)  # (N, 6, 3)
    rhs = np.stack([np.ones_like(A), -np.ones_like(A), -A], axis=-1)
    coef = _solve_equilibrated(hole[:, 0:3, :], rhs)
    return _hole_stiffness(hole, coef, A).reshape(shape)


def stiffness_over_shear_exact_finite(
    q_times_a, q_times_R, nu, outer, *, _force_hole_traction: bool = False
) -> np.ndarray:
    r"""Exact K/G of a bonded rigid rod section in a matrix cylinder of finite radius R.

    Solves the 6x6 Papkovich--Neuber system (K- and I-kind Bessel families, module docstring):
    rows ``V = 1, W = -1, U = -q a`` at ``q r = q a`` and, at ``q r = q R``,
    ``S_rr = S_rtheta = S_rx = 0`` (``outer="free"``) or ``V = W = S_rx = 0``
    (``outer="sleeve"``: held laterally, axially free). ``K = 2 <E_len> / <w^2>`` as in
    :func:`stiffness_over_shear_exact_infinite`. ``free`` uses the volume identity
    ``K/G = pi int rho^2 S_xx d rho`` (accurate as ``qR -> 0``), ``sleeve`` the hole-traction work;
    ``_force_hole_traction`` (tests only) selects the traction form for ``free`` too.

    Parameters
    ----------
    q_times_a : float or array_like
        ``QA_MIN <= q a``.
    q_times_R : float or array_like
        ``q a < q R <= Q_MAX`` (``>= FREE_QR_MIN`` for ``free``), broadcast against ``q_times_a``.
        ``inf`` gives the unbounded result.
    nu : float
        Poisson ratio, ``-1 < nu < 0.5``.
    outer : {"free", "sleeve"}
        Outer surface condition.

    Returns
    -------
    ndarray
        K/G with the broadcast shape of ``q_times_a`` and ``q_times_R``.

    Notes
    -----
    Free outer surface: K -> 0 as q -> 0, ``K/G ~ (1 + nu) pi/2 ((qR)^4 - (qa)^4)`` (Euler--Bernoulli
    bending of the matrix tube); sleeve: K -> plane-strain stiffness of a rigid disc in a clamped
    annulus. Sleeve >= free always (more constraint, higher minimum energy).

    Raises
    ------
    ParameterError
        Invalid ``q_times_a`` (outside [QA_MIN, Q_MAX]), ``q_times_R`` (must exceed ``q_times_a``, be
        <= Q_MAX or inf, and >= FREE_QR_MIN for ``free``), ``nu`` or ``outer``.
    """
    qa_b, qr_b, nu = _checked_finite_inputs(q_times_a, q_times_R, nu, outer)
    shape = qa_b.shape
    A = qa_b.ravel().astype(float)
    B = qr_b.ravel().astype(float)
    result = np.empty(A.shape)
    inf = ~np.isfinite(B)
    if np.any(inf):
        result[inf] = stiffness_over_shear_exact_infinite(A[inf], nu)
    fin = ~inf
    if np.any(fin):
        result[fin] = _finite_stiffness(A[fin], B[fin], nu, outer, _force_hole_traction)
    return result.reshape(shape)


# --------------------------------------------------------------------------------------------
# the section rotating by its own angle (Timoshenko rod): the 2x2 hole-work form
# --------------------------------------------------------------------------------------------
def _hole_solutions(a, b, nu, outer):
    """Coefficients of the translation ``(V, W, U) = (1, -1, 0)`` and rotation ``(0, 0, -q a)`` hole
    motions, and the basis values at the hole: ``(coef (N, 2, n_c), hole (N, 6, n_c))``."""
    if np.all(np.isinf(b)):
        hole = _basis_fields(a, nu, "K", a)
        m = hole[:, 0:3, :]
    else:
        m, _, k_in, i_in = _finite_system(a, b, nu, outer)
        hole = np.concatenate([k_in, i_in], axis=-1)
    size = m.shape[-1]
    rhs_t = np.zeros((a.size, size))
    rhs_t[:, 0], rhs_t[:, 1] = 1.0, -1.0
    rhs_r = np.zeros((a.size, size))
    rhs_r[:, 2] = -a
    coef = np.stack([_solve_equilibrated(m, rhs_t), _solve_equilibrated(m, rhs_r)], axis=1)
    return coef, hole


def hole_work_matrix(q_times_a, q_times_R, nu, outer) -> np.ndarray:
    r"""K/G as a 2x2 form in the hole motion ``(t, s)``: ``u_r = t sin(qx) cos(theta)``,
    ``u_theta = -t sin(qx) sin(theta)``, ``u_x = -q a s cos(qx) cos(theta)`` (``s`` the section
    rotation in units of the Euler--Bernoulli one ``q t``; ``t = s`` is
    :func:`stiffness_over_shear_exact_finite`).

    .. math:: M_{ij} = -\pi\,qa\,[S^{(j)}_{rr} V^{(i)} + S^{(j)}_{r\theta} W^{(i)} + S^{(j)}_{rx} U^{(i)}]_{qr = qa},

    the hole-traction work of motion ``j`` on motion ``i`` (Clapeyron; symmetric by Betti's
    theorem, which the tests check). Returns shape ``broadcast + (2, 2)``. Scalar ``q_times_a``,
    ``q_times_R`` only through broadcasting; ``q_times_R`` all finite or all ``inf``. The sum of the
    entries cancels as ``q R -> 0`` with a free outer surface: use :func:`rotation_split` there.
    """
    qa_b, qr_b, nu = _checked_finite_inputs(q_times_a, q_times_R, nu, outer)
    a, b = qa_b.ravel().astype(float), qr_b.ravel().astype(float)
    _require_uniform_infinity(b)
    coef, hole = _hole_solutions(a, b, nu, outer)
    s = np.einsum("nij,nmj->nmi", hole[:, 3:6, :], coef)  # (N, motion j, traction rr/rt/rx)
    m = np.empty((a.size, 2, 2))
    m[:, 0, :] = -np.pi * a[:, None] * (s[:, :, 0] - s[:, :, 1])  # on the translation (1, -1, 0)
    m[:, 1, :] = np.pi * a[:, None] ** 2 * s[:, :, 2]  # on the rotation (0, 0, -qa)
    return m.reshape(qa_b.shape + (2, 2))


def rotation_split(q_times_a, q_times_R, nu, outer) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""``(K_EB, X, Y)`` / G with ``K(t, s) / G = K_EB t^2 + 2 X t (s - t) + Y (s - t)^2``: the hole
    motion of :func:`hole_work_matrix` written as the Euler--Bernoulli motion ``t`` plus an extra
    section rotation ``s - t``.

    ``K_EB`` = :func:`stiffness_over_shear_exact_finite` (accurate as ``q R -> 0``),
    ``X = pi (qa)^2 S_rx^EB(qa)`` (the Euler--Bernoulli field's hole shear traction working on the
    extra rotation), ``Y = pi (qa)^2 S_rx^rot(qa)`` (the rotation alone). Limit ``q -> 0`` of ``Y``
    (sleeve or free, ``sigma_rx(R) = 0``): anti-plane shear ``u_x = U(r) cos(theta)``, ``U = A r +
    B / r``, ``Y / (qa)^2 -> pi (R^2 - a^2) / (R^2 + a^2)`` (:func:`uniform_rotation_stiffness`).
    """
    qa_b, qr_b, nu = _checked_finite_inputs(q_times_a, q_times_R, nu, outer)
    a, b = qa_b.ravel().astype(float), qr_b.ravel().astype(float)
    _require_uniform_infinity(b)
    coef, hole = _hole_solutions(a, b, nu, outer)
    s_rx = np.einsum("nj,nmj->nm", hole[:, 5, :], coef)  # (N, motion): translation, rotation
    k_eb = stiffness_over_shear_exact_finite(a, b, nu, outer)
    x = np.pi * a**2 * (s_rx[:, 0] + s_rx[:, 1])
    y = np.pi * a**2 * s_rx[:, 1]
    shape = qa_b.shape
    return k_eb.reshape(shape), x.reshape(shape), y.reshape(shape)


def uniform_rotation_stiffness(a_over_R) -> float:
    r"""``2 E_len / (G a^2 beta^2) = pi (1 - (a/R)^2) / (1 + (a/R)^2)``: every section turned by the
    same angle ``beta`` (``u_x = -a beta cos(theta)`` on the hole, no deflection; the ``q = 0`` term of
    the Timoshenko rod's cosine series). Anti-plane shear, ``U = A r + B / r`` with ``U(a) = -a beta``
    and ``U'(R) = 0`` (``sigma_rx = 0``: sleeve and free alike); ``2 E_len = -pi a G U'(a) U(a)``.
    ``a_over_R = 0`` is the unbounded matrix (``pi``)."""
    ratio = require_open_interval("a_over_R", a_over_R, -1e-300, 1.0) ** 2
    return float(np.pi * (1.0 - ratio) / (1.0 + ratio))


def _require_uniform_infinity(b: np.ndarray) -> None:
    if np.any(np.isinf(b)) and not np.all(np.isinf(b)):
        raise ParameterError("q_times_R", "a mix of finite values and inf", "all finite or all inf")
