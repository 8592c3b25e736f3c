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
from cfcore import lattice_edges as le
from cfcore.jit import AVAILABLE, njit
from cfcore.lattice_solve import TINY, LatticeSolve
from cfcore.reductions import max_abs

# columns of the edge table: g = G[e, hi] = -G[e, lo], d = D[lo, e] = -D[hi, e], K_qq, M_qq,
# 1/a, K_TT across the edge; of the point table: M's and K_TT's diagonals
_G, _D, _K_QQ, _M_QQ, _INV_A, _K_LH, _K_HL = range(7)
_M_D, _K_D = range(2)


@dataclass(frozen=True)
class LatticeFlux:
    """The runs of edges (rows: first edge, its lo, its hi, length, class) and of T points
    (first, length, class) of one class each, the classes' values (`lattice_edges.classes`:
    columns _G .. _K_HL of te, _M_D, _K_D of tp), the solve's scaling of a line, K_TT
    present, and the solve."""

    runs_e: np.ndarray
    te: np.ndarray
    runs_p: np.ndarray
    tp: np.ndarray
    rest: np.ndarray
    stiff: bool
    solve: LatticeSolve


def of(stepper) -> LatticeFlux | None:
    """The stepper's lattice flux step (`prepare`), kept on the stepper with its solve."""
    kept = getattr(stepper, "_lattice_flux", None)
    if kept is None or kept[0] is not stepper.solve:  # `with_dt` copies: another solve
        kept = stepper._lattice_flux = (stepper.solve, prepare(stepper))
    return kept[1]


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
    lo, hi = le.edges(shape)
    if n - n_T != len(lo):
        return None
    (TT, Tq), (qT, _) = (cf._cut(K.indptr, K.indices, K.data, a, b, n_T)
                         for a, b in ((0, n_T), (n_T, n)))
    G, D = le.per_edge(qT, True, lo, hi), le.per_edge(Tq, False, lo, hi)
    S = le.stiffness(TT, lo, hi, n_T)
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
        return None  # pairwise differences: one value an edge
    edge = le.classes(np.stack([G[1], D[0], seg(cs._K_QQ), seg(cs._M_QQ), inv_a, K_lh,
                                K_hl], axis=1), le.edge_keys(shape))
    point = le.classes(np.stack([seg(cs._M_D), K_d], axis=1), le.point_keys(shape))
    if edge is None or point is None:
        return None
    runs_e = le.runs_of(edge[0], lo, hi)
    runs_p = le.runs_of(point[0], np.arange(n_T), np.arange(n_T))[:, [1, 3, 4]]
    return LatticeFlux(runs_e, edge[1], runs_p, point[1],
                       np.ascontiguousarray(inner.inv_w_rest.reshape(-1)), stiff, inner)


@njit(cache=True, nogil=True)
def _scatter(b, z, runs, te, n_T, stiff):  # pragma: no cover
    """b at the lo and hi points of every run of edges: minus D z_q (and K_TT w_T across
    the edges); one loop each, unit strides (the two in one loop alias along the last
    axis, hi of an edge the lo of the next)."""
    for r in range(runs.shape[0]):
        e, lo, hi, n, k = runs[r, 0], runs[r, 1], runs[r, 2], runs[r, 3], runs[r, 4]
        zq = z[n_T + e:n_T + e + n]
        bl, bh = b[lo:lo + n], b[hi:hi + n]
        d = te[k, _D]
        for t in range(n):
            bl[t] -= d * zq[t]
        for t in range(n):
            bh[t] += d * zq[t]
        if stiff:
            wl, wh = z[lo:lo + n], z[hi:hi + n]
            k_lh, k_hl = te[k, _K_LH], te[k, _K_HL]
            for t in range(n):
                bl[t] -= k_lh * wh[t]
            for t in range(n):
                bh[t] -= k_hl * wl[t]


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
def _points(b, z, v, base, base_T, runs, tp, w_new, w_old, stiff):  # pragma: no cover
    """b = (W1 + (1 - W1)) base_T - M_TT v_T - diag(K_TT) w_T on the T points."""
    for r in range(runs.shape[0]):
        i0, n, k = runs[r, 0], runs[r, 1], runs[r, 2]
        m_d, k_d = tp[k, _M_D], (tp[k, _K_D] if stiff else 0.0)
        bs, vs, zs, fs = b[i0:i0 + n], v[i0:i0 + n], z[i0:i0 + n], base[i0:i0 + n]
        for t in range(n):
            acc = m_d * vs[t]
            if stiff:
                acc += k_d * zs[t]
            if base_T:
                load = w_new * fs[t]
                if w_old != 0.0:
                    load += w_old * fs[t]
                bs[t] = load - acc
            else:
                bs[t] = -acc


