"""Oscillation metrics over every step (tv_excess, overshoot/undershoot_all_steps)."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.catalogue import SceneCatalogue
from verification.driver.oscillation import OscillationMonitor
from verification.driver.run import run_scene

CATALOGUE = SceneCatalogue()


@pytest.fixture(scope="module")
def carey_tsai():
    """carey-tsai at resolution 400, dt 1e-3 (the review's runs), per formulation."""
    sc = CATALOGUE.get("carey-tsai")
    return {form: run_scene(sc, "mps", resolution=400, dt=1e-3, formulation=form).errors
            for form in ("pairwise", "pairwise-upwind")}


def test_pairwise_oscillates(carey_tsai):
    """Pairwise: rising steps behind the front (20 at t = 0.5, amplitude up to 0.056) that
    the output-time overshoot (0) cannot see. Measured tv_excess 0.975."""
    e = carey_tsai["pairwise"]
    assert e["tv_excess"] >= 0.02, f"pairwise tv_excess {e['tv_excess']:.4g}"
    assert e["oscillation_stride"] == 1 and e["oscillation_samples"] == 401


def test_pairwise_upwind_is_monotone(carey_tsai):
    """Pairwise-upwind: no new extrema and no TV growth at any step (measured 2.2e-16)."""
    e = carey_tsai["pairwise-upwind"]
    assert e["tv_excess"] <= 1e-3, f"pairwise-upwind tv_excess {e['tv_excess']:.3e}"
    assert e["overshoot_all_steps"] <= 1e-12 and e["undershoot_all_steps"] <= 1e-12, e


def test_monitor_sees_a_step_between_outputs():
    """An oscillation at one intermediate step only is counted: T rises 0.05 above its left
    neighbour, so the TV grows by 2 x 0.05."""
    S = sp.identity(5, format="csr")
    mon = OscillationMonitor(S, np.linspace(0, 1, 5)[:, None], steps=4)
    exact = np.array([1.0, 0.75, 0.5, 0.25, 0.0])
    for k in range(5):
        u = exact.copy()
        if k == 2:
            u[2] += 0.3  # a new local maximum above the left neighbour (0.8 > 0.75)
        mon(k, 0.1 * k, u)
    m = mon.metrics(lambda p, t: 1.0 - p[:, 0])
    assert abs(m["tv_excess"] - 0.1) < 1e-12 and abs(m["tv_excess_time"] - 0.2) < 1e-12, m
    assert m["overshoot_all_steps"] == 0.0 and m["undershoot_all_steps"] == 0.0
