"""GS4-1 time marching of M u' + K u = F(t): the one stepping routine (docs/gs4.md#gs4-1).

Each step solves the effective system (thesis eq. (22); Zhou & Tamma 2004)

    (L6W1 M + L5W2 dt K) dv = (1-W1) F_n + W1 F_{n+1} - M v_n - K (u_n + L4W1 dt v_n)
    u_{n+1} = u_n + lam4 dt v_n + lam5 dt dv,    v_{n+1} = v_n + dv

with the effective matrix factorised once. Essential values u_c = g(t) are eliminated
(load R = F_f - M_fc g' - K_fc g). Algebraic rows (M row zero) are enforced at t_{n+1},
K_a u_{n+1} = R_a(t_{n+1}), so a constraint error is not multiplied by -rho_inf every step.
The start is consistent: M v0 = R0 - K u0 on differential rows (erratum E4: the thesis
starts from v0 = 0).
Every step is checked against `cfcore.divergence.GrowthBound`. Without algebraic rows a
step is two fused loops around the one solve (`cfcore.step_kernels`, when numba is present).
"""

from __future__ import annotations

import copy
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cfcore import csr, march_start, step_loop
from cfcore import step_kernels as kern
from cfcore.divergence import DivergenceError, GrowthBound, StepGuard  # noqa: F401
from cfcore.gs4 import GS4FirstOrder
from cfcore.linear_system import LinearSystem  # noqa: F401  (its home before)
from cfcore.linsolve import as_slice, factorise
from cfcore.protocols import FirstOrderSystem
from cfcore.recorder import Recorder, output_set
from cfcore.system import Constraint


@dataclass
class Trajectory:
    """Fields at the output steps, probe histories every step, and the energy bookkeeping.

    power[n] = P(t_n), the discrete heat input; injected_energy[n] = I_n, the same GS4
    recursion applied to E' = P (docs/references.md#energy-balance), so stored - stored_0 = I_N to
    round-off for a conservative discretisation of an adiabatic body.
    """

    times: np.ndarray
    states: np.ndarray
    probe_times: np.ndarray
    probes: np.ndarray
    power: np.ndarray
    injected_energy: np.ndarray
    steps: int
    dt: float
    wall_time: float
    setup_time: float
    condensed: bool
    unknowns: int


def _canonical(A: sp.spmatrix) -> sp.csr_matrix:
    """A as CSR with sorted, summed indices (what `cfcore.csr.select` reads)."""
    A = A if type(A) is sp.csr_matrix else sp.csr_matrix(A)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    return A


def _free_dofs(n: int, constraint: Constraint) -> np.ndarray:
    mask = np.ones(n, dtype=bool)
    mask[constraint.dofs] = False
    return np.flatnonzero(mask)


