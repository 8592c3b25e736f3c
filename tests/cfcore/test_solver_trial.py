"""cfcore.solver_trial: close calls of the cost model settled by timing the candidates."""

import time

import numpy as np
import pytest

from cfcore import solver_trial
from cfcore.lattice_solve import LatticeForm, kronecker_sum
from cfcore.linsolve import FactorisedSolve, clear_cache
from cfcore.solver_trial import TRIAL_MARGIN, close_calls
from cfcore.step_kernels import AVAILABLE


@pytest.mark.parametrize("totals,want", [
    ({"superlu": 3.0, "cg": 1.0, "lattice": 1.5}, ["cg", "lattice"]),
    ({"superlu": 3.0, "cg": 1.0, "lattice": 2.5}, []),  # lattice beyond the band
    ({"superlu": 0.5, "cg": 0.6, "lattice": 0.7}, []),  # the cheapest is a factor
    ({"superlu": 3.0, "lattice": 1.0}, []),  # one factor-free candidate only
    ({"amg": 1.0, "cg": 1.9, "lattice": 1.1}, []),  # amg (not trialled) is the cheapest
])
def test_close_calls(totals, want):
    assert close_calls(totals) == want, totals


@pytest.mark.skipif(not AVAILABLE, reason="the predicted costs that make this a close call "
                    "are the compiled kernels' (uncompiled, CG is priced out of the band)")
def test_auto_settles_a_close_call_by_measurement():
    """A 3D lattice Kronecker sum with a heavy mass term: CG and the lattice solve are both
    candidates within the band; the pick is the cheaper measured one and solves S."""
    form = LatticeForm((30, 30, 30), 50.0, (1.0, 1.0, 1.0))  # predicted 0.15 s / 0.146 s
    S = kronecker_sum(form)
    clear_cache()
    solve = FactorisedSolve(S, method="auto", steps=100)
    assert set(solve.trial) == {"cg", "lattice"}, solve.trial
    fastest = min(solve.trial, key=solve.trial.get)
    assert solve.method == fastest or solve.trial[solve.method] <= TRIAL_MARGIN * solve.trial[
        fastest], (solve.method, solve.trial)
    r = np.random.default_rng(2).standard_normal(S.shape[0])
    res = np.linalg.norm(S @ solve(r) - r) / np.linalg.norm(r)
    assert res < 1e-7, f"{solve.method}: residual {res:.2e}"
    if solve.method == "cg":
        assert solve.inner.last is not None and len(solve.inner.iterations) == 1, "trial kept"


def _burn(seconds: float) -> None:
    t0 = time.process_time()
    while time.process_time() - t0 < seconds:
        pass


def test_trial_discounts_a_first_build_and_samples_cheap_solves_enough():
    """A first build that pays a one-off 30 ms (kernels loading) is built again and the
    faster set-up counted; a solve far below TRIAL_SECONDS is sampled more than
    TRIAL_SOLVES + 1 times (the old trial: one build, three solves)."""
    builds, solves = [], []

    def build(method):
        _burn(0.03 if not builds else 0.0)
        builds.append(method)
        return lambda r: solves.append(len(r))

    inner, total = solver_trial._timed(build, "lattice", 8, steps=10)
    assert len(builds) == 2 and total < 0.01, (builds, total)
    assert len(solves) > solver_trial.TRIAL_SOLVES + 1, len(solves)
    assert len(solves) <= solver_trial.TRIAL_MAX + 1, len(solves)


def test_trial_builds_a_slow_set_up_once():
    builds = []

    def build(method):
        _burn(1.5 * solver_trial.REBUILD_BELOW)
        builds.append(method)
        return lambda r: _burn(0.004)

    inner, total = solver_trial._timed(build, "cg", 8, steps=10)
    assert len(builds) == 1 and total >= 1.5 * solver_trial.REBUILD_BELOW, (builds, total)
