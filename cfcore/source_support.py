"""The part of a source's profile inside the body: P_body = P int_D g(x - c) dx / int g.

A source's `power` P is its power in free space (`cfcore.sources.shape_integral`); the body D
receives only the share of its profile g that lies inside D. A gaussian centred on a straight
insulated edge delivers P/2, not P. The share is computed from the geometry alone, never from
the points that discretise it:

    1D interval, 2D rectangle, 3D box, gaussian: products of erf differences (separable);
    rectangle, disc, annulus, other shapes:     int dx int_{y in D, |x - c| <= reach} g dy,
                                                the inner integral in closed form (erf or a
                                                length), the outer one by adaptive quadrature;
                                                on a rectangle in x = c_x + r sin(theta), by
                                                Gauss-Legendre between the angles where the
                                                chord meets an edge (`_rectangle_integral`).

gmsh geometry files have no analytic outline here: `inside_share` returns None for them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.integrate import quad
from scipy.special import erf

from cfcore.scene import Domain

SQRT_PI = math.sqrt(math.pi)


def _gauss_1d(a: float, b: float, c: float, r: float) -> float:
    """int_a^b exp(-(x - c)^2 / r^2) dx."""
    if b <= a:
        return 0.0
    return 0.5 * SQRT_PI * r * float(erf((b - c) / r) - erf((a - c) / r))


def _segment(shape: str, a: float, b: float, c: float, r: float, half: float) -> float:
    """int over [a, b] of the profile along a line at squared offset d^2 (half-chord `half`
    of the source disc on that line, inf for a gaussian); the exp(-d^2/r^2) factor apart."""
    lo, hi = max(a, c - half), min(b, c + half)
    if hi <= lo:
        return 0.0
    if shape == "uniform":
        return hi - lo
    return _gauss_1d(lo, hi, c, r)


def _y_intervals(domain: Domain, x: float) -> list[tuple[float, float]]:
    """The body's section at abscissa x: a list of [y0, y1] intervals."""
    if domain.shape == "rectangle":
        return [(0.0, float(domain.size[1]))] if 0.0 <= x <= domain.size[0] else []
    R2 = domain.radius**2 - x * x
    if R2 <= 0.0:
        return []
    Y = math.sqrt(R2)
    if domain.shape == "disc" or abs(x) >= domain.inner_radius:
        return [(-Y, Y)]
    y_in = math.sqrt(domain.inner_radius**2 - x * x)
    return [(-Y, -y_in), (y_in, Y)]


def _x_range(domain: Domain) -> tuple[float, float, list[float]]:
    if domain.shape == "rectangle":
        return 0.0, float(domain.size[0]), []
    ri = domain.inner_radius if domain.shape == "annulus" else 0.0
    return -domain.radius, domain.radius, [-ri, ri] if ri > 0 else []


def _planar_integral(shape: str, radius: float, centre: Sequence[float] | np.ndarray,
                     domain: Domain) -> float:
    """int_D g over a planar domain by sections x = const (per unit thickness)."""
    cx, cy = float(centre[0]), float(centre[1])
    reach = radius if shape != "gaussian" else 9.0 * radius  # e^-81: below round-off
    x0, x1, kinks = _x_range(domain)
    lo, hi = max(x0, cx - reach), min(x1, cx + reach)
    if hi <= lo:
        return 0.0

    def section(x: float) -> float:
        dx2 = (x - cx) ** 2
        if shape == "gaussian":
            half, factor = math.inf, math.exp(-dx2 / radius**2)
        else:
            if dx2 >= radius**2:
                return 0.0
            half = math.sqrt(radius**2 - dx2)
            factor = 1.0 if shape == "uniform" else math.exp(-dx2 / radius**2)
        return factor * sum(_segment(shape, a, b, cy, radius, half)
                            for a, b in _y_intervals(domain, x))

    points = sorted({p for p in kinks + [cx - radius, cx + radius, cx] if lo < p < hi})
    value, _ = quad(section, lo, hi, points=points or None, limit=400,
                    epsabs=1e-15 * radius**2, epsrel=1e-12)
    return float(value)


_XI, _WQ = np.polynomial.legendre.leggauss(24)


