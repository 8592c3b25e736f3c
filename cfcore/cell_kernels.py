"""The cell averages of `cfcore.cell_sampling` compiled: one loop over cells, no temporaries.

Same quadrature as the numpy version, cell by cell: in 2D the breakpoints of the chord's
ends (the cell's sides y = lo, hi, the tangents y = c_y +- r_s and the circle's crossings of
x = lo, hi), sorted, and NODES Gauss-Legendre points on each piece of nonzero width; in 3D
the tensor rule of NODES^2 points over (y, z). Along x each row is the exact integral

    int_a^b exp(-(x - c_x)^2 / r^2) dx = sqrt(pi) r / 2 (erf((b - c_x) / r) - erf((a - c_x) / r)).

A cell inside the support and at most FINE r wide takes the exact product of such erf
differences, which the rule equals to round-off. numpy spent ~40 array operations on a few
thousand nodes per call, 60% of a moving source's evaluation on the 1e4-particle plate
(measured); libm's erf here and scipy's there differ in the last bit, so the two agree to
round-off (tests/cfcore/test_cell_sampling.py).
"""

from __future__ import annotations

import math

import numpy as np

from cfcore.step_kernels import njit

_SQRT_PI = math.sqrt(math.pi)
# a cell inside the support is integrated exactly (products of erf differences) when it is
# at most FINE r wide across x: there the 8-point rule along y (z) equals the exact integral
# to 1e-15 (measured: 9e-16 at 0.25 r, 4e-16 at 0.5 r, 9e-15 at r), so both agree to round-off
FINE = 0.5


@njit(cache=True, nogil=True)
def _chord_ends(uniform, r, reach, cx, rho2, lo, hi, e_lo, e_hi):  # pragma: no cover
    """int over x in [lo, hi] of g at transverse offset^2 rho2 (`cell_sampling._row`), with
    e_lo, e_hi = erf((lo - cx) / r), erf((hi - cx) / r) of `_side_erfs`: a chord ending
    beyond a cell side takes that side's value, the same number bitwise, instead of an erf
    per node and end."""
    s = math.sqrt(max(reach * reach - rho2, 0.0))
    a, b = max(lo, cx - s), min(hi, cx + s)
    if not (b > a and rho2 < reach * reach):
        return 0.0
    if uniform:
        return b - a
    eb = e_hi if b == hi else math.erf((b - cx) / r)
    ea = e_lo if a == lo else math.erf((a - cx) / r)
    return 0.5 * _SQRT_PI * r * math.exp(-rho2 / (r * r)) * (eb - ea)


@njit(cache=True, nogil=True)
def _side_erfs(uniform, r, cx, lo, hi):  # pragma: no cover
    """(erf((lo - cx) / r), erf((hi - cx) / r)), zeros for the uniform disc (unused)."""
    if uniform:
        return 0.0, 0.0
    return math.erf((lo - cx) / r), math.erf((hi - cx) / r)


@njit(cache=True, nogil=True)
def _inside(uniform, r, c, lo, hi, i):  # pragma: no cover
    """The exact integral over cell i when the circle (sphere) of radius r centred at c (d,)
    holds the whole cell and the cell is at most FINE r wide across x, else -1.0 (use the
    quadrature)."""
    d2 = 0.0
    for a in range(lo.shape[1]):
        d2 += max(abs(lo[i, a] - c[a]), abs(hi[i, a] - c[a])) ** 2
        if a > 0 and hi[i, a] - lo[i, a] > FINE * r:
            return -1.0
    if not d2 < r * r:
        return -1.0
    total = 1.0
    for a in range(lo.shape[1]):
        if uniform:
            total *= hi[i, a] - lo[i, a]
        else:
            total *= 0.5 * _SQRT_PI * r * (math.erf((hi[i, a] - c[a]) / r)
                                           - math.erf((lo[i, a] - c[a]) / r))
    return total


@njit(cache=True, nogil=True)
def pieces_2d(uniform, radius, c, lo, hi, xi, wq, out):  # pragma: no cover
    """out[i] = int over cell i of g (c: (N, 2) one centre per cell)."""
    bp = np.empty(8)
    for i in range(lo.shape[0]):
        out[i] = cell_2d(uniform, radius, c[i], lo, hi, i, xi, wq, bp)


@njit(cache=True, nogil=True)
def cell_2d(uniform, radius, cen, lo, hi, i, xi, wq, bp):  # pragma: no cover
    """int over cell i of g centred at cen (2,) (bp: 8 floats of work)."""
    exact = _inside(uniform, radius, cen, lo, hi, i)
    if exact >= 0.0:
        return exact
    R = radius
    cx, cy = cen[0], cen[1]
    ylo, yhi = lo[i, 1], hi[i, 1]
    bp[0], bp[1], bp[2], bp[3] = ylo, yhi, cy - R, cy + R
    for e in range(2):
        side = lo[i, 0] if e == 0 else hi[i, 0]
        dy = math.sqrt(max(R * R - (side - cx) ** 2, 0.0))
        bp[4 + 2 * e], bp[5 + 2 * e] = cy - dy, cy + dy
    for k in range(8):
        bp[k] = min(max(bp[k], ylo), yhi)
    bp.sort()
    total = 0.0
    e_lo, e_hi = _side_erfs(uniform, radius, cx, lo[i, 0], hi[i, 0])
    for k in range(7):
        half = 0.5 * (bp[k + 1] - bp[k])
        if not half > 0.0:
            continue
        mid = 0.5 * (bp[k + 1] + bp[k])
        acc = 0.0
        for n in range(xi.shape[0]):
            y = mid + half * xi[n]
            acc += _chord_ends(uniform, radius, R, cx, (y - cy) ** 2, lo[i, 0], hi[i, 0],
                               e_lo, e_hi) * wq[n] * half
        total += acc
    return total


@njit(cache=True, nogil=True)
def tensor_3d(uniform, radius, c, lo, hi, xi, wq, out):  # pragma: no cover
    """out[i] = int over cell i of g by the tensor rule in (y, z) (c: (N, 3))."""
    for i in range(lo.shape[0]):
        out[i] = cell_3d(uniform, radius, c[i], lo, hi, i, xi, wq)


@njit(cache=True, nogil=True)
def cell_3d(uniform, radius, cen, lo, hi, i, xi, wq):  # pragma: no cover
    """int over cell i of g centred at cen (3,) by the tensor rule in (y, z)."""
    exact = _inside(uniform, radius, cen, lo, hi, i)
    if exact >= 0.0:
        return exact
    my, hy = 0.5 * (hi[i, 1] + lo[i, 1]), 0.5 * (hi[i, 1] - lo[i, 1])
    mz, hz = 0.5 * (hi[i, 2] + lo[i, 2]), 0.5 * (hi[i, 2] - lo[i, 2])
    total = 0.0
    e_lo, e_hi = _side_erfs(uniform, radius, cen[0], lo[i, 0], hi[i, 0])
    for a in range(xi.shape[0]):
        dy = (my + hy * xi[a] - cen[1]) ** 2
        for b in range(xi.shape[0]):
            rho2 = dy + (mz + hz * xi[b] - cen[2]) ** 2
            total += (_chord_ends(uniform, radius, radius, cen[0], rho2, lo[i, 0], hi[i, 0],
                                  e_lo, e_hi) * (wq[a] * wq[b] * (hy * hz)))
    return total
