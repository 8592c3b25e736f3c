"""Constant loads in the compiled loop: one load row for a chunk, the same states and verdicts."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import load_batch, step_kernels
from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import clear_cache
from cfcore.load_batch import TimedLoad
from cfcore.march import DivergenceError, GS4Stepper, LinearSystem, integrate
from cfcore.system import Constraint

needs_numba = pytest.mark.skipif(not step_kernels.AVAILABLE, reason="numba not installed")


def chain(n: int = 120, sign: float = 1.0, timed_wall: bool = False) -> LinearSystem:
    """1D heat chain (sign -1: anti-diffusive, growing), left end held at 1 (or sin t),
    a fixed load h exp(-x) as a `TimedLoad` without source or terms."""
    h = 1.0 / (n - 1)
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    K = sp.csr_matrix(sign * sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1])
                      / h**2)
    M = sp.diags(np.full(n, h), format="csr")
    load = TimedLoad(None, h * np.exp(-np.linspace(0.0, 1.0, n)), [])
    if timed_wall:
        con = Constraint(np.array([0]), lambda t: np.array([np.sin(t)]),
                         lambda t: np.array([np.cos(t)]),
                         lambda ts: np.sin(ts)[:, None], lambda ts: np.cos(ts)[:, None])
    else:
        con = Constraint.constant(np.array([0]), 1.0)
    return LinearSystem(M, K, load, con)


def run(system, steps: int, hooks: bool, growth_limit="auto", outputs=(25, 300)):
    """integrate by the compiled loop (no hook) or the Python loop (a per-step hook)."""
    clear_cache()
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    st = GS4Stepper(system, scheme, 1e-3)
    n = system.M.shape[0]
    probe = sp.csr_matrix(([1.0, 0.5, 2.0], ([0, 1, 2], [0, 7, n - 3])), shape=(3, n))
    return integrate(system, scheme, 1e-3, steps, np.zeros(n), output_steps=list(outputs),
                     probe_matrix=probe, stepper=st, growth_limit=growth_limit,
                     on_step=(lambda k, s: None) if hooks else None)


@pytest.fixture
def constant_calls(monkeypatch):
    """The results of `load_batch.constant_rows` during a test (None: the dense rows)."""
    seen = []
    inner = load_batch.constant_rows

    def spy(stepper, times):
        out = inner(stepper, times)
        seen.append(None if out is None else (len(times), out[0].shape[0]))
        return out

    monkeypatch.setattr(load_batch, "constant_rows", spy)
    return seen


@needs_numba
@pytest.mark.parametrize("timed_wall", [False, True])
def test_constant_loads_match_python_loop(constant_calls, timed_wall):
    system = chain(timed_wall=timed_wall)
    compiled = run(system, 300, hooks=False)
    if timed_wall:  # g(t) varies: the dense rows serve
        assert constant_calls and all(c is None for c in constant_calls), constant_calls
    else:  # one row for each chunk: steps 1..25 and 26..300 (the output steps)
        assert constant_calls == [(25, 1), (275, 1)], constant_calls
    python = run(system, 300, hooks=True)
    for name in ("states", "probes", "power", "injected_energy", "times"):
        a, b = getattr(compiled, name), getattr(python, name)
        diff = np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)
        assert diff < 1e-13, f"{name}: relative difference {diff:.2e}"


@needs_numba
@pytest.mark.parametrize("limit", ["auto", 2.0])
def test_constant_loads_growth_guard_fires(constant_calls, limit):
    """An anti-diffusive chain grows: the guard stops both loops at the same step."""
    system = chain(n=40, sign=-1.0)
    errors = []
    for hooks in (False, True):
        with pytest.raises(DivergenceError) as info:
            run(system, 300, hooks=hooks, growth_limit=limit)
        errors.append(info.value)
    assert constant_calls and constant_calls[0] == (25, 1), constant_calls
    a, b = errors
    assert (a.step, a.field_name, str(a)) == (b.step, b.field_name, str(b)), (str(a), str(b))
    assert a.step < 300, a.step
