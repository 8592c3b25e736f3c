"""The right-hand side of a lattice Fourier step from K's stencil, without its CSR arrays.

On a rectangle or box lattice with insulated (or flux) walls the pairwise K is a Kronecker
sum (`cfcore.lattice_solve`, there with c_0 = 0), so that with the per-axis weights
w_a = (1/2, 1, ..., 1, 1/2) and x = u_n + L4W1 dt v_n

    (K x)_p = c_0 W_p x_p + sum_k c_k (prod_{a != k} w_a(p_a)) (K_k x)_p,
    r_p = W1 R_{n+1,p} + (1-W1) R_{n,p} - M_p v_p - (K x)_p          (thesis eq. (33))

is one pass over u, v, the two loads and M: the CSR product reads 12 bytes a stored entry
besides (60 of the ~100 MB a step of the 1e6 plate) and `cfcore.step_kernels.rhs_reduced`
makes two more passes (x, then the copy r -> b). It serves when nothing is condensed or
permuted (the Fourier step), M is diagonal and K is recognised as a Kronecker sum to
`lattice_solve.MATCH_RTOL`; the update after the solve is then u += L4 dt v + L5 dt y,
v += y with y the solve's result itself. The stencil sums in another order than the CSR
product: both agree to round-off (tests/cfcore/test_lattice_step.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cfcore.lattice_solve import TINY, LatticeSolve, lattice_form
from cfcore.step_kernels import AVAILABLE, njit


@dataclass(frozen=True)
class LatticeStep:
    """K's stencil on a (1, m0, m1) or (m0, m1, m2) lattice and the diagonal of M."""

    shape: np.ndarray  # (3,) int64, padded with leading 1s
    c: np.ndarray  # (4,): c_0, then c_k per padded axis (0 on a padded axis)
    M_d: np.ndarray
    inv_rest: np.ndarray  # the solve's W_rest^-1, flat over the transformed axes
    rest_j: int  # its stride along the padded axis 1 (0 when that axis is the recursion's)
    solve: LatticeSolve


def of(stepper) -> LatticeStep | None:
    """The stepper's stencil step (`prepare`), prepared once and kept on the stepper with
    its factor (an operator's, not a run's, preparation: 5 ms at 1e5 unknowns)."""
    kept = getattr(stepper, "_lattice_step", None)
    if kept is None or kept[0] is not stepper.solve:  # `with_dt` copies: another solve
        kept = stepper._lattice_step = (stepper.solve, prepare(stepper))
    return kept[1]


def prepare(stepper) -> LatticeStep | None:
    """The stencil step of `stepper`, or None where it does not apply (module doc); built
    once per stepper (one compiled pass over K's entries, `lattice_form`)."""
    if not AVAILABLE:
        return None
    solve = stepper.solve
    inner = getattr(solve, "inner", None)
    if not isinstance(inner, LatticeSolve) or solve.condensed or stepper.M_diag is None:
        return None
    if len(stepper.alg) or solve.reduced_n != len(stepper.f):
        return None
    parts = solve.kernel_parts()
    nb = len(parts.perm)
    if len(parts.q) or not (np.array_equal(parts.p, np.arange(nb))
                            and np.array_equal(parts.perm, np.arange(nb))):
        return None
    form = lattice_form(stepper.K_ff, positive=False)
    if form is None or form.shape != inner.form.shape:
        return None
    pad = 3 - len(form.shape)
    shape = np.array((1,) * pad + form.shape, dtype=np.int64)
    c = np.array((form.c0,) + (0.0,) * pad + form.c)
    return LatticeStep(shape, c, np.ascontiguousarray(stepper.M_diag, dtype=np.float64),
                       np.ascontiguousarray(inner.inv_w_rest.reshape(-1)),
                       int(shape[2]) if pad == 0 else 0, inner)


def step(ls: LatticeStep, u, v, R_n, R_new, rate_w, scal, b) -> tuple[float, float]:
    """One step in place on u, v: (max |u_{n+1}|, rate); b: a work array of u's size."""
    rate = rhs(ls.shape, ls.c, ls.M_d, ls.inv_rest, ls.rest_j, u, v, R_n, R_new, rate_w,
               scal, b)
    y = ls.solve.core(b)
    return update(y, u, v, scal), rate


