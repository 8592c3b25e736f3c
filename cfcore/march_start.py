"""The state a GS4-1 march starts from: u0 with g(t0) imposed, the rate v0 and the load at t0.

The consistent start (erratum E4: the thesis starts from v0 = 0) solves

    M_ff v0 = R0 - K_ff u0                  (differential rows)
    K_a v0 = R'_a(t0)                       (algebraic rows, `GS4Stepper.initial_rate`)

with R0 = F_f(t0) - M_fc g'(t0) - K_fc g(t0). Where the compiled loop takes its loads as
entries (`cfcore.sparse_loads`: every dof free, one moving source) R0 = F_0 + S_0 is the
first chunk's row at t0 (`step_loop.CompiledLoop.start`), not a dense evaluation of the
source at t0 (0.85 of the 3 ms a 10-step march of 1e5 unknowns spent outside its chunk,
0.66 ms at 8e3 in 3D, measured), and at rest (u0 = 0, K u0 = 0) with a diagonal M

    v0_i = F_0i / M_i  (F_0 / M kept with the loads),   v0_i = (F_0i + S_0i) / M_i on S_0,

the entries of a row being distinct points (`cfcore.source_batch`): the values of the dense
division, bitwise.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from cfcore.jit import AVAILABLE, njit
from cfcore.protocols import FirstOrderSystem

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper
    from cfcore.step_loop import CompiledLoop


def free_state(stepper: GS4Stepper, system: FirstOrderSystem, u0: np.ndarray,
               t0: float) -> tuple[np.ndarray | None, np.ndarray, bool]:
    """(u_full, u, at rest): the full state with g(t0) imposed (None where every dof is
    free: no second copy), the free values (a new array that the steps may update in
    place) and whether they are all zero (one pass with the copy where compiled: the
    separate test was 65 of a ~100 us copy at 1e5 unknowns, measured)."""
    n = stepper.n
    u0 = np.asarray(u0, dtype=float)
    if u0.ndim != 1 or len(u0) > n:
        raise ValueError(f"u0 must hold at most the {n} unknowns, got shape {u0.shape}")
    if stepper.all_free:
        u = np.empty(n) if u0.shape == (n,) else np.zeros(n)
        if AVAILABLE:
            return None, u, not _copy_nonzero(u0, u[:len(u0)])
        u[:len(u0)] = u0
        return None, u, not np.any(u)
    u_full = u0.copy() if u0.shape == (n,) else np.concatenate([u0, np.zeros(n - len(u0))])
    u_full[stepper.c] = system.constraint.values(t0)
    u = u_full[stepper.f]
    return u_full, u, not np.any(u)


@njit(cache=True, nogil=True)
def _copy_nonzero(src, dst):  # pragma: no cover
    """dst = src; True when an entry is not zero (NaN included, as np.any)."""
    nonzero = False
    for i in range(src.shape[0]):
        x = src[i]
        dst[i] = x
        if x != 0.0:
            nonzero = True
    return nonzero


def dense_start(stepper: GS4Stepper, u: np.ndarray, t0: float, dt: float, start: str,
                at_rest: bool) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(u, v, R0, F0) at t0 from the dense loads: the free values (the algebraic ones
    solved, start "consistent"), the rates (module doc; v0 = 0 for "zero"), the reduced
    load R0 and the full load F0; `stepper.last_g` holds g(t0) on return."""
    R = stepper.reduced_load(t0)
    F0, g0 = stepper.last_load, stepper.last_g
    if start == "consistent":
        u_d = stepper.consistent_algebraic(u, R)
        h = 1e-7 * max(dt, 1e-300)
        R_dot = (stepper.reduced_load(t0 + h) - R) / h if len(stepper.alg) else R
        v = stepper.initial_rate(u_d, R, R_dot, at_rest if u_d is u else None)
        stepper.last_g, stepper.last_load = g0, F0
        u = u_d
    else:
        v = np.zeros_like(u)
    # u and v are new arrays (a copy or gather of u0, the rate's solve), which the steps
    # update in place: copying them again was 4 of ~30 vector passes a 10-step march makes
    # outside its steps (3e5 unknowns, measured)
    return u, v, R, F0


def sparse_start(loop: CompiledLoop, u: np.ndarray, at_rest: bool, E: tuple, start: str,
                 rate_w: np.ndarray) -> tuple[np.ndarray, float]:
    """(v0, sum rate_w |F(t0)|) from the first chunk's entries E (row 0: t0); the rate as
    `lattice_step.rhs_sparse` forms those of the later rows, from sum rate_w |F_0|."""
    st, sl = loop.st, loop.sparse
    assert sl is not None
    M_d = st.M_diag
    cnt = int(E[2][0])
    idx, val = E[0][0, :cnt], E[1][0, :cnt]
    base_rate = sl.base_rate(rate_w)
    if start != "consistent":
        return np.zeros_like(u), _start_entries(sl.base, sl.base, sl.base, rate_w, idx, val,
                                                _NO_V, base_rate)
    if not at_rest or M_d is None:  # K u0 (or M's solve) as the dense start does
        R0 = sl.dense(E[0], E[1], E[2], 0)
        return st.initial_rate(u, R0, R0, at_rest), _start_entries(
            sl.base, sl.base, sl.base, rate_w, idx, val, _NO_V, base_rate)
    # v is the march's work array, updated in place and never handed out: a buffer kept on
    # the stepper (a fresh one faulted its pages in: ~0.1 ms at 1e5 unknowns, measured)
    v = getattr(st, "_v_work", None)
    if v is None or v.shape != u.shape:
        v = st._v_work = np.empty_like(u)  # type: ignore[attr-defined]
    rate = _start_entries(sl.base_over_M(M_d), sl.base, M_d, rate_w, idx, val, v, base_rate)
    return v, rate


@njit(cache=True, nogil=True)
def _start_entries(over_M, base, M_d, rate_w, idx, val, v, rate):  # pragma: no cover
    """v = F_0 / M, (F_0 + S_0) / M on the entries (v of length 0: no v); returns rate +
    sum over the entries of rate_w (|F_0 + S_0| - |F_0|)."""
    if v.shape[0]:
        for i in range(v.shape[0]):
            v[i] = over_M[i]
        for t in range(idx.shape[0]):
            p = idx[t]
            v[p] = (base[p] + val[t]) / M_d[p]
    for t in range(idx.shape[0]):
        p = idx[t]
        rate += rate_w[p] * (abs(base[p] + val[t]) - abs(base[p]))
    return rate


_NO_V = np.zeros(0)
