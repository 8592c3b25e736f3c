"""Diagonal-preconditioned conjugate gradients in one compiled loop (no BLAS, no allocation).

(With `asymmetry`, the compiled symmetry test of `cfcore.solvers.is_symmetric`.)

For S y = b with S symmetric positive definite and D = diag(S), from a warm start y_0:

    r_0 = b - S y_0,  z_0 = D^-1 r_0,  p_0 = z_0
    alpha_k = (r_k, z_k) / (p_k, S p_k),  y += alpha_k p_k,  r -= alpha_k S p_k
    z_{k+1} = D^-1 r_{k+1},  p_{k+1} = z_{k+1} + (r_{k+1}, z_{k+1}) / (r_k, z_k) p_k

stopping at ||r_k|| <= rtol ||b||, then the true residual ||b - S y|| / ||b|| is returned so
the caller can check it. Its product S y is kept (work[3]): warm-started from the last
solution, the next solve's r_0 = b - S y_0 needs no product of its own (`known`), one of
the k + 2 products of a k-iteration solve (2D Cattaneo 3e5 unknowns: k = 3).

scipy's `cg` spends its time outside the arithmetic: its dot products go to OpenBLAS, which
threads them above ~1e4 entries, and on the two shared cores of this machine a 3-iteration
solve of 3e4 unknowns took 170 ms against 4 ms with one BLAS thread
(`verification.bench.solvers`, measured); this loop has no BLAS call at all.
"""

from __future__ import annotations

import numpy as np

from cfcore.step_kernels import matvec_into as _matvec  # out = A x, one compiled loop
from cfcore.step_kernels import njit


@njit(cache=True, nogil=True)
def jacobi_cg(ptr, idx, val, inv_diag, b, y, rtol, maxiter, work, known=False
              ):  # pragma: no cover
    """y <- S^-1 b in place from the warm start y (module doc); work is (4, n) scratch
    whose row 3 holds S y on return, and on entry too when `known`.

    Returns (iterations, true relative residual ||b - S y|| / ||b||)."""
    n = b.shape[0]
    r, p, q, Sy = work[0], work[1], work[2], work[3]
    if not known:
        _matvec(ptr, idx, val, y, Sy)
    norm_b2, rr, rz = 0.0, 0.0, 0.0
    for i in range(n):
        norm_b2 += b[i] * b[i]
        ri = b[i] - Sy[i]
        r[i] = ri
        rr += ri * ri
        zi = inv_diag[i] * ri
        p[i] = zi
        rz += ri * zi
    if norm_b2 == 0.0:
        for i in range(n):
            y[i] = 0.0
            Sy[i] = 0.0
        return 0, 0.0
    stop2 = rtol * rtol * norm_b2
    its = 0
    while rr > stop2 and its < maxiter:
        _matvec(ptr, idx, val, p, q)
        pq = 0.0
        for i in range(n):
            pq += p[i] * q[i]
        if not pq > 0.0:  # not positive definite (or p = 0): the caller's check fails
            break
        alpha = rz / pq
        rr, rz_new = 0.0, 0.0
        for i in range(n):
            y[i] += alpha * p[i]
            ri = r[i] - alpha * q[i]
            r[i] = ri
            rr += ri * ri
            rz_new += ri * inv_diag[i] * ri
        beta = rz_new / rz
        rz = rz_new
        for i in range(n):
            p[i] = inv_diag[i] * r[i] + beta * p[i]
        its += 1
    _matvec(ptr, idx, val, y, Sy)
    res2 = 0.0
    for i in range(n):
        d = b[i] - Sy[i]
        res2 += d * d
    return its, np.sqrt(res2 / norm_b2)


@njit(cache=True, nogil=True)
def asymmetry(indptr, indices, data):  # pragma: no cover
    """max |A_ij - A_ji| over the stored entries of a canonical CSR matrix (sorted, no
    duplicates), an absent A_ji counting as 0; one binary search per entry."""
    worst = 0.0
    for i in range(indptr.shape[0] - 1):
        for k in range(indptr[i], indptr[i + 1]):
            j = indices[k]
            lo, hi = indptr[j], indptr[j + 1]
            m = lo + np.searchsorted(indices[lo:hi], i)
            other = data[m] if m < hi and indices[m] == i else 0.0
            worst = max(worst, abs(data[k] - other))
    return worst
