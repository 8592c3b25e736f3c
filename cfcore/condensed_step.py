"""The condensed GS4-1 step with a diagonal flux block, folded into the passes over K's rows.

For u = [T, q] with A = L6W1 M + alpha K (alpha = L5W2 dt, thesis eq. (33)), A_qq = diag(a)
diagonal, M_Tq = M_qT = 0 and M_qq, K_qq diagonal (pairwise MPS, FEM with P0 fluxes), the
condensation's folded blocks are scaled flux blocks of K itself,

    B = A_Tq A_qq^-1 = alpha K_Tq diag(1/a),   C = A_qq^-1 A_qT = alpha diag(1/a) K_qT,

so with w = u + L4W1 dt v and R = W1 R_{n+1} + (1-W1) R_n the step of `cfcore.step_kernels`
(r = R - M v - K w, b = r_T - B r_q, dv_q = A_qq^-1 r_q - C dv_T) reads

    r_q  = R_q - M_qq v_q - K_qq w_q - K_qT w_T
    b_T  = R_T - M_TT v_T - K_TT w_T - K_Tq (w_q + beta r_q),      beta = alpha / a
    dv_T = S^-1 b_T,   dv_q = (r_q - alpha K_qT dv_T) / a

without B and C: one pass over the flux block D = K_Tq instead of two (K's, then B's), and the
pass over G = K_qT after the solve also forms K_qT w_T of the next step (w_T is final once
dv_T is), so inside a run of steps the next q pass gathers nothing. That product is kept in
the work array and flagged in scal[CACHED]: `back_folded` sets the flag, `rhs_folded` clears
it, and whoever hands a state the last step did not produce must clear it first (the chunk
loops of `cfcore.step_loop` and `PackedStep` do). `fold` checks every assumption on the
prepared matrices and returns None when one fails, so the general kernels serve.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore.jit import njit
from cfcore.reductions import max_abs

# scal slots past the general ones (`cfcore.step_kernels`: 0-4 scheme factors, 5 diagonal M,
# 6 natural order): 7 folded, 8 alpha, 9 the cached K_qT w_T is the state's, 10 every row of
# K_qT holds two entries (pairwise MPS: a pair's difference; `_as_pairs`), unrolled: the loop
# over two entries of a CSR row cost 64 us over the 19 800 pairs of the 2D plate, unrolled 43
FOLDED, ALPHA, CACHED, PAIRS, WIDTH = 7, 8, 9, 10, 11  # 11: `WIDTHS`, 0 for CSR rows
FOLD_RTOL = 1e-12  # B, C and the scaled flux blocks of K agree to this (x max |B|, |C|)
# segments: index arrays (I), values (F), work; z = [w_T, w_q + beta r_q] is the one vector
# K's T rows act on (two inner loops, one per block, made that pass 1.2x slower)
_KT_PTR, _KT_IDX, _G_PTR, _G_IDX, _M_PTR, _M_IDX, _PERM = range(7)
_KT_VAL, _G_VAL, _M_VAL, _M_D, _K_QQ, _M_QQ, _INV_A, _BETA = range(8)
_Z, _RQ, _B, _DV, _GQ = range(5)


@njit(cache=True, nogil=True)
def _seg(a, offs, k):  # pragma: no cover
    return a[offs[k]:offs[k + 1]]


@njit(cache=True, nogil=True)
def _gather(ptr, idx, val, x, out, pairs):  # pragma: no cover
    """out = K_qT x: two unrolled entries a row when every row holds two, else CSR rows."""
    if pairs:
        for k in range(out.shape[0]):
            out[k] = val[2 * k] * x[idx[2 * k]] + val[2 * k + 1] * x[idx[2 * k + 1]]
        return
    for k in range(out.shape[0]):
        acc = 0.0
        for e in range(ptr[k], ptr[k + 1]):
            acc += val[e] * x[idx[e]]
        out[k] = acc


@njit(cache=True, nogil=True, fastmath={"reassoc", "nsz"})
def _rhs_q(z, rq, g, u, v, R_new, R_n, K_qq, M_qq, beta, rate_w, scal):  # pragma: no cover
    """r_q and z_q = w_q + beta r_q on the q rows (arguments: their parts), g = K_qT w_T;
    returns their sum w |R_new|. One elementwise pass; with the gather of g in the same
    loop it took 2.9x as long. Reassociation (round-off only; NaN and inf propagate) lets the
    rate's sum vectorise: the pass with it 1.2x faster than without it and a pass of its own
    at 2e4 pairs, measured."""
    w_new, w_old, c_w = scal[0], scal[1], scal[2]
    rate = 0.0
    for k in range(rq.shape[0]):
        wk = u[k] + c_w * v[k]
        r = w_new * R_new[k] + w_old * R_n[k] - M_qq[k] * v[k] - K_qq[k] * wk - g[k]
        rq[k] = r
        z[k] = wk + beta[k] * r
        rate += rate_w[k] * abs(R_new[k])
    return rate


@njit(cache=True, nogil=True)
def rhs_folded(I, io, F, fo, work, wo, u, v, R_n, R_new, rate_w, scal):  # pragma: no cover
    """r_q and the permuted b_T of one step (module doc); returns sum w |R_new|."""
    z, rq, b, gq = _seg(work, wo, _Z), _seg(work, wo, _RQ), _seg(work, wo, _B), \
        _seg(work, wo, _GQ)
    n_T = b.shape[0]
    if scal[CACHED] == 0.0:  # z_T = w_T and g = K_qT w_T, which `back_folded` left otherwise
        c_w = scal[2]
        for i in range(n_T):
            z[i] = u[i] + c_w * v[i]
        _gather(_seg(I, io, _G_PTR), _seg(I, io, _G_IDX), _seg(F, fo, _G_VAL), z, gq,
                scal[PAIRS] > 0.0)
    scal[CACHED] = 0.0
    rate = _rhs_q(z[n_T:], rq, gq, u[n_T:], v[n_T:], R_new[n_T:], R_n[n_T:],
                  _seg(F, fo, _K_QQ), _seg(F, fo, _M_QQ), _seg(F, fo, _BETA), rate_w[n_T:],
                  scal)
    return rate + _rhs_T(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)


def _rows_T(width: int):
    """The T pass for K's T rows in ELL form, `width` entries a row (0: CSR rows)."""

    @njit(cache=True, nogil=True)
    def rows(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal):  # pragma: no cover
        """b_T in the solve's order (perm), one pass over K's and M's T rows; returns
        their sum w |R_new| (in the row loop: a pass of its own re-read R_new, 4 % of the
        step's memory traffic at 3e5 unknowns)."""
        K_ptr, K_idx, K_val = _seg(I, io, _KT_PTR), _seg(I, io, _KT_IDX), \
            _seg(F, fo, _KT_VAL)
        M_ptr, M_idx, M_val = _seg(I, io, _M_PTR), _seg(I, io, _M_IDX), _seg(F, fo, _M_VAL)
        M_d, perm = _seg(F, fo, _M_D), _seg(I, io, _PERM)
        w_new, w_old = scal[0], scal[1]
        diagonal, natural = scal[5] > 0.0, scal[6] > 0.0
        rate = 0.0
        for ii in range(b.shape[0]):
            i = ii if natural else perm[ii]
            acc = 0.0
            if width:  # a constant trip count: the loop unrolled
                for e in range(width * i, width * i + width):
                    acc += K_val[e] * z[K_idx[e]]
            else:
                for e in range(K_ptr[i], K_ptr[i + 1]):
                    acc += K_val[e] * z[K_idx[e]]
            if diagonal:
                acc += M_d[i] * v[i]
            else:
                for e in range(M_ptr[i], M_ptr[i + 1]):
                    acc += M_val[e] * v[M_idx[e]]
            b[ii] = w_new * R_new[i] + w_old * R_n[i] - acc
            rate += rate_w[i] * abs(R_new[i])
        return rate

    return rows


