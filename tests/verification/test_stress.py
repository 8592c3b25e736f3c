"""Stability stress: insulated source-free runs never gain quadratic energy; random scenes
run with a closed energy balance or fail in one line (full 1e5 steps from the CLI)."""

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from verification.diagnostics.stress import GEOMETRIES, MODELS, SOLVERS, energy_run, random_run

CASES = [(m, g, s, r) for m in MODELS for g in GEOMETRIES for s in SOLVERS for r in (1.0, 0.0)]


@pytest.mark.parametrize("model,geometry,solver,rho_inf", CASES)
def test_energy_never_grows(model, geometry, solver, rho_inf):
    """1500 steps: E (rho_inf = 1, Crank-Nicolson) or the BDF2 G-energy (rho_inf = 0) never
    rises above its running minimum by more than 1e-13 E_0, and E decays."""
    r = energy_run(model, geometry, solver, rho_inf, 1500)
    assert r["finite"] and r["coupling_defect"] < 1e-12, r
    rise = r["max_energy_rise"] if rho_inf == 1.0 else r["max_G_energy_rise"]
    assert rise <= 1e-13, r
    assert r["E_end_over_E0"] < 0.999, r


@pytest.mark.slow
def test_energy_never_grows_1e5_steps():
    r = energy_run("cattaneo", "plate", "mps", 1.0, 100_000)
    assert r["finite"] and r["max_energy_rise"] <= 1e-13, r


def _log(lo, hi):
    return st.floats(lo, hi).map(lambda e: 10.0 ** e)


PARAMS = st.fixed_dictionaries({
    "dim": st.integers(1, 2), "k": _log(-1, 2), "rho": _log(-1, 4), "c": _log(-1, 3),
    "tau": st.one_of(st.just(0.0), _log(-4, 1)), "F_T": st.floats(-0.1, 1.1),
    "dt": _log(-4, -1), "steps": st.integers(1, 30), "resolution": st.integers(1, 12),
    "rho_inf": st.floats(0.0, 1.0), "T0": st.floats(-10.0, 10.0), "power": _log(-3, 3),
    "radius": st.floats(-0.02, 0.3), "position": st.lists(st.floats(-0.1, 1.1), min_size=2,
                                                          max_size=2)})


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=PARAMS, solver=st.sampled_from(SOLVERS))
def test_random_scenes_balance_or_fail_clearly(params, solver):
    r = random_run(params, solver)
    if r["ok"]:
        assert r["within"], (r, params)
    else:
        assert r["one_line"], (r, params)
