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

without B and C: one pass over the flux block D = K_Tq instead of two (K's, then B's). The
pass over the q rows after the solve gathers dv_T and the new w_T through G = K_qT together
(w_T is final once dv_T is), so it also leaves the next step's z_q = w_q + beta r_q and r_q
without its loads: inside a run of steps the next q pass only adds the loads. That state
part is flagged in scal[CACHED]: `back_folded` sets the flag, `rhs_folded` clears it, and
whoever hands a state the last step did not produce must clear it first (the chunk loops of
`cfcore.step_chunks` and `PackedStep` do). `rhs_folded_sparse` takes the loads as a base
plus a source's entries (`cfcore.sparse_loads`). `cfcore.condensed_fold` checks every assumption on
the prepared matrices and packs the arrays, or returns None so the general kernels serve.
"""
from __future__ import annotations

from cfcore.jit import njit
from cfcore.reductions import max_abs

# scal slots past the general ones (`cfcore.step_kernels`: 0-4 scheme factors, 5 diagonal M,
# 6 natural order): 7 folded, 8 alpha, 9 the work array holds the state's part of the next
# q pass, 10 every row of K_qT holds two entries (pairwise MPS: a pair's difference), then
# unrolled (the loop over a CSR row of two took 64 us over the 19 800 pairs of the 2D plate,
# unrolled 43 us), 11 the ELL width of K's T rows (`WIDTHS`; 0: CSR rows)
NATURAL, FOLDED, ALPHA, CACHED, PAIRS, WIDTH = 6, 7, 8, 9, 10, 11
# segments: index arrays (I), values (F), work; z = [w_T, w_q + beta r_q] is the one vector
# K's T rows act on (two inner loops, one per block, made that pass 1.2x slower)
_KT_PTR, _KT_IDX, _G_PTR, _G_IDX, _M_PTR, _M_IDX, _PERM = range(7)
_KT_VAL, _G_VAL, _M_VAL, _M_D, _K_QQ, _M_QQ, _INV_A, _BETA = range(8)
_Z, _RQ, _B, _DV = range(4)


@njit(cache=True, nogil=True)
def _seg(a, offs, k):  # pragma: no cover
    return a[offs[k]:offs[k + 1]]


@njit(cache=True, nogil=True)
def _row(ptr, idx, val, x, k, pairs):  # pragma: no cover
    """(K_qT x)_k: two unrolled entries when every row holds two, else the CSR row."""
    if pairs:
        return val[2 * k] * x[idx[2 * k]] + val[2 * k + 1] * x[idx[2 * k + 1]]
    acc = 0.0
    for e in range(ptr[k], ptr[k + 1]):
        acc += val[e] * x[idx[e]]
    return acc


@njit(cache=True, nogil=True)
def _fresh_q(I, io, F, fo, work, wo, u, v, scal):  # pragma: no cover
    """z_T = w_T, and on the q rows the load-free r_q (into rq) and z_q from the state."""
    G_ptr, G_idx, G_val = _seg(I, io, _G_PTR), _seg(I, io, _G_IDX), _seg(F, fo, _G_VAL)
    K_qq, M_qq, beta = _seg(F, fo, _K_QQ), _seg(F, fo, _M_QQ), _seg(F, fo, _BETA)
    z, rq, n_T = _seg(work, wo, _Z), _seg(work, wo, _RQ), wo[_B + 1] - wo[_B]
    c_w, pairs = scal[2], scal[PAIRS] > 0.0
    for i in range(n_T):
        z[i] = u[i] + c_w * v[i]
    for k in range(rq.shape[0]):
        i = n_T + k
        wk = u[i] + c_w * v[i]
        p = -M_qq[k] * v[i] - K_qq[k] * wk - _row(G_ptr, G_idx, G_val, z, k, pairs)
        rq[k] = p
        z[i] = wk + beta[k] * p


@njit(cache=True, nogil=True, fastmath={"reassoc", "nsz"})
def _loads_q(z, rq, R_new, R_n, beta, rate_w, w_new, w_old):  # pragma: no cover
    """The loads of the q rows added to r_q and z_q (arguments: their parts); returns their
    sum w |R_new|. Reassociated (round-off only; NaN and inf propagate), the rate's sum
    vectorises: 1.2x faster than a plain loop and than a pass of its own (2e4 pairs)."""
    rate = 0.0
    for k in range(rq.shape[0]):
        load = w_new * R_new[k]
        if w_old != 0.0:  # W1 = 1 (the presets' first-order schemes): R_n not read
            load += w_old * R_n[k]
        rate += rate_w[k] * abs(R_new[k])
        if load != 0.0:  # flux rows carry loads only next to held temperatures
            rq[k] += load
            z[k] += beta[k] * load
    return rate


@njit(cache=True, nogil=True)
def rhs_folded(I, io, F, fo, work, wo, u, v, R_n, R_new, rate_w, scal):  # pragma: no cover
    """r_q and the permuted b_T of one step (module doc); returns sum w |R_new|."""
    z, rq, n_T = _seg(work, wo, _Z), _seg(work, wo, _RQ), wo[_B + 1] - wo[_B]
    if scal[CACHED] == 0.0:  # else `back_folded` left z_T, z_q and the load-free r_q
        _fresh_q(I, io, F, fo, work, wo, u, v, scal)
    scal[CACHED] = 0.0
    rate = _loads_q(z[n_T:], rq, R_new[n_T:], R_n[n_T:], _seg(F, fo, _BETA), rate_w[n_T:],
                    scal[0], scal[1])
    return rate + _rhs_T(I, io, F, fo, z, _seg(work, wo, _B), v, R_n, R_new, rate_w, scal)


@njit(cache=True, nogil=True)
def rhs_folded_sparse(I, io, F, fo, work, wo, u, v, base, base_q, base_rate, rate_w, scal,
                      E_idx, E_val, E_cnt, j, inv_perm):  # pragma: no cover
    """`rhs_folded` with the loads R_n = base + S_j, R_{n+1} = base + S_{j+1} (the entries
    E_idx[j, :E_cnt[j]], E_val[...] of `cfcore.sparse_loads`; W1 + (1 - W1) = 1, so base
    once): the rows read base, the entries are added after them (b's row of entry p:
    inv_perm[p]); base_rate = sum rate_w |base|, base_q: base has nonzero flux rows."""
    z, rq, n_T = _seg(work, wo, _Z), _seg(work, wo, _RQ), wo[_B + 1] - wo[_B]
    if scal[CACHED] == 0.0:
        _fresh_q(I, io, F, fo, work, wo, u, v, scal)
    scal[CACHED] = 0.0
    beta, b = _seg(F, fo, _BETA), _seg(work, wo, _B)
    w_new, w_old = scal[0], scal[1]
    if base_q:
        for k in range(rq.shape[0]):
            load = base[n_T + k]
            rq[k] += load
            z[n_T + k] += beta[k] * load
    _entries_q(z, rq, beta, E_idx[j + 1], E_val[j + 1], E_cnt[j + 1], w_new, n_T)
    if w_old != 0.0:
        _entries_q(z, rq, beta, E_idx[j], E_val[j], E_cnt[j], w_old, n_T)
    _rhs_T(I, io, F, fo, z, b, v, base, base, rate_w, scal)
    rate = base_rate
    for t in range(E_cnt[j + 1]):
        p, q = E_idx[j + 1, t], E_val[j + 1, t]
        rate += rate_w[p] * (abs(base[p] + q) - abs(base[p]))
        if p < n_T:
            b[inv_perm[p]] += w_new * q
    if w_old != 0.0:
        for t in range(E_cnt[j]):
            p = E_idx[j, t]
            if p < n_T:
                b[inv_perm[p]] += w_old * E_val[j, t]
    return rate


@njit(cache=True, nogil=True)
def _entries_q(z, rq, beta, idx, val, cnt, w, n_T):  # pragma: no cover
    """The entries on flux rows (index >= n_T) added to r_q and z_q, weighted by w."""
    for t in range(cnt):
        k = idx[t] - n_T
        if k >= 0:
            load = w * val[t]
            rq[k] += load
            z[n_T + k] += beta[k] * load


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
            load = w_new * R_new[i]
            if w_old != 0.0:
                load += w_old * R_n[i]
            b[ii] = load - acc
            rate += rate_w[i] * abs(R_new[i])
        return rate

    return rows


# ELL widths of K's T rows: pairwise MPS in 1D, 2D, 3D (a T row: 2d + 1 Laplacian entries,
# 2d pair fluxes; Cattaneo's Laplacian is all zero, its stored zeros dropped by the fold:
# 2d entries); a row padded with (its first column, 0.0), the products unchanged. The
# unrolled rows took the T pass from 1.47 to 0.98 us in 1D and 71 to 55 us in 2D (1e4)
WIDTHS = (2, 4, 5, 6, 9, 13)
_ROWS = tuple(_rows_T(w) for w in (0,) + WIDTHS)
_rows_csr, _rows2, _rows4, _rows5, _rows6, _rows9, _rows13 = _ROWS


@njit(cache=True, nogil=True)
def _rhs_T(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal):  # pragma: no cover
    """The T pass of the width in scal[WIDTH]."""
    width = scal[WIDTH]
    if width == 2.0:
        return _rows2(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 4.0:
        return _rows4(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 5.0:
        return _rows5(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 6.0:
        return _rows6(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 9.0:
        return _rows9(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    if width == 13.0:
        return _rows13(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)
    return _rows_csr(I, io, F, fo, z, b, v, R_n, R_new, rate_w, scal)


@njit(cache=True, nogil=True)
def back_folded(I, io, F, fo, work, wo, y, u, v, scal):  # pragma: no cover
    """dv from y, u and v advanced in place, z and the load-free r_q of the next step
    left in the work array; returns max |u|."""
    if scal[6] > 0.0:  # natural order: dv_T is y itself (a copy was 3 % of the traffic)
        return _back(y, I, io, F, fo, work, wo, u, v, scal)
    dv, perm = _seg(work, wo, _DV), _seg(I, io, _PERM)
    for ii in range(y.shape[0]):
        dv[perm[ii]] = y[ii]
    return _back(dv, I, io, F, fo, work, wo, u, v, scal)


@njit(cache=True, nogil=True)
def _back(dv, I, io, F, fo, work, wo, u, v, scal):  # pragma: no cover
    """`back_folded` with dv_T in natural order. On a q row the pair products of dv_T and
    of the new w_T complete dv_q and give the next step's r_q without its loads (the
    state's part of the next q pass moved here: 10 % less memory traffic a step)."""
    G_ptr, G_idx, G_val = _seg(I, io, _G_PTR), _seg(I, io, _G_IDX), _seg(F, fo, _G_VAL)
    K_qq, M_qq, beta = _seg(F, fo, _K_QQ), _seg(F, fo, _M_QQ), _seg(F, fo, _BETA)
    inv_a, z, rq = _seg(F, fo, _INV_A), _seg(work, wo, _Z), _seg(work, wo, _RQ)
    c_w, c_v, c_dv, alpha = scal[2], scal[3], scal[4], scal[ALPHA]
    pairs = scal[PAIRS] > 0.0
    n_T = dv.shape[0]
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
        ui = u[i] + c_v * v[i] + c_dv * d
        vi = v[i] + d
        u[i] = ui
        v[i] = vi
        wk = ui + c_w * vi
        p = -M_qq[k] * vi - K_qq[k] * wk - g_w
        rq[k] = p
        z[i] = wk + beta[k] * p
    scal[CACHED] = 1.0
    return max_abs(u)
