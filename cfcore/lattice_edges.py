"""A lattice's edges and the values of the flux blocks on them (`cfcore.lattice_flux`).

The pairwise fluxes of a rectangle or box lattice are the edges of its stencil, numbered
axis by axis, each axis's edges in the lattice order of their lower point lo (the upper one
hi = lo + s_a: `edges`). `per_edge` and `stiffness` read D = K_Tq, G = K_qT and K_TT as two
values an edge (None when an entry is off its edge), `classes` groups equal values by their
place at the walls (first, inner or last along each axis), and `runs_of` cuts the edges (or
points) into runs of one class with consecutive lo and hi: the loops of the kernels.
"""

from __future__ import annotations

import numpy as np


def edges(shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of every edge of a lattice, in the canonical order."""
    idx = np.arange(int(np.prod(shape))).reshape(shape)
    lo, hi = [], []
    for a in range(len(shape)):
        cut = [slice(None)] * len(shape)
        cut[a] = slice(0, -1)
        lo.append(idx[tuple(cut)].ravel())
        cut[a] = slice(1, None)
        hi.append(idx[tuple(cut)].ravel())
    return np.concatenate(lo), np.concatenate(hi)


def per_edge(parts, rows_are_edges: bool, lo, hi):
    """(value at lo, value at hi) of every edge from CSR parts of G (rows: edges) or D
    (rows: points), None when an entry is off its edge's two points. Entries summed."""
    ptr, idx, val = parts
    counts: np.ndarray = np.diff(np.asarray(ptr, dtype=np.int64))
    rows = np.repeat(np.arange(len(counts)), counts)
    cols = np.asarray(idx, dtype=np.int64)
    e, point = (rows, cols) if rows_are_edges else (cols, rows)
    at_lo, at_hi = point == lo[e], point == hi[e]
    if np.any(~(at_lo | at_hi) & (val != 0.0)):
        return None
    n_e = len(lo)
    return (np.bincount(e[at_lo], val[at_lo], minlength=n_e),
            np.bincount(e[at_hi], val[at_hi], minlength=n_e))


def stiffness(parts, lo, hi, n_T: int):
    """(K[lo, hi], K[hi, lo], diagonal) of K_TT per edge, None when an entry is neither on
    the diagonal nor on an edge; () when K_TT holds no nonzero entry (Cattaneo)."""
    ptr, idx, val = parts
    counts: np.ndarray = np.diff(np.asarray(ptr, dtype=np.int64))
    rows = np.repeat(np.arange(n_T), counts)
    cols = np.asarray(idx, dtype=np.int64)
    keep = val != 0.0
    rows, cols, val = rows[keep], cols[keep], val[keep]
    if not len(val):
        return ()
    key = np.minimum(rows, cols) * n_T + np.maximum(rows, cols)
    edge_key = lo * n_T + hi
    order = np.argsort(edge_key)
    where = np.searchsorted(edge_key[order], key)
    where = np.minimum(where, len(order) - 1)
    on_edge = edge_key[order][where] == key
    diag = rows == cols
    if np.any(~(on_edge | diag)):
        return None
    e = order[where]
    up = on_edge & ~diag & (rows < cols)
    dn = on_edge & ~diag & (rows > cols)
    n_e = len(lo)
    return (np.bincount(e[up], val[up], minlength=n_e),
            np.bincount(e[dn], val[dn], minlength=n_e),
            np.bincount(rows[diag], val[diag], minlength=n_T))


def runs_of(cls: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """(first, lo, hi, length, class) of the runs of consecutive items of one class whose
    lo and hi are consecutive too (the kernels' loops: unit strides, the class's values
    in registers). On a lattice of one material ~3 runs a line."""
    n = len(cls)
    cut = np.ones(n, dtype=bool)
    cut[1:] = (cls[1:] != cls[:-1]) | (lo[1:] != lo[:-1] + 1) | (hi[1:] != hi[:-1] + 1)
    first = np.flatnonzero(cut)
    length = np.diff(np.append(first, n))
    return np.ascontiguousarray(np.stack([first, lo[first], hi[first], length, cls[first]],
                                         axis=1), dtype=np.int64)


def _flags(c: np.ndarray, m: int) -> np.ndarray:
    """0 at the first of m positions, 2 at the last, 1 between."""
    return np.where(c == 0, 0, np.where(c == m - 1, 2, 1))


def point_keys(shape: tuple[int, ...]) -> np.ndarray:
    """A point's place on the lattice: first, inner or last along each axis (3^d keys)."""
    grids = np.indices(shape).reshape(len(shape), -1)
    return sum(_flags(c, m) * 3 ** a for a, (c, m) in enumerate(zip(grids, shape)))


def edge_keys(shape: tuple[int, ...]) -> np.ndarray:
    """`point_keys` of every edge's lo on its axis's edge grid, and the axis (d 3^d keys),
    in the canonical edge order (`edges`)."""
    d = len(shape)
    keys = []
    for a in range(d):
        grid = list(shape)
        grid[a] -= 1
        keys.append(point_keys(tuple(grid)) + a * 3 ** d)
    return np.concatenate(keys)


def classes(values: np.ndarray, keys: np.ndarray):
    """(class of each row, table of the classes' rows) when the rows of `values` with one
    key are all equal (bitwise: the same products as from the rows), else None. On a
    lattice of one material the values of a flux, a point, depend only on its place at
    the walls: 5 edge and 2 point values from a few tables instead of 0.8 MB of arrays a
    step (at 3e4 unknowns the step's arrays passed the 2 MB cache of a core, and the solve
    between the passes then took 200 against 140 us alone, measured)."""
    lookup = np.full(int(keys.max(initial=0)) + 1, -1, dtype=np.int64)
    used = np.flatnonzero(np.bincount(keys) > 0)
    lookup[used] = np.arange(len(used))
    cls = lookup[keys]
    first = np.zeros(len(used), dtype=np.int64)
    first[cls[::-1]] = np.arange(len(keys))[::-1]
    table = np.ascontiguousarray(values[first])
    if not np.array_equal(table[cls], values):
        return None
    # places with equal values in one class: longer runs (597 -> 299 on the 100^2 plate)
    table, same = np.unique(table, axis=0, return_inverse=True)
    return same.reshape(-1)[cls], np.ascontiguousarray(table)
