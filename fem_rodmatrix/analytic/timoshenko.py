r"""Closed forms for the buckling of a shear-deformable (Timoshenko) rod, dimensionless.

Units as docs/theory.md section 4.1 (``f = lambda / pi^2``, bending stiffness 1, length 1).
``phi = E_r I_r / (kappa G_r A L^2)`` is the shear flexibility (``rod/timoshenko.py``),
``g2 = I_r / (A L^2)`` (``(a / L)^2 / 4`` for a solid circle) the weight of the optional section term.

Energy of one lateral plane under a compressive force ``lambda`` on a Winkler bed ``c = pi^4 k``::

    2 U = int (1 - lambda g2) psi'^2 + (1/phi) int (w' - psi)^2 + c int w^2 - lambda int w'^2.

``g2 = 0`` is the Engesser energy (K_G = int w'^2, the load follows the axis); Euler--Lagrange::

    (1 - lambda g2) psi'' + (w' - psi) / phi = 0,   ((w' - psi) / phi)' = lambda w'' + c w.

Pinned, mode ``n`` (``q = n pi``): ``w = sin(q x)``, ``psi = B cos(q x)`` meet ``w = 0`` and the
natural ``psi' = 0`` exactly. The 2x2 system in ``(1, B)`` is singular when::

    g2 phi q^4 lam^2 - q^2 [1 + phi q^2 + g2 (q^2 + phi c)] lam + q^4 + phi c q^2 + c = 0,

whose smaller root is the buckling force (:func:`pinned_force`). Special cases:

* ``g2 = 0``: ``lam = q^2 / (1 + phi q^2) + c / q^2``, i.e. ``f_n = n^2 / (1 + pi^2 n^2 phi) + k / n^2``:
  shear softens only the bending part; the Winkler part is unchanged because the bed acts on ``w``
  and ``B = q / (1 + phi q^2)`` does not depend on ``c``. Bare: ``P = P_E / (1 + P_E / (kappa G A))``,
  the **Engesser** form.
* **Haringx** form ``P (1 + P / (kappa G A)) = P_E`` (:func:`haringx_pinned_force`) is what one gets
  if the shear force is taken normal to the rotated section (``Q = P psi`` instead of ``P w'``);
  in energy it is the Engesser one with ``+lambda int (w' - psi)^2`` added to K_G. The element of
  ``rod/timoshenko.py`` (K_G = int w'^2, optionally + g2 int psi'^2) is Engesser. The two differ at
  second order: ``f_H / f_Engesser - 1 ~ (pi^2 n^2 phi)^2`` (3.1e-4 at L / a = 100, n = 5).
* ``phi = 0``: ``lam = (q^4 + c) / (q^2 (1 + g2 q^2))``, the Euler--Bernoulli rod with the section term.

Clamped (``w = psi = 0``; bare rod, no bed): with the constant shear force the general solution is
``w = A + B s + C cos(al s) + D sin(al s)`` (``s`` from mid-span) with
``al^2 = lam / ((1 - lam g2)(1 - lam phi))``, ``psi = B + (1 - lam phi) w_h'``.

* symmetric modes: ``psi(+-1/2) = 0`` gives ``al = 2 m pi``: the pinned formula at ``q = 2 m pi``,
  ``f = 4 m^2 / (1 + 4 pi^2 m^2 phi)`` for ``g2 = 0`` (the clamped Engesser counterpart);
* antisymmetric modes: ``tan(al / 2) = (1 - lam phi) al / 2``, ``al / 2`` in ``(m pi, (m + 1/2) pi)``
  (``f = 8.182994`` at ``phi = g2 = 0``); shear enters through ``al`` and through the factor.
"""

from __future__ import annotations

import numpy as np
from scipy import optimize

from ..errors import ParameterError, require_integer_at_least, require_nonnegative


def _lam_pinned(q, phi, c, g2):
    """Smaller root of the pinned quadratic (stable form 2C / (B + sqrt(B^2 - 4 A C)))."""
    q2 = q * q
    a = g2 * phi * q2 * q2
    b = q2 * (1.0 + phi * q2 + g2 * (q2 + phi * c))
    cc = q2 * q2 + phi * c * q2 + c
    return 2.0 * cc / (b + np.sqrt(np.maximum(b * b - 4.0 * a * cc, 0.0)))


def pinned_force(n, phi, k=0.0, g2=0.0) -> np.ndarray:
    """``f_n`` of a pinned Timoshenko rod on a Winkler bed ``k`` (number or per-mode array like n).

    ``g2 = I / (A L^2)`` switches on the section term of K_G (0: Engesser). Exact in the continuum.
    """
    n = np.asarray(n, dtype=float)
    if np.any(n <= 0):
        raise ParameterError("n", n, "half-wave counts >= 1")
    phi = require_nonnegative("phi_total", phi)
    g2 = require_nonnegative("section term g2", g2)
    k = np.asarray(k, dtype=float)
    if np.any(~np.isfinite(k)) or np.any(k < 0):
        raise ParameterError("k", k, "finite values >= 0")
    return _lam_pinned(n * np.pi, phi, np.pi**4 * k, g2) / np.pi**2


def haringx_pinned_force(n, phi) -> np.ndarray:
    """Haringx form of the bare pinned rod: ``f (1 + pi^2 phi f) = n^2`` (comparison only)."""
    q2 = (np.asarray(n, dtype=float) * np.pi) ** 2
    phi = require_nonnegative("phi_total", phi)
    return 2.0 * q2 / (1.0 + np.sqrt(1.0 + 4.0 * phi * q2)) / np.pi**2


