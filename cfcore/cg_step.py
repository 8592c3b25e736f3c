"""The chunk loop of `cfcore.step_loop` with the Jacobi-CG solve compiled in: one call a chunk.

When the inner solve of the fused step is `cfcore.solvers.JacobiCGSolve` (3D, the largest 2D
runs), each step of a chunk is, inside one compiled function,

    b = rhs_reduced(u_n, v_n, R_n, R_{n+1})                  (`cfcore.step_kernels`)
    y = S^-1 b,  warm-started from the last y, r_0 = b - S y_0 with S y_0 kept from the last
               solve's residual check                         (`cfcore.cg_kernel.jacobi_cg`)
    u, v, the guard's bound and the probes from y             (`after_solve`)

where `solve_chunk` makes two compiled calls and one Python call a step, and the solve's
wrapper its checks in Python. The convergence check is the wrapper's (`JacobiCGSolve.check`,
true residual <= 10 rtol): a step that misses it ends the chunk before u, v are touched and
Python raises `SolverError`; steps the growth guard's trigger hands back resume as in the
other chunk loops. The solve keeps its warm start y and S y in place (no copy a step).
"""

from __future__ import annotations

import numpy as np

from cfcore import step_kernels as kern
from cfcore.cg_kernel import jacobi_cg
from cfcore.condensed_step import rhs_folded_sparse
from cfcore.lattice_flux import rhs as flux_rhs
from cfcore.solvers import AMG_MAXITER, JacobiCGSolve
from cfcore.step_chunks import after_solve, back_finish

njit = kern.njit


@njit(cache=True, nogil=True)
def _solved(S, inv_diag, b, y, rtol, cg_work, its, res, j):  # pragma: no cover
    """Step j's CG solve of S y = b from the last y (iterations, residual into its, res);
    False when it missed the wrapper's check, true residual <= 10 rtol (Python raises)."""
    ptr, idx, val = S
    its[j], res[j] = jacobi_cg(ptr, idx, val, inv_diag, b, y, rtol, AMG_MAXITER, cg_work, True)
    return res[j] <= 10.0 * rtol


