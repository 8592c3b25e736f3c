"""The compiled steps of one chunk of `cfcore.step_loop`, one function per kind of step.

Each runs steps j0.. of a chunk and returns the first step to hand to Python's checks (a
non-finite rate, max |u| past the growth guard's global trigger), or the chunk length:
`march_chunk` the whole step compiled around the banded LU (1D), `solve_chunk` two compiled
calls around a solve called from Python, `lattice_chunk` / `lattice_sparse_chunk` the
stencil step of a lattice Fourier step (`cfcore.lattice_step`; its loads dense or as
entries, `cfcore.sparse_loads`), `folded_sparse_chunk` the folded condensed step
(`cfcore.condensed_step`) with its loads as entries. The probes and the guard's bound are
those of `finish`.
"""

from __future__ import annotations

import numpy as np

from cfcore import condensed_step, lattice_flux, lattice_step
from cfcore import step_kernels as kern
from cfcore.banded import band_solve

njit = kern.njit


@njit(cache=True, nogil=True)
def _csr_row_dot(ptr, idx, val, x, i):  # pragma: no cover
    acc = 0.0
    for k in range(ptr[i], ptr[i + 1]):
        acc += val[k] * x[idx[k]]
    return acc


@njit(cache=True, nogil=True)
def after_solve(I, io, F, fo, work, wo, y, u, v, G, scal, gp, rates, big, probe_parts,
                probes, j, rate):  # pragma: no cover
    """Complete step j from the solve's y: u, v, the growth guard's bound and the probes;
    False when the step goes to Python's checks (a non-finite rate, max |u| past the
    guard's global trigger)."""
    biggest = kern.back_update(I, io, F, fo, work, wo, y, u, v, scal)
    return finish(u, G, gp, rates, big, probe_parts, probes, j, rate, biggest)


@njit(cache=True, nogil=True, inline="always")  # inside the banded loop: no call a step
def finish(u, G, gp, rates, big, probe_parts, probes, j, rate, biggest):  # pragma: no cover
    """The guard's bound, the trigger and the probes of step j after u, v were advanced."""
    Pf_ptr, Pf_idx, Pf_val, Pc_ptr, Pc_idx, Pc_val = probe_parts
    gj = G[j]
    for i in range(gj.shape[0]):
        a = abs(gj[i])
        if a > gp[1]:
            gp[1] = a
    gp[0] += gp[6] * max(rates[j], rate)
    rates[j + 1] = rate
    big[j] = biggest
    for i in range(probes.shape[1]):
        probes[j, i] = (_csr_row_dot(Pf_ptr, Pf_idx, Pf_val, u, i)
                        + _csr_row_dot(Pc_ptr, Pc_idx, Pc_val, gj, i))
    limit = gp[3] * (gp[1] + gp[2] * gp[0]) if gp[5] > 0.0 else gp[4]
    return abs(rate) < np.inf and biggest <= limit