@njit(cache=True, nogil=True)
def _second(u, v, c_v, p, i, m, s):  # pragma: no cover
    """(K_k x)_p, x = u + c_v v, along an axis of m points, stride s, index i (insulated
    ends: K_k = tridiag(-1, 2, -1) with 1 at both ends)."""
    if m == 1:
        return 0.0
    xp = u[p] + c_v * v[p]
    if i == 0:
        return xp - (u[p + s] + c_v * v[p + s])
    if i == m - 1:
        return xp - (u[p - s] + c_v * v[p - s])
    return 2.0 * xp - (u[p - s] + c_v * v[p - s]) - (u[p + s] + c_v * v[p + s])


@njit(cache=True, nogil=True)
def _point(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, scal, b, i, j,
           k):  # pragma: no cover
    """b at lattice point (i, j, k), any position (the ends of the last axis)."""
    c_v = scal[2]
    m0, m1, m2 = shape[0], shape[1], shape[2]
    s0, s1 = m1 * m2, m2
    w0 = 0.5 if (m0 > 1 and (i == 0 or i == m0 - 1)) else 1.0
    w1 = 0.5 if (m1 > 1 and (j == 0 or j == m1 - 1)) else 1.0
    w2 = 0.5 if (m2 > 1 and (k == 0 or k == m2 - 1)) else 1.0
    p = i * s0 + j * s1 + k
    acc = c[0] * w0 * w1 * w2 * (u[p] + c_v * v[p])
    acc += c[1] * (w1 * w2) * _second(u, v, c_v, p, i, m0, s0)
    acc += c[2] * (w0 * w2) * _second(u, v, c_v, p, j, m1, s1)
    acc += c[3] * (w0 * w1) * _second(u, v, c_v, p, k, m2, 1)
    r = (scal[0] * R_new[p] + scal[1] * R_n[p] - M_d[p] * v[p] - acc) * inv_rest[j * rest_j + k]
    b[p] = r if abs(r) >= TINY else 0.0


@njit(cache=True, nogil=True)
def _ends(i, m, s):  # pragma: no cover
    """(weight, diagonal count, lower offset, upper offset, lower on, upper on) of index i
    on an axis of m points, stride s: a missing neighbour points at p with weight 0."""
    if m == 1:
        return 1.0, 0.0, 0, 0, 0.0, 0.0
    lo, hi = (0, 0.0) if i == 0 else (s, 1.0)
    up, on = (0, 0.0) if i == m - 1 else (s, 1.0)
    end = i == 0 or i == m - 1
    return (0.5 if end else 1.0), (1.0 if end else 2.0), lo, up, hi, on


@njit(cache=True, nogil=True)
def _line(u, v, R_n, R_new, M_d, inv, b, start, n, offs, a, w_new, w_old,
          c_v):  # pragma: no cover
    """The interior points start .. start + n - 1 of a line: views at fixed offsets, so the
    loop index is never negative (a signed neighbour index p - s cost a wrap-around check
    per access and no vector code: slower than the CSR product, measured)."""
    lo0, up0, lo1, up1 = offs
    diag, a0l, a0u, a1l, a1u, a2 = a
    end = start + n
    uc, vc = u[start:end], v[start:end]
    ua, va = u[start - lo0:end - lo0], v[start - lo0:end - lo0]
    ub, vb = u[start + up0:end + up0], v[start + up0:end + up0]
    ud, vd = u[start - lo1:end - lo1], v[start - lo1:end - lo1]
    ue, ve = u[start + up1:end + up1], v[start + up1:end + up1]
    ul, vl = u[start - 1:end - 1], v[start - 1:end - 1]
    ur, vr = u[start + 1:end + 1], v[start + 1:end + 1]
    Rn, Rw, Md, bo = R_n[start:end], R_new[start:end], M_d[start:end], b[start:end]
    for q in range(n):
        acc = (diag * (uc[q] + c_v * vc[q])
               - a0l * (ua[q] + c_v * va[q]) - a0u * (ub[q] + c_v * vb[q])
               - a1l * (ud[q] + c_v * vd[q]) - a1u * (ue[q] + c_v * ve[q])
               - a2 * ((ul[q] + c_v * vl[q]) + (ur[q] + c_v * vr[q])))
        r = (w_new * Rw[q] + w_old * Rn[q] - Md[q] * vc[q] - acc) * inv[q]
        bo[q] = r if abs(r) >= TINY else 0.0