@njit(cache=True, nogil=True)
def cg_chunk(I, io, F, fo, work, wo, S, inv_diag, y, cg_work, rtol, its, res, u, v, R, G,
             rate_w, scal, gp, rates, big, probe_parts, probes, j0):  # pragma: no cover
    """Steps j0.. of a chunk (as `march_chunk`, S = (ptr, idx, val) solved by CG); returns
    the first step to hand back to Python (a missed tolerance: res[j] > 10 rtol, u and v
    not advanced; the guard's trigger: step j done), or the chunk length."""
    b = kern._seg(work, wo, 2)
    m = R.shape[0] - 1
    scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = kern.rhs_reduced(I, io, F, fo, work, wo, u, v, R[j], R[j + 1], rate_w, scal)
        if not _solved(S, inv_diag, b, y, rtol, cg_work, its, res, j):
            return j
        if not after_solve(I, io, F, fo, work, wo, y, u, v, G, scal, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return m


@njit(cache=True, nogil=True)
def cg_sparse_chunk(I, io, F, fo, work, wo, S, inv_diag, y, cg_work, rtol, its, res, u, v,
                    base, base_q, base_rate, inv_perm, E_idx, E_val, E_cnt, G, rate_w, scal,
                    gp, rates, big, probe_parts, probes, j0):  # pragma: no cover
    """`cg_chunk` of the folded step with the loads as base + entries
    (`cfcore.sparse_loads`, `cfcore.condensed_step.rhs_folded_sparse`)."""
    b = kern._seg(work, wo, 2)
    m = E_cnt.shape[0] - 1
    scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = rhs_folded_sparse(I, io, F, fo, work, wo, u, v, base, base_q, base_rate, rate_w,
                                 scal, E_idx, E_val, E_cnt, j, inv_perm)
        if not _solved(S, inv_diag, b, y, rtol, cg_work, its, res, j):
            return j
        if not after_solve(I, io, F, fo, work, wo, y, u, v, G, scal, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return m


@njit(cache=True, nogil=True)
def cg_flux_chunk(runs_e, te, runs_p, tp, rest, stiff, I, io, F, fo, work, wo, S, inv_diag, y,
                  cg_work, rtol, its, res, u, v, base, base_T, base_q, base_rate, E_idx, E_val,
                  E_cnt, G, rate_w, scal, gp, rates, big, probe_parts, probes,
                  j0):  # pragma: no cover
    """`cg_sparse_chunk` with the folded step's passes over a lattice's edges
    (`cfcore.lattice_flux`, its scaling 1: the CG takes b_T as it is)."""
    b = kern._seg(work, wo, 2)
    m = E_cnt.shape[0] - 1
    scal[kern.folded.CACHED] = 0.0  # the state may not be the last step's (a new run)
    for j in range(j0, m):
        rate = flux_rhs(runs_e, te, runs_p, tp, rest, stiff, I, io, F, fo, work, wo, u, v,
                        base, base_T, base_q, base_rate, rate_w, scal, E_idx, E_val, E_cnt, j)
        if not _solved(S, inv_diag, b, y, rtol, cg_work, its, res, j):
            return j
        if not back_finish(runs_e, te, work, wo, y, u, v, scal, G, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return m


def of(stepper) -> JacobiCGSolve | None:
    """The stepper's compiled Jacobi-CG solve when `cg_chunk` serves its fused step: the
    packed step calls that solve's own `solve_permuted` (a wrapper put in its place, e.g.
    the bench's timer of the solve inside the march, is called from Python instead)."""
    inner = stepper.solve.inner
    if not isinstance(inner, JacobiCGSolve) or not inner.compiled:
        return None
    return inner if stepper._packed.solve == inner.solve_permuted else None


def chunk(cg: JacobiCGSolve, p, u, v, R, G, rate_w, gp, rates, big, probe_parts, probes,
          j0, sparse: tuple | None = None, flux=None) -> int:
    """`cg_chunk` from step j0 with the solve's checks: the iterations of every step are
    recorded, and a step that missed the tolerance raises `SolverError`; with `sparse` =
    (base, base_q, base_rate, inv_perm, base_T) R is the entries (E_idx, E_val, E_cnt) of
    the sparse loads (`cg_sparse_chunk`; with `flux`, a `lattice_flux.LatticeFlux` of the
    CG, `cg_flux_chunk`)."""
    m = (R.shape[0] if sparse is None else R[2].shape[0]) - 1
    its, res = np.zeros(m, dtype=np.int64), np.zeros(m)
    assert cg.parts is not None  # compiled (`of`)
    if not cg.known:  # a warm start assigned from elsewhere: its product first
        ptr, idx, val = cg.parts
        kern.matvec_into(ptr, idx, val, cg.y, cg.work[3])
        cg.known = True
    if sparse is None:
        j = cg_chunk(p.I, p.io, p.F, p.fo, p.work, p.wo, cg.parts, cg.inv_diag, cg.y, cg.work,
                     cg.rtol, its, res, u, v, R, G, rate_w, p.scal, gp, rates, big,
                     probe_parts, probes, j0)
    elif flux is not None:
        base, base_q, base_rate, _, base_T = sparse
        E_idx, E_val, E_cnt = R
        j = cg_flux_chunk(flux.runs_e, flux.te, flux.runs_p, flux.tp, flux.rest, flux.stiff,
                          p.I, p.io, p.F, p.fo, p.work, p.wo, cg.parts, cg.inv_diag, cg.y,
                          cg.work, cg.rtol, its, res, u, v, base, base_T, base_q, base_rate,
                          E_idx, E_val, E_cnt, G, rate_w, p.scal, gp, rates, big,
                          probe_parts, probes, j0)
    else:
        base, base_q, base_rate, inv_perm, _ = sparse
        E_idx, E_val, E_cnt = R
        j = cg_sparse_chunk(p.I, p.io, p.F, p.fo, p.work, p.wo, cg.parts, cg.inv_diag, cg.y,
                            cg.work, cg.rtol, its, res, u, v, base, base_q, base_rate,
                            inv_perm, E_idx, E_val, E_cnt, G, rate_w, p.scal, gp, rates, big,
                            probe_parts, probes, j0)
    for k in range(j0, min(j + 1, m)):  # step j: done, or its solve missed (raises)
        cg.check(int(its[k]), float(res[k]))
    return j
