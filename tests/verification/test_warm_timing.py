"""A run's wall time leaves out numba's one-off compilation (`studies.warm_timing`)."""

import time

import numpy as np
import pytest

from cfcore.jit import AVAILABLE, njit
from verification.studies.warm_timing import JIT_SHARE, timed_warm


def _counting_run(kernel):
    """A run calling `kernel` once, timed like a solver run; the number of calls kept."""
    calls = []

    def run():
        t0 = time.perf_counter()
        value = kernel(np.arange(4.0))
        calls.append(value)
        return {"wall_time": time.perf_counter() - t0, "value": value}, {}

    return run, calls


@pytest.mark.skipif(not AVAILABLE, reason="numba is not installed")
def test_a_run_that_compiled_is_run_again_and_its_warm_time_kept():
    """A kernel new to the process compiles inside the first call (numba 0.68.1: 0.60 s of
    a 0.63 s first call, the second 28 us): the numbers kept are the second call's."""
    @njit(cache=False)
    def fresh_sum(x):
        return x.sum()

    run, calls = _counting_run(fresh_sum)
    numbers, _ = timed_warm(run)
    assert len(calls) == 2, f"{len(calls)} calls: the compiling run was not made again"
    assert numbers["compile_time"] > JIT_SHARE * numbers["cold_wall_time"], numbers
    assert numbers["wall_time"] < 0.5 * numbers["cold_wall_time"], numbers
    assert numbers["value"] == 6.0


def test_a_warm_run_is_made_once():
    """A run that compiles nothing (plain numpy) is made once, its numbers unchanged."""
    run, calls = _counting_run(np.sum)
    numbers, _ = timed_warm(run)
    assert len(calls) == 1 and "cold_wall_time" not in numbers, (calls, numbers)
