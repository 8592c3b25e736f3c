"""bench's solve_ivp comparison: the tolerance ladder's stops, the CPU budget, the bound row,
and `bench --only` on the command line."""

import json
import math

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.norms import relative_l1, relative_l2
from verification.bench import ivp
from verification.bench.registry import BENCHMARKS, check_names
from verification.driver.cli import main

TOLS = (1e-3, 1e-4, 1e-5, 1e-6)


def _scripted(monkeypatch, errors: dict, over: tuple = ()):
    """solve_within replaced: error by tolerance, OverBudget at the tolerances in `over`."""
    calls = []

    def fake(rhs, J, u0, t_end, method, tol, budget, scale):
        calls.append(tol)
        if tol in over:
            raise ivp.OverBudget
        return 0.01 / tol ** 0.5, np.array([errors[tol]])

    monkeypatch.setattr(ivp, "solve_within", fake)
    return calls


@pytest.mark.parametrize("errors,over,expected_tols,cut", [
    # reached the smallest target (1e-3) at 1e-5: the tighter 1e-6 cannot help
    ({1e-3: 5e-2, 1e-4: 1e-2, 1e-5: 8e-4, 1e-6: 1e-4}, (), [1e-3, 1e-4, 1e-5], None),
    # stalled: 9.5e-3 > 0.9 x 1e-2 (a space floor); 1e-6 would not reach 1e-3 either
    ({1e-3: 5e-2, 1e-4: 1e-2, 1e-5: 9.5e-3, 1e-6: 9.4e-3}, (), [1e-3, 1e-4, 1e-5], None),
    # over budget at 1e-4: stopped there, reported as the cut attempt
    ({1e-3: 5e-2, 1e-4: 1e-2, 1e-5: 1e-3, 1e-6: 1e-4}, (1e-4,), [1e-3, 1e-4], 1e-4),
    # still improving by more than 10 %: the whole ladder runs
    ({1e-3: 5e-2, 1e-4: 1e-2, 1e-5: 5e-3, 1e-6: 2e-3}, (), list(TOLS), None),
])
def test_ladder_stops(monkeypatch, errors, over, expected_tols, cut):
    calls = _scripted(monkeypatch, errors, over)
    ode = (None, None, np.zeros(1), 1.0, 1.0)
    runs, c = ivp._ivp_ladder("BDF", ode, TOLS, 5.0, 1e-3, lambda y: float(y[0]))
    assert calls == expected_tols, calls
    assert [r["tol"] for r in runs] == [t for t in expected_tols if t not in over], runs
    assert (c or {}).get("tol") == cut, c


def _heat(n: int):
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1],
                 format="csc") * n**2
    return K, (lambda t, u: -(K @ u) + 1.0)


@pytest.mark.parametrize("n", [200, 2500])  # the clock read every 32nd call / every call
def test_solve_within_stops_at_its_budget(n):
    """A stiff heat system at rtol 1e-10 needs thousands of rhs calls: with a zero budget
    the attempt is stopped (OverBudget), not run to the end."""
    K, rhs = _heat(n)
    with pytest.raises(ivp.OverBudget):
        ivp.solve_within(rhs, -K, np.zeros(n), 1.0, "BDF", 1e-10, 0.0, 1.0)


def test_solve_within_returns_the_state():
    n = 200
    K, rhs = _heat(n)
    J = -K
    wall, y = ivp.solve_within(rhs, J, np.zeros(n), 1.0, "BDF", 1e-4, 60.0, 1.0)
    assert y is not None and 0.0 < wall < 60.0, wall
    # by t = 1 the slowest mode (rate pi^2) has decayed to 5e-5: u = K^-1 1, the discrete
    # parabola u_i = i (n + 1 - i) / (2 n^2)
    i = np.arange(1, n + 1)
    steady = i * (n + 1 - i) / (2.0 * n**2)
    assert np.abs(y - steady).max() < 1e-3 * steady.max(), np.abs(y - steady).max()


def _runs(ours: float, peer: float | None):
    out = [{"method": "GS4 gear", "error": 5e-4, "wall_s": ours}]
    if peer is not None:
        out.append({"method": "BDF", "error": 5e-4, "wall_s": peer})
    return out


def test_target_row_speedup_and_bound():
    row = ivp.target_row("p", 1e-3, _runs(0.01, 0.07), [], 60.0)
    assert row["speedup"] == pytest.approx(7.0) and row["speedup_at_least"] is None, row
    cut = [{"method": "Radau", "tol": 1e-4, "budget_s": 60.0, "res": 400}]
    row = ivp.target_row("p", 1e-3, _runs(0.5, None), cut, 60.0)
    assert math.isnan(row["speedup"]) and row["speedup_at_least"] == pytest.approx(120.0), row
    assert "not reached within 60 s (Radau)" in row["note"], row
    # no attempt was cut: the sweep ended above the target, no bound is claimed
    row = ivp.target_row("p", 1e-3, _runs(0.5, None), [], 60.0)
    assert row["speedup_at_least"] is None and row["note"] == "not reached in the sweep", row


@pytest.mark.parametrize("norm,fn", [("l1", relative_l1), ("l2", relative_l2)])
def test_case_norms_are_cfcore_norms(norm, fn):
    T, ex, w = np.array([1.0, 2.0, 4.0]), np.array([1.0, 1.0, 2.0]), np.array([0.5, 1, 0.25])
    assert ivp._error(T, ex, w, norm) == fn(T, ex, w)
    assert ivp._error(T, ex, w, norm) != (relative_l2 if norm == "l1" else relative_l1)(T, ex, w)


def test_check_names():
    assert check_names(["ivp", "thesis"]) == ("ivp", "thesis")
    with pytest.raises(ValueError, match="known: " + ", ".join(BENCHMARKS)):
        check_names(["ivp", "nope"])


def test_cli_only_unknown_is_one_line(tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", "--quick", "--only", "ivp,nope", "--out", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "nope" in err, err
    assert all(name in err for name in BENCHMARKS), err
    assert not out.exists()  # nothing ran, no folder made


def test_cli_only_runs_just_those(tmp_path, capsys):
    out = tmp_path / "bench"
    assert main(["bench", "--quick", "--json", "--only", "mps_fem", "--out", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert list(summary["benchmarks"]) == ["mps_fem"], list(summary["benchmarks"])
    times = summary["bench_times"]["mps_fem"]
    assert times["cpu_s"] > 0 and times["wall_s"] > 0 and times["child_cpu_s"] >= 0, times
    assert sorted(p.name for p in out.iterdir()) == ["mps_fem.json", "summary.json"]


def test_ode_rhs_is_the_system_with_a_cached_forcing():
    """rhs(t, u) = M^-1 (F(t) - K u) on every call, the forcing computed once per t."""
    from cfcore.march import LinearSystem

    n = 6
    K = sp.diags([2.0 * np.ones(n), -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1],
                 format="csr")
    m = np.linspace(1.0, 2.0, n)
    calls = []

    def load(t):
        calls.append(t)
        return np.sin(t + np.arange(n))

    rhs, J, f = ivp._ode(LinearSystem(sp.diags(m, format="csr"), K, load))
    u = np.random.default_rng(1).standard_normal(n)
    for t in (0.3, 0.3, 0.7, 0.3):
        assert np.allclose(rhs(t, u), (load(t) - K @ u) / m, rtol=1e-14, atol=1e-14), t
    assert calls.count(0.3) == 1 + 3 and calls.count(0.7) == 1 + 1, calls  # + the checks
    assert np.allclose(J.toarray(), -(K.toarray() / m[:, None])), J.toarray()
    assert list(f) == list(range(n))