def _rectangle_integral(shape: str, radius: float, cx: float, cy: float, width: float,
                        height: float) -> float:
    """int over [0, W] x [0, H] of a hard-edged profile of radius r (uniform or truncated
    gaussian), in x = c_x + r sin(theta): the chord's half-length r cos(theta) is smooth in
    theta, and breaking at the angles where the chord reaches y = 0 or y = H leaves analytic
    pieces, each integrated by 24-point Gauss-Legendre (the adaptive quadrature of
    `_planar_integral` took 0.4-2 ms a call near an edge, against ~30 us; their values agree
    to 1e-13, `tests/cfcore/test_source_support.py`)."""
    r = radius
    lo, hi = max(0.0, cx - r), min(width, cx + r)
    if hi <= lo:
        return 0.0
    t_lo, t_hi = math.asin(max(-1.0, (lo - cx) / r)), math.asin(min(1.0, (hi - cx) / r))
    cuts = {t_lo, t_hi}
    for d in (abs(cy), abs(height - cy)):  # a chord end meets y = 0 or y = H
        if 0.0 < d < r:
            a = math.acos(d / r)
            cuts.update(t for t in (-a, a) if t_lo < t < t_hi)
    edges = np.array(sorted(cuts))
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * (edges[1:] - edges[:-1])
    theta = (mid[:, None] + half[:, None] * _XI).ravel()
    chord = r * np.cos(theta)
    y0, y1 = np.maximum(0.0, cy - chord), np.minimum(height, cy + chord)
    if shape == "uniform":
        section = np.maximum(y1 - y0, 0.0)
    else:
        dx2 = (r * np.sin(theta)) ** 2
        section = np.where(y1 > y0, np.exp(-dx2 / r**2) * 0.5 * SQRT_PI * r
                           * (erf((y1 - cy) / r) - erf((y0 - cy) / r)), 0.0)
    weights = (half[:, None] * _WQ).ravel()
    return float(np.sum(weights * section * chord))


def inside_integral(shape: str, radius: float, centre: Sequence[float] | np.ndarray,
                    domain: Domain) -> float | None:
    """int_D g(x - c) dx (per unit thickness in 2D); None where D has no analytic outline."""
    r = float(radius)
    c = np.asarray(centre, dtype=float)
    if domain.shape in ("interval", "box") or (domain.shape == "rectangle"
                                              and shape == "gaussian"):
        if shape != "gaussian" and domain.shape == "box":
            return None
        size = domain.size
        if shape == "gaussian":
            return float(np.prod([_gauss_1d(0.0, float(L), float(c[k]), r)
                                  for k, L in enumerate(size)]))
        return _segment(shape, 0.0, float(size[0]), float(c[0]), r, r)
    if domain.shape == "rectangle" and shape in ("uniform", "truncated-gaussian"):
        return _rectangle_integral(shape, r, float(c[0]), float(c[1]), *map(float, domain.size))
    if domain.shape in ("rectangle", "disc", "annulus"):
        return _planar_integral(shape, r, c, domain)
    return None


def _support_inside(shape: str, radius: float, c: np.ndarray, domain: Domain) -> bool:
    """True when the profile's support (9 r for a gaussian, e^-81 beyond) lies in the body."""
    rho = 9.0 * radius if shape == "gaussian" else radius
    if domain.shape in ("interval", "rectangle", "box"):
        size = np.asarray(domain.size, dtype=float)[: len(c)]
        return bool(len(size) == len(c) and np.all(c - rho >= 0.0) and np.all(c + rho <= size))
    if domain.shape in ("disc", "annulus"):
        r_c = math.hypot(*c[:2])
        inner = domain.inner_radius if domain.shape == "annulus" else 0.0
        return r_c + rho <= domain.radius and (inner <= 0.0 or r_c - rho >= inner)
    return False


def inside_share(shape: str, radius: float, centre: Sequence[float] | np.ndarray,
                 domain: Domain | None) -> float | None:
    """The share int_D g / int g of a source's free-space power the body receives."""
    from cfcore.sources import shape_integral

    if domain is None:
        return None
    if _support_inside(shape, float(radius), np.asarray(centre, dtype=float), domain):
        # the whole profile lies in the body: the quadrature gave 1 to 1e-15 at 1 ms a step
        # (a moving truncated gaussian on the 1e4-point plate, half its step; measured)
        return 1.0
    inside = inside_integral(shape, radius, centre, domain)
    if inside is None:
        return None
    return min(1.0, inside / shape_integral(shape, radius, domain.dim))
