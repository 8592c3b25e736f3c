"""A moving source's lattice cell averages from per-step erf tables (`cfcore.source_batch`).

The sides of a lattice's cells lie on a few grid lines l_{a,k} per axis (`LatticeCells.lines`),
so per step one erf at each line near the centre c,

    E_a[k] = erf((l_{a,k} - c_a) / r_s),

serves every cell: a cell inside the support and at most FINE r_s wide takes the product

    int_C g dx = prod_a sqrt(pi) r_s / 2 (E_a[hi_a] - E_a[lo_a])

and a cut cell the Gauss-Legendre rule of `cfcore.cell_kernels` with its sides' erf read
from the table. Both are the numbers of `cell_kernels.cell_2d` and `cell_3d` bitwise (the
same arguments to the same libm calls); what goes is the work around them: 4 erf a cell
inside the disc (449 of the 559 cells a step on the 2D 1e5 plate, measured), 2 a cut cell,
numpy's sort of the 8 breakpoints (285 ns, measured; an insertion sort here) and the nodes
of a cell whose nearest point lies beyond the support (the rule gives 0.0 there: every chord
misses the cell by more than the round-off of its ends, which the margin OUT_MARGIN keeps).
"""

from __future__ import annotations

import math

import numpy as np

from cfcore.cell_kernels import FINE, _chord_ends
from cfcore.cell_sampling import _WQ, _XI, NODES
from cfcore.lattice_reach import SLACK, _box
from cfcore.source_kernels import _emit
from cfcore.step_kernels import njit

_SQRT_PI = math.sqrt(math.pi)
# a cell whose nearest point is beyond (1 + OUT_MARGIN) r_s^2 (squared) of the centre: every
# chord misses it by ~1e-10 r_s, far above the ~1e-16 of the ends' round-off, so the rule's
# 0.0 is exact there and the cell takes 0.0 without its nodes
OUT_MARGIN = 1e-9


@njit(cache=True, nogil=True)
def _sorted8(b0, b1, b2, b3, b4, b5, b6, b7):  # pragma: no cover
    """The 8 values sorted: an optimal network of 19 compare-exchanges (checked on every
    0-1 input, tests/cfcore/test_cell_tables.py), on scalars, not an array."""
    b0, b2 = (b2, b0) if b2 < b0 else (b0, b2)
    b1, b3 = (b3, b1) if b3 < b1 else (b1, b3)
    b4, b6 = (b6, b4) if b6 < b4 else (b4, b6)
    b5, b7 = (b7, b5) if b7 < b5 else (b5, b7)
    b0, b4 = (b4, b0) if b4 < b0 else (b0, b4)
    b1, b5 = (b5, b1) if b5 < b1 else (b1, b5)
    b2, b6 = (b6, b2) if b6 < b2 else (b2, b6)
    b3, b7 = (b7, b3) if b7 < b3 else (b3, b7)
    b0, b1 = (b1, b0) if b1 < b0 else (b0, b1)
    b2, b3 = (b3, b2) if b3 < b2 else (b2, b3)
    b4, b5 = (b5, b4) if b5 < b4 else (b4, b5)
    b6, b7 = (b7, b6) if b7 < b6 else (b6, b7)
    b2, b4 = (b4, b2) if b4 < b2 else (b2, b4)
    b3, b5 = (b5, b3) if b5 < b3 else (b3, b5)
    b1, b4 = (b4, b1) if b4 < b1 else (b1, b4)
    b3, b6 = (b6, b3) if b6 < b3 else (b3, b6)
    b1, b2 = (b2, b1) if b2 < b1 else (b1, b2)
    b3, b4 = (b4, b3) if b4 < b3 else (b3, b4)
    b5, b6 = (b6, b5) if b6 < b5 else (b5, b6)
    return b0, b1, b2, b3, b4, b5, b6, b7


@njit(cache=True, nogil=True)
def _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, p, q):  # pragma: no cover
    """The rule's NODES points on the piece [p, q] of a cut cell (0.0 for an empty one)."""
    half = 0.5 * (q - p)
    if not half > 0.0:
        return 0.0
    mid = 0.5 * (q + p)
    acc = 0.0
    for n in range(NODES):
        y = mid + half * _XI[n]
        acc += _chord_ends(uniform, R, R, cx, (y - cy) ** 2, x0, x1, e_lo, e_hi) \
            * _WQ[n] * half
    return acc


