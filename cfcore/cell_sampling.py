"""Cell averages of hard-edged source profiles: g_i = int_{C_i} g(x - c) dx / |C_i|.

The truncated Gaussian of thesis eq. (156), g = exp(-r^2 / r_s^2) for r < r_s and 0 beyond,
and the uniform disc, g = 1 for r < r_s, jump at r = r_s. Sampled at the particles
(g(x_i - c), what the thesis does), the jump puts an O(h) error on the O(r_s / h) particles
whose cell the edge cuts, and the MPS space order against the exact solution falls to 1.41
(square-pulsed-fourier) and 0.72 (disc-source-fourier). Averaged over the cells of a
lattice (C_i = [x_i - h/2, x_i + h/2]^d clipped to the box, the cells of the trapezoid
volumes of `mps.particles`), each row is integrated exactly along x:

    int_a^b exp(-(x - c_x)^2 / r^2) dx = sqrt(pi) r / 2 (erf((b - c_x) / r) - erf((a - c_x) / r))

over the chord [a, b] = [c_x - s, c_x + s] clipped to the cell, s = sqrt(r_s^2 - rho^2) with
rho the transverse offset. In 2D the chord's ends are smooth in y between the breakpoints
where the circle meets the cell's sides x = lo, x = hi or is tangent (y = c_y +- r_s): the
y-integral is Gauss-Legendre (NODES points) on each piece between them. In 3D the (y, z)
integral is a tensor Gauss-Legendre rule of NODES^2 points over the cell (a fixed sub-cell
quadrature). 1D is exact.

On a 2D node cloud the cell of node i is its median-dual cell (in each triangle the part
where lambda_i is the largest barycentric coordinate, |K| / 3: the lumped volumes of
`mps.cloud`), cut into two triangles per corner; a triangle the circle r = r_s may cut is
split in four, DEPTH times at most, and every leaf takes the edge-midpoint rule (exact for
quadratics). A leaf still cut at the last level errs by at most its area, 4^-DEPTH of its
triangle's.

`LatticeCells` and `DualCells` give the mean over the cells of a set of points and the pad,
the distance a cell reaches beyond its point (`cfcore.sources.SourceEvaluator(cells=...)`).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.special import erf

from cfcore.step_kernels import AVAILABLE

HARD_EDGED = ("truncated-gaussian", "uniform")
NODES = 8  # Gauss-Legendre points per piece (2D) or per transverse axis (3D)
DEPTH = 7  # halvings of a cut dual triangle on a cloud (leaves 1/128 of its size)
_XI, _WQ = np.polynomial.legendre.leggauss(NODES)
COMPILED = AVAILABLE  # the compiled cell loops of `cfcore.cell_kernels` (numba present)


def lattice_cells(points: np.ndarray, spacing: tuple[float, ...], lower: np.ndarray,
                  upper: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi), each (N, d): the lattice cells [x_i - h/2, x_i + h/2] clipped to the box."""
    half = 0.5 * np.asarray(spacing, dtype=float)
    return (np.maximum(points - half, lower), np.minimum(points + half, upper))


