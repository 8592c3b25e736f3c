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
Python overhead was 4x the floor (one solve + one matvec), measured by `verification.bench.step`.
With a diagonal flux block both kernels hand over to the folded ones of
`cfcore.condensed_step` (no B and C products: 1.1-1.2x faster steps, measured); max |u| and
the rate are vectorising reductions (`cfcore.reductions`). Set CFHEAT_NUMBA=0 to force the
numpy path (`cfcore.jit`). Compiled kernels are cached on disk (cache=True).
"""

from __future__ import annotations

from collections.abc import Sequence
from itertools import accumulate

import numpy as np

from cfcore import condensed_fold
from cfcore import condensed_step as folded
from cfcore.jit import AVAILABLE, njit  # noqa: F401  (re-exported to the other kernels)
from cfcore.reductions import max_abs

# Unsigned indices: with signed ones numba checks for negative (wrap-around) indices on
# every gather, 5x slower than scipy's csr_matvec at 1e4 unknowns (148 vs 28 us, 5-point
# Laplacian); with uint32 indices and u + c v formed first: 29 us.
INDEX = np.uint32
_INDEX_MAX = int(np.iinfo(INDEX).max)  # np.iinfo was half of an `indices` call (1 us)


# The index arrays (I) and values (F) of K, M, B, A_qq^-1, C and the maps p, q, perm travel
# packed in two arrays with offsets: numba unboxes each array argument (~0.25 us), and 23 of
# them made the dispatch 6.5 us against 1.2 us for 4 (measured), a fifth of a 401-unknown step.
_K_PTR, _K_IDX, _M_PTR, _M_IDX, _P, _Q, _B_PTR, _B_IDX, _PERM, _Q_PTR, _Q_IDX, _C_PTR, \
    _C_IDX = range(13)
_K_VAL, _M_VAL, _B_VAL, _Q_VAL, _C_VAL = range(5)
_W, _R, _BV, _DV = range(4)


@njit(cache=True, nogil=True)
def _seg(a, offs, k):  # pragma: no cover
    return a[offs[k]:offs[k + 1]]


@njit(cache=True, nogil=True)
def rhs_reduced(I, io, F, fo, work, wo, u, v, R_n, R_new, rate_w, scal):  # pragma: no cover
    """r and the permuted condensed b of one step; returns sum w |R_new| (module doc)."""
    if scal[folded.FOLDED] > 0.0:
        return folded.rhs_folded(I, io, F, fo, work, wo, u, v, R_n, R_new, rate_w, scal)
    K_ptr, K_idx, K_val = _seg(I, io, 0), _seg(I, io, 1), _seg(F, fo, 0)
    M_ptr, M_idx, M_val = _seg(I, io, 2), _seg(I, io, 3), _seg(F, fo, 1)
    p, q, perm = _seg(I, io, 4), _seg(I, io, 5), _seg(I, io, 8)
    B_ptr, B_idx, B_val = _seg(I, io, 6), _seg(I, io, 7), _seg(F, fo, 2)
    w, r, b = _seg(work, wo, 0), _seg(work, wo, 1), _seg(work, wo, 2)
    M_d = _seg(F, fo, 5)
    w_new, w_old, c_v = scal[0], scal[1], scal[2]
    diagonal, natural = scal[5] > 0.0, scal[6] > 0.0
    n = r.shape[0]
    for i in range(n):
        w[i] = u[i] + c_v * v[i]
    rate = 0.0  # summed in the row loop: a pass of its own re-read R_new
    for i in range(n):
        acc = 0.0
        for k in range(K_ptr[i], K_ptr[i + 1]):
            acc += K_val[k] * w[K_idx[k]]
        if diagonal:  # M_d: the diagonal of M, every stored entry of M on it
            acc += M_d[i] * v[i]
        else:
            for k in range(M_ptr[i], M_ptr[i + 1]):
                acc += M_val[k] * v[M_idx[k]]
        load = w_new * R_new[i]
        if w_old != 0.0:  # W1 = 1 (the presets' first-order schemes): R_n not read
            load += w_old * R_n[i]
        r[i] = load - acc
        rate += rate_w[i] * abs(R_new[i])
    for i in range(b.shape[0]):
        row = i if natural else perm[i]
        acc = r[i] if natural else r[p[row]]
        for k in range(B_ptr[row], B_ptr[row + 1]):
            acc -= B_val[k] * r[q[B_idx[k]]]
        b[i] = acc
    return rate


@njit(cache=True, nogil=True)
def back_update(I, io, F, fo, work, wo, y, u, v, scal):  # pragma: no cover
    """Scatter y, complete the fluxes, advance u, v in place; returns max |u|."""
    if scal[folded.FOLDED] > 0.0:
        return folded.back_folded(I, io, F, fo, work, wo, y, u, v, scal)
    p, q, perm = _seg(I, io, 4), _seg(I, io, 5), _seg(I, io, 8)
    Q_ptr, Q_idx, Q_val = _seg(I, io, 9), _seg(I, io, 10), _seg(F, fo, 3)
    C_ptr, C_idx, C_val = _seg(I, io, 11), _seg(I, io, 12), _seg(F, fo, 4)
    r, dv = _seg(work, wo, 1), _seg(work, wo, 3)
    c_v, c_dv = scal[3], scal[4]
    if scal[6] > 0.0:  # p and perm the identity: y is dv's first rows
        for i in range(y.shape[0]):
            dv[i] = y[i]
    else:
        for i in range(y.shape[0]):
            dv[p[perm[i]]] = y[i]
    for i in range(q.shape[0]):
        acc = 0.0
        for k in range(Q_ptr[i], Q_ptr[i + 1]):
            acc += Q_val[k] * r[q[Q_idx[k]]]
        for k in range(C_ptr[i], C_ptr[i + 1]):
            acc -= C_val[k] * dv[p[C_idx[k]]]
        dv[q[i]] = acc
    for i in range(u.shape[0]):
        u[i] = u[i] + c_v * v[i] + c_dv * dv[i]
        v[i] += dv[i]
    return max_abs(u)


def _pack(arrays, dtype):
    # offsets by a running sum and the cast inside concatenate: 6.1 -> 2.6 us a call
    offs = np.fromiter(accumulate((len(a) for a in arrays), initial=0), dtype=np.int64,
                       count=len(arrays) + 1)
    return np.concatenate(arrays, dtype=dtype, casting="unsafe"), offs


class PackedStep:
    """The fused step of one stepper: K, M and the prepared solve's parts packed once;
    the folded kernels of `cfcore.condensed_step` when their assumptions hold (alpha: the
    factor of K in the effective matrix, L5W2 dt; None keeps the general kernels)."""

    def __init__(self, K, M, parts, scal: Sequence[float] | np.ndarray,
                 alpha: float | None = None):
        """Prepare from the arguments (see the class docstring); a diagonal M is applied
        as a vector and identity maps p, perm skip their gathers (scal[5], scal[6]): the
        row loop over M and the two index levels were a third of rhs_reduced (1e4, 2D)."""
        n = K.shape[0]
        M_d = M.diagonal()
        diagonal = M.nnz == np.count_nonzero(M_d)  # every stored entry a nonzero diagonal
        nb = len(parts.perm)
        natural = bool(np.array_equal(parts.perm, np.arange(nb)))
        plan = condensed_fold.fold(K, M, parts, alpha)
        pairs, width = False, 0
        if plan is not None:
            index, values, lengths, diagonal, pairs, width = plan
        else:
            natural = natural and bool(np.array_equal(parts.p[:nb], np.arange(nb))
                                       and len(parts.p) == nb)
            K, M = csr_parts(K), csr_parts(M)
            index = [K[0], K[1], M[0], M[1], parts.p, parts.q, parts.B[0], parts.B[1],
                     parts.perm, parts.Q[0], parts.Q[1], parts.C[0], parts.C[1]]
            values = [K[2], M[2], parts.B[2], parts.Q[2], parts.C[2],
                      M_d if diagonal else np.zeros(0)]
            lengths = [n, n, nb, n]
        self.I, self.io = _pack(index, INDEX)
        self.F, self.fo = _pack(values, np.float64)
        self.work, self.wo = _pack([np.zeros(k) for k in lengths], np.float64)
        self.b = self.work[self.wo[2]:self.wo[3]]
        self.folded = plan is not None
        self.scal = np.ascontiguousarray(
            list(scal) + [1.0 if diagonal else 0.0, 1.0 if natural else 0.0,
                          1.0 if self.folded else 0.0, alpha or 0.0, 0.0, 1.0 if pairs else 0.0,
                          float(width)],
            dtype=np.float64)
        self.solve = parts.solve_permuted

    def __call__(self, u, v, R_n, R_new, rate_w) -> tuple[float, float]:
        """(max |u_{n+1}|, rate) with u, v advanced in place."""
        self.scal[folded.CACHED] = 0.0  # u, v may come from anywhere
        rate = rhs_reduced(self.I, self.io, self.F, self.fo, self.work, self.wo, u, v, R_n,
                           R_new, rate_w, self.scal)
        y = self.solve(self.b)
        biggest = back_update(self.I, self.io, self.F, self.fo, self.work, self.wo, y, u, v,
                              self.scal)
        return biggest, rate


@njit(cache=True, nogil=True)
def matvec_into(ptr, idx, val, x, out):  # pragma: no cover
    """out = A x for CSR parts (ptr, idx, val)."""
    for i in range(out.shape[0]):
        acc = 0.0
        for k in range(ptr[i], ptr[i + 1]):
            acc += val[k] * x[idx[k]]
        out[i] = acc


@njit(cache=True, nogil=True)
def reduced_load(F, f, ptr, idx, val, g, out):  # pragma: no cover
    """out = F[f] - A g (the free-dof load with the essential values eliminated)."""
    for i in range(out.shape[0]):
        acc = F[f[i]]
        for k in range(ptr[i], ptr[i + 1]):
            acc -= val[k] * g[idx[k]]
        out[i] = acc


@njit(cache=True, nogil=True)
def reduced_rows(F, f, ptr, idx, val, G, out):  # pragma: no cover
    """out[j] = F[j, f] - A G[j] for every row j (`reduced_load` of a chunk of steps)."""
    for j in range(out.shape[0]):
        Fj, gj, oj = F[j], G[j], out[j]
        for i in range(oj.shape[0]):
            acc = Fj[f[i]]
            for k in range(ptr[i], ptr[i + 1]):
                acc -= val[k] * gj[idx[k]]
            oj[i] = acc


def indices(a) -> np.ndarray:
    """An index array in the kernels' unsigned type."""
    a = np.asarray(a)
    if a.size and int(a.max()) >= _INDEX_MAX:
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
        """Prepare from the arguments (see the class docstring)."""
        import scipy.sparse as sp

        self.A = A if type(A) is sp.csr_matrix else sp.csr_matrix(A)  # no re-wrap: 8 us
        self.parts = csr_parts(self.A)
        self.shape = self.A.shape

    def __call__(self, x: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        if not AVAILABLE:
            y = self.A @ x
            if out is None:
                return y
            out[:] = y
            return out
        out = np.empty(self.shape[0]) if out is None else out
        matvec_into(*self.parts, x, out)  # returning the array re-boxed it: 1 us a call
        return out

    def reduced_load(self, F: np.ndarray, f: np.ndarray, g: np.ndarray) -> np.ndarray:
        """F[f] - A g in one pass (f: the kernels' index type)."""
        if not AVAILABLE:
            return F[f] - self.A @ g
        out = np.empty(self.shape[0])
        reduced_load(F, f, *self.parts, g, out)
        return out


@njit(cache=True, nogil=True)
def energy_recursion(P, E, W1, L6W1, c_v, c_dv):  # pragma: no cover
    """E_{n+1} = E_n + c_v v_n + c_dv dv_n, dv_n = ((1-W1) P_n + W1 P_{n+1} - v_n) / L6W1,
    v_0 = P_0: GS4-1 on E' = P (a Python loop cost 1 us a step, half a 1D step's floor)."""
    v = P[0] if P.shape[0] else 0.0
    for n in range(P.shape[0] - 1):
        dv = ((1.0 - W1) * P[n] + W1 * P[n + 1] - v) / L6W1
        E[n + 1] = E[n] + c_v * v + c_dv * dv
        v = v + dv
