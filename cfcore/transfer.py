"""Field transfer between point sets that interpolates: phi(y_i) = sum_j W_ij phi(x_j).

Each target row is built by the first rule that applies:

1. a target within `tol` of a source point takes that point's value (the identity on equal
   sets, injection from a fine lattice onto a coarse one that is its subset);
2. 1D: piecewise linear between the two neighbouring sources;
3. nD: linear on the source's simplices, phi(y) = sum_v lambda_v(y) phi(x_v) with the
   barycentric coordinates lambda of the containing simplex (given `simplices`, e.g. an
   FE mesh, where this is its P1 basis; else scipy's Delaunay triangulation);
4. outside every simplex (beyond the ends of a 1D set, or between two coarse boundary
   points of a curved boundary): a linear least-squares fit on the nearest 2d + 2 sources.
   Exact for linear fields but not interpolating; it is only used there.

Rules 1-3 reproduce the source values at source points and linear fields exactly; the
moving-least-squares fit this replaces changed a field mapped onto its own points by 5.5 %
(disc-source-fourier, resolution 40).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import Delaunay, cKDTree

from cfcore import csr

COINCIDE = 1e-9  # relative to the source's bounding-box diagonal
BARY_EPS = 1e-10


def _as_points(a) -> np.ndarray:
    a = np.asarray(a, dtype=float)
    return a[:, None] if a.ndim == 1 else a


def coincident(source: np.ndarray, target: np.ndarray, tol: float | None = None):
    """(index into source or -1, per target) for targets within tol of a source point."""
    source, target = _as_points(source), _as_points(target)
    if tol is None:
        tol = COINCIDE * max(float(np.ptp(source, axis=0).max(initial=0.0)), 1e-300)
    dist, idx = cKDTree(source).query(target, k=1)
    return np.where(dist <= tol, idx, -1)


def barycentric(source: np.ndarray, simplices: np.ndarray, cells: np.ndarray,
                target: np.ndarray) -> np.ndarray:
    """(n, d + 1) barycentric coordinates of each target in its simplex `cells[i]`.

    Degenerate simplices (zero volume) get NaN coordinates, so no target is placed in them.
    """
    vert = source[simplices[cells]]  # (n, d+1, d)
    J = np.moveaxis(vert[:, 1:] - vert[:, :1], 1, 2)  # (n, d, d): columns x_v - x_0
    size = np.abs(J).max(axis=(1, 2)) + 1e-300
    ok = np.abs(np.linalg.det(J)) > 1e-12 * size ** J.shape[1]
    J[~ok] = np.eye(J.shape[1])
    lam = np.linalg.solve(J, (target - vert[:, 0])[..., None])[..., 0]
    lam[~ok] = np.nan
    return np.concatenate([1.0 - lam.sum(axis=1, keepdims=True), lam], axis=1)


def locate(source: np.ndarray, simplices: np.ndarray, target: np.ndarray,
           candidates: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """(cell or -1, barycentric coordinates) of each target among the given simplices,
    searching the `candidates` simplices with the nearest centroids."""
    source, target = _as_points(source), _as_points(target)
    simplices = np.asarray(simplices, dtype=np.int64)
    n, d = len(target), source.shape[1]
    cell = np.full(n, -1, dtype=np.int64)
    lam = np.zeros((n, d + 1))
    if n == 0 or len(simplices) == 0:
        return cell, lam
    k = min(candidates, len(simplices))
    _, near = cKDTree(source[simplices].mean(axis=1)).query(target, k=k)
    near = near.reshape(n, k)
    for j in range(k):
        todo = np.flatnonzero(cell < 0)
        if todo.size == 0:
            break
        c = near[todo, j]
        b = barycentric(source, simplices, c, target[todo])
        ok = b.min(axis=1) >= -BARY_EPS  # False for NaN (degenerate simplices)
        cell[todo[ok]], lam[todo[ok]] = c[ok], b[ok]
    return cell, lam


def _linear_fit_rows(source: np.ndarray, target: np.ndarray):
    """Rows of an unweighted linear least-squares fit on the 2d + 2 nearest sources."""
    d = source.shape[1]
    k = min(len(source), 2 * d + 2)
    _, idx = cKDTree(source).query(target, k=k)
    idx = idx.reshape(len(target), k)
    rel = source[idx] - target[:, None, :]
    scale = np.abs(rel).max(axis=(1, 2), keepdims=True) + 1e-300
    basis = np.concatenate([np.ones((len(target), k, 1)), rel / scale], axis=2)
    coef = np.linalg.pinv(basis)[:, 0, :]  # the constant term's functional
    return idx, coef


def _linear_1d(x: np.ndarray, y: np.ndarray):
    """(indices, weights) of piecewise-linear interpolation in a 1D set; -1 outside."""
    order = np.argsort(x)
    xs = x[order]
    j = np.clip(np.searchsorted(xs, y) - 1, 0, len(xs) - 2)
    inside = (y >= xs[0]) & (y <= xs[-1])
    w = (y - xs[j]) / (xs[j + 1] - xs[j])
    idx = np.stack([order[j], order[j + 1]], axis=1)
    wts = np.stack([1.0 - w, w], axis=1)
    idx[~inside] = -1
    return idx, wts


def transfer_matrix(source, target, simplices=None, tol: float | None = None) -> sp.csr_matrix:
    """(n_target, n_source) interpolating transfer (rules 1-4 of the module docstring)."""
    source, target = _as_points(source), _as_points(target)
    n_s, d = source.shape
    target = target[:, :d]
    n_t = len(target)
    if n_t == 0 or n_s == 0:  # no probes: one object, not scipy's checked empty matrix
        return csr.wrap(np.zeros(0), np.zeros(0, np.int64), np.zeros(n_t + 1, np.int64),
                        (n_t, n_s))
    rows, cols, vals = [], [], []

    def add(r, c, v):
        rows.append(np.broadcast_to(np.asarray(r)[:, None], np.shape(c)).ravel())
        cols.append(np.ravel(c))
        vals.append(np.ravel(v))

    hit = coincident(source, target, tol)
    same = np.flatnonzero(hit >= 0)
    add(same, hit[same, None], np.ones((len(same), 1)))
    rest = np.flatnonzero(hit < 0)
    if rest.size and n_s >= d + 1:
        if d == 1:
            idx, wts = _linear_1d(source[:, 0], target[rest, 0])
            ok = idx[:, 0] >= 0
        else:
            # Delaunay.find_simplex took 5 s for one point on a 51 x 51 lattice (degenerate
            # co-circular input): the centroid search of `locate` is used for both
            simplices = Delaunay(source).simplices if simplices is None else simplices
            simplices = np.asarray(simplices, dtype=np.int64)
            cell, lam = locate(source, simplices, target[rest])
            again = np.flatnonzero(cell < 0)  # stretched cells: a wider candidate search
            if again.size:
                cell[again], lam[again] = locate(source, simplices, target[rest[again]], 96)
            ok = cell >= 0
            idx, wts = simplices[np.maximum(cell, 0)], lam
        add(rest[ok], idx[ok], wts[ok])
        rest = rest[~ok]
    if rest.size:
        idx, coef = _linear_fit_rows(source, target[rest])
        add(rest, idx, coef)
    W = sp.coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n_t, n_s))
    return W.tocsr()
