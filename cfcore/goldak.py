"""Goldak double-ellipsoid weld source (Goldak, Chakravarti & Bibby 1984), per unit power.

In the source's frame, xi along the direction of travel, eta across it and zeta the depth
below the centre (into the body, -z in a box whose top face carries the source):

    q(xi, eta, zeta) = 6 sqrt(3) f P / (a b c pi sqrt(pi)) exp(-3 xi^2/c^2 - 3 eta^2/a^2
                                                              - 3 zeta^2/b^2),   zeta >= 0,

with c = c_f, f = f_front ahead of the centre (xi >= 0) and c = c_r, f = f_rear behind it,
f_front + f_rear = 2, and q = 0 above the centre (zeta < 0). Each quarter ellipsoid then
carries f P / 2, so the half space zeta >= 0 receives P: for a source centred on a face all
of its profile lies in the body. The default fractions f_front = 2 c_f / (c_f + c_r),
f_rear = 2 c_r / (c_f + c_r) make q continuous at xi = 0 (f / c is the same on both sides).

The direction of travel is the horizontal part of the current leg's velocity, +x while the
source is at rest. `profile` returns q / P [1/m^3]; `cfcore.sources.SourceEvaluator`
renormalises its sampled values so the discrete integral is the stated power.
"""

from __future__ import annotations

import math

import numpy as np

from cfcore.scene import SceneError, Source

GOLDAK = "goldak"
REACH = 4.0  # semi-axes / sqrt(3) per axis: e^-16 of the peak, as the gaussian's 4 r_s
_NORM = 6.0 * math.sqrt(3.0) / (math.pi * math.sqrt(math.pi))


def fractions(s: Source) -> tuple[float, float]:
    """(f_front, f_rear): the stated pair, else the continuous one 2 c_f/(c_f + c_r), ..."""
    if s.fractions:
        return float(s.fractions[0]), float(s.fractions[1])
    total = s.front + s.rear
    return 2.0 * s.front / total, 2.0 * s.rear / total


def check(s: Source, key: str) -> None:
    """One-line SceneError for a Goldak source with a bad parameter (`key` names it)."""
    for name in ("width", "depth", "front", "rear"):
        v = getattr(s, name)
        if not v > 0.0:
            raise SceneError(f"{key}.{name} must be > 0 for a goldak source, got {v:g}")
    if s.fractions:
        if len(s.fractions) != 2:
            raise SceneError(f"{key}.fractions must be [f_front, f_rear], got "
                             f"{len(s.fractions)} number(s)")
        ff, fr = s.fractions
        if ff < 0.0 or fr < 0.0 or abs(ff + fr - 2.0) > 1e-9:
            raise SceneError(f"{key}.fractions must be >= 0 with f_front + f_rear = 2, got "
                             f"[{ff:g}, {fr:g}]")
    if len(s.position) != 3:
        raise SceneError(f"{key}: a goldak source needs a 3D domain (box), got "
                         f"{len(s.position)}D")


def reach(s: Source) -> float:
    """Radius of the ball holding the evaluated part of the profile."""
    return REACH * max(s.width, s.depth, s.front, s.rear) / math.sqrt(3.0)


def direction(s: Source, t: float) -> np.ndarray:
    """Unit direction of travel at t: the current leg's horizontal velocity, +x at rest."""
    v = np.zeros(3)
    vel = s.velocity_at(t)
    v[: min(2, vel.size)] = vel[:2]
    n = float(np.linalg.norm(v))
    return v / n if n > 0.0 else np.array([1.0, 0.0, 0.0])


def profile(s: Source, points: np.ndarray, centre: np.ndarray, t: float) -> np.ndarray:
    """q / P [1/m^3] at points (N, 3) for the source centred at `centre`, moving at t."""
    e = direction(s, t)
    rel = np.asarray(points, dtype=float) - np.asarray(centre, dtype=float)[:3]
    xi = rel @ e
    eta = rel @ np.array([-e[1], e[0], 0.0])
    zeta = -rel[:, 2]
    ff, fr = fractions(s)
    front = xi >= 0.0
    c = np.where(front, s.front, s.rear)
    f = np.where(front, ff, fr)
    q = (_NORM * f / (s.width * s.depth * c)
         * np.exp(-3.0 * (xi / c) ** 2 - 3.0 * (eta / s.width) ** 2
                  - 3.0 * (zeta / s.depth) ** 2))
    return np.where(zeta >= 0.0, q, 0.0)


def _half_gauss(lo: float, hi: float, length: float) -> float:
    """int_lo^hi exp(-3 u^2 / length^2) du."""
    s = math.sqrt(3.0) / length
    return 0.5 * math.sqrt(math.pi) / s * (math.erf(s * hi) - math.erf(s * lo))


def box_share(s: Source, centre, size, t: float = 0.0) -> float:
    """int_box q / P for travel along +-x or +-y (the in-body share, 1 for a centred face).

    A rotated source in a box is not separable; it raises ValueError there.
    """
    e = direction(s, t)
    axis = int(np.argmax(np.abs(e)))
    if abs(abs(e[axis]) - 1.0) > 1e-12:
        raise ValueError("box_share needs travel along a box axis")
    c = np.asarray(centre, dtype=float)
    L = np.asarray(size, dtype=float)
    lo, hi = -c, L - c  # box in coordinates relative to the centre
    sign = float(np.sign(e[axis]))
    a_lo, a_hi = sorted((sign * lo[axis], sign * hi[axis]))  # along xi
    ff, fr = fractions(s)
    along = (ff / s.front * _half_gauss(max(a_lo, 0.0), max(a_hi, 0.0), s.front)
             + fr / s.rear * _half_gauss(min(a_lo, 0.0), min(a_hi, 0.0), s.rear))
    other = 1 - axis
    across = _half_gauss(lo[other], hi[other], s.width) / s.width
    z_lo, z_hi = max(-hi[2], 0.0), max(-lo[2], 0.0)  # zeta = -(z - c_z) >= 0
    down = _half_gauss(z_lo, z_hi, s.depth) / s.depth
    return float(_NORM * along * across * down)


__all__ = ["GOLDAK", "box_share", "check", "direction", "fractions", "profile", "reach"]