@njit(cache=True, nogil=True)
def _cut_2d(uniform, R, cx, cy, x0, x1, ylo, yhi, e_lo, e_hi):  # pragma: no cover
    """`cell_kernels.cell_2d` past its `_inside` test, the sides' erf given."""
    d0 = math.sqrt(max(R * R - (x0 - cx) ** 2, 0.0))
    d1 = math.sqrt(max(R * R - (x1 - cx) ** 2, 0.0))
    b = _sorted8(ylo, yhi, min(max(cy - R, ylo), yhi), min(max(cy + R, ylo), yhi),
                 min(max(cy - d0, ylo), yhi), min(max(cy + d0, ylo), yhi),
                 min(max(cy - d1, ylo), yhi), min(max(cy + d1, ylo), yhi))
    total = 0.0
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[0], b[1])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[1], b[2])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[2], b[3])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[3], b[4])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[4], b[5])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[5], b[6])
    total += _piece(uniform, R, cx, cy, x0, x1, e_lo, e_hi, b[6], b[7])
    return total


@njit(cache=True, nogil=True, inline="always")
def _row_nodes(uniform, r, cy, cz, y0, y1, z0, z1, half, ex, slot):  # pragma: no cover
    """At each node (a, b) of the (y, z) rule of a row of cells along x: half[slot, k] the
    chord's half length sqrt(r^2 - rho^2) (-1.0 beyond the support) and ex[slot, k] its
    exp(-rho^2 / r^2), k = a NODES + b (`cell_kernels.cell_3d`'s numbers)."""
    my, hy = 0.5 * (y1 + y0), 0.5 * (y1 - y0)
    mz, hz = 0.5 * (z1 + z0), 0.5 * (z1 - z0)
    for a in range(NODES):
        dy = (my + hy * _XI[a] - cy) ** 2
        for b in range(NODES):
            rho2 = dy + (mz + hz * _XI[b] - cz) ** 2
            k = a * NODES + b
            if rho2 < r * r:
                half[slot, k] = math.sqrt(max(r * r - rho2, 0.0))
                ex[slot, k] = 1.0 if uniform else math.exp(-rho2 / (r * r))
            else:
                half[slot, k] = -1.0


@njit(cache=True, nogil=True, inline="always")
def _cut_row(uniform, r, cx, x0, x1, y0, y1, z0, z1, half, ex, slot, e_lo,
             e_hi):  # pragma: no cover
    """`cell_kernels.cell_3d` past its `_inside` test from its row's nodes (`_row_nodes`):
    the same chord ends, erf and sums in the same order."""
    hy, hz = 0.5 * (y1 - y0), 0.5 * (z1 - z0)
    total = 0.0
    for a in range(NODES):
        for b in range(NODES):
            s = half[slot, a * NODES + b]
            if not s >= 0.0:
                continue
            lo, hi = max(x0, cx - s), min(x1, cx + s)
            if not hi > lo:
                continue
            if uniform:
                chord = hi - lo
            else:
                eb = e_hi if hi == x1 else math.erf((hi - cx) / r)
                ea = e_lo if lo == x0 else math.erf((lo - cx) / r)
                chord = 0.5 * _SQRT_PI * r * ex[slot, a * NODES + b] * (eb - ea)
            total += chord * (_WQ[a] * _WQ[b] * (hy * hz))
    return total


@njit(cache=True, nogil=True)
def _fill(uniform, r, cen, lines, kmin, kmax, tab):  # pragma: no cover
    """tab[a, k] = erf((lines[a, k] - cen[a]) / r) for k in kmin[a] .. kmax[a]."""
    if uniform:
        return
    for a in range(lines.shape[0]):
        for k in range(kmin[a], kmax[a] + 1):
            tab[a, k] = math.erf((lines[a, k] - cen[a]) / r)


