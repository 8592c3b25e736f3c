"""Fourier bar whose wall temperature is a piecewise-linear function of t (Duhamel).

Carslaw & Jaeger (1959) 2.5 and 3.3: for T(0, t) = T_i + R t on a semi-infinite body,
T - T_i = 4 R t i2erfc(x / (2 sqrt(alpha t))), i2erfc(z) = [(1 + 2 z^2) erfc z
- 2 z exp(-z^2) / sqrt(pi)] / 4, which is the time integral of the step response erfc. On a
bar [0, L] the same images as `verification.exact.erf.bar_step` apply term by term. A wall
history f(t), piecewise linear with slope changes dm_j at times tau_j and f(0) - T_i as an
initial step, is the superposition (Duhamel's theorem)

    T = T_i + (f(0) - T_i) U(x, t) + sum_j dm_j R(x, t - tau_j) H(t - tau_j),

U the unit step response (erfc images) and R its time integral (4 t i2erfc images).
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import quad_vec
from scipy.special import erfc, erfcinv, erfcx

from verification.exact.erf import FAR_ENDS


def i2erfc(z):
    """Second repeated integral of erfc, exp(-z^2) [(1 + 2z^2) erfcx z - 2z / sqrt(pi)] / 4
    (erfcx keeps it accurate where erfc underflows); valid for z >= 0."""
    z = np.asarray(z, dtype=float)
    return np.exp(-z * z) * ((1.0 + 2.0 * z * z) * erfcx(z) - 2.0 * z / np.sqrt(np.pi)) / 4.0


def _images(x, t, alpha, L, far_end, kernel, tol=1e-16):
    """sum_k s_k [K((2kL + x)/s) + r K((2(k+1)L - x)/s)], s = 2 sqrt(alpha t) (bar_step's)."""
    s = 2.0 * np.sqrt(alpha * t)
    n = int(np.ceil(float(erfcinv(tol)) * float(np.max(s)) / (2.0 * L))) + 2
    out = np.zeros(np.broadcast(x, t).shape)
    for k in range(n):
        sign = (-1.0) ** k if far_end == "insulated" else 1.0
        mirror = 1.0 if far_end == "insulated" else -1.0
        out += sign * (kernel((2 * k * L + x) / s) + mirror * kernel((2 * (k + 1) * L - x) / s))
    return out


def slope_changes(times, values, T_i: float):
    """(initial step f(0) - T_i, [(tau_j, dm_j)]) of a table extended constantly at both ends."""
    ts, vs = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
    if ts[0] < 0.0:
        raise ValueError(f"the table must start at t >= 0, got {ts[0]}")
    slopes = np.concatenate([[0.0], np.diff(vs) / np.diff(ts), [0.0]])
    return float(vs[0] - T_i), list(zip(ts, np.diff(slopes), strict=True))


def bar_wall_history(x, t, alpha, L, T_i, times, values, far_end="insulated"):
    """T(x, t) on [0, L] from T_i with T(0, t) = the piecewise-linear table (module doc)."""
    if far_end not in FAR_ENDS:
        raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")
    x = np.asarray(x, dtype=float)
    if not t > 0.0:
        raise ValueError("t must be > 0")
    step, kinks = slope_changes(times, values, T_i)
    T = np.full(x.shape, float(T_i))
    if step:
        T += step * _images(x, t, alpha, L, far_end, erfc)
    for tau, dm in kinks:
        if t > tau and dm:
            lag = t - tau
            T += dm * 4.0 * lag * _images(x, lag, alpha, L, far_end, i2erfc)
    return T


def bar_wall_history_quad(x, t, alpha, L, T_i, f0, rate, far_end="insulated", epsabs=1e-10):
    """The same superposition for any wall history with value f0 = f(0) and rate f'(s):
    T = T_i + (f0 - T_i) U(x, t) + int_0^t f'(s) U(x, t - s) ds, the integral by adaptive
    vector quadrature (scipy quad_vec) over the erfc images (used for expression data)."""
    if far_end not in FAR_ENDS:
        raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")
    x = np.asarray(x, dtype=float)
    if not t > 0.0:
        raise ValueError("t must be > 0")

    def step(lag):
        if lag <= 0.0:
            return (x == 0.0).astype(float)
        return _images(x, lag, alpha, L, far_end, erfc)

    integral, _ = quad_vec(lambda s: rate(s) * step(t - s), 0.0, t, epsabs=epsabs,
                           epsrel=1e-10, limit=2000)
    return T_i + (f0 - T_i) * step(t) + integral
