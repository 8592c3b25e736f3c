"""cfcore.source_support on a rectangle: hard-edged profiles cut by its edges, against exact
segment areas (uniform disc) and an independent mpmath quadrature (truncated gaussian)."""

import math

import mpmath
import pytest

from cfcore.scene import Domain
from cfcore.source_support import inside_share
from cfcore.sources import shape_integral

RECT = Domain("rectangle", (0.05, 0.03))
R = 0.004


@pytest.mark.parametrize("centre,want", [
    ((0.0, 0.015), 0.5),
    ((0.0, 0.0), 0.25),
    ((0.05, 0.03), 0.25),
    ((0.001, 0.015), None),  # one edge at d = 1 mm: the disc less its segment
    ((0.02, 0.029), None),
    ((0.02, 0.0315), None),  # centre outside, 1.5 mm beyond the edge: the segment alone
])
def test_uniform_disc_share_is_the_exact_area(centre, want):
    cx, cy = centre
    if want is None:
        d = min(cx, cy, 0.05 - cx, 0.03 - cy)
        dd = abs(d)
        segment = R * R * math.acos(dd / R) - dd * math.sqrt(R * R - dd * dd)
        area = segment if d < 0 else math.pi * R * R - segment
        want = area / (math.pi * R * R)
    got = inside_share("uniform", R, centre, RECT)
    assert abs(got - want) < 1e-13, f"{centre}: {got!r} vs exact {want!r}"


def _mp_truncated(cx, cy, W, H, r):
    """int over the rectangle of exp(-rho^2/r^2) on rho < r, by mpmath on sections in x
    split at every kink (the chord meets y = 0 or y = H, the edges)."""
    mpmath.mp.dps = 30

    def section(x):
        h2 = r * r - (x - cx) ** 2
        if h2 <= 0:
            return mpmath.mpf(0)
        h = mpmath.sqrt(h2)
        y0, y1 = max(mpmath.mpf(0), cy - h), min(mpmath.mpf(H), cy + h)
        if y1 <= y0:
            return mpmath.mpf(0)
        g = mpmath.sqrt(mpmath.pi) * r / 2 * (mpmath.erf((y1 - cy) / r)
                                              - mpmath.erf((y0 - cy) / r))
        return mpmath.exp(-((x - cx) ** 2) / r**2) * g

    lo, hi = max(0.0, cx - r), min(W, cx + r)
    pts = {lo, hi}
    for d in (abs(cy), abs(H - cy)):
        if d < r:
            s = math.sqrt(r * r - d * d)
            pts.update(p for p in (cx - s, cx + s) if lo < p < hi)
    return float(mpmath.quad(section, sorted(pts)))


@pytest.mark.parametrize("centre", [(0.001, 0.015), (0.0012, 0.0007), (0.049, 0.0315),
                                    (0.02, -0.002), (0.03, 0.0299)])
def test_truncated_gaussian_share_matches_mpmath(centre):
    want = _mp_truncated(*centre, 0.05, 0.03, R) / shape_integral("truncated-gaussian", R, 2)
    got = inside_share("truncated-gaussian", R, centre, RECT)
    assert abs(got - want) < 1e-13, f"{centre}: {got!r} vs mpmath {want!r}"
