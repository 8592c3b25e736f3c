"""A moving source's candidate points on a lattice: index boxes instead of KD-tree queries.

`cfcore.source_batch` groups the consecutive centres c_j of a chunk that stay within SPAN
reach of the group's first, the anchor a, and takes as the group's candidates the points x_i
with

    |x_i - a| <= reach + max_j |c_j - a|,

a superset of the points within reach of every centre of the group (the rows test each pair
themselves). On a lattice (the points' coordinates a tensor grid, each node once) the grid
gives them by per-axis index ranges: no tree query (36 us for 2228 points at 1e5, measured)
and no list of Python ints turned into an array (34 us more). Where the point indices grow
along the grid in C order the candidates come out sorted, as the tree's sorted ones;
elsewhere `grid` returns None and the tree serves.
"""

from __future__ import annotations

import numpy as np

from cfcore.step_kernels import njit

# the ball test keeps points within (1 + SLACK) of the radius: a superset of the tree's set
# whatever the rounding of the distances at the boundary
SLACK = 1e-12


def grid(points: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """(axes (d, n_max) padded with +inf, counts (d,), index (prod counts,) the point at each
    grid node in C order) when the points are a full tensor lattice whose indices grow in C
    order, else None."""
    n, d = points.shape
    axes, pos = [], np.empty((n, d), dtype=np.int64)
    for a in range(d):
        x, inv = np.unique(points[:, a], return_inverse=True)
        axes.append(x)
        pos[:, a] = inv.ravel()
    counts = np.array([len(x) for x in axes], dtype=np.int64)
    if int(np.prod(counts)) != n:
        return None
    flat = np.ravel_multi_index(tuple(pos.T), tuple(counts))
    index = np.full(n, -1, dtype=np.int64)
    index[flat] = np.arange(n)
    if np.any(index < 0) or np.any(np.diff(index) <= 0):
        return None
    padded = np.full((d, int(counts.max())), np.inf)
    for a, x in enumerate(axes):
        padded[a, :len(x)] = x
    return padded, counts, index


@njit(cache=True, nogil=True)
def groups(c, reach, span, pts, axes, counts, index):  # pragma: no cover
    """(bounds (g + 1,), cand (total,), starts (g + 1,)): group k holds the centres
    bounds[k] .. bounds[k + 1] and the candidates cand[starts[k]:starts[k + 1]] (module
    doc; span: the groups' largest distance from their anchor)."""
    m, d = c.shape
    bounds = np.empty(m + 1, np.int64)
    radii = np.empty(m)
    g, j = 0, 0
    while j < m:
        far = 0.0
        end = j + 1
        while end < m:
            d2 = 0.0
            for a in range(d):
                d2 += (c[end, a] - c[j, a]) ** 2
            if d2 > span * span:
                break
            far = max(far, d2)
            end += 1
        bounds[g] = j
        radii[g] = reach + np.sqrt(far)
        g += 1
        j = end
    bounds[g] = m
    lo = np.empty(d, np.int64)
    hi = np.empty(d, np.int64)
    size = 0
    for k in range(g):  # the boxes' sizes bound the candidates
        _box(c[bounds[k]], radii[k], axes, counts, lo, hi)
        box = 1
        for a in range(d):
            box *= max(hi[a] - lo[a], 0)
        size += box
    cand = np.empty(size, np.int64)
    starts = np.empty(g + 1, np.int64)
    count = 0
    for k in range(g):
        starts[k] = count
        anchor, r = c[bounds[k]], radii[k]
        _box(anchor, r, axes, counts, lo, hi)
        count = _ball(anchor, r * r * (1.0 + SLACK), pts, counts, index, lo, hi, cand, count)
    starts[g] = count
    return bounds[:g + 1], cand[:count], starts


@njit(cache=True, nogil=True)
def _box(anchor, r, axes, counts, lo, hi):  # pragma: no cover
    """lo[a] .. hi[a] - 1: the grid lines of axis a within [anchor_a - r, anchor_a + r]."""
    for a in range(anchor.shape[0]):
        x = axes[a, :counts[a]]
        lo[a] = np.searchsorted(x, anchor[a] - r, side="left")
        hi[a] = np.searchsorted(x, anchor[a] + r, side="right")


@njit(cache=True, nogil=True)
def _ball(anchor, r2, pts, counts, index, lo, hi, cand, count):  # pragma: no cover
    """Append the points of the box lo .. hi within sqrt(r2) of the anchor, in C order."""
    d = anchor.shape[0]
    nz = hi[2] - lo[2] if d == 3 else 1
    for ix in range(lo[0], hi[0]):
        for iy in range(lo[1], hi[1]):
            row = ix * counts[1] + iy
            for iz in range(nz):
                i = index[row * counts[2] + lo[2] + iz] if d == 3 else index[row]
                d2 = 0.0
                for a in range(d):
                    d2 += (pts[i, a] - anchor[a]) ** 2
                if d2 <= r2:
                    cand[count] = i
                    count += 1
    return count


@njit(cache=True, nogil=True)
def box_cap(c, r, axes, counts):  # pragma: no cover
    """The most grid nodes in the index box of radius r around one of the centres c (at
    least 1): a bound on the points within r of a centre."""
    d = c.shape[1]
    lo, hi = np.empty(d, np.int64), np.empty(d, np.int64)
    size = 1
    for j in range(c.shape[0]):
        _box(c[j], r, axes, counts, lo, hi)
        box = 1
        for a in range(d):
            box *= max(hi[a] - lo[a], 0)
        size = max(size, box)
    return size
