"""Moving Gaussian source on a Fourier plate: Green's function time quadrature and Rosenthal.

Plate of thickness d, source S = P/(pi r_s^2 d) exp(-|x - p(t)|^2/r_s^2) [W/m^3] moving along
a piecewise-linear path p(t). The 2D heat kernel convolved with the Gaussian is Gaussian
(variances r_s^2/2 + 2 alpha (t - t') add), so (Carslaw & Jaeger 10.7; Nguyen et al. 1999)

    T - T0 = int_0^t P(t')/(pi rho c d w) exp(-|x - p(t')|^2/w) dt',  w = r_s^2 + 4 alpha (t - t'),
           = 1/(4 pi k d) int P exp(-|x - p(t')|^2/w) d(ln w),

a bounded 1D integral in l = ln w, done by composite Gauss-Legendre on panels split at path
corners and power switches, with at most `dl` in l and a source travel of at most
`travel` sqrt(w) per panel. An adiabatic rectangle [0, a] x [0, b] is the mirror-image sum,
which factorises per axis (the part of the Gaussian outside the plate is folded back in):

    exp(-R^2/w) -> prod_axes sum_m [e^{-(x - p - 2ma)^2/w} + e^{-(x + p - 2ma)^2/w}].

Rosenthal (1946) thin plate, source Q moving at speed v, quasi-steady (point source):

    T - T0 = Q/(2 pi k d) exp(-v xi/(2 alpha)) K0(v r/(2 alpha)),

xi the distance ahead of the source along its motion, r the distance to it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import k0e


@dataclass(frozen=True)
class PiecewiseLinearPath:
    """Source centre p(t): linear between (times[i], points[i]), at rest outside them."""

    times: np.ndarray
    points: np.ndarray

    def __post_init__(self):
        t = np.asarray(self.times, dtype=float)
        p = np.atleast_2d(np.asarray(self.points, dtype=float))
        if t.ndim != 1 or p.shape[0] != t.size or np.any(np.diff(t) <= 0.0):
            raise ValueError("path needs increasing times and one point per time")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "points", p)

    @classmethod
    def from_legs(cls, start, legs):
        """From a start point and legs with `.until` and `.velocity` (cfcore.scene.Leg)."""
        start = np.asarray(start, dtype=float)
        times, points = [0.0], [start]
        for leg in legs:
            span = leg.until - times[-1]
            points.append(points[-1] + span * np.asarray(leg.velocity[: start.size], float))
            times.append(float(leg.until))
        if len(times) == 1:
            times.append(1.0)
            points.append(start)
        return cls(np.array(times), np.array(points))

    @classmethod
    def straight(cls, start, velocity, t_end):
        """Constant velocity from `start` at t = 0 until t_end."""
        start = np.asarray(start, dtype=float)
        return cls(np.array([0.0, t_end]), np.array([start, start + t_end * np.asarray(velocity)]))

    def position(self, t):
        """p(t) for an array of times: shape (n, dim)."""
        t = np.asarray(t, dtype=float)
        return np.stack([np.interp(t, self.times, col) for col in self.points.T], axis=-1)

    @property
    def max_speed(self):
        """Largest speed along the path [m/s]."""
        v = np.diff(self.points, axis=0) / np.diff(self.times)[:, None]
        return float(np.max(np.linalg.norm(v, axis=1)))


def _panels(t, alpha, r_s, breaks, speed, dl, travel):
    """Panel edges in t' on [0, t], stepping back from t' = t (where w is smallest)."""
    stops = sorted({float(b) for b in breaks if 0.0 < b < t})
    edges = [t]
    while edges[-1] > 0.0:
        tp = edges[-1]
        w = r_s**2 + 4.0 * alpha * (t - tp)
        step = w * np.expm1(dl) / (4.0 * alpha)  # l = ln w grows by at most dl
        if speed > 0.0:
            step = min(step, travel * np.sqrt(w) / speed)
        nxt = max(tp - step, 0.0)
        below = [s for s in stops if nxt < s < tp]
        edges.append(max(below) if below else nxt)
    return np.array(edges[::-1])


def _axis_images(x, p, w, length, tol):
    """sum_m [e^{-(x - p - 2m a)^2/w} + e^{-(x + p - 2m a)^2/w}] (or e^{-(x-p)^2/w}).

    x (n, 1) points, p and w (1, m) per quadrature node. An image is evaluated only at the
    nodes where it comes within sqrt(-ln(tol) w) of [0, a] (elsewhere it is below tol).
    """
    if length is None:
        return np.exp(-((x - p) ** 2) / w)
    cut = -np.log(tol)
    reach = np.sqrt(cut * np.max(w))
    m_max = int(np.ceil((reach + length) / (2.0 * length))) + 1
    out = np.zeros((x.shape[0], p.shape[1]))
    for m in range(-m_max, m_max + 1):
        for centre in (p + 2 * m * length, -p + 2 * m * length):
            # distance from the image centre to the plate interval [0, a]
            gap = np.maximum(np.maximum(-centre, centre - length), 0.0)
            cols = np.flatnonzero(gap[0] ** 2 < cut * w[0])
            if cols.size:
                out[:, cols] += np.exp(-((x - centre[:, cols]) ** 2) / w[:, cols])
    return out


def moving_gaussian(
    points,
    t,
    k,
    rho,
    c,
    d,
    power,
    r_s,
    path,
    on=(0.0, np.inf),
    T0=0.0,
    plate=None,
    order=16,
    dl=0.25,
    travel=0.25,
    tol=1e-10,
    chunk=2048,
):
    """Temperature T(points, t) of a moving Gaussian source on a plate (Fourier).

    points (N, 2); path a PiecewiseLinearPath; power P [W] while on[0] <= t' <= on[1];
    plate None (infinite) or (a, b): adiabatic rectangle [0, a] x [0, b] by mirror images
    (terms below `tol` dropped). Returns T (N,).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    alpha = k / (rho * c)
    t_end = min(float(t), on[1])
    t_start = max(0.0, on[0])
    T = np.full(pts.shape[0], float(T0))
    if t_end <= t_start:
        return T
    breaks = [*path.times, t_start, t_end]
    edges = _panels(float(t), alpha, r_s, breaks, path.max_speed, dl, travel)
    edges = edges[(edges >= t_start) & (edges <= t_end)]
    edges = np.unique(np.r_[t_start, edges, t_end])
    xi, wi = np.polynomial.legendre.leggauss(order)
    # quadrature in l = ln w on each panel (w decreasing in t')
    l_lo = np.log(r_s**2 + 4.0 * alpha * (t - edges[1:]))
    l_hi = np.log(r_s**2 + 4.0 * alpha * (t - edges[:-1]))
    half = 0.5 * (l_hi - l_lo)
    ln_w = (0.5 * (l_hi + l_lo))[:, None] + half[:, None] * xi[None, :]
    weights = (half[:, None] * wi[None, :]).ravel()
    w = np.exp(ln_w).ravel()
    tp = t - (w - r_s**2) / (4.0 * alpha)
    centre = path.position(tp)
    lengths = (None, None) if plate is None else tuple(float(v) for v in plate)
    for start in range(0, pts.shape[0], chunk):
        p = pts[start : start + chunk]
        g = np.ones((p.shape[0], w.size))
        for axis in range(2):
            g *= _axis_images(
                p[:, axis : axis + 1], centre[None, :, axis], w[None, :], lengths[axis], tol
            )
        T[start : start + chunk] += power / (4.0 * np.pi * k * d) * (g @ weights)
    return T


def rosenthal(points, source, velocity, k, rho, c, d, Q, T0=0.0):
    """Rosenthal thin plate: T - T0 = Q/(2 pi k d) exp(-v xi/(2 alpha)) K0(v r/(2 alpha)).

    points (N, 2), source the current centre, velocity its velocity vector (nonzero).
    Evaluated as k0e(z) exp(-v (r + xi)/(2 alpha)) (no overflow ahead or behind).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    vel = np.asarray(velocity, dtype=float)
    v = float(np.linalg.norm(vel))
    if v <= 0.0:
        raise ValueError("Rosenthal needs a moving source")
    alpha = k / (rho * c)
    rel = pts - np.asarray(source, dtype=float)
    r = np.linalg.norm(rel, axis=1)
    xi = rel @ (vel / v)
    z = v * r / (2.0 * alpha)
    return T0 + Q / (2.0 * np.pi * k * d) * k0e(z) * np.exp(-v * (r + xi) / (2.0 * alpha))
