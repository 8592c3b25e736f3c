"""The GS4-1 time loop in chunks: loads evaluated per chunk, the steps compiled around the solve.

A march of a fused step (`cfcore.step_kernels`: no algebraic rows) without per-step hooks is
cut into chunks ending at output steps. Each chunk's reduced loads R_k, essential values g_k
and powers P_k are evaluated at once (`cfcore.load_batch`; one call per step for loads that
do not batch); then every step is the fused step of `cfcore.step_kernels` around the solve,

    r = W1 R_{n+1} + (1-W1) R_n - M v_n - K (u_n + L4W1 dt v_n),   dv = A^-1 r, ...

with the probes P_f u + P_c g and the growth guard's sqrt E += dt max(rate_n, rate_{n+1})
(`cfcore.divergence`) compiled (`after_solve`). A banded solve (`cfcore.banded`, 1D) runs
inside one compiled call per chunk (`march_chunk`); any other solve is called from Python
between two compiled calls (`solve_chunk`). A step whose load rate is not finite or whose
max |u| passes the guard's global trigger returns to Python, which runs `StepGuard.check` on
it (raising or resuming), so the checks are those of the step-by-step loop (`python_loop`,
kept for per-step hooks and algebraic rows). At 401 unknowns the step-by-step loop spent
20 us a step around a 4 us solve, the per-step load callbacks 7.5 of a 13.6 us step. A
lattice Fourier step takes its right-hand side from K's stencil (`cfcore.lattice_step`), a
folded condensed step around a lattice solve its passes from the lattice's edges
(`cfcore.lattice_flux`); with one moving source these and the folded step around any other
solve take their loads as entries (`cfcore.sparse_loads`). The kernels of a chunk are in
`cfcore.step_chunks`. Loads constant in time (no source, fixed essential values: the 1D
bars) give one row for a chunk of any length (`load_batch.constant_rows`; the dense rows
and their powers were ~1.4 of a ~10 us step at 1601 Cattaneo unknowns, measured).
"""

from __future__ import annotations

from collections.abc import Callable
from functools import partial
from typing import TYPE_CHECKING

import numpy as np

from cfcore import cg_step, lattice_flux, lattice_step, load_batch, sparse_loads
from cfcore import step_chunks as chunks
from cfcore import step_kernels as kern
from cfcore.banded import BandedSolve
from cfcore.divergence import StepGuard
from cfcore.protocols import FirstOrderSystem
from cfcore.recorder import Recorder

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper

# loads held per chunk: 64k values (512 kB) stay in the cache between their evaluation and
# the steps (2e6, 16 MB, made the loads 7 us of a 14 us step at 401 unknowns, measured)
CHUNK_VALUES = 1 << 16
# fewest steps a chunk holds (the source's candidates and the Python around a chunk cost
# ~0.4 ms: 16 steps instead of 8 took the 1e4 plate from 453 to 399 us a step, measured),
# and most steps whose loads the step-by-step loop batches
PY_CHUNK = (16, 256)
# steps a chunk of sparse loads holds (`cfcore.sparse_loads`: no dense rows to keep in
# cache; the entries of 17 rows took 34-40 us a step at 1e4 points, of 51 rows 33)
SPARSE_CHUNK = 64
VALUES_MAX = 1 << 23  # but no more than 64 MB of loads in a chunk (3e6 unknowns: 2 steps)


def applies(stepper: GS4Stepper, per_step_hooks: bool) -> bool:
    """True when the chunked loop serves: a fused step (compiled kernels, no algebraic rows)
    and no per-step hook; the whole step is compiled when the inner solve is banded."""
    return not per_step_hooks and stepper.solve.inner is not None and stepper.fused()


def compiled_solve(stepper: GS4Stepper) -> bool:
    """True when the chunked loop's solve is compiled too (the banded LU, 1D)."""
    inner = stepper.solve.inner
    return inner is not None and inner.kind == "banded"


