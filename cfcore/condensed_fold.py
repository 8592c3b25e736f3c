"""The packed arrays of the folded condensed step (`cfcore.condensed_step`), assumptions checked.

`fold` splits K and M at the T/q boundary, checks that A_qq^-1 is diagonal, M_Tq = M_qT = 0,
M_qq and K_qq are diagonal, the T rows come first and the prepared B and C are alpha K_Tq
diag(1/a) and alpha diag(1/a) K_qT to FOLD_RTOL, and returns None when one of these fails.
K's T rows go to ELL form (`_as_ell`, their stored zeros dropped first: Cattaneo's K_TT) and
K_qT to two entries a row (`_as_pairs`) where they fit: unrolled loops of the kernels.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore.condensed_step import WIDTHS

FOLD_RTOL = 1e-12  # B, C and the scaled flux blocks of K agree to this (x max |B|, |C|)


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


def _entries(parts, shape, scale_rows, scale_cols) -> tuple[np.ndarray, np.ndarray]:
    """(row * n_cols + col, scale_rows[row] value scale_cols[col]) of every stored entry."""
    ptr, idx, val = parts
    counts: np.ndarray = np.diff(np.asarray(ptr, dtype=np.int64))
    rows = np.repeat(np.arange(shape[0]), counts)
    cols = np.asarray(idx, dtype=np.int64)
    return rows * shape[1] + cols, scale_rows[rows] * val * scale_cols[cols]


def _matches(folded, parts, shape, scale_rows, scale_cols) -> bool:
    """True when the CSR parts `folded` equal diag(scale_rows) parts diag(scale_cols) to
    FOLD_RTOL, duplicates summed. Compared entry by entry on sorted keys: scipy's products,
    abs and difference took 0.83 of a 1.1 ms fold at 801 unknowns (carey-tsai; measured),
    more than a 100-step run saves."""
    ones = np.ones(max(shape))
    k_have, v_have = _entries(folded, shape, ones, ones)
    k_want, v_want = _entries(parts, shape, scale_rows, scale_cols)
    keys, where = np.unique(np.concatenate([k_have, k_want]), return_inverse=True)
    have = np.bincount(where[:len(k_have)], weights=v_have, minlength=len(keys))
    want = np.bincount(where[len(k_have):], weights=v_want, minlength=len(keys))
    scale = max(float(np.abs(have).max(initial=0.0)), float(np.abs(want).max(initial=0.0)))
    return float(np.abs(have - want).max(initial=0.0)) <= FOLD_RTOL * scale


def fold(K: sp.csr_matrix, M: sp.csr_matrix, parts, alpha: float | None):
    """(index arrays, value arrays, work lengths, M diagonal, pairs, ELL width) of the folded
    step in the layout of `cfcore.condensed_step`, or None when one of its assumptions fails
    (module doc; parts: `cfcore.linsolve.KernelParts`, alpha: K's factor in A)."""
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
    K_ptr, K_idx, K_val = _nonzero_rows(K.indptr[:n_T + 1], K.indices, K.data)
    width, K_idx, K_val = _as_ell(K_ptr, K_idx, K_val)
    index = [K_ptr, K_idx, qT[0], qT[1], MT[0], MT[1], parts.perm]
    values = [K_val, qT[2], MT[2], M_d if diagonal else np.zeros(0), K_qq, M_qq,
              inv_a, alpha * inv_a]
    paired = _as_pairs(*qT)
    if paired is not None:
        index[2:4], values[1] = paired[:2], paired[2]
    return index, values, [n, n_q, n_T, n_T], diagonal, paired is not None, width


def _nonzero_rows(ptr: np.ndarray, idx: np.ndarray, val: np.ndarray):
    """CSR rows (ptr over the first rows of idx, val) without their stored zeros: a
    Cattaneo K_TT is stored as the Laplacian's pattern with zero values, 5 of the 9 entries
    of a 2D T row (the T pass 66 -> 33 us at 1e4 points without them, measured)."""
    end = int(ptr[-1])
    keep = val[:end] != 0.0
    if keep.all():
        return ptr, idx[:end], val[:end]
    per_row: np.ndarray = np.diff(np.asarray(ptr, dtype=np.int64))
    rows = np.repeat(np.arange(len(ptr) - 1), per_row)
    counts = np.bincount(rows[keep], minlength=len(ptr) - 1)
    return (np.concatenate([[0], np.cumsum(counts)]), idx[:end][keep], val[:end][keep])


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