class GS4Stepper:
    """The factorised GS4-1 step of one (system, scheme, dt), reusable across runs."""

    def __init__(self, system: FirstOrderSystem, scheme: GS4FirstOrder, dt: float,
                 solver: str = "auto", steps: int = 1000):
        """Prepare from the arguments (see the class docstring)."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        t0 = _time.perf_counter()
        self.system, self.scheme, self.dt = system, scheme, float(dt)
        M, K = _canonical(system.M), _canonical(system.K)
        self.n = M.shape[0]
        con = system.constraint
        self.c = np.asarray(con.dofs, dtype=np.int64)
        self.f = _free_dofs(self.n, con)
        f, c = self.f, self.c
        self.all_free = len(c) == 0
        self._probe_split: tuple | None = None  # `cfcore.recorder.probe_split`'s, per P
        # the sub-matrices straight from the CSR arrays (`cfcore.csr`): the scipy row and
        # column selections and the sum below were ~1 ms of a 1.4 ms stepper set-up at 50
        # unknowns (measured); a slice where f is a contiguous range
        rows = as_slice(f)
        in_c = np.zeros(self.n, dtype=bool)
        in_c[c] = True
        lumped = None if self.all_free else csr.diagonal_block(M, f)
        self.M_ff, self.M_fc = (lumped, csr.empty((len(f), len(c)))) if lumped is not None \
            else csr.split(M, rows, in_c)
        self.K_ff, self.K_fc = csr.split(K, rows, in_c)
        # a diagonal (lumped) M is applied as a vector product
        d = lumped.data.copy() if lumped is not None else self.M_ff.diagonal()
        self.M_diag = d if self.M_ff.nnz == np.count_nonzero(d) else None
        # algebraic rows: no time derivative (e.g. qF kept as a field in the dual mixed FEM);
        # boolean masks (np.setdiff1d sorted 1e6 indices: 0.8 s of a 2D set-up, measured)
        is_alg = np.diff(M.indptr)[rows] == 0
        self.alg = np.flatnonzero(is_alg)
        if len(self.alg):  # the per-row coefficients of `step` and `_factorise`
            s = scheme
            self.diff = np.flatnonzero(~is_alg)
            self._row_K = np.full(len(f), s.L5W2)
            self._row_K[self.alg] = s.lam5
            self.row_v = np.full(len(f), s.L4W1)
            self.row_v[self.alg] = s.lam4
            self.w_new = np.full(len(f), s.W1)
            self.w_new[self.alg] = 1.0
        self._solver, self._steps = solver, steps
        flux = np.asarray(system.flux_dofs, dtype=np.int64)
        if len(flux):
            is_flux = np.zeros(self.n, dtype=bool)
            is_flux[flux] = True
            self._local = np.flatnonzero(is_flux[f])
        else:  # no flux unknowns (Fourier): nothing to condense
            self._local = np.zeros(0, dtype=np.int64)
        self._factorise(None)
        # lumped mass: no M_fc, so no constraint rates (a finite difference of g) per step
        self.needs_rate = self.M_fc.nnz > 0
        self._K_fc = kern.FastCSR(self.K_fc)
        self._f_index = kern.indices(self.f)
        self.setup_time = _time.perf_counter() - t0

    def _factorise(self, like) -> None:
        """The effective matrix at self.dt, factorised (like: a solve of the same pattern
        whose ordering and method are reused, `cfcore.linsolve.factorise`)."""
        s = self.scheme
        if len(self.alg):
            A = s.L6W1 * self.M_ff + sp.diags(self.dt * self._row_K) @ self.K_ff
        else:  # one scalar per matrix (the diagonal scaling was a third sparse product)
            A = csr.combine(s.L6W1, self.M_ff, s.L5W2 * self.dt, self.K_ff, self.M_diag)
        # prepared once per (operator, dt, scheme) and cached across runs (cfcore.linsolve)
        self.solve = factorise(A, self._local, method=self._solver, steps=self._steps,
                               like=like)
        self.last_g = np.zeros(0)
        self._last_load: np.ndarray | None = None
        self._load_of: Callable[[], np.ndarray] | None = None
        self._fused: bool | None = None

    def with_dt(self, dt: float) -> GS4Stepper:
        """The stepper of the same system and scheme at another dt: every dt-free part
        (row and column selections, masses, the load kernels) shared, only the effective
        matrix built and factorised again, in this one's ordering (adaptive ladders: the
        selections and the band/RCM search were ~2/3 of a level's 13 ms set-up)."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        t0 = _time.perf_counter()
        new = copy.copy(self)
        new.dt = float(dt)
        new._factorise(self.solve)
        new.setup_time = _time.perf_counter() - t0
        return new

    @property
    def last_load(self) -> np.ndarray:
        """The full F of the last load evaluated (made on first read where a chunk of sparse
        loads left it as entries, `pend_load`)."""
        if self._load_of is not None:
            self._last_load, self._load_of = self._load_of(), None
        assert self._last_load is not None, "no load evaluated yet"
        return self._last_load

    @last_load.setter
    def last_load(self, F: np.ndarray) -> None:
        self._last_load, self._load_of = F, None

    def pend_load(self, make: Callable[[], np.ndarray]) -> None:
        """`last_load` to be made by make() when read (a dense row nobody may read: 0.1 ms
        a run at 1e5 unknowns, measured)."""
        self._load_of = make

    def reduced_load(self, t: float) -> np.ndarray:
        """R(t) = F_f - M_fc g'(t) - K_fc g(t); the full F(t) is kept as `last_load`."""
        self.last_load = self.system.load(t)
        if self.all_free:
            return self.last_load
        con = self.system.constraint
        self.last_g = np.asarray(con.values(t), dtype=float)
        R = self._K_fc.reduced_load(np.asarray(self.last_load, dtype=float), self._f_index,
                                    self.last_g)
        if self.needs_rate:
            R = R - self.M_fc @ con.rate(t)
        return R

    def fused(self) -> bool:
        """True when `advance` runs the compiled loops (numba present, no algebraic rows)."""
        if self._fused is None:
            parts = self.solve.kernel_parts() if kern.AVAILABLE and not len(self.alg) else None
            self._fused = parts is not None
            if parts is not None:
                s, dt = self.scheme, self.dt
                self._packed = kern.PackedStep(
                    self.K_ff, self.M_ff, parts,
                    [s.W1, 1.0 - s.W1, s.L4W1 * dt, s.lam4 * dt, s.lam5 * dt],
                    alpha=s.L5W2 * dt)  # K's factor in A (`_factorise`): the folded step
        return bool(self._fused)

    def advance(self, u: np.ndarray, v: np.ndarray, R_n: np.ndarray, R_new: np.ndarray,
                rate_w: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float]:
        """One step as `step`, plus (max |u_{n+1}|, sum rate_w |R_new|); in place when fused.

        Non-finite u or load show as an infinite maximum or a NaN rate."""
        if not self.fused():
            u, v = self.step(u, v, R_n, R_new)
            return u, v, float(np.abs(u).max(initial=0.0)), kern.weighted_abs_sum(rate_w,
                                                                                 R_new)
        biggest, rate = self._packed(u, v, R_n, R_new, rate_w)
        return u, v, biggest, rate

    def consistent_algebraic(self, u_f: np.ndarray, R0: np.ndarray) -> np.ndarray:
        """u0 with the algebraic unknowns (columns without M entries) solved from the
        algebraic rows at t0, K_aa u_a = R_a - K_ad u_d (e.g. the dual FEM's qF from T0)."""
        if len(self.alg) == 0:  # no algebraic rows (the CSC copy was a third of a 1D start)
            return u_f
        cols = np.flatnonzero(np.diff(self.M_ff.tocsc().indptr) == 0)
        if len(cols) != len(self.alg):
            return u_f
        u = u_f.copy()
        u[cols] = 0.0
        K_a = self.K_ff[self.alg]
        u[cols] = spla.spsolve(K_a[:, cols].tocsc(), R0[self.alg] - K_a @ u)
        return u

    def initial_rate(self, u_f: np.ndarray, R0: np.ndarray, R_dot: np.ndarray,
                     at_rest: bool | None = None) -> np.ndarray:
        """v0 from M_ff v0 = R0 - K_ff u0 (differential rows), K_a v0 = R'_a (algebraic);
        at_rest: whether u_f is zero, when known."""
        # a state at rest (T0 = 0 everywhere) has K u0 = 0: the product was 10 of the
        # 46 ms a 1e6-particle march spends before its first step (measured)
        at_rest = not np.any(u_f) if at_rest is None else at_rest
        if at_rest and len(self.alg) == 0 and self.M_diag is not None:
            return R0 / self.M_diag  # a new array, no copy of R0 first
        rhs = np.array(R0, dtype=float) if at_rest else R0 - self.K_ff @ u_f
        if len(self.alg) == 0:
            if self.M_diag is not None:
                return rhs / self.M_diag
            return spla.spsolve(self.M_ff.tocsc(), rhs)
        # the M rows on differential rows, the K rows on algebraic ones (row selection by
        # diagonal scaling keeps the matrix sparse; LIL row assignment densified it)
        a = np.zeros(len(self.f))
        a[self.alg] = 1.0
        A = sp.diags(1.0 - a) @ self.M_ff + sp.diags(a) @ self.K_ff
        rhs[self.alg] = R_dot[self.alg]
        return spla.spsolve(A.tocsc(), rhs)

    def step(self, u: np.ndarray, v: np.ndarray, R_n: np.ndarray, R_new: np.ndarray):
        """One GS4-1 step on the free dofs; returns (u_{n+1}, v_{n+1})."""
        s, dt = self.scheme, self.dt
        if len(self.alg):
            load = R_new * self.w_new
            load[self.diff] += (1.0 - s.W1) * R_n[self.diff]
            Ku = self.K_ff @ u + dt * (self.row_v * (self.K_ff @ v))
        else:  # the common case: plain vector operations, no index gathers
            load = s.W1 * R_new + (1.0 - s.W1) * R_n
            Ku = self.K_ff @ (u + (s.L4W1 * dt) * v)
        Mv = self.M_diag * v if self.M_diag is not None else self.M_ff @ v
        dv = self.solve(load - Mv - Ku)
        return u + (s.lam4 * dt) * v + (s.lam5 * dt) * dv, v + dv


