"""GS4-1 step doubling: the local error estimate, the dt ladder and the dense output.

One step of size h from (u_n, v_n) and two of h/2 give u^(1) and u^(2); GS4-1 being second
order (thesis eq. (35)), its local error is C h^3 + O(h^4), so (docs/gs4.md#adaptive)

    u(t_n + h) - u^(2) = (u^(2) - u^(1)) / (2^2 - 1) + O(h^4)

is the estimate of the error of the kept (two half-step) solution: an order-3 estimate of an
order-3 local error (`tests/cfcore/test_adaptive.py` checks est / true -> 1 on
u' = -lambda u + f(t)). The ladder dt_k = dt_max 2^-k makes every step size a level whose
effective matrix is factorised once (`Ladder`); the step and its two halves use levels k
and k + 1. Off-ladder steps (landing on an output or break time) get one-off factors.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import GS4Stepper
from cfcore.protocols import FirstOrderSystem

ORDER = 2  # GS4-1's global order: the local error is O(h^3)
RICHARDSON = 1.0 / (2.0**ORDER - 1.0)
LEVELS = 24  # dt_max / dt_min = 2^23 ~ 8e6 (a 15 s run down to ~2 us steps)
DYADIC = 3  # a stop on the grid of <= 3 levels below the step is reached on the ladder
LAND = 1.25  # a stop off the grid within 1.25 h is landed on in one step (still checked)
ONE_OFF = 4  # off-ladder factors kept (equal output spacing reuses the same landing step)


class Ladder:
    """GS4Steppers on dt_k = dt_max 2^-k (k = 0..levels-1), built on first use and kept;
    off-ladder steppers in a small LRU (`one_off`)."""

    def __init__(self, system: FirstOrderSystem, scheme: GS4FirstOrder, dt_max: float,
                 levels: int = LEVELS, solver: str = "auto", steps: int = 1000):
        """An empty ladder topped by dt_max; `steps` guides the solver choice (linsolve)."""
        if not dt_max > 0.0:
            raise ValueError(f"dt_max must be > 0, got {dt_max}")
        self.system, self.scheme, self.dt_max = system, scheme, float(dt_max)
        self.levels, self.solver, self.steps = int(levels), solver, steps
        self._level: dict[int, GS4Stepper] = {}
        self._one_off: OrderedDict[float, GS4Stepper] = OrderedDict()
        self.factorisations = 0
        self.setup_time = 0.0

    def dt(self, k: int) -> float:
        """The step size of level k."""
        return self.dt_max * 2.0**-k

    def level_of(self, dt: float) -> int:
        """The level whose dt is nearest to (and not above 1.01 times) dt."""
        k = math.ceil(math.log2(self.dt_max / dt) - math.log2(1.01))
        return min(max(k, 0), self.levels - 1)

    def _build(self, dt: float) -> GS4Stepper:
        """A stepper at dt: the first one built in full, the rest by `GS4Stepper.with_dt`
        from it (shared selections, its band or RCM order reused)."""
        first = next(iter(self._level.values()), None) or next(iter(self._one_off.values()),
                                                               None)
        s = first.with_dt(dt) if first is not None else GS4Stepper(
            self.system, self.scheme, dt, solver=self.solver, steps=self.steps)
        self.factorisations += 1
        self.setup_time += s.setup_time
        return s

    def at(self, k: int) -> GS4Stepper:
        """The stepper of level k (factorised on first use)."""
        if k not in self._level:
            self._level[k] = self._build(self.dt(k))
        return self._level[k]

    def one_off(self, dt: float) -> GS4Stepper:
        """A stepper for an off-ladder dt (a landing step), kept in a small LRU."""
        key = float(dt)
        hit = self._one_off.get(key)
        if hit is None:
            hit = self._one_off[key] = self._build(key)
            while len(self._one_off) > ONE_OFF:
                self._one_off.popitem(last=False)
        self._one_off.move_to_end(key)
        return hit

    @property
    def used_levels(self) -> list[int]:
        """The ladder levels factorised so far."""
        return sorted(self._level)


def stepper_for(ladder: Ladder, h: float, half: bool = False):
    """The stepper of h (or h/2): its level when h is one, else a one-off factor."""
    j = round(math.log2(ladder.dt_max / h)) + int(half)
    if 0 <= j < ladder.levels and math.isclose(ladder.dt(j), h / (1 + int(half)),
                                               rel_tol=1e-12):
        return ladder.at(j)
    return ladder.one_off(h / (1 + int(half)))


def on_grid(x: float, h: float) -> bool:
    """x is an integer multiple of h (to round-off)."""
    q = x / h
    return abs(q - round(q)) <= 1e-6 + 1e-12 * abs(q)


def plan_step(ladder: Ladder, t0: float, t: float, stop: float, k: int):
    """(h, t1, landed; None: landed off the grid) at the first level j >= k on whose grid
    t lies (t - t0 a multiple of dt_j); a stop on the grid DYADIC levels further down is
    reached by levels alone, any other by one shortened (one-off) step within LAND h."""
    last = ladder.levels - 2  # the finest level whose half step is still a level
    j = k
    while j < last and not on_grid(t - t0, ladder.dt(j)):
        j += 1
    h, gap = ladder.dt(j), stop - t
    fine = min(last, j + DYADIC)
    if on_grid(stop - t0, ladder.dt(fine)):
        while j < fine and h > gap * (1.0 + 1e-9):
            j, h = j + 1, ladder.dt(j + 1)
        t1 = t0 + round((t - t0) / h + 1.0) * h
        return (gap, stop, True) if abs(t1 - stop) <= 1e-9 * h else (h, t1, False)
    if t + LAND * h >= stop:
        return gap, stop, None  # off the grid: the grid restarts at the stop
    return h, t + h, False


def doubled_step(big: GS4Stepper, half: GS4Stepper, u, v, R0, R_mid, R1, rate_w):
    """u^(1), (u_mid, v_mid), (u^(2), v^(2)) and max |u^(2)|: one step of h and two of h/2
    from (u, v), which are left unchanged (the compiled `advance` works in place)."""
    u1, _, _, _ = big.advance(u.copy(), v.copy(), R0, R1, rate_w)
    um, vm, _, _ = half.advance(u.copy(), v.copy(), R0, R_mid, rate_w)
    mid = (um.copy(), vm.copy())
    u2, v2, biggest, _ = half.advance(um, vm, R_mid, R1, rate_w)
    return u1, mid, (u2, v2), biggest


def levels_down(ratio: float) -> int:
    """Levels to drop after a rejection: the error falls by 2^3 per level (local order 3)."""
    if not math.isfinite(ratio):
        return 4
    return max(1, math.ceil(math.log2(ratio) / (ORDER + 1)))


def error_constant(scheme: GS4FirstOrder, omega: float = 1e-3) -> float:
    """C of the local error C h^3 u^(3) of the temperature sequence: for u' = -lambda u, the
    principal root z(Omega) of the amplification matrix minus exp(-Omega), over -Omega^3
    (Omega = lambda h -> 0; -1/12 for the trapezoidal rule, -2/9 for BDF2)."""
    z = np.linalg.eigvals(scheme.amplification(omega))
    root = z[np.argmin(np.abs(z - 1.0))].real
    return float((root - math.exp(-omega)) / -omega**3)


def third_derivative(ts: Sequence[float], us: Sequence[np.ndarray]) -> np.ndarray:
    """u^(3) ~ 6 u[t_0, t_1, t_2, t_3], the third divided difference of four states."""
    d = [np.asarray(u) for u in us]
    for order in (1, 2, 3):
        d = [(d[i + 1] - d[i]) / (ts[i + order] - ts[i]) for i in range(len(d) - 1)]
    return 6.0 * d[0]


def hermite(t: float, ta: float, ua: np.ndarray, va: np.ndarray,
            tb: float, ub: np.ndarray, vb: np.ndarray) -> np.ndarray:
    """Cubic Hermite u(t) from (u, v) at ta and tb (GS4's v as the rates): the dense output."""
    h = tb - ta
    s = (t - ta) / h
    h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
    h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
    return h00 * ua + h10 * h * va + h01 * ub + h11 * h * vb