@njit(cache=True, nogil=True)
def _product(uniform, r, x0, x1, e0, e1):  # pragma: no cover
    """One axis's factor of `cell_kernels._inside`: the width, or the erf difference."""
    if uniform:
        return x1 - x0
    return 0.5 * _SQRT_PI * r * (e1 - e0)


@njit(cache=True, nogil=True)
def _far(x0, x1, c):  # pragma: no cover
    """(farthest, nearest) squared distance from c to a point of [x0, x1]."""
    near = min(max(c, x0), x1) - c
    return max(abs(x0 - c), abs(x1 - c)) ** 2, near * near


@njit(cache=True, nogil=True)
def _mean_2d(uniform, r, cx, cy, x0, x1, y0, y1, e0, e1, f0, f1):  # pragma: no cover
    """`source_kernels._cell` of the cell [x0, x1] x [y0, y1], its sides' erf e0, e1 (x)
    and f0, f1 (y) from the tables."""
    size = 1.0
    size *= x1 - x0
    size *= y1 - y0
    fx, nx = _far(x0, x1, cx)
    fy, ny = _far(y0, y1, cy)
    if not y1 - y0 > FINE * r and 0.0 + fx + fy < r * r:  # `cell_kernels._inside`
        total = 1.0
        total *= _product(uniform, r, x0, x1, e0, e1)
        total *= _product(uniform, r, y0, y1, f0, f1)
        return total / size
    if nx + ny > (1.0 + OUT_MARGIN) * r * r:
        return 0.0
    return _cut_2d(uniform, r, cx, cy, x0, x1, y0, y1, e0, e1) / size


@njit(cache=True, nogil=True, inline="always")
def _mean_3d(uniform, r, cx, cy, cz, x0, x1, y0, y1, z0, z1, e0, e1, f0, f1, g0, g1, half,
             ex, key, slot):  # pragma: no cover
    """`_mean_2d` of the cell [x0, x1] x [y0, y1] x [z0, z1] (z's sides' erf g0, g1); a cut
    cell's nodes from its row's slot of (half, ex), filled by the row's first cut cell
    (key[slot]: the centre's y, z and the row's sides they were filled for)."""
    size = 1.0
    size *= x1 - x0
    size *= y1 - y0
    size *= z1 - z0
    fx, nx = _far(x0, x1, cx)
    fy, ny = _far(y0, y1, cy)
    fz, nz = _far(z0, z1, cz)
    if not (y1 - y0 > FINE * r or z1 - z0 > FINE * r) and 0.0 + fx + fy + fz < r * r:
        total = 1.0
        total *= _product(uniform, r, x0, x1, e0, e1)
        total *= _product(uniform, r, y0, y1, f0, f1)
        total *= _product(uniform, r, z0, z1, g0, g1)
        return total / size
    if nx + ny + nz > (1.0 + OUT_MARGIN) * r * r:
        return 0.0
    if not (key[slot, 0] == cy and key[slot, 1] == cz and key[slot, 2] == y0
            and key[slot, 3] == y1 and key[slot, 4] == z0 and key[slot, 5] == z1):
        _row_nodes(uniform, r, cy, cz, y0, y1, z0, z1, half, ex, slot)
        key[slot, 0], key[slot, 1], key[slot, 2] = cy, cz, y0
        key[slot, 3], key[slot, 4], key[slot, 5] = y1, z0, z1
    return _cut_row(uniform, r, cx, x0, x1, y0, y1, z0, z1, half, ex, slot, e0, e1) / size


@njit(cache=True, nogil=True)
def _boxes(c, reach, axes, counts):  # pragma: no cover
    """Each centre's index box (blo, bhi (m, d)), their union g0 .. g1 and the largest."""
    m, d = c.shape
    blo, bhi = np.empty((m, d), np.int64), np.empty((m, d), np.int64)
    g0, g1 = np.full(d, counts.max()), np.zeros(d, np.int64)
    size = 1
    for j in range(m):
        _box(c[j], reach * (1.0 + SLACK), axes, counts, blo[j], bhi[j])  # a superset
        box = 1
        for a in range(d):
            box *= max(bhi[j, a] - blo[j, a], 0)
            g0[a], g1[a] = min(g0[a], blo[j, a]), max(g1[a], bhi[j, a])
        size = max(size, box)
    return blo, bhi, g0, g1, size