@njit(cache=True, nogil=True)
def rhs(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, rate_w, scal,
        b):  # pragma: no cover
    """b = W_rest^-1 r of the module doc, flushed as `LatticeSolve` does, x = u + c_v v
    formed where it is read; returns sum rate_w |R_new| (NaN when the load is not finite)."""
    rate = 0.0
    for p in range(u.shape[0]):  # its own loop: a reduction in the line loop kept that
        rate += rate_w[p] * abs(R_new[p])  # from vector code (325 -> 425 us at 1e5)
    _dense(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, scal, b)
    return rate


@njit(cache=True, nogil=True)
def rhs_sparse(shape, c, M_d, inv_rest, rest_j, u, v, base, base_rate, rate_w, scal, E_idx,
               E_val, E_cnt, j, b):  # pragma: no cover
    """`rhs` with the loads R_n = base + S_j, R_{n+1} = base + S_{j+1}, S_j the entries
    E_idx[j, :E_cnt[j]], E_val[...] (`cfcore.sparse_loads`): the dense pass reads base once,
    the sources' entries are added after it; base_rate = sum rate_w |base|."""
    w_new, w_old = scal[0], scal[1]
    _dense(shape, c, M_d, inv_rest, rest_j, u, v, base, base, scal, b)
    rest = inv_rest.shape[0]
    rate = base_rate
    for t in range(E_cnt[j + 1]):
        p, q = E_idx[j + 1, t], E_val[j + 1, t]
        rate += rate_w[p] * (abs(base[p] + q) - abs(base[p]))
        b[p] += w_new * q * inv_rest[p % rest]
    for t in range(E_cnt[j]):
        p = E_idx[j, t]
        b[p] += w_old * E_val[j, t] * inv_rest[p % rest]
    return rate


@njit(cache=True, nogil=True)
def _dense(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, scal, b):  # pragma: no cover
    """b of `rhs` without the rate. Along the last axis the interior points take one
    branch-free loop (neighbours and weights fixed per line)."""
    w_new, w_old, c_v = scal[0], scal[1], scal[2]
    m0, m1, m2 = shape[0], shape[1], shape[2]
    s0, s1 = m1 * m2, m2
    for i in range(m0):
        w0, e0, lo0, up0, h0, g0 = _ends(i, m0, s0)
        for j in range(m1):
            w1, e1, lo1, up1, h1, g1 = _ends(j, m1, s1)
            base = i * s0 + j * s1
            _point(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, scal, b, i, j, 0)
            if m2 > 1:
                _point(shape, c, M_d, inv_rest, rest_j, u, v, R_n, R_new, scal, b, i, j,
                       m2 - 1)
            diag = c[0] * w0 * w1 + c[1] * w1 * e0 + c[2] * w0 * e1 + 2.0 * c[3] * w0 * w1
            a0l, a0u = c[1] * w1 * h0, c[1] * w1 * g0
            a1l, a1u = c[2] * w0 * h1, c[2] * w0 * g1
            a2 = c[3] * w0 * w1
            rj = j * rest_j
            _line(u, v, R_n, R_new, M_d, inv_rest[rj + 1:rj + m2 - 1], b, base + 1, m2 - 2,
                  (lo0, up0, lo1, up1), (diag, a0l, a0u, a1l, a1u, a2), w_new, w_old, c_v)


@njit(cache=True, nogil=True)
def update(y, u, v, scal):  # pragma: no cover
    """u += L4 dt v + L5 dt y, v += y in place with y flushed as `LatticeSolve` does;
    returns max |u| (inf when not finite)."""
    c_v, c_dv = scal[3], scal[4]
    biggest = 0.0
    finite = True
    for i in range(u.shape[0]):
        dv = y[i] if abs(y[i]) >= TINY else 0.0
        ui = u[i] + c_v * v[i] + c_dv * dv
        u[i] = ui
        v[i] += dv
        a = abs(ui)
        if not a < np.inf:
            finite = False
        elif a > biggest:
            biggest = a
    return biggest if finite else np.inf