class CompiledLoop:
    """Chunks of compiled steps between output steps (module docstring)."""

    def __init__(self, stepper: GS4Stepper, system: FirstOrderSystem):
        """Prepare from the arguments (see the class docstring); the parts are kept on the
        stepper by the functions that make them (`lattice_step.of`, `sparse_loads.prepare`,
        ...): an operator's and the loads' preparation, not a run's."""
        self.st, self.system = stepper, system
        inner = stepper.solve.inner
        self.parts: BandedSolve | None = inner if isinstance(inner, BandedSolve) else None
        self.lattice = lattice_step.of(stepper) if self.parts is None else None
        # loads as entries for the lattice step and the folded step around a solve
        folded = self.parts is None and stepper._packed.folded
        self.sparse = sparse_loads.prepare(stepper, system) if self.lattice or folded \
            else None
        self.flux = lattice_flux.of(stepper) if self.sparse is not None and folded else None
        self.cg = cg_step.of(stepper) if self.parts is None and not self.lattice else None
        if self.sparse is not None:
            parts = stepper.solve.kernel_parts()
            assert parts is not None  # a fused step has them
            self.inv_perm = _inverse_perm(stepper._packed, parts.perm)
        self.buf: list[np.ndarray] = []  # the full loads of a chunk, reused
        self.Rs = np.empty((0, len(stepper.f)))
        self.one: tuple | None = None  # a chunk's constant loads (`run`)
        self.first: tuple | None = None  # (end, entries) of the first chunk (`start`)
        self.rec: Recorder | None = None  # the run's (`run`)
        self.guard: StepGuard | None = None

    def start(self, t0: float, dt: float, steps: int, rec: Recorder, power: np.ndarray):
        """The first chunk's entries, t0's row first, kept for `run` (one source evaluation
        for the start and the chunk); P(t0) .. into power[0:]; `last_load` F(t0)."""
        sparse = self.sparse
        assert sparse is not None
        end = min(rec.next_output(1, steps), SPARSE_CHUNK)
        E = sparse.chunk(t0, dt, 1, end, power, first=True)
        self.first = (end, E)
        self.st.pend_load(partial(sparse.dense, E[0], E[1], E[2], 0))
        return E

    @staticmethod
    def _probe_parts(rec: Recorder) -> tuple:
        return _NO_PROBES if rec.parts is None else rec.parts

    def run(self, rec: Recorder, guard: StepGuard, u: np.ndarray, v: np.ndarray,
            R: np.ndarray | None, rate: float, t0: float, dt: float, steps: int,
            power: np.ndarray) -> None:
        """March steps 1..steps in place on u, v (R, rate: the load and its rate at t0; R
        None with sparse loads, whose first chunk `start` evaluated)."""
        self.rec, self.guard, self.probe_parts = rec, guard, self._probe_parts(rec)
        k = 1
        nf = len(u)
        cap = _cap(nf + 1, PY_CHUNK[0]) if self.sparse is None else SPARSE_CHUNK
        # constant loads: one row for a chunk, which then holds only g's rows
        wide = max(CHUNK_VALUES // max(len(self.st.c), 1), cap) if self.sparse is None \
            and self.cg is None and load_batch.constant(self.system.load) else 0
        state = self.guard.packed(dt)
        while k <= steps:
            end = min(self.rec.next_output(k, steps), k + max(cap, wide) - 1)
            self.one = load_batch.constant_rows(self.st, t0 + (k + np.arange(end - k + 1)) * dt
                                                ) if wide else None
            if self.one is None or R is None or not np.array_equal(self.one[0][0], R):
                self.one, end = None, min(end, k + cap - 1)  # the dense rows of a chunk
            R, rate = self._chunk(u, v, R, rate, t0, dt, k, end, state, power)
            k = end + 1
        self.guard.unpack(state, rate)

    def _loads(self, t0: float, dt: float, k: int, end: int, R: np.ndarray, power: np.ndarray):
        m = end - k + 1
        one = self.one  # constant loads (`run`): the chunks of `cfcore.step_chunks` take
        if one is not None:  # one row for all
            self.st.last_g, self.st.last_load = one[1][-1], one[3]
            power[k:end + 1] = one[2]
            return one[0], one[1]
        assert R is not None
        if self.Rs.shape[0] < m + 1:  # one buffer for all chunks (fresh pages cost faults)
            self.Rs = np.empty((m + 1, len(R)))
        Rs = self.Rs[:m + 1]
        Rs[0] = R
        _, G, power[k:end + 1] = chunk_loads(self.st, self.system, t0, dt, k, end, self.buf,
                                             Rs[1:])
        return Rs, G

    def _steps(self, j, u, v, loads, G, state, rates, big, probes) -> int:
        """The compiled steps j.. of a chunk (`cfcore.step_chunks`); loads: the dense rows
        Rs, or the entries E of the sparse loads."""
        assert self.guard is not None
        p, b, w, pp = self.st._packed, self.parts, self.guard.rate_w, self.probe_parts
        if self.sparse is not None:
            sl = self.sparse
            base, base_rate, base_q, base_T = sl.base, sl.base_rate(w), sl.base_q, sl.base_T
            if self.lattice is not None:
                return chunks.lattice_sparse_chunk(p, self.lattice, base, base_rate,
                                                   loads, u, v, G, w, state, rates, big, pp,
                                                   probes, j)
            flux = self.flux
            if flux is not None and flux.solve is None and self.cg is not None:
                return cg_step.chunk(self.cg, p, u, v, loads, G, w, state, rates, big, pp,
                                     probes, j, (base, base_q, base_rate,
                                                 self.inv_perm, base_T), flux)
            if flux is not None and flux.solve is not None:
                return chunks.lattice_flux_chunk(p, self.flux, base, base_T,
                                                 base_q, base_rate, loads, u, v, G,
                                                 w, state, rates, big, pp, probes, j)
            if self.cg is not None:  # the CG compiled in too (`cfcore.cg_step`)
                return cg_step.chunk(self.cg, p, u, v, loads, G, w, state, rates, big, pp,
                                     probes, j, (base, base_q, base_rate,
                                                 self.inv_perm, base_T))
            return chunks.folded_sparse_chunk(p, base, base_q, base_rate,
                                              self.inv_perm, loads, u, v, G, w, state, rates,
                                              big, pp, probes, j)
        if self.lattice is not None:
            return chunks.lattice_chunk(p, self.lattice, u, v, loads, G, w, state, rates, big,
                                        pp, probes, j)
        if self.cg is not None:
            return cg_step.chunk(self.cg, p, u, v, loads, G, w, state, rates, big, pp, probes,
                                 j)
        if b is None:
            return chunks.solve_chunk(p, u, v, loads, G, w, state, rates, big, pp, probes, j)
        return chunks.march_chunk(p.I, p.io, p.F, p.fo, p.work, p.wo, b.ab, b.piv, b.kl, b.ku,
                                  u, v, loads, G, w, p.scal, state, rates, big, pp, probes, j)

    def _chunk(self, u, v, R, rate, t0, dt, k, end, state, power):
        assert self.rec is not None and self.guard is not None
        m = end - k + 1
        sparse = self.sparse
        if sparse is not None:
            first, self.first = self.first, None
            E = first[1] if first is not None and k == 1 and first[0] == end \
                else sparse.chunk(t0, dt, k, end, power)
            G = np.zeros((m, 0))

            def row(i: int) -> np.ndarray:
                return sparse.dense(E[0], E[1], E[2], i)
        else:
            Rs, G = self._loads(t0, dt, k, end, R, power)

            def row(i: int) -> np.ndarray:  # one row: constant loads (`_loads`)
                return Rs[min(i, len(Rs) - 1)]
        rates = np.empty(m + 1)
        rates[0] = rate
        big = np.empty(m)
        probes = self.rec.probes[k:end + 1]
        hist = list(self.guard.recent)  # max |u| of the steps before the chunk
        j = 0
        while j < m:
            j = self._steps(j, u, v, Rs if sparse is None else E, G, state, rates, big, probes)
            if j < m:  # a step the compiled trigger hands back: Python's checks decide
                self.guard.recent = (hist + [float(x) for x in big[:j]])[-3:]
                self.guard.unpack(state, float(rates[j + 1]))
                self.guard.check(k + j, t0 + (k + j) * dt, u, float(big[j]),
                                 float(rates[j + 1]), row(j + 1))
                j += 1
        self.guard.recent = (hist + [float(x) for x in big[max(m - 3, 0):m]])[-3:]
        self.rec.record_state(end, t0 + end * dt, u, G[m - 1])
        if sparse is None:
            return row(m).copy(), float(rates[m])
        self.st.last_g = G[m - 1]  # F(t_end) made when read: nobody in the loop does
        self.st.pend_load(partial(sparse.dense, E[0], E[1], E[2], m))
        return R, float(rates[m])


def chunk_loads(st: GS4Stepper, system: FirstOrderSystem, t0: float, dt: float, k: int,
                end: int, buf: list | None = None, out_R: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(R, G, P) of steps k..end, one row a step (R into out_R when given): in one batch
    when the system's loads batch (`cfcore.load_batch`; F in buf[0], reused while large
    enough), else one `reduced_load` call per step; `st.last_g` and `st.last_load` are
    those of step `end`."""
    m = end - k + 1
    if load_batch.fully_batched(system):
        times = t0 + (k + np.arange(m)) * dt
        out_F = None
        if buf is not None and not st.all_free:
            if not buf or buf[0].shape[0] < m:
                buf[:] = [np.zeros((m, st.n))]
            out_F = buf[0][:m]
        R, G, F = load_batch.reduced_loads(st, times, out_F, out_R)
        st.last_g, st.last_load = G[-1], F[-1]
        return R, G, load_batch.powers(system, F, times)
    R = np.empty((m, len(st.f))) if out_R is None else out_R
    G = np.empty((m, len(st.c)))
    P = np.empty(m)
    for j in range(m):
        t = t0 + (k + j) * dt
        R[j] = st.reduced_load(t)
        G[j] = st.last_g
        P[j] = system.power_of_load(st.last_load, t)
    return R, G, P


def python_loop(stepper: GS4Stepper, system: FirstOrderSystem, rec: Recorder,
                guard: StepGuard, state: tuple[np.ndarray, np.ndarray, np.ndarray, float],
                t0: float, steps: int, power: np.ndarray,
                on_step: Callable[[int, int], None] | None) -> None:
    """Steps 1..steps one at a time (per-step hooks, algebraic rows, non-banded solves);
    the loads of up to PY_CHUNK steps at a time when they batch, else one step's."""
    u, v, R, rate = state
    dt = stepper.dt
    cap = min(_cap(stepper.n, PY_CHUNK[0]), PY_CHUNK[1])
    if not load_batch.fully_batched(system):
        cap = 1
    k, buf = 1, []  # type: tuple[int, list[np.ndarray]]
    R_buf = np.empty((cap, len(stepper.f)))
    while k <= steps:
        end = min(steps, k + cap - 1)
        Rs, G, P = chunk_loads(stepper, system, t0, dt, k, end, buf, R_buf[:end - k + 1])
        for j in range(end - k + 1):
            t = t0 + (k + j) * dt
            R_new = Rs[j]
            stepper.last_g = G[j]
            old_rate = rate
            u, v, biggest, rate = stepper.advance(u, v, R, R_new, guard.rate_w)
            guard.advance(dt, old_rate, rate, G[j])
            guard.check(k + j, t, u, biggest, rate, R_new)
            R = R_new
            power[k + j] = P[j]
            rec.record(k + j, t, u, G[j])
            if on_step is not None:
                on_step(k + j, steps)
        R = R.copy()  # a row of the load buffer, which the next chunk overwrites
        k = end + 1


def _inverse_perm(packed, perm: np.ndarray) -> np.ndarray:
    """The row of b each unknown goes to (perm itself in natural order), kept on the
    packed step: an operator's, not a run's, preparation."""
    inv = getattr(packed, "inv_perm", None)
    if inv is None:
        if packed.scal[kern.folded.NATURAL] > 0.0:
            inv = perm
        else:
            inv = np.empty(len(perm), dtype=np.int64)
            inv[perm] = np.arange(len(perm))
            inv = kern.indices(inv)
        packed.inv_perm = inv
    return inv


def _cap(n: int, fewest: int) -> int:
    """Steps a chunk holds: CHUNK_VALUES loads, at least `fewest` steps, VALUES_MAX at most."""
    n = max(n, 1)
    return max(min(max(CHUNK_VALUES // n - 1, fewest), VALUES_MAX // n), 1)


_NO_PROBES = (kern.indices(np.zeros(1, np.int64)), kern.indices(np.zeros(0, np.int64)),
              np.zeros(0)) * 2