def _row(shape: str, radius: float, reach: float, cx: float | np.ndarray, rho2: np.ndarray,
         lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """int over x in [lo, hi] of g at transverse offset^2 rho2 (arrays broadcast)."""
    s = np.sqrt(np.maximum(reach**2 - rho2, 0.0))
    a, b = np.maximum(lo, cx - s), np.minimum(hi, cx + s)
    inside = (b > a) & (rho2 < reach**2)
    if shape == "uniform":
        return np.where(inside, b - a, 0.0)
    r = radius
    val = (0.5 * math.sqrt(math.pi) * r * np.exp(-rho2 / r**2)
           * (erf((b - cx) / r) - erf((a - cx) / r)))
    return np.where(inside, val, 0.0)


def _per_cell(c: np.ndarray) -> np.ndarray | float:
    """A centre coordinate broadcast against (N, pieces, nodes): one per cell, or a scalar."""
    return float(c) if np.ndim(c) == 0 else np.reshape(c, (-1, 1, 1))


def _pieces_2d(shape, radius, centre, lo, hi) -> np.ndarray:
    cx, cy = centre[..., 0], centre[..., 1]  # scalars, or one per cell (N,)
    R = radius
    zero = np.zeros(lo.shape[0])
    cands = [lo[:, 1], hi[:, 1], cy - R + zero, cy + R + zero]
    for side in (lo[:, 0], hi[:, 0]):
        dy = np.sqrt(np.maximum(R**2 - (side - cx) ** 2, 0.0))
        cands += [cy - dy, cy + dy]
    bp = np.sort(np.clip(np.stack(cands, axis=1), lo[:, 1:2], hi[:, 1:2]), axis=1)
    mid, half = 0.5 * (bp[:, 1:] + bp[:, :-1]), 0.5 * (bp[:, 1:] - bp[:, :-1])  # (N, 7)
    # the pieces of nonzero width only: a cell the circle does not cut has one of its 7, and
    # the empty ones were 80% of a moving source's evaluation (2D square path, measured)
    cell, piece = np.nonzero(half > 0.0)
    h = half[cell, piece]
    y = mid[cell, piece][:, None] + h[:, None] * _XI  # (pieces, NODES)
    f = _row(shape, radius, R, _per_piece(cx, cell), (y - _per_piece(cy, cell)) ** 2,
             lo[cell, 0, None], hi[cell, 0, None])
    return np.bincount(cell, np.sum(f * _WQ * h[:, None], axis=1), minlength=lo.shape[0])


def _per_piece(c, cell: np.ndarray):
    """A centre coordinate against (pieces, NODES): a scalar, or the cell's (one per cell)."""
    return float(c) if np.ndim(c) == 0 else c[cell][:, None]


def _tensor_3d(shape, radius, centre, lo, hi) -> np.ndarray:
    cx = _per_cell(centre[..., 0])
    mid, half = 0.5 * (hi[:, 1:] + lo[:, 1:]), 0.5 * (hi[:, 1:] - lo[:, 1:])  # (N, 2)
    y = mid[:, 0, None, None] + half[:, 0, None, None] * _XI[:, None]
    z = mid[:, 1, None, None] + half[:, 1, None, None] * _XI[None, :]
    rho2 = (y - _per_cell(centre[..., 1])) ** 2 + (z - _per_cell(centre[..., 2])) ** 2
    f = _row(shape, radius, radius, cx, rho2, lo[:, 0, None, None], hi[:, 0, None, None])
    w = np.outer(_WQ, _WQ) * (half[:, 0] * half[:, 1])[:, None, None]
    return np.sum(f * w, axis=(1, 2))


def cell_average(shape: str, radius: float, centre: np.ndarray, lo: np.ndarray,
                 hi: np.ndarray) -> np.ndarray:
    """g averaged over each cell [lo_i, hi_i] (N,), for the HARD_EDGED shapes of radius r_s
    (centre (d,), or (N, d): one per cell, as a batch of steps of a moving source needs)."""
    lo, hi = np.atleast_2d(lo), np.atleast_2d(hi)
    centre = np.asarray(centre, dtype=float)
    dim = lo.shape[1]
    if dim == 1:
        cx = centre[..., 0]
        total = _row(shape, radius, radius, float(cx) if np.ndim(cx) == 0 else cx,
                     np.zeros(lo.shape[0]), lo[:, 0], hi[:, 0])
    elif COMPILED:  # one loop over the cells (`cfcore.cell_kernels`)
        from cfcore import cell_kernels

        c = np.ascontiguousarray(np.broadcast_to(centre, lo.shape), dtype=float)
        total = np.empty(lo.shape[0])
        kernel = cell_kernels.pieces_2d if dim == 2 else cell_kernels.tensor_3d
        kernel(shape == "uniform", float(radius), c, np.ascontiguousarray(lo, dtype=float),
               np.ascontiguousarray(hi, dtype=float), _XI, _WQ, total)
    elif dim == 2:
        total = _pieces_2d(shape, radius, centre, lo, hi)
    else:
        total = _tensor_3d(shape, radius, centre, lo, hi)
    return total / np.prod(hi - lo, axis=1)


def _profile(shape: str, radius: float, r2: np.ndarray) -> np.ndarray:
    g = np.ones_like(r2) if shape == "uniform" else np.exp(-r2 / radius**2)
    return np.where(r2 < radius**2, g, 0.0)


def triangle_integrals(shape: str, radius: float, centre: np.ndarray, tri: np.ndarray,
                       owner: np.ndarray, n: int, depth: int = DEPTH) -> np.ndarray:
    """sum over the triangles tri (M, 3, 2) of int g, per owner (n,): cut ones refined."""
    out = np.zeros(n)
    c = np.asarray(centre, dtype=float)[:2]
    for level in range(depth + 1):
        mids = 0.5 * (tri + np.roll(tri, -1, axis=1))  # (M, 3, 2) edge midpoints
        dist = np.linalg.norm(tri - c, axis=2)
        diam = np.max(np.linalg.norm(tri - np.roll(tri, -1, axis=1), axis=2), axis=1)
        cut = (dist.min(axis=1) - diam < radius) & (dist.max(axis=1) > radius)
        if level == depth:
            cut[:] = False
        done = ~cut
        e1, e2 = tri[done, 1] - tri[done, 0], tri[done, 2] - tri[done, 0]
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        g = _profile(shape, radius, np.sum((mids[done] - c) ** 2, axis=2)).mean(axis=1)
        out += np.bincount(owner[done], area * g, minlength=n)
        t, m, owner = tri[cut], mids[cut], owner[cut]
        if not owner.size:
            break
        tri = np.concatenate([np.stack([t[:, 0], m[:, 0], m[:, 2]], 1),
                              np.stack([m[:, 0], t[:, 1], m[:, 1]], 1),
                              np.stack([m[:, 2], m[:, 1], t[:, 2]], 1),
                              np.stack([m[:, 0], m[:, 1], m[:, 2]], 1)])
        owner = np.tile(owner, 4)
    return out


class LatticeCells:
    """The clipped lattice cells [lo_i, hi_i] (`lattice_cells`)."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray) -> None:
        """Cells (N, d) each; pad = half the largest diagonal."""
        self.lo, self.hi = lo, hi
        self.pad = 0.5 * float(np.sqrt(np.max(np.sum((hi - lo) ** 2, axis=1))))
        self._lines: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def lines(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(lines (d, L), ilo (N, d), ihi (N, d)): each axis's distinct side coordinates
        (padded with +inf to the longest axis's count) and each cell's sides as indices
        into them, lines[a, ilo[i, a]] == lo[i, a] bitwise (`cfcore.cell_tables`)."""
        if self._lines is None:
            n, d = self.lo.shape
            axes = [np.unique(np.concatenate([self.lo[:, a], self.hi[:, a]])) for a in range(d)]
            lines = np.full((d, max(len(x) for x in axes)), np.inf)
            ilo, ihi = np.empty((n, d), dtype=np.int64), np.empty((n, d), dtype=np.int64)
            for a, x in enumerate(axes):
                lines[a, :len(x)] = x
                ilo[:, a] = np.searchsorted(x, self.lo[:, a])
                ihi[:, a] = np.searchsorted(x, self.hi[:, a])
            self._lines = (lines, ilo, ihi)
        return self._lines

    def mean(self, shape: str, radius: float, centre: np.ndarray,
             idx: np.ndarray) -> np.ndarray:
        """g averaged over the cells of the points idx."""
        return cell_average(shape, radius, centre[: self.lo.shape[1]], self.lo[idx],
                            self.hi[idx])


class DualCells:
    """The median-dual cells of a 2D triangle cloud (points (N, 2), simplices (K, 3))."""

    def __init__(self, points: np.ndarray, simplices: np.ndarray) -> None:
        """Corner triangles (6 per simplex) with their owners, and each cell's area."""
        p = points[simplices]  # (K, 3, 2)
        g = p.mean(axis=1)
        mid = 0.5 * (p + np.roll(p, -1, axis=1))  # mid[:, a] between corners a and a + 1
        tris, owners = [], []
        for a in range(3):
            for m in (mid[:, a], mid[:, a - 1]):
                tris.append(np.stack([p[:, a], m, g], axis=1))
                owners.append(simplices[:, a])
        self.tri, self.owner = np.concatenate(tris), np.concatenate(owners)
        e1, e2 = self.tri[:, 1] - self.tri[:, 0], self.tri[:, 2] - self.tri[:, 0]
        area = 0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])
        self.n = points.shape[0]
        self.area = np.bincount(self.owner, area, minlength=self.n)
        edges = np.linalg.norm(p - np.roll(p, -1, axis=1), axis=2)
        self.pad = float(edges.max())

    def mean(self, shape: str, radius: float, centre: np.ndarray,
             idx: np.ndarray) -> np.ndarray:
        """g averaged over the dual cells of the points idx."""
        keep = np.isin(self.owner, idx)
        total = triangle_integrals(shape, radius, centre, self.tri[keep], self.owner[keep],
                                   self.n)
        return total[idx] / self.area[idx]


__all__ = ["DEPTH", "HARD_EDGED", "NODES", "DualCells", "LatticeCells", "cell_average",
           "lattice_cells", "triangle_integrals"]
