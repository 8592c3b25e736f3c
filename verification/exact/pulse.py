"""Fourier plane pulse: energy Q rho c per unit area released on a plane, with images.

Infinite medium, pulse at x0 at t = 0 (Carslaw & Jaeger 2.2), variance v = sigma^2 + 2 alpha t:

    G(x - x0) = Q/sqrt(2 pi v) exp(-(x - x0)^2/(2 v))   (sigma = 0: Q/sqrt(4 pi alpha t) ...),

so an initial Gaussian profile of standard deviation sigma stays Gaussian. An insulated surface
at x = 0 adds the image G(x + x0): for x0 = 0 it doubles G (thesis eq. (130) omits the
factor: erratum E5). A bar [0, L] adds images at 2nL (docs/references.md#pulse):

    T = sum_n s_n [G(x - x0 - 2nL) + G(x + x0 - 2nL)],  s_n = 1 (insulated at L),
                                                         s_n = (-1)^n (T = 0 at x = L),

summed over n in Z until the dropped Gaussians are below 1e-16 of the peak.
"""

from __future__ import annotations

import numpy as np

from verification.exact._common import broadcast

FAR_ENDS = ("insulated", "cold", None)


def _gauss(d, v, Q):
    return Q / np.sqrt(2.0 * np.pi * v) * np.exp(-(d**2) / (2.0 * v))


def infinite_pulse(x, t, alpha, Q=1.0, x0=0.0, sigma=0.0):
    """Infinite medium: T = Q/sqrt(2 pi v) exp(-(x - x0)^2/(2 v)), v = sigma^2 + 2 alpha t."""
    x, t = broadcast(x, t)
    v = sigma**2 + 2.0 * alpha * t
    if np.any(v <= 0.0):
        raise ValueError("need t > 0 or sigma > 0")
    return _gauss(x - x0, v, Q)


def plane_pulse(x, t, alpha, Q=1.0, L=None, far_end="insulated", x0=0.0, sigma=0.0, tol=1e-16):
    """Pulse Q at x0 in a half-space x >= 0 (L = None) or bar [0, L], insulated at x = 0.

    T = sum_n s_n [G(x - x0 - 2nL) + G(x + x0 - 2nL)] (n = 0 only for the half-space);
    integral of T over the insulated bar or half-space = Q for every t.
    """
    x, t = broadcast(x, t)
    v = sigma**2 + 2.0 * alpha * t
    if np.any(v <= 0.0):
        raise ValueError("need t > 0 or sigma > 0")
    if L is None or not np.isfinite(L):
        return _gauss(x - x0, v, Q) + _gauss(x + x0, v, Q)
    if far_end not in ("insulated", "cold"):
        raise ValueError(f"far_end must be 'insulated' or 'cold', got {far_end!r}")
    # exp(-z^2/2) < tol beyond z = sqrt(-2 ln tol); images 2nL away from [0, L]
    reach = np.sqrt(-2.0 * np.log(tol) * np.max(v))
    n_max = int(np.ceil((reach + 2.0 * L) / (2.0 * L))) + 1
    T = np.zeros_like(x)
    for n in range(-n_max, n_max + 1):
        s = 1.0 if far_end == "insulated" else (-1.0) ** n
        T += s * (_gauss(x - x0 - 2 * n * L, v, Q) + _gauss(x + x0 - 2 * n * L, v, Q))
    return T


def initial_profile(x, Q=1.0, sigma=1.0, L=None, far_end="insulated", x0=0.0):
    """The t = 0 Gaussian start of `plane_pulse` with width sigma (images included)."""
    return plane_pulse(x, 0.0, 1.0, Q, L, far_end, x0, sigma)
