"""The folded condensed step on a lattice: the flux blocks as the edges of the lattice stencil.

On a rectangle or box lattice the pairwise fluxes are the edges of the (2d + 1)-point stencil,
numbered axis by axis, each axis's edges in the lattice order of their lower point lo (the
upper one hi = lo + s_a). The flux blocks D = K_Tq and G = K_qT then hold two entries an
edge e, D[lo, e], D[hi, e] and G[e, lo], G[e, hi], and K_TT (Jeffreys: a Laplacian; Cattaneo:
none) two off the diagonal, K[lo, hi], K[hi, lo]: values per edge, no index arrays. The
folded step of `cfcore.condensed_step` (thesis eq. (33); z = [w_T, w_q + beta r_q])

    b_T = W_rest^-1 (R_T - M_TT v_T - K_TT w_T - D z_q)      (flushed; the solve's input)
    dv_T = LatticeSolve.core(b_T),  dv_q = (r_q - alpha G dv_T) / a

is then a pass over the T points and one per run of edges (along an axis the lo and hi of
consecutive edges are consecutive points: loops of unit stride, no gathers), with the
lattice solve's scaling and flush (`LatticeSolve.__call__`) folded into those passes, as
`cfcore.lattice_step` does for the Fourier step; the loads come as base + a source's entries
(`cfcore.sparse_loads`). `prepare` recognises the pattern from the prepared arrays of the
folded step (the q rows in the canonical edge order, every entry of D, G, K_TT on its edge)
or returns None, and the general folded kernels serve. The passes sum in another order than
the CSR rows: the two agree to round-off (tests/cfcore/test_lattice_flux.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfcore import condensed_fold as cf
from cfcore import condensed_step as cs
from cfcore.jit import AVAILABLE, njit
from cfcore.lattice_solve import TINY, LatticeSolve
from cfcore.reductions import max_abs

# value segments: per edge g = G[e, hi] = -G[e, lo], d = D[lo, e] = -D[hi, e], K_TT across
# it; per T point K_TT's and M's diagonals; per edge K_qq, M_qq, 1/a; the solve's scaling
_G, _D, _K_LH, _K_HL, _K_D, _M_D, _K_QQ, _M_QQ, _INV_A, _REST = range(10)


@dataclass(frozen=True)
class LatticeFlux:
    """The lattice's shape (3,) padded with leading 1s, the first edge of each padded axis
    (4,: the last one the edge count), the packed values, K_TT present, and the solve."""

    shape: np.ndarray
    e0: np.ndarray
    V: np.ndarray
    vo: np.ndarray
    stiff: bool
    solve: LatticeSolve


def of(stepper) -> LatticeFlux | None:
    """The stepper's lattice flux step (`prepare`), kept on the stepper with its solve."""
    kept = getattr(stepper, "_lattice_flux", None)
    if kept is None or kept[0] is not stepper.solve:  # `with_dt` copies: another solve
        kept = stepper._lattice_flux = (stepper.solve, prepare(stepper))
    return kept[1]


