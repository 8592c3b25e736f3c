"""Adaptive GS4-1 marching of M u' + K u = F(t) on a dt ladder (docs/gs4.md#adaptive).

Each step of size h is checked by an estimate of its local error (`cfcore.step_error`):
"doubling" (default), one step of h against two of h/2, the two halves kept,
est = max_T |u^(2) - u^(1)| / 3; or "history", C h^3 |u^(3)| with u^(3) from the third
divided difference of the last four states (C: the scheme's principal-root constant).
The step is accepted when

    e = est / (atol + rtol S) <= 1,   S = max(max_{s <= t} |T(s)|, FLOOR_STEPS |T_new - T|)

(S: the largest temperature so far, so a decaying field keeps a fixed absolute target,
floored while the field is still ~0). On rejection the level drops by ceil(log2(e) / 3)
(the error falls 8x a level); after GROW_AFTER accepted steps with e <= GROW it rises by
one. Steps stay on the grid of their level (t - t0 a multiple of dt_k), so an output or
break time on the grid of a level at most DYADIC below is reached by ladder steps alone;
any other is landed on by one shortened step (one-off factors). At a break (source
windows, table knots: `break_times`) the load jumps between steps, never inside one: the
step before ends on the left-hand limit, and the state restarts consistently from the
right-hand one (v from M v = R(t+) - K u, the start of thesis eq. (22) with erratum E4),
the level back at dt0's. The injected energy follows the same recursion and restarts
(docs/references.md#energy-balance).
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore import step_error as se
from cfcore.divergence import DivergenceError, GrowthBound
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import Trajectory
from cfcore.protocols import FirstOrderSystem
from cfcore.scene import Scene
from cfcore.timefunc import TimeFunction

GROW = 0.9 / 2.0 ** (se.ORDER + 1)  # doubling h multiplies e by 8: grow only below 0.9 / 8
GROW_AFTER = 2  # accepted steps in a row below GROW before the level rises (no ping-pong)
MAX_STEPS = 10**7
ESTIMATORS = ("history", "doubling")
FLOOR_STEPS = 100


class StepSizeError(RuntimeError):
    """The controller needed a step below the smallest level of the ladder."""


@dataclass
class AdaptiveTrajectory(Trajectory):
    """A `Trajectory` whose probe times are the accepted half steps, plus the step history."""

    dt_history: np.ndarray = field(default_factory=lambda: np.zeros(0))
    step_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    rejected: int = 0
    forced: int = 0
    levels: tuple[int, ...] = ()
    dt_max: float = 0.0
    factorisations: int = 0
    rtol: float = 0.0
    atol: float = 0.0
    estimator: str = ""


def break_times(scene: Scene) -> tuple[float, ...]:
    """Times inside (0, end) where the data jump or kink: source windows and table knots."""
    end = scene.time.end
    out: set[float] = set()
    for s in scene.sources:
        out.update(x for x in s.on if 0.0 < x < end)
    funcs = [b.value for b in scene.boundaries] + [s.power for s in scene.sources]
    for f in funcs:
        if isinstance(f, TimeFunction) and not f.text:
            out.update(x for x in f.times if 0.0 < x < end)
    return tuple(sorted(out))


class _Energy:
    """E' = P by the GS4 recursion with variable steps and restarts (`march.injected_energy`)."""

    def __init__(self, scheme: GS4FirstOrder, P0: float):
        self.s, self.E, self.v, self.P = scheme, 0.0, P0, P0

    def step(self, h: float, P_new: float) -> float:
        s = self.s
        dv = ((1.0 - s.W1) * self.P + s.W1 * P_new - self.v) / s.L6W1
        self.E += s.lam4 * h * self.v + s.lam5 * h * dv
        self.v, self.P = self.v + dv, P_new
        return self.E

    def restart(self, P: float) -> None:
        self.v = self.P = P


