"""Fourier conduction after a step in surface temperature: semi-infinite erf and finite bar.

Carslaw & Jaeger (1959), sections 2.4 and 3.3 (thesis eqs. (94)-(95)):

    (T - T_s)/(T_i - T_s) = erf(x / (2 sqrt(alpha t))),   q_s = k (T_s - T_i)/sqrt(pi alpha t).

A bar [0, L] heated at x = 0 is the image sum (docs/references.md#erf), s = 2 sqrt(alpha t):

    insulated x = L:  u = sum_k (-1)^k [erfc((2kL + x)/s) + erfc((2(k+1)L - x)/s)],
    cold x = L:       u = sum_k        [erfc((2kL + x)/s) - erfc((2(k+1)L - x)/s)],

u = (T - T_i)/(T_s - T_i); the sums stop once every dropped term is below `tol`.
"""

from __future__ import annotations

import numpy as np
from scipy.special import erf, erfc, erfcinv

FAR_ENDS = ("insulated", "cold")


def _xt(x, t):
    """Broadcast x and t to float arrays; t must be > 0."""
    x, t = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(t, dtype=float))
    if np.any(t <= 0.0):
        raise ValueError("t must be > 0 (the step is applied at t = 0)")
    return x, t


def semi_infinite_step(x, t, alpha, T_i, T_s):
    """T(x, t) = T_s + (T_i - T_s) erf(x / (2 sqrt(alpha t))) (Carslaw & Jaeger 2.4)."""
    x, t = _xt(x, t)
    return T_s + (T_i - T_s) * erf(x / (2.0 * np.sqrt(alpha * t)))


def semi_infinite_step_flux(x, t, k, alpha, T_i, T_s):
    """q(x, t) = -k T_x = k (T_s - T_i) exp(-x^2/(4 alpha t)) / sqrt(pi alpha t).

    At x = 0 this is the surface flux q_s = k (T_s - T_i)/sqrt(pi alpha t).
    """
    x, t = _xt(x, t)
    return k * (T_s - T_i) * np.exp(-(x**2) / (4.0 * alpha * t)) / np.sqrt(np.pi * alpha * t)


def _image_count(t_max, alpha, L, tol):
    """Image pairs needed: erfc((2kL)/s) < tol for the first dropped k."""
    z = float(erfcinv(tol))  # erfc(z) = tol
    s = 2.0 * np.sqrt(alpha * t_max)
    return int(np.ceil(z * s / (2.0 * L))) + 2


def _check(L, far_end):
    if L <= 0.0:
        raise ValueError(f"L must be > 0, got {L}")
    if far_end not in FAR_ENDS:
        raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")


def bar_step(x, t, alpha, L, T_i, T_s, far_end="insulated", tol=1e-16):
    """Finite bar [0, L], T(0, t) = T_s, far end insulated or cold (T = T_i): image sum.

    u = sum_k s_k [erfc((2kL + x)/s) + r erfc((2(k+1)L - x)/s)] with s = 2 sqrt(alpha t),
    (s_k, r) = ((-1)^k, +1) insulated, (1, -1) cold (Carslaw & Jaeger 3.3; docs/references.md#erf).
    Terms are summed until they drop below `tol` (default 1e-16).
    """
    _check(L, far_end)
    x, t = _xt(x, t)
    s = 2.0 * np.sqrt(alpha * t)
    n = _image_count(float(np.max(t, initial=0.0)), alpha, L, tol)
    u = np.zeros_like(x)
    for k in range(n):
        sign = (-1.0) ** k if far_end == "insulated" else 1.0
        mirror = 1.0 if far_end == "insulated" else -1.0
        u += sign * (erfc((2 * k * L + x) / s) + mirror * erfc((2 * (k + 1) * L - x) / s))
    return T_i + (T_s - T_i) * u


def bar_step_flux(x, t, k, alpha, L, T_i, T_s, far_end="insulated", tol=1e-16):
    """Heat flux q = -k T_x of `bar_step`, term by term.

    d/dx erfc((a + x)/s) = -2/(sqrt(pi) s) exp(-((a + x)/s)^2), mirrored terms change sign.
    """
    _check(L, far_end)
    x, t = _xt(x, t)
    s = 2.0 * np.sqrt(alpha * t)
    n = _image_count(float(np.max(t, initial=0.0)), alpha, L, tol)
    g = 2.0 / (np.sqrt(np.pi) * s)
    du = np.zeros_like(x)
    for kk in range(n):
        sign = (-1.0) ** kk if far_end == "insulated" else 1.0
        mirror = 1.0 if far_end == "insulated" else -1.0
        du += sign * (
            -g * np.exp(-(((2 * kk * L + x) / s) ** 2))
            + mirror * g * np.exp(-(((2 * (kk + 1) * L - x) / s) ** 2))
        )
    return -k * (T_s - T_i) * du
