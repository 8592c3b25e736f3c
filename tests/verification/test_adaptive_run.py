"""Adaptive runs through `run_scene` and the CLI: energy, output times, bad input, and the
gate of issue 16: on the pulsed-source scene the same error as the best fixed dt in at most
half its wall time (verification.bench.adaptive; ratio measured in this run)."""

from __future__ import annotations

import json
import time
from dataclasses import replace

import numpy as np
import pytest

from cfcore.adaptive import break_times, integrate_adaptive
from cfcore.catalogue import SceneCatalogue
from cfcore.linsolve import clear_cache
from cfcore.scene import SceneError
from verification.bench.registry import adaptive as ba
from verification.driver.run import run_scene


def _small(sid: str, resolution: int = 20, **time_changes):
    sc = SceneCatalogue().get(sid)
    sc = replace(sc, discretization=replace(sc.discretization, resolution=resolution))
    return replace(sc, time=replace(sc.time, **time_changes)) if time_changes else sc


def test_adiabatic_energy_is_conserved_with_restarts():
    """square-path (insulated, moving source) on a coarse lattice: stored = injected to
    round-off through level changes (the GS4 recursion of E' = P follows the steps;
    measured 2.8e-13 J of 199 J)."""
    r = run_scene(_small("square-path-fourier", 10, end=0.5), "mps", rtol=1e-4)
    e = r.energy
    assert abs(e["stored"] - e["injected"]) <= 1e-10 * abs(e["injected"]), e
    assert r.adaptive["accepted"] > 0 and r.adaptive["rejected"] >= 0


def test_pulsed_window_energy_against_the_scene():
    """A source switched off at t = 5 (square-pulsed): the injected energy equals the
    nominal int P dt to round-off (the step ends on the window's left-hand limit)."""
    r = run_scene(_small("square-pulsed-fourier", end=7.3, outputs=(1.0, 5.0)), "mps",
                  rtol=1e-4)
    e = r.energy
    assert abs(e["injected"] - e["nominal"]) <= 1e-12 * e["nominal"], e
    assert list(r.times) == [1.0, 5.0, 7.3]


def test_outputs_need_not_be_multiples_of_dt():
    """Fixed dt refuses an output at 1/3 with dt 0.05; the adaptive run lands on it."""
    sc = _small("square-pulsed-fourier", end=2.0, outputs=(1.0 / 3.0,))
    with pytest.raises(SceneError, match="not a multiple of dt"):
        run_scene(sc, "mps")
    r = run_scene(sc, "mps", rtol=1e-3)
    assert np.allclose(r.times, [1.0 / 3.0, 2.0], rtol=0, atol=0)
    hist = r.adaptive["dt_history"]
    assert abs(float(np.sum(hist["dt"])) - 2.0) <= 1e-12, np.sum(hist["dt"])


@pytest.mark.parametrize(("rtol", "atol", "match"), [(0.0, None, "need --rtol"),
                                                     (float("nan"), None, "finite")])
def test_bad_tolerances_are_one_line_errors(rtol, atol, match):
    with pytest.raises(SceneError, match=match):
        run_scene(_small("square-pulsed-fourier", end=1.0), "mps", rtol=rtol, atol=atol)


def test_cli_rtol_writes_the_dt_history(tmp_path):
    from verification.driver.cli import main

    out = tmp_path / "run"
    assert main(["run", "square-pulsed-fourier", "--resolution", "10", "--rtol", "1e-3",
                 "--out", str(out)]) == 0
    data = json.loads((out / "result.json").read_text())
    a = data["adaptive"]
    assert a["rtol"] == 1e-3 and a["estimator"] == "doubling"
    assert len(a["dt_history"]["dt"]) == a["accepted"] == len(a["dt_history"]["t"])
    assert a["dt_history"]["t"][-1] == data["output_times"][-1] == 15.0


def _interleaved(fns, repeat: int = 3) -> list[float]:
    """Min wall time of each fn over `repeat` rounds, the fns alternating within a round
    (so a load change hits all alike); factor caches cleared before every call."""
    best = [np.inf] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            clear_cache()
            t0 = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t0)
    return best


def test_adaptive_same_error_in_half_the_fixed_wall_time():
    """Issue 16's check on the pulsed scene (three 1 s windows in 150 s): adaptive at
    rtol 1e-5 against the largest fixed dt (restarted at the window edges, the fair
    baseline) with at most its error; ratio of min-of-3 interleaved wall times <= 0.5
    (measured 0.28 at 441 unknowns: 696 steps against 9600)."""
    scene = ba.pulsed_scene("pulsed")
    d, system, scheme = ba._parts(scene)
    ref = ba.ode_reference(scene, system, d.initial_T)
    size, n_T, end = float(np.abs(ref).max()), system.n_T, scene.time.end
    outs = scene.time.output_times

    def err(states):
        return float(np.abs(np.asarray(states)[:, :n_T] - ref).max() / size)

    def adaptive():
        return integrate_adaptive(system, scheme, end, d.initial_T, rtol=1e-5, dt0=0.05,
                                  output_times=outs, breaks=break_times(scene))

    e_a = err(adaptive().states)
    dt = 0.5
    while err(ba.fixed_segmented(scene, system, scheme, dt, d.initial_T)) > e_a:
        dt /= 2.0
        assert dt > 1e-4, f"no fixed dt reaches the adaptive error {e_a:.3g}"
    w_a, w_f = _interleaved([adaptive, lambda: ba.fixed_segmented(scene, system, scheme, dt,
                                                                  d.initial_T)])
    ratio = w_a / w_f
    assert ratio <= 0.5, (f"adaptive {w_a:.3f} s (error {e_a:.3g}) vs fixed dt {dt:g} "
                          f"{w_f:.3f} s: ratio {ratio:.3f}")
