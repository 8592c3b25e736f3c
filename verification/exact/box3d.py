"""Moving anisotropic Gaussian (symmetric Goldak) in an insulated box: images, time quadrature.

Source S = P / (pi^1.5 r_x r_y r_z) exp(-sum_k (x_k - p_k(t))^2 / r_k^2) [W/m^3] on a Fourier
box [0, L_x] x [0, L_y] x [0, L_z] with insulated walls. The 3D heat kernel is the product of
1D kernels, and a Gaussian of variance r_k^2/2 convolved with it stays Gaussian, so
(Carslaw & Jaeger 10.7, per axis)

    T - T0 = int_0^t P(t') / (rho c) prod_k (pi w_k)^(-1/2) S_k(x_k, t') dt',
    w_k = r_k^2 + 4 alpha (t - t'),
    S_k = sum_m [e^{-(x_k - p_k - 2 m L_k)^2 / w_k} + e^{-(x_k + p_k - 2 m L_k)^2 / w_k}],

the mirror images of each axis (the part of the Gaussian outside the box is folded back in:
the body receives P). The t' integral is done by composite Gauss-Legendre in l = ln w with
w = r_min^2 + 4 alpha (t - t') on the panels of `verification.exact.moving`.

A symmetric Goldak source (c_f = c_r = c, f = 1) centred on the top face z = L_z is the
Gaussian with r = (c, a, b) / sqrt(3) centred on the face: its images at p_z = L_z pair up,
doubling the half ellipsoid inside the body to power P, which is what it receives
(`goldak_box`).
"""

from __future__ import annotations

import math

import numpy as np

from verification.exact.moving import PiecewiseLinearPath, _axis_images, _panels


def gaussian_box(points, t, k, rho, c, power, radii, path: PiecewiseLinearPath, size,
                 on=(0.0, np.inf), T0=0.0, order=16, dl=0.25, travel=0.25, tol=1e-12,
                 chunk=4096):
    """T(points, t) of the moving Gaussian with per-axis radii in the insulated box `size`.

    points (N, 3); radii (r_x, r_y, r_z) [m]; path the centre (a PiecewiseLinearPath); power
    P [W] while on[0] <= t' <= on[1]. Returns T (N,).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    r = np.asarray(radii, dtype=float)
    alpha = k / (rho * c)
    t = float(t)
    t_start, t_end = max(0.0, on[0]), min(t, on[1])
    T = np.full(pts.shape[0], float(T0))
    if t_end <= t_start:
        return T
    r_min = float(r.min())
    edges = _panels(t, alpha, r_min, [*path.times, t_start, t_end], path.max_speed, dl, travel)
    edges = np.unique(np.r_[t_start, edges[(edges >= t_start) & (edges <= t_end)], t_end])
    xi, wi = np.polynomial.legendre.leggauss(order)
    l_lo = np.log(r_min**2 + 4.0 * alpha * (t - edges[1:]))
    l_hi = np.log(r_min**2 + 4.0 * alpha * (t - edges[:-1]))
    half = 0.5 * (l_hi - l_lo)
    ln_w = ((0.5 * (l_hi + l_lo))[:, None] + half[:, None] * xi[None, :]).ravel()
    w = np.exp(ln_w)
    s = (w - r_min**2) / (4.0 * alpha)  # t - t'
    # dt' = w dl / (4 alpha); the 1D kernels' (pi w_k)^(-1/2) go into the weights
    wk = r[:, None] ** 2 + 4.0 * alpha * s[None, :]  # (3, n)
    weights = (half[:, None] * wi[None, :]).ravel() * w / (4.0 * alpha)
    weights = weights / np.prod(np.sqrt(math.pi * wk), axis=0) * power / (rho * c)
    centre = path.position(t - s)
    for start in range(0, pts.shape[0], chunk):
        p = pts[start : start + chunk]
        g = np.ones((p.shape[0], w.size))
        for axis in range(3):
            g *= _axis_images(p[:, axis : axis + 1], centre[None, :, axis],
                              wk[axis][None, :], float(size[axis]), tol)
        T[start : start + chunk] += g @ weights
    return T


def goldak_box(points, t, k, rho, c, power, width, depth, length, path, size, **kw):
    """Symmetric Goldak (a = width, b = depth, c_f = c_r = length, f = 1) on the top face."""
    radii = np.array([length, width, depth]) / math.sqrt(3.0)
    return gaussian_box(points, t, k, rho, c, power, radii, path, size, **kw)


def rosenthal_3d(points, source, velocity, k, rho, c, Q, T0=0.0):
    """Rosenthal (1946) point source Q on the surface of a semi-infinite body, quasi-steady:

    T - T0 = Q / (2 pi k R) exp(-v (R + xi) / (2 alpha)),  R = |x - p|, xi ahead along v.
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    vel = np.asarray(velocity, dtype=float)
    v = float(np.linalg.norm(vel))
    alpha = k / (rho * c)
    rel = pts - np.asarray(source, dtype=float)
    R = np.linalg.norm(rel, axis=1)
    xi = rel @ (vel / v) if v > 0.0 else np.zeros(len(R))
    return T0 + Q / (2.0 * math.pi * k * R) * np.exp(-v * (R + xi) / (2.0 * alpha))