def injected_energy(power: np.ndarray, scheme: GS4FirstOrder, dt: float) -> np.ndarray:
    """I_n: the GS4 recursion of E' = P(t), E_0 = 0, v_0 = P_0 (docs/references.md)."""
    s = scheme
    E = np.zeros(len(power))
    kern.energy_recursion(np.ascontiguousarray(power, dtype=float), E, s.W1, s.L6W1,
                          s.lam4 * dt, s.lam5 * dt)
    return E


def integrate(
    system: FirstOrderSystem,
    scheme: GS4FirstOrder,
    dt: float,
    steps: int,
    u0: np.ndarray,
    output_steps: Sequence[int] | None = None,
    start: str = "consistent",
    probe_matrix: sp.spmatrix | None = None,
    stepper: GS4Stepper | None = None,
    on_step: Callable[[int, int], None] | None = None,
    growth_limit: float | np.ndarray | str = "auto",
    t0: float = 0.0,
    observe: Callable[[int, float, np.ndarray], None] | None = None,
) -> Trajectory:
    """March `steps` GS4-1 steps from u0 at t0; keep states at `output_steps` (None: all).

    growth_limit: "auto" (`GrowthBound`), a number or per-dof array bounding |u|, or np.inf.
    observe(k, t, u): called at every step k = 0..steps with the full state (a buffer reused
    between calls: copy what you keep), e.g. for metrics that need every step. Without
    per-step hooks a banded system steps in compiled chunks (`cfcore.step_loop`).
    """
    if start not in ("consistent", "zero"):
        raise ValueError(f"start must be 'consistent' or 'zero', got {start!r}")
    stepper = stepper or GS4Stepper(system, scheme, dt, steps=steps)
    wall0 = _time.perf_counter()
    keep = output_set(steps, output_steps)
    hooks = observe is not None or on_step is not None
    loop = step_loop.CompiledLoop(stepper, system) if step_loop.applies(stepper, hooks) \
        else None
    u_full, u, at_rest = march_start.free_state(stepper, system, u0, t0)
    guard = StepGuard(system, stepper, u if u_full is None else u_full, growth_limit, at_rest)
    rec = Recorder(stepper, steps, keep, u_full, probe_matrix, observe)
    power = np.zeros(steps + 1)
    R: np.ndarray | None
    if loop is not None and loop.sparse is not None:  # t0's load: the first chunk's row
        E = loop.start(t0, dt, steps, rec, power)
        v, rate = march_start.sparse_start(loop, u, at_rest, E, start, guard.rate_w)
        R = None
    else:
        u, v, R, F0 = march_start.dense_start(stepper, u, t0, dt, start, at_rest)
        power[0] = system.power_of_load(F0, t0)
        rate = kern.weighted_abs_sum(guard.rate_w, R)
    rec.record(0, t0, u, stepper.last_g)
    if loop is not None:
        loop.run(rec, guard, u, v, R, rate, t0, dt, steps, power)
    else:
        assert R is not None
        step_loop.python_loop(stepper, system, rec, guard, (u, v, R, rate), t0, steps,
                              power, on_step)
    wall = _time.perf_counter() - wall0
    return Trajectory(
        times=rec.times(), states=rec.states(), probe_times=t0 + dt * np.arange(steps + 1),
        probes=rec.probes, power=power, injected_energy=injected_energy(power, scheme, dt),
        steps=steps, dt=float(dt), wall_time=wall + stepper.setup_time,
        setup_time=stepper.setup_time, condensed=stepper.solve.condensed, unknowns=stepper.n,
    )


def solve_steady(system: FirstOrderSystem, t: float = 0.0) -> np.ndarray:
    """Stationary solution K u = F(t) with the essential values imposed (one sparse solve)."""
    K = sp.csr_matrix(system.K)
    n = K.shape[0]
    con = system.constraint
    c = np.asarray(con.dofs, dtype=np.int64)
    f = _free_dofs(n, con)
    u = np.zeros(n)
    rhs = system.load(t)[f]
    if len(c):
        u[c] = con.values(t)
        rhs = rhs - K[f][:, c] @ u[c]
    u[f] = spla.spsolve(K[f][:, f].tocsc(), rhs)
    return u
