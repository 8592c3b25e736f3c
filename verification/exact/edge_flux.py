"""Fourier rectangle with a uniform flux g into every side, from rest: a sum of two slabs.

Slab [0, L], rho c u_t = k u_xx, flux g INTO the body at both ends (-k u_x(0) = g,
k u_x(L) = g), u(x, 0) = 0:

    u = 2 g t/(rho c L) + g/(k L) (x - L/2)^2 - g L/(12 k)
        - sum_{m>=1} g L/(k m^2 pi^2) cos(2 m pi x/L) exp(-4 m^2 pi^2 alpha t/L^2)

(the quasi-steady parabola carries the mean 2 g t/(rho c L); the cosine series of
(x - L/2)^2 has only even modes, coefficient 2 L^2/(n^2 pi^2) with n = 2m). On a rectangle
[0, a] x [0, b] with g on all four sides, u(x, t; a) + u(y, t; b) satisfies the heat
equation and each side's condition (the other axis' term has no normal derivative there),
so it superposes on the adiabatic moving-Gaussian image solution (resendiz-plate).
"""

from __future__ import annotations

import numpy as np


def slab_both_ends(x, t, k, rho, c, g, L, n_modes=400):
    """u(x, t) of the slab [0, L] with flux g into both ends from u = 0."""
    x = np.asarray(x, dtype=float)
    alpha = k / (rho * c)
    m = np.arange(1, n_modes + 1, dtype=float)
    decay = np.exp(-4.0 * (m * np.pi) ** 2 * alpha * t / L**2)
    series = np.cos(2.0 * np.pi * np.multiply.outer(x, m) / L) @ (decay / (m * np.pi) ** 2)
    return (2.0 * g * t / (rho * c * L) + g / (k * L) * (x - 0.5 * L) ** 2
            - g * L / (12.0 * k) - g * L / k * series)


def rectangle_all_sides(points, t, k, rho, c, g, size, n_modes=400):
    """u(x, y, t) of the rectangle [0, a] x [0, b] with flux g into all four sides."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    a, b = size
    return (slab_both_ends(p[:, 0], t, k, rho, c, g, a, n_modes)
            + slab_both_ends(p[:, 1], t, k, rho, c, g, b, n_modes))