class _Run:
    """The state of one adaptive run (see `integrate_adaptive`)."""

    def __init__(self, system, scheme, ladder: se.Ladder, k0: int, u0, t0, start,
                 probe_matrix):
        self.system, self.scheme, self.ladder, self.t = system, scheme, ladder, float(t0)
        self.base = base = ladder.at(k0)  # loads, rates and the guard: dt-independent parts
        self.f, self.c, self.n = base.f, base.c, base.n
        self.rows = np.flatnonzero(self.f < system.n_T)
        u_full = np.array(u0, dtype=float, copy=True)
        if u_full.shape != (self.n,):
            u_full = np.concatenate([u_full, np.zeros(self.n - len(u_full))])
        con = system.constraint
        if len(self.c):
            u_full[self.c] = con.values(t0)
        self.u_full = u_full
        self.R = base.reduced_load(t0)
        self.F, self.g = base.last_load, base.last_g
        self.u = u_full[self.f].copy()
        self.start = start
        if start == "consistent":
            self.u = base.consistent_algebraic(self.u, self.R)
        self.v = self.rate(self.t, self.R)
        self.scale = float(np.abs(u_full[: system.n_T]).max(initial=0.0))
        self.guard = GrowthBound(system, base, u_full)
        self.rate_w = self.guard.rate_weights()
        self.P = None if probe_matrix is None else sp.csr_matrix(probe_matrix)
        self.energy = _Energy(scheme, system.power_of_load(self.F, t0))
        self.times, self.power, self.injected, self.probes = [], [], [], []
        self.record(self.t, self.u, self.g, self.F, 0.0)

    def rate(self, t: float, R: np.ndarray) -> np.ndarray:
        """v at t from the data (the consistent start), or 0 under start = 'zero'."""
        if self.start != "consistent":
            return np.zeros_like(self.u)
        base = self.base
        R_dot = R
        if len(base.alg):
            h = 1e-7 * self.ladder.dt(self.ladder.levels - 1)
            R_dot = (base.reduced_load(t + h) - R) / h
        return base.initial_rate(self.u, R, R_dot)

    def full(self, u_f: np.ndarray, g: np.ndarray) -> np.ndarray:
        """The full state from the free dofs and the essential values."""
        self.u_full[self.f] = u_f
        if len(self.c):
            self.u_full[self.c] = g
        return self.u_full

    def record(self, t, u_f, g, F, h) -> None:
        """Power, injected energy and probes at an accepted (half) step ending at t."""
        P = self.system.power_of_load(F, t)
        self.times.append(t)
        self.power.append(P)
        self.injected.append(self.energy.step(h, P) if h > 0.0 else 0.0)
        if self.P is not None:
            full = self.full(u_f, g)
            self.probes.append(self.P @ full[: self.P.shape[1]])

    def load(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R, F, g) at t."""
        R = self.base.reduced_load(t)
        return R, self.base.last_load, self.base.last_g

    def check(self, u2: np.ndarray, biggest: float, h: float, R1, g1) -> None:
        """NaN/Inf and the growth bound of `cfcore.divergence`, as `cfcore.march` does."""
        self.guard.update(h, self.R, R1, g1)
        if not np.isfinite(biggest) or biggest > self.guard.global_limit():
            over = ~np.isfinite(u2) | (np.abs(u2) > self.guard.limits())
            if over.any():
                i = int(np.flatnonzero(over)[0])
                name = "T" if self.f[i] < self.system.n_T else "qC"
                raise DivergenceError(len(self.times), self.t + h, name,
                                      f"reached {abs(u2[i]):.3g} in an adaptive step "
                                      f"(h = {h:.3g})")


@dataclass
class _End:
    """An accepted (half) step: its end time, state, essential values, load and length."""

    t: float
    u: np.ndarray
    v: np.ndarray
    g: np.ndarray
    F: np.ndarray
    h: float


class _Controller:
    """Attempts, estimates and the ladder level of `integrate_adaptive` (module docstring)."""

    def __init__(self, run: _Run, ladder: se.Ladder, k: int, rtol: float, atol: float,
                 estimator: str):
        self.run, self.ladder, self.k, self.k0 = run, ladder, k, k
        self.t0 = run.t
        self.rtol, self.atol, self.estimator = rtol, atol, estimator
        self.C = abs(se.error_constant(run.scheme))
        self.streak = self.rejected = self.forced = 0
        self.last_e: float | None = None
        self.past: list[tuple[float, np.ndarray]] = [(run.t, run.u[run.rows].copy())]
        self.attempts = 0

    def attempt(self, h: float, t1: float, left: bool):
        """(e, ends, biggest, R1) of a step of h to t1 (left: the load's left limit at t1)."""
        run, rows = self.run, self.run.rows
        self.attempts += 1
        R1, F1, g1 = run.load(np.nextafter(t1, -math.inf) if left else t1)
        if self.estimator == "history" and len(self.past) >= 3:
            u1, v1, biggest, _ = se.stepper_for(self.ladder, h).advance(
                run.u.copy(), run.v.copy(), run.R, R1, run.rate_w)
            ts = [p[0] for p in self.past[-3:]] + [t1]
            d3 = se.third_derivative(ts, [p[1] for p in self.past[-3:]] + [u1[rows]])
            est = self.C * h**3 * float(np.abs(d3).max(initial=0.0))
            ends = [_End(t1, u1, v1, g1, F1, h)]
        else:
            R_m, F_m, g_m = run.load(run.t + 0.5 * h)
            u1, (um, vm), (u2, v2), biggest = se.doubled_step(
                se.stepper_for(self.ladder, h), se.stepper_for(self.ladder, h, half=True),
                run.u, run.v, run.R, R_m, R1, run.rate_w)
            est = se.RICHARDSON * float(np.abs(u2[rows] - u1[rows]).max(initial=0.0))
            ends = [_End(run.t + 0.5 * h, um, vm, g_m, F_m, 0.5 * h),
                    _End(t1, u2, v2, g1, F1, 0.5 * h)]
        last = ends[-1]
        change = float(np.abs(last.u[rows] - run.u[rows]).max(initial=0.0))
        scale = max(run.scale, float(np.abs(last.u[rows]).max(initial=0.0)),
                    float(np.abs(last.g).max(initial=0.0)))
        # floor: the change over FLOOR_STEPS such steps (a field growing from T = 0 has no
        # size yet, and gear's first step from the consistent start errs by O(h^2))
        scale = max(scale, FLOOR_STEPS * change)
        tol = self.atol + self.rtol * scale
        e = (0.0 if est == 0.0 else math.inf) if tol <= 0.0 else est / tol
        return e, ends, biggest, R1, max(run.scale, float(np.abs(last.u[rows]).max(initial=0.0)))

    def start_transient(self, e: float) -> bool:
        """True to accept a failing first step after a (re)start whose error did not fall
        when h was halved: a start error of the scheme, not a truncation error (gear's
        first step from the consistent start errs by ~1/3 of a t^2 solution at any h)."""
        first = len(self.past) == 1
        falls = self.last_e is None or e < 0.5 * self.last_e or not math.isfinite(e)
        self.last_e = e if first else None
        if first and not falls:
            self.forced += 1
            self.last_e = None
            return True
        return False

    def reject(self, e: float) -> None:
        """Drop ceil(log2(e) / 3) levels; a StepSizeError below the ladder."""
        self.rejected += 1
        self.k, self.streak = self.k + se.levels_down(e), 0
        if self.k >= self.ladder.levels - 1:
            dt_min = self.ladder.dt(self.ladder.levels - 2)
            raise StepSizeError(f"adaptive step below the smallest level {dt_min:.3g} at "
                                f"t = {self.run.t:.6g} (error ratio {e:.3g}): loosen rtol/atol")

    def accepted(self, ends: list[_End], e: float, landed: bool) -> None:
        """Keep the history for the estimate; rise a level after GROW_AFTER easy steps."""
        self.last_e = None
        self.past = (self.past + [(x.t, x.u[self.run.rows].copy()) for x in ends])[-3:]
        if landed:
            return
        self.streak = self.streak + 1 if e <= GROW else 0
        if self.streak >= GROW_AFTER and self.k > 0:
            self.k, self.streak = self.k - 1, 0

    def restart(self) -> None:
        """After a break: the divided differences start again (u' jumps there) and the
        step from dt0's level (measured: keeping the level before a 1 s window let one
        step of 1 s cross it, error 5.8e-3 against 1.0e-4 elsewhere at rtol 1e-4)."""
        self.last_e = None
        self.k, self.streak = max(self.k, self.k0), 0
        self.past = [(self.run.t, self.run.u[self.run.rows].copy())]


class _Dense:
    """Outputs between steps by GS4's dense output: the cubic Hermite of (u, v) at the ends
    of the (half) step holding the time (`cfcore.step_error.hermite`)."""

    def __init__(self, run: _Run, times: Sequence[float]):
        self.run, self.pending = run, sorted(times)
        self.out: dict[float, np.ndarray] = {}

    def __call__(self, t0: float, u0: np.ndarray, v0: np.ndarray, ends: list[_End]) -> None:
        """Fill the outputs in (t0, ends[-1].t]."""
        a = (t0, u0, v0)
        for x in ends:
            while self.pending and self.pending[0] <= x.t:
                t = self.pending.pop(0)
                u = se.hermite(t, a[0], a[1], a[2], x.t, x.u, x.v)
                g = self.run.system.constraint.values(t) if len(self.run.c) else x.g
                self.out[t] = self.run.full(u, g).copy()
            a = (x.t, x.u, x.v)


def _march_to(ctl: _Controller, stop: float, is_break: bool, observe, hist: list,
              dense: _Dense | None = None) -> None:
    """Steps until run.t == stop, the last one shortened to land on it."""
    run, ladder = ctl.run, ctl.ladder
    while run.t < stop:
        h, t1, land = se.plan_step(ladder, ctl.t0, run.t, stop, ctl.k)
        e, ends, biggest, R1, scale = ctl.attempt(h, t1, land is not False and is_break)
        if not e <= 1.0 and not ctl.start_transient(e):
            ctl.reject(e)
            continue
        run.check(ends[-1].u, biggest, h, R1, ends[-1].g)
        for x in ends:
            run.record(x.t, x.u, x.g, x.F, x.h)
            if observe is not None:
                observe(len(run.times) - 1, x.t, run.full(x.u, x.g))
        if dense is not None:
            dense(run.t, run.u, run.v, ends)
        last = ends[-1]
        run.t, run.u, run.v, run.R, run.scale = t1, last.u, last.v, R1, scale
        hist.append((t1, h))
        if len(hist) > MAX_STEPS:
            raise StepSizeError(f"more than {MAX_STEPS} adaptive steps by t = {t1:.6g}")
        if land is None:
            ctl.t0 = t1
        ctl.accepted(ends, e, land is not False)


def integrate_adaptive(
    system: FirstOrderSystem, scheme: GS4FirstOrder, t_end: float, u0: np.ndarray, *,
    rtol: float, atol: float = 0.0, dt0: float, output_times: Sequence[float] = (),
    breaks: Sequence[float] = (), start: str = "consistent",
    probe_matrix: sp.spmatrix | None = None, t0: float = 0.0, solver: str = "auto",
    levels: int = se.LEVELS, estimator: str = "doubling", dense: bool = True,
    observe: Callable[[int, float, np.ndarray], None] | None = None,
) -> AdaptiveTrajectory:
    """March from t0 to t_end with adaptive GS4-1 on a dt ladder (module docstring).

    dt0: the first step; the ladder's top is dt0 2^m, the largest not above a quarter of the
    run. estimator: "history" (the third divided difference, one solve a step) or
    "doubling" (one step against two half steps, three solves). Output states are kept at
    `output_times` (t_end included): interpolated by GS4's dense output (dense=True; at
    off-grid outputs of the pulsed bench as accurate as landing, 1.2-1.7x faster, 6-8
    factorisations instead of 14-26), or landed on; outputs at breaks are landed on.
    observe(k, t, u): at t0 and every accepted step end.
    """
    if not (rtol > 0.0 or atol > 0.0) or rtol < 0.0 or atol < 0.0:
        raise ValueError(f"need rtol > 0 or atol > 0 (both >= 0), got {rtol}, {atol}")
    if start not in ("consistent", "zero") or estimator not in ESTIMATORS:
        raise ValueError(f"start must be 'consistent' or 'zero' (got {start!r}), estimator "
                         f"one of {ESTIMATORS} (got {estimator!r})")
    span = t_end - t0
    if not (dt0 > 0.0 and span > 0.0):
        raise ValueError(f"need dt0 > 0 and t_end > t0, got dt0 = {dt0}, span {span}")
    m = min(max(0, math.floor(math.log2(span / (4.0 * dt0)))), levels - 2)
    ladder = se.Ladder(system, scheme, dt0 * 2.0**m, levels, solver)
    wall0 = _time.perf_counter()
    run = _Run(system, scheme, ladder, m, u0, t0, start, probe_matrix)
    ctl = _Controller(run, ladder, m, rtol, atol, estimator)
    outs = sorted({float(x) for x in output_times if t0 <= x <= t_end} | {float(t_end)})
    brk = {float(b) for b in breaks if t0 < b < t_end}
    out_t, out_u = ([t0], [run.full(run.u, run.g).copy()]) if outs[0] == t0 else ([], [])
    if observe is not None:
        observe(0, t0, run.full(run.u, run.g))
    hist: list[tuple[float, float]] = []
    between = [t for t in outs if t0 < t < t_end and t not in brk] if dense else []
    filler = _Dense(run, between) if between else None
    for stop in sorted(brk | set(outs) - {t0} - set(between)):
        _march_to(ctl, stop, stop in brk, observe, hist, filler)
        if stop in brk and start == "consistent":  # the data jump: restart from the right
            run.R, run.F, run.g = run.load(np.nextafter(stop, math.inf))
            run.v = run.rate(stop, run.R)
            run.energy.restart(system.power_of_load(run.F, stop))
            ctl.restart()
        if stop in outs:
            out_t.append(stop)
            out_u.append(run.full(run.u, run.g).copy())
    if filler is not None:  # merge the interpolated outputs in time order
        merged = sorted([*zip(out_t, out_u, strict=True), *filler.out.items()],
                        key=lambda p: p[0])
        out_t, out_u = [p[0] for p in merged], [p[1] for p in merged]
    n_probe = 0 if probe_matrix is None else probe_matrix.shape[0]
    steps = np.array(hist).reshape(len(hist), 2)
    return AdaptiveTrajectory(
        times=np.array(out_t), states=np.array(out_u).reshape(len(out_u), run.n),
        probe_times=np.array(run.times),
        probes=np.array(run.probes).reshape(len(run.times), n_probe),
        power=np.array(run.power), injected_energy=np.array(run.injected),
        steps=len(run.times) - 1, dt=float(dt0), wall_time=_time.perf_counter() - wall0,
        setup_time=ladder.setup_time, condensed=run.base.solve.condensed, unknowns=run.n,
        dt_history=steps[:, 1], step_times=steps[:, 0], rejected=ctl.rejected, forced=ctl.forced,
        levels=tuple(ladder.used_levels), dt_max=ladder.dt_max,
        factorisations=ladder.factorisations, rtol=rtol, atol=atol, estimator=estimator)