@njit(cache=True, nogil=True)
def rhs(runs_e, te, runs_p, tp, rest, stiff, I, io, F, fo, work, wo, u, v, base, base_T,
        base_q, base_rate, rate_w, scal, E_idx, E_val, E_cnt, j):  # pragma: no cover
    """The solve's input W_rest^-1 b_T, flushed, into b (the packed step's work), the loads
    R_n = base + S_j, R_{n+1} = base + S_{j+1} (`cfcore.condensed_step.rhs_folded_sparse`;
    base_T, base_q: base has nonzero T, flux rows); returns sum rate_w |R_{n+1}|."""
    z, rq, b = cs._seg(work, wo, cs._Z), cs._seg(work, wo, cs._RQ), cs._seg(work, wo, cs._B)
    n_T = b.shape[0]
    if scal[cs.CACHED] == 0.0:  # else the last q pass left z and the load-free r_q
        cs._fresh_q(I, io, F, fo, work, wo, u, v, scal)
    scal[cs.CACHED] = 0.0
    w_new, w_old = scal[0], scal[1]
    _loads_q(z, rq, cs._seg(F, fo, cs._BETA), base, base_q, E_idx, E_val, E_cnt, j, w_new,
             w_old, n_T)
    _points(b, z, v, base, base_T, runs_p, tp, w_new, w_old, stiff)
    _scatter(b, z, runs_e, te, n_T, stiff)
    _scaled(b, rest)
    nr = rest.shape[0]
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
def _edges_q(runs, te, y, z, u, v, rq, n_T, c_w, c_v, c_dv, alpha):  # pragma: no cover
    """dv_q, u_q, v_q of every run of edges and the next step's load-free r_q and z_q
    (`cfcore.condensed_step._back` on the edges: unit strides, no gathers)."""
    for r in range(runs.shape[0]):
        e, lo, hi, n, k = runs[r, 0], runs[r, 1], runs[r, 2], runs[r, 3], runs[r, 4]
        g, inv_a, m_qq, k_qq = te[k, _G], te[k, _INV_A], te[k, _M_QQ], te[k, _K_QQ]
        beta = alpha * inv_a  # bitwise the fold's (checked in `prepare`)
        yl, yh, zl, zh = y[lo:lo + n], y[hi:hi + n], z[lo:lo + n], z[hi:hi + n]
        uq, vq = u[n_T + e:n_T + e + n], v[n_T + e:n_T + e + n]
        zq, rqe = z[n_T + e:n_T + e + n], rq[e:e + n]
        for t in range(n):
            d = inv_a * (rqe[t] - alpha * (g * (yh[t] - yl[t])))
            ui = uq[t] + c_v * vq[t] + c_dv * d
            vi = vq[t] + d
            uq[t] = ui
            vq[t] = vi
            wk = ui + c_w * vi
            pk = -m_qq * vi - k_qq * wk - g * (zh[t] - zl[t])
            rqe[t] = pk
            zq[t] = wk + beta * pk


@njit(cache=True, nogil=True)
def back(runs_e, te, work, wo, y, u, v, scal):  # pragma: no cover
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
    _edges_q(runs_e, te, y, z, u, v, rq, n_T, c_w, c_v, c_dv, alpha)
    scal[cs.CACHED] = 1.0
    return max_abs(u)
