"""Loads of many steps at once: F(t_j), g(t_j), R(t_j) as arrays the compiled loop reads.

A march's loads depend on t only, so those of a chunk of steps t_1..t_m can be evaluated
before the chunk is stepped. Loads that know their structure carry `batch_add(times, out)`, adding
the rows F(t_j) into out (m, n):

    F(t) = F_0 + sum_j f_j(t) w_j + S(t)          (boundary load, timed sides, sources)

(`mps.discretise.TimedLoad`, `cfcore.system.JoinedLoad`; the sources' S(t_j) by
`cfcore.source_batch`), and constraints `batch_values` / `batch_rates`. The reduced load of
`cfcore.march` is then one product per chunk,

    R = F[:, f] - G K_fc^T - G' M_fc^T,

instead of a Python call per step (7.5 of 13.6 us of a 401-unknown step, measured). A load
without `batch` is called once per step as before (`stack`), so any callable still serves;
the batch equals the per-step loads to round-off (tests/cfcore/test_load_batch.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from cfcore import step_kernels as kern

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper
    from cfcore.protocols import FirstOrderSystem
    from cfcore.system import Constraint


def batchable(fn: Callable) -> bool:
    """True when `fn` evaluates many times in one call (`batch_add`)."""
    return callable(getattr(fn, "batch_add", None))


def stack(fn: Callable[[float], np.ndarray], times: np.ndarray,
          out: np.ndarray | None = None) -> np.ndarray:
    """(m, n): fn(t_j) row by row, by `fn.batch_add` when it has one (into `out`, zeroed
    here, when given: a buffer reused between chunks is not page-faulted again)."""
    times = np.asarray(times, dtype=float)
    if batchable(fn):
        if out is None:
            out = np.empty((len(times), _width(fn, times)))
        fill = getattr(fn, "batch_fill", None)
        if fill is not None:  # sets every entry: no zeroing pass
            fill(times, out)
            return out
        out[...] = 0.0
        fn.batch_add(times, out)  # type: ignore[attr-defined]
        return out
    rows = np.array([np.asarray(fn(float(t)), dtype=float) for t in times]).reshape(
        len(times), -1)
    if out is None:
        return rows
    out[...] = rows
    return out


def _width(fn, times: np.ndarray) -> int:
    n = getattr(fn, "size", None)
    return int(n) if n is not None else len(fn(float(times[0])))


def constraint_rows(con: Constraint, times: np.ndarray, rates: bool = False) -> np.ndarray:
    """(m, n_c): the essential values (or their rates) at each time."""
    fn = con.batch_rates if rates else con.batch_values
    if fn is not None:
        return fn(np.asarray(times, dtype=float))
    one = con.rate if rates else con.values
    return np.array([np.asarray(one(float(t)), dtype=float) for t in times]).reshape(
        len(times), len(con.dofs))


def fully_batched(system: FirstOrderSystem) -> bool:
    """True when the load and the constraint of `system` both evaluate in batches."""
    con = system.constraint
    return batchable(system.load) and (len(con.dofs) == 0 or con.batch_values is not None)


def powers(system: FirstOrderSystem, F: np.ndarray, times: np.ndarray) -> np.ndarray:
    """P(t_j) of evaluated loads (rows of F): `power_of_loads` where the system has it."""
    many = getattr(system, "power_of_loads", None)
    if many is not None:
        return np.asarray(many(F), dtype=float)
    return np.array([system.power_of_load(F[j], float(t)) for j, t in enumerate(times)])


def reduced_loads(stepper: GS4Stepper, times: np.ndarray, out_F: np.ndarray | None = None,
                  out_R: np.ndarray | None = None):
    """(R (m, n_f), G (m, n_c), F (m, n)) at the times: `GS4Stepper.reduced_load` per row,
    into the buffers when given (R is F itself when nothing is constrained). One pass a row:
    chunks larger than the cache cost more in passes over R than the loads themselves
    (7 us a step at 401 unknowns with 1000-step chunks, measured)."""
    system = stepper.system
    if stepper.all_free:
        F = stack(system.load, times, out_R)
        return F, np.zeros((len(times), 0)), F
    F = stack(system.load, times, out_F)
    con = system.constraint
    G = constraint_rows(con, times)
    R = np.empty((len(times), len(stepper.f))) if out_R is None else out_R
    if kern.AVAILABLE:
        kern.reduced_rows(F, stepper._f_index, *stepper._K_fc.parts, G, R)
    else:
        R[...] = F[:, stepper.f] - stepper.K_fc.dot(G.T).T
    if stepper.needs_rate:
        R -= stepper.M_fc.dot(constraint_rows(con, times, rates=True).T).T
    return R, G, F


def constant(load) -> bool:
    """True when the load does not depend on time: a `TimedLoad` without source and terms,
    or a `JoinedLoad` of such parts (the C/F systems'; a missing flux load is zeros)."""
    if type(load) is TimedLoad:
        return load.source is None and not load.terms
    from cfcore.system import JoinedLoad

    return type(load) is JoinedLoad and constant(load.load_T) and (
        load.load_q is None or constant(load.load_q))


def constant_rows(stepper: GS4Stepper, times: np.ndarray):
    """(R (1, n_f), G (m, n_c), P (m,), F (n,)) when the reduced load is the same at every time (a
    `constant` load and essential values, and their rates, equal at all times), else None:
    one row instead of m (at 1601 Cattaneo unknowns the m rows and their powers were ~1.4 us
    of a ~10 us step, measured). R's row is `reduced_loads`' at times[0], bitwise."""
    system = stepper.system
    if not constant(system.load) or not batchable(system.load):
        return None
    con = system.constraint
    G = constraint_rows(con, times) if len(con.dofs) else np.zeros((len(times), 0))
    if not np.array_equal(G, np.broadcast_to(G[:1], G.shape)):
        return None
    if len(con.dofs) and stepper.needs_rate:
        Gr = constraint_rows(con, times, rates=True)
        if not np.array_equal(Gr, np.broadcast_to(Gr[:1], Gr.shape)):
            return None
    R, _, F = reduced_loads(stepper, times[:1])
    P = np.full(len(times), powers(system, F, times[:1])[0])
    return R, G, P, F[0]


class TimedLoad:
    """F(t) = S(t) + F_0 + sum_j f_j(t) w_j: sources S (None: none), a fixed load F_0 and
    terms (f_j, w_j) of scalar time functions (`f.at`) times fixed vectors, per time or
    added into the rows of an array (`batch_add`, when S has one)."""

    def __init__(self, source: Callable[[float], np.ndarray] | None, base: np.ndarray,
                 terms):
        """Prepare from the arguments (see the class docstring)."""
        self.source, self.base, self.terms = source, np.asarray(base, dtype=float), list(terms)
        self.size = len(self.base)
        if source is None or batchable(source):
            self.batch_add, self.batch_fill = self._batch_add, self._batch_fill

    def __call__(self, t: float) -> np.ndarray:
        """The load at t (one row of `batch_fill` when the source batches: one pass instead
        of the evaluator's zeros and the sum, 0.34 ms at 1e5 points)."""
        if self.source is not None and hasattr(self, "batch_fill"):
            out = np.empty((1, self.size))
            self._batch_fill(np.array([float(t)]), out)
            return out[0]
        out = self.source(t) + self.base if self.source is not None else self.base.copy()
        for f, unit in self.terms:
            out += f.at(t) * unit
        return out

    def _batch_fill(self, times: np.ndarray, out: np.ndarray) -> None:
        """out = the rows F(t_j): F_0 first, then S and the terms (F_0 + S equals S + F_0
        bitwise for one source; several sources add in another order, round-off)."""
        out[...] = self.base
        if self.source is not None:
            self.source.batch_add(times, out)  # type: ignore[attr-defined]
        for f, unit in self.terms:
            out += np.array([f.at(float(t)) for t in times])[:, None] * unit

    def _batch_add(self, times: np.ndarray, out: np.ndarray) -> None:
        if self.source is not None:
            self.source.batch_add(times, out)  # type: ignore[attr-defined]
        out += self.base
        for f, unit in self.terms:
            out += np.array([f.at(float(t)) for t in times])[:, None] * unit