@njit(cache=True, nogil=True)
def _select(cen, reach2, pts, counts, index, ilo, ihi, blo, bhi, g0, nz, sel, slot, kmin,
            kmax):  # pragma: no cover
    """The points of the box blo .. bhi within reach of cen into sel (in C order), their 3D
    slots, the lines kmin .. kmax their cells span; their count."""
    d = cen.shape[0]
    count = 0
    kmin[:] = 1 << 62  # above any line index: an empty range when no point is within
    kmax[:] = -1
    depth = bhi[2] - blo[2] if d == 3 else 1
    for ix in range(blo[0], bhi[0]):
        for iy in range(blo[1], bhi[1]):
            row = ix * counts[1] + iy
            for iz in range(depth):
                i = index[row * counts[2] + blo[2] + iz] if d == 3 else index[row]
                r2 = 0.0
                for a in range(d):
                    r2 += (pts[i, a] - cen[a]) ** 2
                if not r2 <= reach2:
                    continue
                sel[count] = i
                if d == 3:
                    slot[count] = (iy - g0[1]) * nz + blo[2] + iz - g0[2]
                count += 1
                for a in range(d):
                    kmin[a] = min(kmin[a], ilo[i, a])
                    kmax[a] = max(kmax[a], ihi[i, a])
    return count


@njit(cache=True, nogil=True)
def lattice_rows(uniform, radius, reach, pts, axes, counts, index, c, lo, hi, lines, ilo, ihi,
                 weights, target, renormalise, scale, rows, out, empty, E_idx, E_val,
                 E_cnt):  # pragma: no cover
    """`source_kernels.group_rows` of kind CELL on a lattice (module doc): per step the
    points within reach from the grid's index box around the centre (`lattice_reach`, in C
    order: the points' order), the erf tables over the lines their cells span, the means."""
    m, d = c.shape
    blo, bhi, g0, g1, size = _boxes(c, reach, axes, counts)
    gw, sel, slot = np.empty(size), np.empty(size, np.int64), np.zeros(size, np.int64)
    tab = np.empty(lines.shape)
    kmin, kmax = np.empty(d, np.int64), np.empty(d, np.int64)
    # 3D: one slot of nodes per row of cells along x (a grid line in y and in z)
    nz = max(g1[d - 1] - g0[d - 1], 0)
    slots = max(g1[1] - g0[1], 0) * nz if d == 3 else 0
    half, ex = np.empty((slots, NODES * NODES)), np.empty((slots, NODES * NODES))
    key = np.full((slots, 6), np.nan)
    for j in range(m):
        cen = c[j]
        count = _select(cen, reach * reach, pts, counts, index, ilo, ihi, blo[j], bhi[j], g0,
                        nz, sel, slot, kmin, kmax)
        _fill(uniform, radius, cen, lines, kmin, kmax, tab)
        total = 0.0
        for t in range(count):
            i = sel[t]
            if d == 2:
                g = _mean_2d(uniform, radius, cen[0], cen[1], lo[i, 0], hi[i, 0], lo[i, 1],
                             hi[i, 1], tab[0, ilo[i, 0]], tab[0, ihi[i, 0]],
                             tab[1, ilo[i, 1]], tab[1, ihi[i, 1]])
            else:
                g = _mean_3d(uniform, radius, cen[0], cen[1], cen[2], lo[i, 0], hi[i, 0],
                             lo[i, 1], hi[i, 1], lo[i, 2], hi[i, 2], tab[0, ilo[i, 0]],
                             tab[0, ihi[i, 0]], tab[1, ilo[i, 1]], tab[1, ihi[i, 1]],
                             tab[2, ilo[i, 2]], tab[2, ihi[i, 2]], half, ex, key, slot[t])
            val = g * weights[i]
            gw[t] = val
            total += val
        empty[j] = renormalise and not total > 0.0
        if not empty[j]:
            _emit(j, rows[j], count, total, gw, sel, target, renormalise, scale, out, E_idx,
                  E_val, E_cnt)