def clamped_symmetric_force(m, phi, g2=0.0) -> np.ndarray:
    """Bare clamped rod, symmetric mode ``m`` (1, 2, ...): the pinned formula at ``q = 2 m pi``."""
    return pinned_force(2 * np.asarray(m), phi, 0.0, g2)


def clamped_antisymmetric_force(m, phi, g2=0.0) -> float:
    """Bare clamped rod, antisymmetric mode ``m`` (1, 2, ...): root of ``tan(al/2) = (1 - lam phi) al/2``."""
    m = require_integer_at_least("m", m, 1)
    phi = require_nonnegative("phi_total", phi)
    g2 = require_nonnegative("section term g2", g2)

    def lam(x):  # al = 2 x solves al^2 (1 - lam g2)(1 - lam phi) = lam: the pinned quadratic at q = al
        return _lam_pinned(2.0 * x, phi, 0.0, g2)

    def residual(x):
        return np.sin(x) - (1.0 - lam(x) * phi) * x * np.cos(x)

    lo, hi = m * np.pi, (m + 0.5) * np.pi
    x = optimize.brentq(residual, lo * (1 + 1e-14), hi * (1 - 1e-14), xtol=1e-15, rtol=1e-15)
    return float(lam(x) / np.pi**2)


def clamped_forces(phi, g2=0.0, n_modes: int = 4) -> np.ndarray:
    """Lowest ``n_modes`` forces of the bare clamped rod (both families, sorted)."""
    n_modes = require_integer_at_least("n_modes", n_modes, 1)
    sym = [float(clamped_symmetric_force(m, phi, g2)) for m in range(1, n_modes + 1)]
    anti = [clamped_antisymmetric_force(m, phi, g2) for m in range(1, n_modes + 1)]
    return np.sort(np.array(sym + anti))[:n_modes]


def pinned_force_tied(n, phi, k_eb, k_x=0.0, k_y=0.0, g2=0.0) -> np.ndarray:
    r"""``f_n`` of a pinned Timoshenko rod on a foundation that also resists the section rotation.

    The foundation energy of ``w = t sin(q x)``, ``psi = q s cos(q x)`` is
    ``pi^4 / 2 [k_EB t^2 + 2 k_X t (s - t) + k_Y (s - t)^2]`` (k units: per-mode arrays like ``n``;
    ``k_EB`` the Euler--Bernoulli ``k_n``, ``s = t`` the rigid normal section;
    :func:`fem_rodmatrix.analytic.foundation_exact.rotation_split`). ``k_x = k_y = 0`` is the Winkler
    bed on ``w`` (:func:`pinned_force`). With ``a = pi^4 (k_EB - 2 k_X + k_Y)``, ``b = pi^4 (k_X - k_Y)``,
    ``c = pi^4 k_Y`` the energy of ``(w, psi) = (sin, B cos)`` is, times 2 / (1/2),
    ``[1 B] [[q^2/phi + a - lam q^2, -q/phi + b/q], [.., q^2 + 1/phi + c/q^2 - lam g2 q^2]] [1 B]^T``;
    its determinant times ``phi`` is the quadratic (exact in the continuum, no division by ``phi``)::

        phi g2 q^4 lam^2 - q^2 [1 + phi q^2 + phi c / q^2 + g2 (q^2 + phi a)] lam
            + q^4 + pi^4 k_EB + phi [a q^2 + pi^8 (k_EB k_Y - k_X^2) / q^2] = 0,

    smaller root; with ``b = c = 0`` it is the quadratic of the module docstring. ``phi = 0``:
    ``lam = (q^4 + pi^4 k_EB) / (q^2 (1 + g2 q^2))``.
    """
    n = np.asarray(n, dtype=float)
    if np.any(n <= 0):
        raise ParameterError("n", n, "half-wave counts >= 1")
    phi = require_nonnegative("phi_total", phi)
    g2 = require_nonnegative("section term g2", g2)
    k_eb, k_x, k_y = (np.asarray(v, dtype=float) for v in (k_eb, k_x, k_y))
    if np.any(~np.isfinite(k_eb)) or np.any(k_eb < 0) or np.any(~np.isfinite(k_y)) or np.any(k_y < 0):
        raise ParameterError("k", (k_eb, k_y), "finite k_EB >= 0 and k_Y >= 0")
    q = n * np.pi
    q2 = q * q
    p4 = np.pi**4
    a, c = p4 * (k_eb - 2.0 * k_x + k_y), p4 * k_y
    qa = g2 * phi * q2 * q2
    qb = q2 * (1.0 + phi * q2 + phi * c / q2 + g2 * (q2 + phi * a))
    qc = q2 * q2 + p4 * k_eb + phi * (a * q2 + p4 * p4 * (k_eb * k_y - k_x**2) / q2)
    lam = 2.0 * qc / (qb + np.sqrt(np.maximum(qb * qb - 4.0 * qa * qc, 0.0)))
    return lam / np.pi**2


def shear_limit_force(phi, g2=0.0) -> float:
    r"""``sup_n`` of the bare pinned force: ``1 / (pi^2 max(phi, g2))`` (the quadratic tends to
    ``q^4 (1 - lam phi)(1 - lam g2)`` as ``q -> inf``): shear buckling at vanishing wavelength, where
    no beam theory holds. ``inf`` for ``phi = g2 = 0``."""
    top = max(require_nonnegative("phi_total", phi), require_nonnegative("section term g2", g2))
    return np.inf if top == 0.0 else 1.0 / (np.pi**2 * top)
