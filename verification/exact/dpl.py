"""Jeffreys / dual-phase-lag (C/F, any F_T) slab after a wall step: Laplace-space solution.

Lengths in sqrt(alpha tau), time in tau, B = F_T (= tau_T/tau_q), u = (T - T_i)/(T_s - T_i).
The C/F equation s(s + 1) U = (1 + B s) U'' (zero initial data) on [0, l] gives
(docs/references.md#dpl)

    insulated x = l:  U = cosh(q(l - x))/(s cosh(q l)),
    cold x = l:       U = sinh(q(l - x))/(s sinh(q l)),
    q = sqrt(s (s + 1)/(1 + B s)),

and the total flux (1 + s) Q = -(1 + B s) U' (qC relaxes, qF does not):

    Q = sqrt(s (1 + B s)/(s + 1)) sinh(q(l - x))/(s cosh(q l))  (insulated; cold: cosh/sinh),

Q in units of k (T_s - T_i)/sqrt(alpha tau). Inverted by de Hoog, Knight & Stokes (1982)
(mpmath.invertlaplace, method='dehoog'), which copes with fronts better than Talbot. Each
point is one mpmath inversion (~ms to tens of ms): use few points.
"""

from __future__ import annotations

import mpmath as mp
import numpy as np

from verification.exact._common import Field, broadcast

FAR_ENDS = ("insulated", "cold")


def _ratio(q, x, ell, far_end):
    """cosh(q(l-x))/cosh(ql) or sinh(q(l-x))/sinh(ql) via decaying exponentials."""
    sign = 1 if far_end == "insulated" else -1
    return (
        mp.exp(-q * x)
        * (1 + sign * mp.exp(-2 * q * (ell - x)))
        / (1 + sign * mp.exp(-2 * q * ell))
    )


def _co_ratio(q, x, ell, far_end):
    """sinh(q(l-x))/cosh(ql) (insulated) or cosh(q(l-x))/sinh(ql) (cold)."""
    sign = 1 if far_end == "insulated" else -1
    return (
        mp.exp(-q * x)
        * (1 - sign * mp.exp(-2 * q * (ell - x)))
        / (1 + sign * mp.exp(-2 * q * ell))
    )


def laplace_theta(s, x, ell, B, far_end="insulated"):
    """U(x, s) of the slab (dimensionless), an mpmath number."""
    q = mp.sqrt(s * (s + 1) / (1 + B * s))
    return _ratio(q, x, ell, far_end) / s


def laplace_flux(s, x, ell, B, far_end="insulated"):
    """Q(x, s) of the slab (dimensionless total flux), an mpmath number."""
    q = mp.sqrt(s * (s + 1) / (1 + B * s))
    return mp.sqrt(s * (1 + B * s) / (s + 1)) * _co_ratio(q, x, ell, far_end) / s


def _invert(F, x, t, ell, B, far_end, dps, degree):
    x, t = broadcast(x, t)
    out = np.empty(x.size)
    opts = {} if degree is None else {"degree": degree}
    with mp.workdps(dps):
        for i, (xi, ti) in enumerate(zip(x.ravel(), t.ravel())):
            if ti <= 0.0:
                raise ValueError("t must be > 0")
            xm, lm = mp.mpf(float(xi)), mp.mpf(float(ell))

            def f(s, xm=xm, lm=lm):
                return F(s, xm, lm, B, far_end)

            out[i] = float(mp.invertlaplace(f, float(ti), method="dehoog", **opts))
    return out.reshape(x.shape)


def _check(ell, B, far_end):
    if far_end not in FAR_ENDS:
        raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")
    if ell <= 0.0 or not 0.0 <= B <= 1.0:
        raise ValueError(f"need l > 0 and 0 <= F_T <= 1, got l = {ell}, F_T = {B}")


def theta(x, t, ell, F_T, far_end="insulated", dps=30, degree=None):
    """Dimensionless u(x, t) on [0, l] by de Hoog inversion (x, l in sqrt(alpha tau), t in tau)."""
    _check(ell, F_T, far_end)
    return _invert(laplace_theta, x, t, ell, F_T, far_end, dps, degree)


def flux(x, t, ell, F_T, far_end="insulated", dps=30, degree=None):
    """Dimensionless total flux q sqrt(alpha tau)/(k (T_s - T_i)) by de Hoog inversion."""
    _check(ell, F_T, far_end)
    return _invert(laplace_flux, x, t, ell, F_T, far_end, dps, degree)


def dpl_slab_step(x, t, k, rho, c, tau, F_T, L, T_i, T_s, far_end="insulated", dps=30):
    """Dimensional C/F (DPL, tau_q = tau, tau_T = F_T tau) slab [0, L]: Field(T, q).

    x_hat = x/sqrt(alpha tau), t_hat = t/tau, T = T_i + (T_s - T_i) u,
    q = k (T_s - T_i)/sqrt(alpha tau) Q.
    """
    if tau <= 0.0:
        raise ValueError("tau must be > 0 (tau = 0 is Fourier: use verification.exact.erf)")
    x, t = broadcast(x, t)
    alpha = k / (rho * c)
    ls = np.sqrt(alpha * tau)
    u = theta(x / ls, t / tau, L / ls, F_T, far_end, dps)
    Q = flux(x / ls, t / tau, L / ls, F_T, far_end, dps)
    dT = T_s - T_i
    return Field(T_i + dT * u, k * dT / ls * Q)
