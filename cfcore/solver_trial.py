"""The cost model's close calls settled by a trial on S itself: measured set-up + steps x solve.

`cfcore.solvers.predicted_totals` ranks the candidates from (unknowns, dimension, stencil
width, steps). Where the cheapest and another candidate within TRIAL_BAND of it can both be
prepared in a moment (Jacobi-CG and the lattice solve: no factor), each is prepared (twice
when that takes under REBUILD_BELOW, the faster set-up counted: the first build in a process
loads compiled kernels) and solves random right-hand sides, the first not counted (it loads
the compiled kernel), then TRIAL_SOLVES of them and more up to TRIAL_SECONDS; the cheapest
predicted stays the pick unless another's

    measured set-up + steps x min(solve times)       (process CPU time)

is TRIAL_MARGIN times lower.

The model alone cannot rank these two: the lattice solve's cost follows the prime factors
of the lattice's axis lengths (its DCT-I has length 2 (m - 1): 2.6e-8 s per unknown on
100^2 points, 9.2e-8 on 173^2), and CG's passes slow down once its vectors leave the cache
(6.5 -> 12 ns per unknown from 1e5 on). On the 3D Fourier box of 125k unknowns the model
picked CG at 1.63x the lattice's measured total (`verification.bench.solvers`, full run).
CG's iteration count on a random right-hand side from zero is the one the march sees: the
warm start from the predictor saved no iterations (`cfcore.solvers`, CG_WARM).

A pick by timing can differ between runs on a busy machine; the two candidates agree to the
CG tolerance (a 1e-8 fraction of each step's increment, `cfcore.solvers`), and a stepper
built with a named inner solver (`cfcore.march.GS4Stepper(solver="lattice")`) takes none.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

TRIALLED = ("cg", "lattice")
TRIAL_BAND = 2.0
TRIAL_SOLVES = 3
# counted solves go on to TRIAL_SECONDS of CPU (at most TRIAL_MAX), and a set-up under
# REBUILD_BELOW is built twice, its minimum taken: on the 3D 8e3 Fourier box the first
# build in a process and two single solves of ~0.14 ms measured the lattice at 5.2-6.7 ms
# against 3.9-4.1 in later builds, and once let the model's CG pick (7.6 ms) stand against
# it (a 1.9x slower step in the march)
TRIAL_SECONDS = 5e-3
TRIAL_MAX = 40
REBUILD_BELOW = 0.05
REBUILT = TRIALLED
# the model's pick stands unless the trial measures another faster by this factor: on the
# 173^2 Cattaneo plate the lattice's solves were 1.2x faster than CG's on random data, its
# steps 1.6x slower in the march (subnormal numbers in the state; measured)
TRIAL_MARGIN = 1.3


def close_calls(totals: dict[str, float], band: float = TRIAL_BAND) -> list[str]:
    """The trialled candidates within `band` of the cheapest predicted total, when the
    cheapest is one of them and there are at least two (else [])."""
    best = min(totals, key=lambda k: totals[k])
    close = [k for k in TRIALLED if k in totals and totals[k] <= band * totals[best]]
    return close if best in TRIALLED and len(close) >= 2 else []


def _timed(build: Callable[[str], object], method: str, n: int, steps: int):
    """(prepared inner solver, measured set-up + steps x solve) of one candidate."""
    setup, inner = math.inf, None
    for _ in range(2 if method in REBUILT else 1):
        t0 = time.process_time()
        inner = build(method)
        setup = min(setup, time.process_time() - t0)
        if setup > REBUILD_BELOW:
            break
    rng = np.random.default_rng(0)
    solve, spent, k = np.inf, 0.0, 0
    while k <= TRIAL_SOLVES or (spent < TRIAL_SECONDS and k <= TRIAL_MAX):
        r = rng.standard_normal(n)
        t1 = time.process_time()
        inner(r)  # type: ignore[operator]
        if k:
            took = time.process_time() - t1
            solve, spent = min(solve, took), spent + took
        k += 1
    for name, fresh in (("last", None), ("iterations", [])):  # forget the trial's solves
        if hasattr(inner, name):
            setattr(inner, name, fresh)
    return inner, setup + steps * solve


def settle(totals: dict[str, float], steps: int, n: int,
           build: Callable[[str], object]) -> tuple[str, object | None, dict[str, float]]:
    """(method, its prepared inner solver or None, measured totals): the cheapest
    predicted unless a trial (`close_calls`) measures another TRIAL_MARGIN x cheaper."""
    close = close_calls(totals)
    if not close:
        return min(totals, key=lambda k: totals[k]), None, {}
    prepared, measured = {}, {}
    for method in close:
        prepared[method], measured[method] = _timed(build, method, n, steps)
    pick = min(totals, key=lambda k: totals[k])
    fastest = min(measured, key=lambda k: measured[k])
    if measured[fastest] * TRIAL_MARGIN < measured[pick]:
        pick = fastest
    return pick, prepared[pick], measured