@njit(cache=True, nogil=True)
def march_chunk(I, io, F, fo, work, wo, band, piv, kl, ku, u, v, R, G, rate_w, scal, gp,
                rates, big, probe_parts, probes, j0):  # pragma: no cover
    """Steps j0.. of a chunk (R[j], R[j+1]: loads at t_n, t_{n+1}, or R's one row for loads
    constant over the chunk; G[j]: g at t_{n+1}); returns the first step to hand to Python's
    checks, or the chunk length."""
    b = kern._seg(work, wo, 2)
    m, last = G.shape[0], R.shape[0] - 1
    scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = kern.rhs_reduced(I, io, F, fo, work, wo, u, v, R[min(j, last)],
                                R[min(j + 1, last)], rate_w, scal)
        band_solve(band, kl, ku, piv, b)
        if not after_solve(I, io, F, fo, work, wo, b, u, v, G, scal, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return m


def solve_chunk(p, u, v, R, G, rate_w, gp, rates, big, probe_parts, probes, j0) -> int:
    """`march_chunk` around a solve called from Python (CHOLMOD, SuperLU, the lattice
    solve, AMG-CG): two compiled calls a step instead of the per-step Python checks."""
    m, last = G.shape[0], R.shape[0] - 1
    p.scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = kern.rhs_reduced(p.I, p.io, p.F, p.fo, p.work, p.wo, u, v, R[min(j, last)],
                                R[min(j + 1, last)], rate_w, p.scal)
        y = p.solve(p.b)
        if not after_solve(p.I, p.io, p.F, p.fo, p.work, p.wo, y, u, v, G, p.scal, gp, rates,
                           big, probe_parts, probes, j, rate):
            return j
    return m


def lattice_chunk(p, ls, u, v, R, G, rate_w, gp, rates, big, probe_parts, probes,
                  j0) -> int:
    """`solve_chunk` by `cfcore.lattice_step.step`: the right-hand side from K's stencil,
    scaled for the solve, and dv the solve's result, in the passes of their neighbours."""
    m, last = G.shape[0], R.shape[0] - 1
    for j in range(j0, m):
        biggest, rate = lattice_step.step(ls, u, v, R[min(j, last)], R[min(j + 1, last)],
                                          rate_w, p.scal, p.b)
        if not finish(u, G, gp, rates, big, probe_parts, probes, j, rate, biggest):
            return j
    return m


def lattice_sparse_chunk(p, ls, base, base_rate, E, u, v, G, rate_w, gp, rates, big,
                         probe_parts, probes, j0) -> int:
    """`lattice_chunk` with the loads as base + entries (`cfcore.sparse_loads`)."""
    E_idx, E_val, E_cnt = E
    m = E_cnt.shape[0] - 1
    for j in range(j0, m):
        rate = lattice_step.rhs_sparse(ls.shape, ls.c, ls.M_d, ls.inv_rest, ls.rest_j, u, v,
                                       base, base_rate, rate_w, p.scal, E_idx, E_val, E_cnt,
                                       j, p.b)
        y = ls.solve.core(p.b)
        if not update_finish(y, u, v, p.scal, G, gp, rates, big, probe_parts, probes, j,
                             rate):
            return j
    return m


@njit(cache=True, nogil=True)
def update_finish(y, u, v, scal, G, gp, rates, big, probe_parts, probes, j,
                  rate):  # pragma: no cover
    """`lattice_step.update` and `finish` in one compiled call (one dispatch a step)."""
    biggest = lattice_step.update(y, u, v, scal)
    return finish(u, G, gp, rates, big, probe_parts, probes, j, rate, biggest)


def folded_sparse_chunk(p, base, base_q, base_rate, inv_perm, E, u, v, G, rate_w, gp, rates,
                        big, probe_parts, probes, j0) -> int:
    """`solve_chunk` of the folded step with the loads as base + entries."""
    E_idx, E_val, E_cnt = E
    m = E_cnt.shape[0] - 1
    p.scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = condensed_step.rhs_folded_sparse(p.I, p.io, p.F, p.fo, p.work, p.wo, u, v,
                                                base, base_q, base_rate, rate_w, p.scal,
                                                E_idx, E_val, E_cnt, j, inv_perm)
        y = p.solve(p.b)
        if not after_solve(p.I, p.io, p.F, p.fo, p.work, p.wo, y, u, v, G, p.scal, gp, rates,
                           big, probe_parts, probes, j, rate):
            return j
    return m


def lattice_flux_chunk(p, lf, base, base_T, base_q, base_rate, E, u, v, G, rate_w, gp, rates,
                       big, probe_parts, probes, j0) -> int:
    """`folded_sparse_chunk` on a lattice (`cfcore.lattice_flux`): the passes over the
    lattice's edges with the solve's scaling, `LatticeSolve.core` between them."""
    E_idx, E_val, E_cnt = E
    m = E_cnt.shape[0] - 1
    p.scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = lattice_flux.rhs(lf.runs_e, lf.te, lf.runs_p, lf.tp, lf.rest, lf.stiff,
                                p.I, p.io, p.F, p.fo, p.work, p.wo, u, v, base, base_T, base_q,
                                base_rate, rate_w, p.scal, E_idx, E_val, E_cnt, j)
        y = lf.solve.core(p.b)
        if not back_finish(lf.runs_e, lf.te, p.work, p.wo, y, u, v, p.scal, G,
                           gp, rates, big, probe_parts, probes, j, rate):
            return j
    return m


@njit(cache=True, nogil=True)
def back_finish(runs_e, te, work, wo, y, u, v, scal, G, gp, rates, big, probe_parts, probes,
                j, rate):  # pragma: no cover
    """`lattice_flux.back` and `finish` in one compiled call."""
    biggest = lattice_flux.back(runs_e, te, work, wo, y, u, v, scal)
    return finish(u, G, gp, rates, big, probe_parts, probes, j, rate, biggest)
