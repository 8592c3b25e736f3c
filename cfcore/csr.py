"""Sparse matrices built straight from their CSR arrays: one scipy object per result.

Every scipy construction (`diags`, a product, a COO conversion, a fancy selection) costs
tens of microseconds of Python whatever its size: on the 51-particle erf bar `diags(1/l) @ B`
took 680 us, a COO-to-CSR constructor 226 us and a CSR constructor from finished arrays
11 us (timeit, loaded 2-core machine), and a set-up made ~50 such objects for a 1 ms march.
The helpers here compute the index arrays with numpy and wrap them once; each result is
canonical CSR (sorted column indices per row, no duplicates), with int32 indices where they
fit (scipy's own choice). Values are the same products and sums as scipy's to round-off.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore.step_kernels import AVAILABLE, njit

INT32_MAX = np.iinfo(np.int32).max
# entries above which `from_entries` hands over to scipy's COO conversion (O(nnz) counting
# sort): numpy's argsort took 0.049 / 1.16 / 17.8 ms against scipy's 0.093 / 0.80 / 10.8 ms
# on the 5N entries of a 2D lattice Laplacian at N = 1e3 / 1e4 / 1e5 (CPU, measured)
SORT_MAX = 8192


def _index_dtype(*bounds: int) -> type:
    return np.int32 if max(bounds, default=0) < INT32_MAX else np.int64


def _plain(data, indices, indptr, shape) -> sp.csr_matrix:
    return sp.csr_matrix((data, indices, indptr), shape=shape, copy=False)


def _direct(data, indices, indptr, shape) -> sp.csr_matrix:
    """The object scipy's constructor makes from finished arrays, without its checks (the
    constructor took 40 us a call, measured at load 16 on 2 cores)."""
    A = sp.csr_matrix.__new__(sp.csr_matrix)
    A.__dict__.update(_shape=shape, maxprint=_MAXPRINT, indices=indices, indptr=indptr,
                      data=data)
    return A


def _probe():
    """`_direct` when it makes what the constructor makes on this scipy, else `_plain`."""
    args = (np.ones(2), np.array([1, 0], np.int32), np.array([0, 1, 2], np.int32), (2, 2))
    ref = _plain(*args)
    fast = _direct(*args)
    same = vars(fast).keys() == vars(ref).keys() and (fast != ref).nnz == 0 and \
        fast.shape == ref.shape and fast.format == "csr"
    return _direct if same else _plain


_MAXPRINT = sp.csr_matrix((1, 1)).maxprint
_make = _probe()


def as_csr(A) -> sp.csr_matrix:
    """A itself when it is canonical CSR already, else `scipy.sparse.csr_matrix(A)` (whose
    constructor and format checks took ~8 us a call on a finished 51-row matrix, measured)."""
    if type(A) is sp.csr_matrix and A.has_canonical_format:
        return A
    return sp.csr_matrix(A)


def wrap(data: np.ndarray, indices: np.ndarray, indptr: np.ndarray,
         shape: tuple[int, int]) -> sp.csr_matrix:
    """A CSR matrix of canonical arrays (sorted, no duplicates: the caller's promise)."""
    dt = _index_dtype(shape[0], shape[1], len(data))
    A = _make(np.ascontiguousarray(data, dtype=float), np.ascontiguousarray(indices, dtype=dt),
              np.ascontiguousarray(indptr, dtype=dt), (int(shape[0]), int(shape[1])))
    A.has_sorted_indices = True
    A.has_canonical_format = True
    return A


def diagonal(d: np.ndarray) -> sp.csr_matrix:
    """diag(d) in CSR; zeros not stored, as `scipy.sparse.diags(d).tocsr()` (a row without
    an entry is what `cfcore.march` reads as an algebraic row)."""
    d = np.asarray(d, dtype=float)
    n = d.size
    if np.count_nonzero(d) == n:  # the usual mass matrix: no index search (2.4x faster at
        ar: np.ndarray = np.arange(n + 1, dtype=_index_dtype(n, n))  # 1e6)
        return wrap(d.copy(), ar[:n], ar, (n, n))
    nonzero = d != 0.0
    keep = np.flatnonzero(nonzero)
    indptr = np.zeros(n + 1, dtype=np.int64)
    indptr[1:] = np.cumsum(nonzero)
    return wrap(d[keep], keep, indptr, (n, n))


def from_entries(rows: np.ndarray, cols: np.ndarray, vals: np.ndarray,
                 shape: tuple[int, int], summed: bool = False) -> sp.csr_matrix:
    """CSR of entries (rows, cols, vals); positions must be distinct unless `summed`, where
    repeated positions are added (in the order given)."""
    rows = np.asarray(rows, dtype=np.int64)
    cols = np.asarray(cols, dtype=np.int64)
    vals = np.asarray(vals, dtype=float)
    if vals.size > SORT_MAX:  # scipy's counting sort beats numpy's argsort here
        A = sp.csr_matrix((vals, (rows, cols)), shape=shape)  # sums duplicates, sorts
        A.has_canonical_format = True
        return A
    key = rows * shape[1] + cols
    order = np.argsort(key, kind="stable")
    key, vals = key[order], vals[order]
    if summed and key.size:
        first = np.r_[True, key[1:] != key[:-1]]
        start = np.flatnonzero(first)
        vals = np.add.reduceat(vals, start)
        key = key[start]
    r = key // shape[1]
    indptr = np.zeros(shape[0] + 1, dtype=np.int64)
    np.cumsum(np.bincount(r, minlength=shape[0]), out=indptr[1:])
    return wrap(vals, key - r * shape[1], indptr, shape)


def two_point_rows(i: np.ndarray, j: np.ndarray, vi: np.ndarray, vj: np.ndarray,
                   n_cols: int) -> sp.csr_matrix:
    """Row e holds vi[e] at column i[e] and vj[e] at column j[e], i[e] < j[e]: an incidence
    matrix scaled per row (the pairwise gradient)."""
    n = len(i)
    indices = np.empty(2 * n, dtype=np.int64)
    indices[0::2], indices[1::2] = i, j
    data = np.empty(2 * n)
    data[0::2], data[1::2] = vi, vj
    return wrap(data, indices, np.arange(0, 2 * n + 1, 2), (n, n_cols))


def _row_positions(indptr: np.ndarray, rows: np.ndarray | slice, n_r: int):
    """(positions in data, entries per selected row) of the rows selected."""
    if isinstance(rows, slice):
        r0, r1, _ = rows.indices(n_r)
        ptr = indptr[r0:r1 + 1]
        return np.arange(ptr[0], ptr[-1]), np.diff(ptr)
    rows = np.asarray(rows, dtype=np.int64)
    counts = indptr[rows + 1] - indptr[rows]
    starts = np.zeros(len(rows) + 1, dtype=np.int64)
    np.cumsum(counts, out=starts[1:])
    return np.repeat(indptr[rows] - starts[:-1], counts) + np.arange(starts[-1]), counts


def select(A: sp.csr_matrix, rows: np.ndarray | slice, cols: np.ndarray | slice
           ) -> sp.csr_matrix:
    """A[rows][:, cols] of a canonical CSR matrix, rows and cols as index arrays or slices
    of step 1; cols distinct (sorted per row afterwards unless they increase)."""
    n_r, n_c = A.shape
    pos, counts = _row_positions(A.indptr, rows, n_r)
    col = A.indices[pos]
    if isinstance(cols, slice):
        c0, c1, _ = cols.indices(n_c)
        if c0 == 0 and c1 == n_c:  # every column: the rows as they are
            ptr = np.zeros(len(counts) + 1, dtype=np.int64)
            np.cumsum(counts, out=ptr[1:])
            return wrap(A.data[pos], col, ptr, (len(counts), n_c))
        new = col.astype(np.int64) - c0
        keep = (new >= 0) & (new < c1 - c0)
        width = c1 - c0
    else:
        cols = np.asarray(cols, dtype=np.int64)
        remap = np.full(n_c, -1, dtype=np.int64)
        remap[cols] = np.arange(len(cols))
        new = remap[col]
        keep = new >= 0
        width = len(cols)
    row_of = np.repeat(np.arange(len(counts)), counts)
    out_ptr = np.zeros(len(counts) + 1, dtype=np.int64)
    np.cumsum(np.bincount(row_of[keep], minlength=len(counts)), out=out_ptr[1:])
    out = wrap(A.data[pos[keep]], new[keep], out_ptr, (len(counts), width))
    if not isinstance(cols, slice) and not is_increasing(cols):
        out.has_sorted_indices = False
        out.sort_indices()
    return out


@njit(cache=True, nogil=True)
def _split_rows(indptr, indices, data, r0, r1, in_c):  # pragma: no cover
    """The f and c blocks of rows r0 .. r1 - 1 (f: columns where in_c is False, numbered in
    order, c the others) as (ptr, indices, data) each, in two passes."""
    remap = np.empty(in_c.shape[0], dtype=np.int64)
    nf = nc = 0
    for j in range(in_c.shape[0]):
        if in_c[j]:
            remap[j] = nc
            nc += 1
        else:
            remap[j] = nf
            nf += 1
    m = r1 - r0
    n_c = 0
    for k in range(indptr[r0], indptr[r1]):
        if in_c[indices[k]]:
            n_c += 1
    n_f = indptr[r1] - indptr[r0] - n_c
    ptr_f = np.zeros(m + 1, dtype=np.int64)
    ptr_c = np.zeros(m + 1, dtype=np.int64)
    idx_f, val_f = np.empty(n_f, dtype=np.int64), np.empty(n_f)
    idx_c, val_c = np.empty(n_c, dtype=np.int64), np.empty(n_c)
    a = b = 0
    for r in range(m):
        for k in range(indptr[r0 + r], indptr[r0 + r + 1]):
            j = indices[k]
            if in_c[j]:
                idx_c[b], val_c[b] = remap[j], data[k]
                b += 1
            else:
                idx_f[a], val_f[a] = remap[j], data[k]
                a += 1
        ptr_f[r + 1], ptr_c[r + 1] = a, b
    return ptr_f, idx_f, val_f, ptr_c, idx_c, val_c


def split(A: sp.csr_matrix, rows: np.ndarray | slice, in_c: np.ndarray
          ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """(A[rows][:, f], A[rows][:, c]) for the column mask in_c (c = its True columns, f the
    others, each in increasing order): both blocks in one pass over the selected rows, their
    row pointers from one running count of the c entries (no per-entry row ids: 36 -> 20 us
    at 51 unknowns, CPU, measured)."""
    n_r, n_c = A.shape
    if not in_c.any() and isinstance(rows, slice) and rows.indices(n_r) == (0, n_r, 1):
        # nothing constrained (insulated bodies): A itself, no copy (1.4 ms at 5e4 entries)
        return A, empty((n_r, 0))
    if isinstance(rows, slice) and AVAILABLE:  # contiguous rows, compiled (27 -> 12 us at
        r0, r1, _ = rows.indices(n_r)  # 51 unknowns, CPU, measured)
        n_cc = int(np.count_nonzero(in_c))
        pf, jf, vf, pc, jc, vc = _split_rows(A.indptr, A.indices, A.data, r0, max(r1, r0),
                                             np.ascontiguousarray(in_c, dtype=np.bool_))
        return (wrap(vf, jf, pf, (len(pf) - 1, n_c - n_cc)),
                wrap(vc, jc, pc, (len(pc) - 1, n_cc)))
    if isinstance(rows, slice):  # contiguous rows: their entries are one range
        r0, r1, _ = rows.indices(n_r)
        ptr = A.indptr[r0:r1 + 1].astype(np.int64)
        p0, p1 = int(ptr[0]), int(ptr[-1])
        col, val, starts = A.indices[p0:p1], A.data[p0:p1], ptr - p0
    else:
        pos, counts = _row_positions(A.indptr, rows, n_r)
        col, val = A.indices[pos], A.data[pos]
        starts = np.zeros(len(counts) + 1, dtype=np.int64)
        np.cumsum(counts, out=starts[1:])
    hit = in_c[col]
    seen = np.zeros(len(col) + 1, dtype=np.int64)  # c entries before each position
    np.cumsum(hit, out=seen[1:])
    ptr_c = seen[starts]
    to_c = np.cumsum(in_c) - 1
    n_cc = int(to_c[-1]) + 1 if n_c else 0
    to_f = np.arange(n_c) - to_c - 1
    miss = ~hit
    shape_f, shape_c = (len(starts) - 1, n_c - n_cc), (len(starts) - 1, n_cc)
    return (wrap(val[miss], to_f[col[miss]], starts - ptr_c, shape_f),
            wrap(val[hit], to_c[col[hit]], ptr_c, shape_c))


def diagonal_block(A: sp.csr_matrix, keep: np.ndarray) -> sp.csr_matrix | None:
    """A[keep][:, keep] when A stores exactly its diagonal (a lumped mass), else None:
    the entries as they are (explicit zeros kept), without a selection pass. One entry a
    row, in its own column: entry k in column k alone let a row of two entries beside a row
    of none pass (tests/cfcore/test_csr.py)."""
    n = A.shape[0]
    if A.shape[1] != n or A.nnz != n or not np.array_equal(A.indices, np.arange(n)) \
            or not np.array_equal(A.indptr, np.arange(n + 1)):
        return None
    m = len(keep)
    ar = np.arange(m + 1)
    return wrap(A.data[keep], ar[:m], ar, (m, m))


def empty(shape: tuple[int, int]) -> sp.csr_matrix:
    """A CSR matrix without entries."""
    return wrap(np.zeros(0), np.zeros(0, np.int64), np.zeros(shape[0] + 1, np.int64), shape)


def row_ids(A: sp.csr_matrix) -> np.ndarray:
    """The row of every stored entry (int64), as a COO copy's `row` (the same order)."""
    return np.repeat(np.arange(A.shape[0], dtype=np.int64), np.diff(A.indptr))


def is_increasing(idx: np.ndarray) -> bool:
    """True when idx is strictly increasing (a selection that keeps columns sorted)."""
    return bool(np.all(np.diff(idx) > 0))


@njit(cache=True, nogil=True)
def _diagonal_positions(indptr, indices, pos):  # pragma: no cover
    """pos[i] = the position of row i's diagonal entry; False when a row has none."""
    for i in range(pos.shape[0]):
        found = False
        for k in range(indptr[i], indptr[i + 1]):
            if indices[k] == i:
                pos[i] = k
                found = True
                break
        if not found:
            return False
    return True


def diagonal_positions(A: sp.csr_matrix) -> np.ndarray | None:
    """Position in A.data of each row's diagonal entry, None unless every row stores one."""
    n = A.shape[0]
    if A.shape[1] != n:
        return None
    if AVAILABLE:  # one compiled pass (the numpy search below: 6 us at 51 rows, CPU)
        pos = np.empty(n, dtype=np.int64)
        return pos if _diagonal_positions(A.indptr, A.indices, pos) else None
    row_of = np.repeat(np.arange(n), np.diff(A.indptr))
    pos = np.flatnonzero(A.indices == row_of)
    return pos if pos.size == n else None


def scaled(c: float, A: sp.csr_matrix) -> sp.csr_matrix:
    """c A of a canonical CSR matrix (the product of every stored value, zeros kept)."""
    return wrap(c * A.data, A.indices, A.indptr, A.shape)


def combine(a: float, A: sp.csr_matrix, b: float, B: sp.csr_matrix,
            A_diag: np.ndarray | None = None) -> sp.csr_matrix:
    """a A + b B for canonical CSR of one shape: on B's pattern when A is diagonal
    (`A_diag` its diagonal) and B stores every diagonal entry, on the shared pattern when
    the two are equal; scipy's sum otherwise."""
    if A_diag is not None:
        pos = diagonal_positions(B)
        if pos is not None:
            data = b * B.data
            data[pos] += a * A_diag
            return wrap(data, B.indices, B.indptr, B.shape)
    elif (A.nnz == B.nnz and np.array_equal(A.indptr, B.indptr)
          and np.array_equal(A.indices, B.indices)):
        return wrap(a * A.data + b * B.data, B.indices, B.indptr, B.shape)
    return sp.csr_matrix(a * A + b * B)