# ELL widths of K's T rows: pairwise MPS in 1D, 2D, 3D (a T row: 2d + 1 Laplacian entries,
# 2d pair fluxes); a row padded with (its first column, 0.0), the products unchanged. The
# unrolled rows took the T pass from 1.47 to 0.98 us in 1D and 71 to 55 us in 2D (1e4)
WIDTHS = (5, 9, 13)
_rows_csr, _rows5, _rows9, _rows13 = _rows_T(0), _rows_T(5), _rows_T(9), _rows_T(13)


@njit(cache=True, nogil=True)
def _rhs_T(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal):  # pragma: no cover
    """The T pass of the width in scal[WIDTH]."""
    width = scal[WIDTH]
    if width == 5.0:
        return _rows5(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 9.0:
        return _rows9(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 13.0:
        return _rows13(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    return _rows_csr(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)


@njit(cache=True, nogil=True)
def back_folded(I, io, F, fo, work, wo, y, u, v, scal):  # pragma: no cover
    """dv from y, u and v advanced in place, K_qT w_T of the next step kept; max |u|."""
    G_ptr, G_idx, G_val = _seg(I, io, _G_PTR), _seg(I, io, _G_IDX), _seg(F, fo, _G_VAL)
    perm, inv_a = _seg(I, io, _PERM), _seg(F, fo, _INV_A)
    z, rq, dv, gq = _seg(work, wo, _Z), _seg(work, wo, _RQ), _seg(work, wo, _DV), \
        _seg(work, wo, _GQ)
    c_w, c_v, c_dv, alpha = scal[2], scal[3], scal[4], scal[ALPHA]
    pairs = scal[PAIRS] > 0.0
    n_T = y.shape[0]
    for ii in range(n_T):
        dv[ii if scal[6] > 0.0 else perm[ii]] = y[ii]
    for i in range(n_T):
        ui = u[i] + c_v * v[i] + c_dv * dv[i]
        vi = v[i] + dv[i]
        u[i] = ui
        v[i] = vi
        z[i] = ui + c_w * vi  # w_T of the next step
    for k in range(rq.shape[0]):
        i = n_T + k
        if pairs:
            e0, e1 = 2 * k, 2 * k + 1
            j0, j1, a0, a1 = G_idx[e0], G_idx[e1], G_val[e0], G_val[e1]
            g_dv, g_w = a0 * dv[j0] + a1 * dv[j1], a0 * z[j0] + a1 * z[j1]
        else:
            g_dv, g_w = 0.0, 0.0
            for e in range(G_ptr[k], G_ptr[k + 1]):
                g_dv += G_val[e] * dv[G_idx[e]]
                g_w += G_val[e] * z[G_idx[e]]
        d = inv_a[k] * (rq[k] - alpha * g_dv)
        u[i] = u[i] + c_v * v[i] + c_dv * d
        v[i] += d
        gq[k] = g_w
    scal[CACHED] = 1.0
    return max_abs(u)


def _cut(ptr: np.ndarray, idx: np.ndarray, val: np.ndarray, lo: int, hi: int, cut: int):
    """Rows lo..hi of CSR parts split at column `cut`: (ptr, idx, val) left and right, the
    right ones' columns counted from `cut`."""
    ptr = np.asarray(ptr[lo:hi + 1], dtype=np.int64)
    idx, val = idx[ptr[0]:ptr[-1]].astype(np.int64), val[ptr[0]:ptr[-1]]
    rows = np.repeat(np.arange(hi - lo), np.diff(ptr))
    out = []
    for keep, shift in ((idx < cut, 0), (idx >= cut, cut)):
        counts = np.bincount(rows[keep], minlength=hi - lo)
        out.append((np.concatenate([[0], np.cumsum(counts)]), idx[keep] - shift, val[keep]))
    return out


def _diagonal_of(parts, n: int) -> np.ndarray | None:
    """The diagonal of square CSR parts, None if an entry off it is not zero."""
    ptr, idx, val = parts
    counts: np.ndarray = np.diff(np.asarray(ptr, dtype=np.int64))
    rows = np.repeat(np.arange(n), counts)
    on = np.asarray(idx, dtype=np.int64) == rows
    if np.any(val[~on] != 0.0):
        return None
    d = np.zeros(n)
    np.add.at(d, rows[on], val[on])
    return d


def _csr(parts, shape) -> sp.csr_matrix:
    """A copy: scipy sorts unsorted indices in place, which would permute the kernel's
    values under its own index arrays."""
    ptr, idx, val = parts
    return sp.csr_matrix((val.copy(), np.asarray(idx, np.int64).copy(),
                          np.asarray(ptr, np.int64).copy()), shape)


def _matches(folded, parts, shape, scale_rows, scale_cols) -> bool:
    """True when the CSR parts `folded` equal diag(scale_rows) parts diag(scale_cols)."""
    want = sp.diags(scale_rows) @ _csr(parts, shape) @ sp.diags(scale_cols)
    have = _csr(folded, shape)
    scale = max(abs(have).max() if have.nnz else 0.0, abs(want).max() if want.nnz else 0.0)
    diff = abs(have - want)
    return (diff.max() if diff.nnz else 0.0) <= FOLD_RTOL * scale


def fold(K: sp.csr_matrix, M: sp.csr_matrix, parts, alpha: float | None):
    """(index arrays, value arrays, work lengths) of the folded step, or None when one of
    its assumptions fails (module doc; parts: `cfcore.linsolve.KernelParts`)."""
    n, n_T = K.shape[0], len(parts.p)
    n_q = n - n_T
    if alpha is None or not n_q or not np.array_equal(parts.p, np.arange(n_T)) \
            or not np.array_equal(parts.q, np.arange(n_T, n)):
        return None
    inv_a = _diagonal_of(parts.Q, n_q)
    K = sp.csr_matrix(K)
    M = sp.csr_matrix(M)
    (TT, Tq), (qT, qq) = (_cut(K.indptr, K.indices, K.data, lo, hi, n_T)
                          for lo, hi in ((0, n_T), (n_T, n)))
    (MT, MTq), (MqT, Mqq) = (_cut(M.indptr, M.indices, M.data, lo, hi, n_T)
                             for lo, hi in ((0, n_T), (n_T, n)))
    K_qq, M_qq = _diagonal_of(qq, n_q), _diagonal_of(Mqq, n_q)
    if inv_a is None or K_qq is None or M_qq is None or np.any(MTq[2] != 0.0) \
            or np.any(MqT[2] != 0.0):
        return None
    if not (_matches(parts.B, Tq, (n_T, n_q), np.full(n_T, alpha), inv_a)
            and _matches(parts.C, qT, (n_q, n_T), alpha * inv_a, np.ones(n_T))):
        return None
    M_d = M.diagonal()[:n_T]
    diagonal = M.nnz == np.count_nonzero(M.diagonal())
    end = K.indptr[n_T]
    width, K_idx, K_val = _as_ell(K.indptr[:n_T + 1], K.indices[:end], K.data[:end])
    index = [K.indptr[:n_T + 1], K_idx, qT[0], qT[1], MT[0], MT[1], parts.perm]
    values = [K_val, qT[2], MT[2], M_d if diagonal else np.zeros(0), K_qq, M_qq,
              inv_a, alpha * inv_a]
    paired = _as_pairs(*qT)
    if paired is not None:
        index[2:4], values[1] = paired[:2], paired[2]
    return index, values, [n, n_q, n_T, n_T, n_q], diagonal, paired is not None, width


def _as_ell(ptr: np.ndarray, idx: np.ndarray, val: np.ndarray, fill: float = 1.25):
    """(width, indices, values) of CSR rows padded to the narrowest of `WIDTHS` that holds
    every row, each padding (the row's first column, 0.0); (0, idx, val) when none does or
    the padding would pass `fill` x the entries."""
    counts = np.diff(np.asarray(ptr, dtype=np.int64))
    n = len(counts)
    fits = [w for w in WIDTHS if n and counts.max() <= w and w * n <= fill * len(idx)]
    if not fits or counts.min() < 1:
        return 0, idx, val
    width = fits[0]
    start = np.asarray(ptr[:-1], dtype=np.int64)
    slot = np.arange(width)[None, :]
    take = np.minimum(start[:, None] + slot, start[:, None] + counts[:, None] - 1)
    real = slot < counts[:, None]
    return width, idx[take].ravel(), np.where(real, val[take], 0.0).ravel()


def _as_pairs(ptr: np.ndarray, idx: np.ndarray, val: np.ndarray):
    """CSR parts with two entries in every row, a row of one padded with (its column, 0.0):
    a0 x_j + 0 x_j is a0 x_j, so the products are unchanged (None if a row holds 0 or > 2;
    in 1D the rows at a held end hold one)."""
    counts = np.diff(ptr)
    if not len(counts) or counts.min() < 1 or counts.max() > 2:
        return None
    start = ptr[:-1]
    second = np.where(counts == 2, start + 1, start)
    idx2 = np.stack([idx[start], idx[second]], axis=1).ravel()
    val2 = np.stack([val[start], np.where(counts == 2, val[second], 0.0)], axis=1).ravel()
    return 2 * np.arange(len(counts) + 1), idx2, val2
