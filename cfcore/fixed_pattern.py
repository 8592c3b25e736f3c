"""T-dependent matrices on a fixed CSR pattern: the values are a linear map of the weights.

A Newton step re-evaluates its matrices at every iterate, but their sparsity does not change:

    M(w) = A diag(w) B + R,   M(w).data = W w + r   on the pattern of |A| |B| + |R|

(`WeightedProduct`; W holds a_ie b_ej at the position of (i, j) in column e), and a block
arrangement of such matrices is a fixed permutation of their values (`BlockAssembly`).
Scipy built each product and `bmat` anew: on the 41-unknown Jeffreys bar with c(T) and
tau(T) (`cfvar-enthalpy`, MPS at 20) they were 38 of 41 s of CPU over its three time
steps, ~1 ms of Python a matrix (cProfile). The values equal scipy's to round-off (the
products are summed in another order). Every result is a new matrix sharing the index
arrays, so a caller may keep one (a factorised tangent) while the next is built.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import scipy.sparse as sp

from cfcore import csr


class WeightedProduct:
    """M(w) = A diag(w) B + R (module doc); A (m x E), B (E x n), R (m x n) or None."""

    def __init__(self, A: sp.spmatrix, B: sp.spmatrix, R: sp.spmatrix | None = None):
        A, B = sp.csc_matrix(A), sp.csr_matrix(B)
        A.sum_duplicates()
        B.sum_duplicates()
        m, n, E = A.shape[0], B.shape[1], A.shape[1]
        if B.shape[0] != E:
            raise ValueError(f"A is {A.shape}, B is {B.shape}: inner sizes differ")
        ca, cb = np.diff(A.indptr), np.diff(B.indptr)
        pairs = ca * cb  # entries a_ie b_ej of edge e
        e = np.repeat(np.arange(E), pairs)
        k = np.arange(e.size) - np.repeat(np.cumsum(pairs) - pairs, pairs)
        ia = A.indptr[e] + k // np.maximum(cb[e], 1)
        ib = B.indptr[e] + k % np.maximum(cb[e], 1)
        rows, cols = A.indices[ia].astype(np.int64), B.indices[ib].astype(np.int64)
        Rc = None if R is None else sp.coo_matrix(R)
        keys = rows * n + cols
        r_keys = np.zeros(0, np.int64) if Rc is None else \
            Rc.row.astype(np.int64) * n + Rc.col.astype(np.int64)
        pattern = np.unique(np.concatenate([keys, r_keys]))
        pos = np.searchsorted(pattern, keys)
        self.W = sp.csr_matrix((A.data[ia] * B.data[ib], (pos, e)), shape=(pattern.size, E))
        self.r = np.zeros(pattern.size)
        if Rc is not None:
            np.add.at(self.r, np.searchsorted(pattern, r_keys), Rc.data)
        r_of = pattern // n
        indptr = np.zeros(m + 1, dtype=np.int64)
        np.cumsum(np.bincount(r_of, minlength=m), out=indptr[1:])
        first = csr.wrap(self.r, pattern - r_of * n, indptr, (m, n))  # index dtype as wrap's
        self.indices, self.indptr, self.shape = first.indices, first.indptr, first.shape
        self.has_R = Rc is not None

    def __call__(self, w: np.ndarray) -> sp.csr_matrix:
        """A diag(w) B + R as CSR on the fixed pattern."""
        data = self.W @ np.asarray(w, dtype=float)
        if self.has_R:
            data += self.r
        return csr.wrap(data, self.indices, self.indptr, self.shape)


class BlockAssembly:
    """`scipy.sparse.bmat(blocks)` of blocks whose patterns stay fixed: the first call
    records where each block's values go, later ones scatter the values there (a block of
    another pattern makes it record again, as the first call did)."""

    def __init__(self) -> None:
        self._patterns: list | None = None
        self._order = self._indices = self._indptr = np.zeros(0, np.int64)
        self._shape: tuple[int, int] = (0, 0)

    def __call__(self, blocks: Sequence[Sequence[sp.spmatrix | None]]) -> sp.csr_matrix:
        """The assembled CSR matrix of the block grid (None: a zero block)."""
        flat = [_canonical(b) for row in blocks for b in row if b is not None]
        if not self._same(flat):
            self._record(blocks, flat)
        data = np.concatenate([b.data for b in flat])[self._order]
        return csr.wrap(data, self._indices, self._indptr, self._shape)

    def _same(self, flat: list[sp.csr_matrix]) -> bool:
        if self._patterns is None or len(flat) != len(self._patterns):
            return False
        return all(b.shape == s and _equal(b.indices, i) and _equal(b.indptr, p)
                   for b, (s, i, p) in zip(flat, self._patterns))

    def _record(self, blocks, flat: list[sp.csr_matrix]) -> None:
        offsets = np.cumsum([0] + [b.nnz for b in flat])
        tagged = iter([csr.wrap(np.arange(o, o + b.nnz, dtype=float) + 1.0, b.indices,
                                b.indptr, b.shape) for b, o in zip(flat, offsets)])
        grid = [[None if b is None else next(tagged) for b in row] for row in blocks]
        M = sp.csr_matrix(sp.bmat(grid, format="csr"))
        M.sort_indices()
        self._order = M.data.astype(np.int64) - 1  # exact: tags are integers below 2^53
        self._indices, self._indptr, self._shape = M.indices, M.indptr, M.shape
        self._patterns = [(b.shape, b.indices, b.indptr) for b in flat]


def _canonical(A) -> sp.csr_matrix:
    """A as canonical CSR (sorted, duplicates summed; a copy where A is not): the tags of
    `_record` would be summed over a duplicate entry and point at another value (a block
    with (0, 0) stored twice came out with a wrong entry, without an error)."""
    A = csr.as_csr(A)
    if not A.has_canonical_format:
        A = sp.csr_matrix(A, copy=True)
        A.sum_duplicates()
    return A


def _equal(a: np.ndarray, b: np.ndarray) -> bool:
    return a is b or (a.shape == b.shape and bool(np.array_equal(a, b)))
