"""The bench's cheap parts: every headline JSON key present, ratios finite and positive."""

import json
import math
from pathlib import Path

import pytest

from cfcore import solver_trial
from verification.bench.registry import run_bench
from verification.bench.solvers import WITHIN, cases, cost_model_pick, measure, regret, verdict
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


def test_step_and_floor_sampled_alike(monkeypatch):
    """The march and each of the floor's four parts get one sample a round, SAMPLES rounds a
    repeat (one march against three floor samples let one slow spell decide a row)."""
    import verification.bench.step as bench_step

    counts, real = [], bench_step.cpu_best
    monkeypatch.setattr(bench_step, "cpu_best",
                        lambda fn, repeat=5: counts.append(repeat) or real(fn, repeat))
    row = step_cost("fourier", 400, steps=5, dim=2, repeat=1)
    assert set(counts) == {1} and len(counts) == 5 * bench_step.SAMPLES, counts
    assert row["first_run_s"] > 0.0, row


def test_solver_candidates_agree():
    """Every inner solver marches the same 2D scene to the same state (AMG: to its tol)."""
    r = measure("fourier", 2, 2500, steps=3)
    assert r["max_rel_difference"] < 1e-6, r["max_rel_difference"]
    assert r["auto"] in r["candidates"] or r["auto"] == "superlu", r


RECORDED = json.loads((Path(__file__).parent / "data" / "solver_costs.json").read_text())


@pytest.mark.parametrize("case", RECORDED["cases"],
                         ids=lambda c: f"{c['model']}-{c['dim']}-{c['particles']:g}")
def test_cost_model_pick_is_near_the_recorded_best(case, monkeypatch):
    """On each of the bench's quick solver cases the cost model's pick costs (set-up + 100
    steps, CPU) at most WITHIN x the cheapest candidate of a recorded measurement. Nothing is
    timed: the close calls' trial (`cfcore.solver_trial`) is handed the recorded totals; the
    live claim is the bench's gate (`auto_regret_verdict`)."""
    assert (case["model"], case["dim"], case["particles"]) in [c[:3] for c in cases(True)], case
    monkeypatch.setattr(solver_trial, "_timed",
                        lambda build, method, n, steps: (None, case["total_100_s"][method]))
    auto, unknowns = cost_model_pick(case["model"], case["dim"], case["particles"])
    assert unknowns == case["unknowns"], f"scene changed: re-record ({RECORDED['provenance']})"
    totals = case["total_100_s"]
    r = regret(totals, auto)
    assert r <= WITHIN, f"{case['model']} {case['dim']}D: auto {auto}, regret {r:.2f}: {totals}"


def test_every_quick_solver_case_is_recorded():
    recorded = [(c["model"], c["dim"], c["particles"]) for c in RECORDED["cases"]]
    missing = [c[:3] for c in cases(True) if c[:3] not in recorded]
    assert not missing, f"record them: {RECORDED['provenance']}; missing {missing}"


@pytest.mark.parametrize("totals,pick,expected", [
    ({"cg": 1.0, "lattice": 1.81}, "lattice", "fail"),  # the tie lost under load: 1.81x
    ({"cg": 1.0, "lattice": 1.3}, "lattice", "pass"),
    ({"cg": 1.0, "lattice": 1.31}, "lattice", "fail"),
    ({"cg": 1.0, "lattice": 1.05}, "cg", "pass"),
    ({"cg": 1.0}, "lattice", "fail"),  # the pick was not measured: nan regret
])
def test_regret_gate_can_fail(totals, pick, expected):
    """The bench's gate on synthetic timings: the pick's total over the best, <= WITHIN."""
    got = verdict([regret(totals, pick)])
    assert got == expected, (totals, pick, regret(totals, pick), got)


@pytest.mark.parametrize("cpu_s,most,want", [(0.0, 60, "min"), (1e9, 12, 12)])
def test_scaling_point_samples_enough_pairs(monkeypatch, cpu_s, most, want):
    """A scaling point's warm pairs: at least WARM_PAIRS_MIN, on until WARM_CPU_S of CPU,
    at most WARM_PAIRS_MAX (five fixed pairs read one 1e6 step at 20.4 and 25.2 ms)."""
    import verification.bench.scaling as scaling

    monkeypatch.setattr(scaling, "WARM_CPU_S", cpu_s)
    monkeypatch.setattr(scaling, "WARM_PAIRS_MAX", most)
    row = scaling.size_point(2, 400, 5)
    expected = scaling.WARM_PAIRS_MIN if want == "min" else want
    assert row["warm_pairs"] == expected and expected > 5, (row["warm_pairs"], expected)
    assert 0.0 < row["per_step_cpu_s"] < 0.05, row["per_step_cpu_s"]


def test_scaling_point_stops_at_its_cpu_budget(monkeypatch):
    """Between the least and the most pairs the CPU budget ends the sampling: with one pair
    at least and 1 ns of CPU, one pair (a march costs far more). The cases above pass with
    the budget never counted (every point would then run WARM_PAIRS_MAX pairs: 60 of
    ~0.6 s at the 1e6 point against 9)."""
    import verification.bench.scaling as scaling

    monkeypatch.setattr(scaling, "WARM_CPU_S", 1e-9)
    monkeypatch.setattr(scaling, "WARM_PAIRS_MIN", 1)
    row = scaling.size_point(2, 400, 5)
    assert row["warm_pairs"] == 1 < scaling.WARM_PAIRS_MAX, row["warm_pairs"]
