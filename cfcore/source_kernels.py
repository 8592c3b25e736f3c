"""A moving source's rows for a group of steps in one compiled loop (`cfcore.source_batch`).

For each step j of a group sharing one candidate set (the points within 1.5 reach of the
group's anchor) and each candidate i within the reach of the centre c_j,

    g_ji = exp(-|x_i - c_j|^2 / r_s^2)      (gaussian, truncated-gaussian sampled at points)
         = 1                                (uniform disc sampled at points)
         = int_{C_i} g(x - c_j) dx / |C_i|  (hard-edged profile averaged over lattice cells,
                                             `cfcore.cell_kernels`)
    q_ji = T_j g_ji w_i / sum_k g_jk w_k   (renormalised to the body's power T_j, erratum E6)
         = T_j g_ji w_i                     (the thesis's q_max, `normalise=False`)

added into out[row_j, i] (times the power history's scale, when it has one). The numpy
version spent ~30 array operations a group on (steps x candidates) temporaries: 30 of the 50
us a step of the loads on the 1e4 square path (measured). The sums run in the candidates'
order as `np.bincount` does; only libm's exp and erf against numpy's and scipy's differ
(round-off, tests/cfcore/test_load_batch.py).
"""

from __future__ import annotations

import math

import numpy as np

from cfcore.cell_kernels import cell_2d, cell_3d
from cfcore.step_kernels import njit

POINT_EXP, POINT_ONE, CELL = 0, 1, 2


@njit(cache=True, nogil=True)
def _cell(uniform, radius, cen, lo, hi, i, xi, wq, bp):  # pragma: no cover
    """The mean of g over cell i for a centre cen (`cfcore.cell_kernels`)."""
    size = 1.0
    for a in range(lo.shape[1]):
        size *= hi[i, a] - lo[i, a]
    if lo.shape[1] == 2:
        return cell_2d(uniform, radius, cen, lo, hi, i, xi, wq, bp) / size
    return cell_3d(uniform, radius, cen, lo, hi, i, xi, wq) / size


@njit(cache=True, nogil=True)
def group_rows(kind, uniform, radius, reach, pts, cand, c, lo, hi, xi, wq, weights, target,
               renormalise, scale, rows, out, empty, E_idx, E_val, E_cnt):  # pragma: no cover
    """Add the rows of the module doc into out, or, when E_idx has rows, store them as
    entries E_idx[row, :E_cnt[row]], E_val[...] (`cfcore.sparse_loads`); empty[j] = True
    where no candidate is within reach of c_j (nothing added: the caller puts T_j on the
    nearest point)."""
    nc, d = cand.shape[0], c.shape[1]
    gw = np.empty(nc)
    sel = np.empty(nc, np.int64)
    bp = np.empty(8)
    reach2, r2s = reach * reach, radius * radius
    for j in range(c.shape[0]):
        count, total = 0, 0.0
        for t in range(nc):
            i = cand[t]
            r2 = 0.0
            for a in range(d):
                r2 += (pts[i, a] - c[j, a]) ** 2
            if not r2 <= reach2:
                continue
            if kind == CELL:  # the exp and the 1 inline (a call per point was 4x slower)
                g = _cell(uniform, radius, c[j], lo, hi, i, xi, wq, bp)
            else:
                g = math.exp(-r2 / r2s) if kind == POINT_EXP else 1.0
            val = g * weights[i]
            gw[count] = val
            sel[count] = i
            count += 1
            total += val
        empty[j] = renormalise and not total > 0.0
        if not empty[j]:
            _emit(j, rows[j], count, total, gw, sel, target, renormalise, scale, out, E_idx,
                  E_val, E_cnt)


@njit(cache=True, nogil=True)
def _emit(j, row, count, total, gw, sel, target, renormalise, scale, out, E_idx, E_val,
          E_cnt):  # pragma: no cover
    """Step j's values q into out[row] or its entries (`group_rows`)."""
    entries = E_idx.shape[0] > 0
    for t in range(count):
        q = target[j] * gw[t] / total if renormalise else target[j] * gw[t]
        if scale.shape[0]:
            q *= scale[j]
        if entries:
            E_idx[row, t], E_val[row, t] = sel[t], q
        else:
            out[row, sel[t]] += q
    if entries:
        E_cnt[row] = count


@njit(cache=True, nogil=True)
def centres(start, until, vel, times, out):  # pragma: no cover
    """out[j] = the centre at times[j] (`source_batch.positions`: the same operations in the
    same order, leg by leg)."""
    for j in range(times.shape[0]):
        t = times[j]
        for a in range(out.shape[1]):
            out[j, a] = start[a]
        t_prev = 0.0
        for k in range(until.shape[0]):
            span = max(min(t, until[k]) - t_prev, 0.0)
            for a in range(out.shape[1]):
                out[j, a] = out[j, a] + span * vel[k, a]
            t_prev = until[k]


@njit(cache=True, nogil=True)
def inside_box(c, rho, size, inside):  # pragma: no cover
    """inside[j] = every c[j, a] - rho >= 0 and c[j, a] + rho <= size[a] (`source_batch`)."""
    for j in range(c.shape[0]):
        ok = True
        for a in range(c.shape[1]):
            ok = ok and c[j, a] - rho >= 0.0 and c[j, a] + rho <= size[a]
        inside[j] = ok
