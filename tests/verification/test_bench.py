"""The bench's cheap parts: every headline JSON key present, ratios finite and positive."""

import json
import math

import pytest

from verification.bench.registry import run_bench
from verification.bench.solvers import WITHIN, cases, measure
from verification.bench.step import step_cost

KEYS = ("step_cost_ratio", "speedup_vs_solve_ivp", "speedup_vs_thesis", "step_growth_exponent",
        "step_cost_ratio_max", "speedup_vs_solve_ivp_min", "speedup_vs_thesis_min",
        "scale_2d_1e6_s", "scale_3d_1e6_s", "peak_rss_gb", "time_to_error")


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    return run_bench(quick=True, out=out, only=("thesis",)), out


def test_thesis_ratio_finite_positive(summary):
    value = summary[0]["speedup_vs_thesis_min"]
    assert value is not None and math.isfinite(value) and value > 0, value


def test_json_written_with_keys(summary):
    data = json.loads((summary[1] / "summary.json").read_text())
    missing = [k for k in KEYS if k not in data]
    assert not missing, missing


@pytest.mark.parametrize("model,dim", [("cattaneo", 1), ("fourier", 2)])
def test_step_cost_row(model, dim):
    row = step_cost(model, 400, steps=50, dim=dim, repeat=1)
    for key in ("ratio", "strict_ratio", "per_step_s", "solve_s"):
        assert row[key] > 0 and math.isfinite(row[key]), (key, row[key])
    assert row["strict_ratio"] >= row["ratio"] * 0.5, row


def test_solver_candidates_agree():
    """Every inner solver marches the same 2D scene to the same state (AMG: to its tol)."""
    r = measure("fourier", 2, 2500, steps=3)
    assert r["max_rel_difference"] < 1e-6, r["max_rel_difference"]
    assert r["auto"] in r["candidates"] or r["auto"] == "superlu", r


@pytest.mark.parametrize("model,dim,n,skip", [
    pytest.param(*c, marks=pytest.mark.slow) if c[1] == 3 else c for c in cases(quick=True)])
def test_cost_model_pick_is_near_the_measured_best(model, dim, n, skip):
    """On each of the bench's quick solver cases the cost model's pick costs (set-up + 100
    steps, CPU) at most WITHIN x the measured cheapest candidate."""
    r = measure(model, dim, n, skip=skip)
    totals = {k: round(c["total_100_s"], 4) for k, c in r["candidates"].items()}
    assert r["regret"] <= WITHIN, f"{model} {dim}D: auto {r['auto']} vs best {r['best']}: {totals}"
