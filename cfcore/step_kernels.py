"""Fused compiled loops of one linear GS4-1 step (optional numba; numpy does the same math).

With the effective matrix prepared (`cfcore.linsolve`), a step of `cfcore.march` is

    r   = W1 R_{n+1} + (1-W1) R_n - M v_n - K (u_n + L4W1 dt v_n)        (thesis eq. (33))
    b   = P (r_p - B r_q)                          (condensed, permuted right-hand side)
    y   = S^-1 b                                   (the one solve with the reused factor)
    dv  = [P^T y, A_qq^-1 r_q - C x_p];   u += lam4 dt v + lam5 dt dv;   v += dv

`rhs_reduced` computes r and b in one pass over K, M and B, and returns sum_i w_i |R_{n+1,i}|
(the growth guard's energy rate, NaN when the load is not finite); `back_update` scatters y,
completes the fluxes, updates u and v in place and returns max |u| (inf when not finite).
numpy makes ~20 passes and allocations for the same step: at 401 unknowns (carey-tsai) that
Python overhead was 4x the floor (one solve + one matvec), measured by `verification.bench_step`.
Set CFHEAT_NUMBA=0 to force the numpy path. Compiled kernels are cached on disk (cache=True).
"""

from __future__ import annotations

import os

import numpy as np

try:  # pragma: no cover - exercised when numba is installed
    if os.environ.get("CFHEAT_NUMBA", "1") == "0":
        raise ImportError("numba disabled by CFHEAT_NUMBA=0")
    from numba import njit

    AVAILABLE = True
except ImportError:  # numba is optional: the numpy step is the reference
    AVAILABLE = False

    def njit(*args, **kwargs):
        def wrap(fn):
            return fn
        return wrap


# Unsigned indices: with signed ones numba checks for negative (wrap-around) indices on
# every gather, 5x slower than scipy's csr_matvec at 1e4 unknowns (148 vs 28 us, 5-point
# Laplacian); with uint32 indices and u + c v formed first: 29 us.
INDEX = np.uint32


@njit(cache=True, nogil=True)
def rhs_reduced(K_ptr, K_idx, K_val, M_ptr, M_idx, M_val, u, v, R_n, R_new, w_new, w_old,
                c_v, rate_w, w, r, p, q, B_ptr, B_idx, B_val, perm, b):  # pragma: no cover
    n = r.shape[0]
    rate = 0.0
    for i in range(n):
        w[i] = u[i] + c_v * v[i]
        rate += rate_w[i] * abs(R_new[i])
    for i in range(n):
        acc = 0.0
        for k in range(K_ptr[i], K_ptr[i + 1]):
            acc += K_val[k] * w[K_idx[k]]
        for k in range(M_ptr[i], M_ptr[i + 1]):
            acc += M_val[k] * v[M_idx[k]]
        r[i] = w_new * R_new[i] + w_old * R_n[i] - acc
    for i in range(b.shape[0]):
        row = perm[i]
        acc = r[p[row]]
        for k in range(B_ptr[row], B_ptr[row + 1]):
            acc -= B_val[k] * r[q[B_idx[k]]]
        b[i] = acc
    return rate


@njit(cache=True, nogil=True)
def back_update(y, perm, p, q, r, Q_ptr, Q_idx, Q_val, C_ptr, C_idx, C_val, u, v, c_v, c_dv,
                dv):  # pragma: no cover
    for i in range(y.shape[0]):
        dv[p[perm[i]]] = y[i]
    for i in range(q.shape[0]):
        acc = 0.0
        for k in range(Q_ptr[i], Q_ptr[i + 1]):
            acc += Q_val[k] * r[q[Q_idx[k]]]
        for k in range(C_ptr[i], C_ptr[i + 1]):
            acc -= C_val[k] * dv[p[C_idx[k]]]
        dv[q[i]] = acc
    biggest = 0.0
    finite = True
    for i in range(u.shape[0]):
        ui = u[i] + c_v * v[i] + c_dv * dv[i]
        u[i] = ui
        v[i] += dv[i]
        a = abs(ui)
        if not a < np.inf:
            finite = False
        elif a > biggest:
            biggest = a
    return biggest if finite else np.inf


@njit(cache=True, nogil=True)
def matvec_into(ptr, idx, val, x, out):  # pragma: no cover
    for i in range(out.shape[0]):
        acc = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            acc += val[k] * x[idx[k]]
        out[i] = acc
    return out


def indices(a) -> np.ndarray:
    """An index array in the kernels' unsigned type."""
    a = np.asarray(a)
    if a.size and int(a.max()) >= np.iinfo(INDEX).max:
        raise ValueError("index beyond the kernels' uint32 range")
    return np.ascontiguousarray(a, dtype=INDEX)


def csr_parts(A) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(indptr, indices, data) of a CSR matrix with uint32 indices (one kernel signature)."""
    return indices(A.indptr), indices(A.indices), np.ascontiguousarray(A.data, np.float64)


def weighted_abs_sum(w: np.ndarray, x: np.ndarray) -> float:
    """sum w_i |x_i| without BLAS: OpenBLAS threads its dot above ~1e4 entries, which cost
    10 ms a call (vs 20 us) with the two cores of this machine shared (measured at 3e4)."""
    return float(np.einsum("i,i->", w, np.abs(x)))


class FastCSR:
    """y = A x for a fixed CSR matrix: the compiled loop (no scipy dispatch, ~4 us at 400
    unknowns) when numba is present, A @ x otherwise."""

    def __init__(self, A):
        import scipy.sparse as sp

        self.A = sp.csr_matrix(A)
        self.parts = csr_parts(self.A)
        self.shape = self.A.shape

    def __call__(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        if not AVAILABLE:
            y = self.A @ x
            if out is None:
                return y
            out[:] = y
            return out
        out = np.empty(self.shape[0]) if out is None else out
        return matvec_into(*self.parts, x, out)
