"""Banded LU with partial pivoting, compiled: the inner solve of narrow-band systems (1D).

After reverse Cuthill-McKee a 1D system has half-bandwidths kl, ku of a few entries; its
factor PA = LU (LAPACK's gbtf2 algorithm: row interchanges within the kl rows below the
pivot, so U's upper bandwidth grows to kl + ku) costs n kl (kl + ku) operations and a solve
2 n (2 kl + ku), both in a compiled loop. SuperLU's solve of the same tridiagonal system at
400 unknowns took 9.7 us, nearly all of it the Python call; the compiled banded solve is
called inside `cfcore.step_loop`'s compiled time loop with no Python in between.

Row i of the band array holds columns i - kl .. i + ku + kl at ab[i, j - i + kl].
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from cfcore import csr
from cfcore.step_kernels import AVAILABLE, njit

BAND_MAX = 8  # largest half-bandwidth taken (1D pairwise: 1, 1D collocated: 2-4)


@njit(cache=True, nogil=True)
def band_factor(ab, kl, ku, piv):  # pragma: no cover
    """In place: PA = LU of the band array (L's multipliers below the diagonal, U's pivots
    stored as reciprocals); returns the smallest |pivot| (0.0 for a singular matrix)."""
    n = ab.shape[0]
    w = kl + ku
    smallest = np.inf
    for k in range(n):
        last = min(n - 1, k + kl)
        p = k
        big = abs(ab[k, kl])
        for i in range(k + 1, last + 1):
            a = abs(ab[i, k - i + kl])
            if a > big:
                big, p = a, i
        piv[k] = p
        smallest = min(smallest, big)
        if big == 0.0:
            return 0.0
        right = min(n - 1, k + w)
        if p != k:
            for j in range(k, right + 1):
                a = ab[k, j - k + kl]
                ab[k, j - k + kl] = ab[p, j - p + kl]
                ab[p, j - p + kl] = a
        pivot = ab[k, kl]
        for i in range(k + 1, last + 1):
            m = ab[i, k - i + kl] / pivot
            ab[i, k - i + kl] = m
            if m != 0.0:
                for j in range(k + 1, right + 1):
                    ab[i, j - i + kl] -= m * ab[k, j - k + kl]
    for k in range(n):  # reciprocal pivots: the back substitution's chain has no division
        ab[k, kl] = 1.0 / ab[k, kl]
    return smallest


@njit(cache=True, nogil=True)
def band_solve(ab, kl, ku, piv, b):  # pragma: no cover
    """In place: b <- A^-1 b from the factor of `band_factor`."""
    n = ab.shape[0]
    w = kl + ku
    for k in range(n):
        p = piv[k]
        if p != k:
            a = b[k]
            b[k] = b[p]
            b[p] = a
        bk = b[k]
        for i in range(k + 1, min(n - 1, k + kl) + 1):
            b[i] -= ab[i, k - i + kl] * bk
    for i in range(n - 1, -1, -1):
        acc = b[i]
        for j in range(i + 1, min(n - 1, i + w) + 1):
            acc -= ab[i, j - i + kl] * b[j]
        b[i] = acc * ab[i, kl]


@njit(cache=True, nogil=True)
def _csr_bandwidths(indptr, indices):  # pragma: no cover
    """(kl, ku) from the CSR arrays: max over entries of row - column and column - row."""
    kl, ku = 0, 0
    for i in range(indptr.shape[0] - 1):
        for k in range(indptr[i], indptr[i + 1]):
            d = int(indices[k]) - i
            if d > ku:
                ku = d
            elif -d > kl:
                kl = -d
    return kl, ku


@njit(cache=True, nogil=True)
def _fill_band(indptr, indices, data, kl, ab):  # pragma: no cover
    """ab[i, j - i + kl] = A_ij for every stored entry (a zero ab); returns max |A_ij|."""
    scale = 0.0
    for i in range(indptr.shape[0] - 1):
        for k in range(indptr[i], indptr[i + 1]):
            ab[i, int(indices[k]) - i + kl] = data[k]
            a = abs(data[k])
            if a > scale:
                scale = a
    return scale


def bandwidths(A: sp.csr_matrix) -> tuple[int, int]:
    """(kl, ku): the lower and upper half-bandwidths of A."""
    A = csr.as_csr(A)
    if A.nnz == 0:
        return 0, 0
    if AVAILABLE:  # one compiled pass (the numpy differences below: 10 us at 51 rows)
        kl, ku = _csr_bandwidths(A.indptr, A.indices)
        return int(kl), int(ku)
    # from the CSR arrays: a COO copy was most of a 1D stepper's band search (measured)
    d = A.indices[: A.nnz].astype(np.int64) - csr.row_ids(A)
    return int(max(-d.min(), 0)), int(max(d.max(), 0))


def banded_order(A: sp.spmatrix) -> tuple[np.ndarray, int, int] | None:
    """(perm, kl, ku): the natural order or else reverse Cuthill-McKee's, when both
    half-bandwidths are at most BAND_MAX and numba compiles the kernels; None otherwise."""
    if not AVAILABLE:
        return None
    A = csr.as_csr(A)
    kl, ku = bandwidths(A)
    if max(kl, ku) <= BAND_MAX:  # already banded (1D lattices): no permutation
        return np.arange(A.shape[0], dtype=np.int64), kl, ku
    pattern = (abs(A) + abs(A).T).tocsr()  # RCM needs a symmetric pattern
    perm = csgraph.reverse_cuthill_mckee(pattern, symmetric_mode=True).astype(np.int64)
    kl, ku = bandwidths(A[perm][:, perm])
    if max(kl, ku) > BAND_MAX:
        return None
    return perm, kl, ku


class BandedSolve:
    """Banded LU of A in the RCM order: solve_permuted(b) with b = r[perm], x[perm] = y."""

    kind = "banded"

    def __init__(self, A: sp.spmatrix, order: tuple[np.ndarray, int, int]):
        """Prepare from the arguments (see the class docstring)."""
        self.perm, self.kl, self.ku = order
        natural = bool(np.array_equal(self.perm, np.arange(len(self.perm))))
        A = csr.as_csr(A)
        P = A if natural else sp.csr_matrix(A[self.perm][:, self.perm])
        n = P.shape[0]
        self.ab = np.zeros((n, 2 * self.kl + self.ku + 1))
        # one compiled pass (BandedSolve is built only where the kernels compile)
        scale = float(_fill_band(P.indptr, P.indices, P.data, self.kl, self.ab))
        self.piv = np.zeros(n, dtype=np.int64)
        smallest = band_factor(self.ab, self.kl, self.ku, self.piv)
        if not smallest > 1e-14 * scale:
            raise np.linalg.LinAlgError(f"banded LU: pivot {smallest:.3g} (scale {scale:.3g})")
        self.factor_nnz = int(self.ab.size)

    def solve_permuted(self, b: np.ndarray) -> np.ndarray:
        """y = A_perm^-1 b (a copy: b is not changed)."""
        y = np.array(b, dtype=np.float64)
        band_solve(self.ab, self.kl, self.ku, self.piv, y)
        return y

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        x = np.empty_like(r)
        x[self.perm] = self.solve_permuted(r[self.perm])
        return x