def edges(shape: tuple[int, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(lo, hi, first edge of each axis + the count) of a lattice, in the canonical order."""
    idx = np.arange(int(np.prod(shape))).reshape(shape)
    lo, hi, first = [], [], [0]
    for a in range(len(shape)):
        cut = [slice(None)] * len(shape)
        cut[a] = slice(0, -1)
        lo.append(idx[tuple(cut)].ravel())
        cut[a] = slice(1, None)
        hi.append(idx[tuple(cut)].ravel())
        first.append(first[-1] + lo[-1].size)
    return np.concatenate(lo), np.concatenate(hi), np.array(first)


def _per_edge(parts, rows_are_edges: bool, lo, hi, n_T: int):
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


def _stiffness(parts, lo, hi, n_T: int):
    """(K[lo, hi], K[hi, lo], diagonal) of K_TT per edge, None when an entry is neither on
    the diagonal nor on an edge; all None when K_TT holds no nonzero entry."""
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


def prepare(stepper) -> LatticeFlux | None:
    """The lattice flux step of a folded stepper whose solve is the lattice's, or None
    (module doc); one pass over the flux blocks' entries, once per stepper."""
    if not AVAILABLE or not stepper.fused():
        return None
    p, inner = stepper._packed, stepper.solve.inner
    if not (p.folded and isinstance(inner, LatticeSolve) and p.scal[cs.NATURAL] > 0.0
            and p.scal[5] > 0.0 and len(inner.form.shape) in (2, 3)):
        return None
    shape = inner.form.shape
    n_T = int(np.prod(shape))
    K = stepper.K_ff
    n = K.shape[0]
    lo, hi, first = edges(shape)
    if n - n_T != len(lo):
        return None
    (TT, Tq), (qT, _) = (cf._cut(K.indptr, K.indices, K.data, a, b, n_T)
                         for a, b in ((0, n_T), (n_T, n)))
    G, D, S = _per_edge(qT, True, lo, hi, n_T), _per_edge(Tq, False, lo, hi, n_T), \
        _stiffness(TT, lo, hi, n_T)
    if G is None or D is None or S is None:
        return None
    stiff = len(S) > 0
    n_e = len(lo)
    K_lh, K_hl, K_d = S if stiff else (np.zeros(n_e), np.zeros(n_e), np.zeros(n_T))

    def seg(k):
        return p.F[p.fo[k]:p.fo[k + 1]]

    beta, inv_a = seg(cs._BETA), seg(cs._INV_A)
    if not (np.array_equal(G[1], -G[0]) and np.array_equal(D[1], -D[0])
            and np.array_equal(beta, p.scal[cs.ALPHA] * inv_a)):
        return None  # pairwise differences: one value an edge (the passes read 5, not 8)
    V, vo = cs_pack([G[1], D[0], K_lh, K_hl, K_d, seg(cs._M_D), seg(cs._K_QQ),
                     seg(cs._M_QQ), inv_a, np.ascontiguousarray(inner.inv_w_rest.reshape(-1))])
    pad = 3 - len(shape)
    e0 = np.concatenate([np.zeros(pad, dtype=np.int64), first]).astype(np.int64)
    return LatticeFlux(np.array((1,) * pad + shape, dtype=np.int64), e0, V, vo, stiff, inner)


def cs_pack(arrays) -> tuple[np.ndarray, np.ndarray]:
    """The arrays in one (values, offsets): one argument for the kernels."""
    offs = np.cumsum([0] + [len(a) for a in arrays]).astype(np.int64)
    return np.concatenate(arrays).astype(np.float64), offs


@njit(cache=True, nogil=True)
def _seg(a, offs, k):  # pragma: no cover
    return a[offs[k]:offs[k + 1]]


@njit(cache=True, nogil=True)
def _runs(shape, e0, a):  # pragma: no cover
    """(first edge, its lo, run length, count of runs, edge step, lo step, stride) of the
    runs of edges along padded axis a: consecutive edges, consecutive lo points."""
    m0, m1, m2 = shape[0], shape[1], shape[2]
    if a == 0:
        return e0[0], 0, (m0 - 1) * m1 * m2, 1, 0, 0, m1 * m2
    if a == 1:
        return e0[1], 0, (m1 - 1) * m2, m0, (m1 - 1) * m2, m1 * m2, m2
    return e0[2], 0, m2 - 1, m0 * m1, m2 - 1, m2, 1


@njit(cache=True, nogil=True)
def _scatter(b, z, V, vo, e, lo, hi, n, n_T, stiff):  # pragma: no cover
    """b at the lo and hi points of n consecutive edges from e: minus D z_q (and K_TT w_T
    across the edges); one loop each, unit strides (the two in one loop alias along the
    last axis, hi of an edge the lo of the next)."""
    zq = z[n_T + e:n_T + e + n]
    bl, bh = b[lo:lo + n], b[hi:hi + n]
    d = _seg(V, vo, _D)[e:e + n]
    for t in range(n):
        bl[t] -= d[t] * zq[t]
    for t in range(n):
        bh[t] += d[t] * zq[t]
    if stiff:
        wl, wh = z[lo:lo + n], z[hi:hi + n]
        k_lh, k_hl = _seg(V, vo, _K_LH)[e:e + n], _seg(V, vo, _K_HL)[e:e + n]
        for t in range(n):
            bl[t] -= k_lh[t] * wh[t]
        for t in range(n):
            bh[t] -= k_hl[t] * wl[t]


@njit(cache=True, nogil=True)
def _loads_q(z, rq, beta, base, base_q, E_idx, E_val, E_cnt, j, w_new, w_old,
             n_T):  # pragma: no cover
    """The flux rows' loads (base, and entries of steps j, j + 1) added to r_q and z_q."""
    if base_q:
        for k in range(rq.shape[0]):
            load = base[n_T + k]
            rq[k] += load
            z[n_T + k] += beta[k] * load
    cs._entries_q(z, rq, beta, E_idx[j + 1], E_val[j + 1], E_cnt[j + 1], w_new, n_T)
    if w_old != 0.0:
        cs._entries_q(z, rq, beta, E_idx[j], E_val[j], E_cnt[j], w_old, n_T)


@njit(cache=True, nogil=True)
def _scaled(b, rest):  # pragma: no cover
    """b *= W_rest^-1 line by line (rest: one line's scaling), subnormals flushed."""
    nr = rest.shape[0]
    for line in range(b.shape[0] // nr):
        bl = b[line * nr:(line + 1) * nr]
        for k in range(nr):
            x = bl[k] * rest[k]
            bl[k] = x if abs(x) >= TINY else 0.0


@njit(cache=True, nogil=True)
def rhs(shape, e0, V, vo, stiff, I, io, F, fo, work, wo, u, v, base, base_q, base_rate,
        rate_w, scal, E_idx, E_val, E_cnt, j):  # pragma: no cover
    """The solve's input W_rest^-1 b_T, flushed, into b (the packed step's work), the loads
    R_n = base + S_j, R_{n+1} = base + S_{j+1} (`cfcore.condensed_step.rhs_folded_sparse`);
    returns sum rate_w |R_{n+1}|."""
    z, rq, b = cs._seg(work, wo, cs._Z), cs._seg(work, wo, cs._RQ), cs._seg(work, wo, cs._B)
    n_T = b.shape[0]
    if scal[cs.CACHED] == 0.0:  # else the last q pass left z and the load-free r_q
        cs._fresh_q(I, io, F, fo, work, wo, u, v, scal)
    scal[cs.CACHED] = 0.0
    w_new, w_old = scal[0], scal[1]
    _loads_q(z, rq, cs._seg(F, fo, cs._BETA), base, base_q, E_idx, E_val, E_cnt, j, w_new, w_old,
             n_T)
    M_d, K_d = _seg(V, vo, _M_D), _seg(V, vo, _K_D)
    for i in range(n_T):
        load = w_new * base[i]
        if w_old != 0.0:
            load += w_old * base[i]
        acc = M_d[i] * v[i]
        if stiff:
            acc += K_d[i] * z[i]
        b[i] = load - acc
    for a in range(3):
        first, _, length, count, e_step, lo_step, s = _runs(shape, e0, a)
        for r in range(count):
            _scatter(b, z, V, vo, first + r * e_step, r * lo_step, r * lo_step + s, length,
                     n_T, stiff)
    rest = _seg(V, vo, _REST)
    nr = rest.shape[0]
    _scaled(b, rest)
    rate = base_rate
    for t in range(E_cnt[j + 1]):
        p, q = E_idx[j + 1, t], E_val[j + 1, t]
        rate += rate_w[p] * (abs(base[p] + q) - abs(base[p]))
        if p < n_T:
            b[p] += w_new * q * rest[p % nr]
    if w_old != 0.0:
        for t in range(E_cnt[j]):
            p = E_idx[j, t]
            if p < n_T:
                b[p] += w_old * E_val[j, t] * rest[p % nr]
    return rate


@njit(cache=True, nogil=True)
def _edges_q(V, vo, y, z, u, v, rq, e, lo, hi, n, n_T, c_w, c_v, c_dv,
             alpha):  # pragma: no cover
    """dv_q, u_q, v_q of n consecutive edges from e and the next step's load-free r_q and
    z_q (`cfcore.condensed_step._back` on the edges: unit strides, no gathers)."""
    g, inv_a = _seg(V, vo, _G)[e:e + n], _seg(V, vo, _INV_A)[e:e + n]
    M_qq, K_qq = _seg(V, vo, _M_QQ)[e:e + n], _seg(V, vo, _K_QQ)[e:e + n]
    yl, yh, zl, zh = y[lo:lo + n], y[hi:hi + n], z[lo:lo + n], z[hi:hi + n]
    uq, vq = u[n_T + e:n_T + e + n], v[n_T + e:n_T + e + n]
    zq, rqe = z[n_T + e:n_T + e + n], rq[e:e + n]
    for t in range(n):
        g_dv = g[t] * (yh[t] - yl[t])
        g_w = g[t] * (zh[t] - zl[t])
        d = inv_a[t] * (rqe[t] - alpha * g_dv)
        ui = uq[t] + c_v * vq[t] + c_dv * d
        vi = vq[t] + d
        uq[t] = ui
        vq[t] = vi
        wk = ui + c_w * vi
        pk = -M_qq[t] * vi - K_qq[t] * wk - g_w
        rqe[t] = pk
        zq[t] = wk + (alpha * inv_a[t]) * pk  # beta, bitwise (checked in `prepare`)


@njit(cache=True, nogil=True)
def back(shape, e0, V, vo, work, wo, y, u, v, scal):  # pragma: no cover
    """u, v advanced in place from the solve's y = dv_T (flushed here, in place), z and
    the next step's load-free r_q left in the work array; returns max |u|."""
    z, rq = cs._seg(work, wo, cs._Z), cs._seg(work, wo, cs._RQ)
    n_T = y.shape[0]
    c_w, c_v, c_dv, alpha = scal[2], scal[3], scal[4], scal[cs.ALPHA]
    for i in range(n_T):
        d = y[i] if abs(y[i]) >= TINY else 0.0
        y[i] = d
        ui = u[i] + c_v * v[i] + c_dv * d
        vi = v[i] + d
        u[i] = ui
        v[i] = vi
        z[i] = ui + c_w * vi
    for a in range(3):
        first, _, length, count, e_step, lo_step, s = _runs(shape, e0, a)
        for r in range(count):
            _edges_q(V, vo, y, z, u, v, rq, first + r * e_step, r * lo_step,
                     r * lo_step + s, length, n_T, c_w, c_v, c_dv, alpha)
    scal[cs.CACHED] = 1.0
    return max_abs(u)
