"""Loads in batches (cfcore.load_batch, cfcore.source_batch) against the per-step path."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import load_batch, source_batch
from cfcore.catalogue import SceneCatalogue
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import Boundary, Domain, Leg, Scene, Source
from cfcore.system import build_cf_system
from cfcore.timefunc import TimeFunction
from mps import discretise

RTOL = 1e-12  # round-off: the batch sums some rows in another order


def _scene(sid: str, res: int, steps: int, box: bool = False) -> Scene:
    sc = SceneCatalogue().get(sid)
    sc = replace(sc, discretization=replace(sc.discretization, resolution=res),
                 time=replace(sc.time, end=steps * sc.time.dt, outputs=()))
    if box:  # the square path lifted to a box at mid-depth (the step bench's 3D case)
        L = sc.domain.size[0]
        srcs = tuple(Source(s.shape, s.power, (*s.position[:2], 0.5 * L), s.radius,
                            tuple(Leg(leg.until, (*leg.velocity[:2], 0.0)) for leg in s.path),
                            s.on) for s in sc.sources)
        sc = replace(sc, domain=Domain("box", size=(L, L, L)), sources=srcs,
                     boundaries=(Boundary("all", "insulated"),), time=replace(sc.time, probes=()))
    return sc


def _timed_ends(sc: Scene) -> Scene:
    """The bar with a temperature f(t) on its left end and a flux g(t) on its right."""
    f = TimeFunction.parse("1 + 0.5*sin(40*t)", "value")
    g = TimeFunction.parse("2e4*t", "value")
    return replace(sc, boundaries=(Boundary("left", "temperature", f),
                                   Boundary("right", "flux", g)))


def _ramped(sc: Scene) -> Scene:
    """Every source's power as a ramp P (1 + 10 t)."""
    srcs = tuple(replace(s, power=TimeFunction.parse(f"{float(s.power)!r}*(1 + 10*t)", "power"))
                 for s in sc.sources)
    return replace(sc, sources=srcs)


def _at_edge(sc: Scene) -> Scene:
    """The source started 3.5 mm from the left edge: its disc (r_s = 3 mm) crosses it."""
    return replace(sc, sources=tuple(replace(s, position=(0.0035, s.position[1]))
                                     for s in sc.sources))


CASES = {  # id: (scene, model) covering F/C/J, 1D/2D/3D, still and moving sources, g(t)
    "erf-bar F 1D timed ends": (lambda: _timed_ends(_scene("erf-bar", 60, 40)), "F"),
    "carey-tsai C 1D": (lambda: _scene("carey-tsai", 60, 40), "C"),
    "jeffreys-bar J 1D timed ends": (lambda: _timed_ends(_scene("jeffreys-bar-ft02", 60, 40)),
                                     "J"),
    "glass-source-bar C 1D still source": (lambda: _scene("glass-source-bar", 60, 40), "C"),
    "square-path F 2D moving, cell averaged": (lambda: _scene("square-path-fourier", 24, 30),
                                               "F"),
    "two-sources J 2D ramped": (lambda: _ramped(_scene("two-sources-jeffreys", 20, 30)), "J"),
    "thin-plate F 2D point-sampled gaussian": (lambda: _scene("thin-plate-2d", 20, 20), "F"),
    "edge-approach C 2D (body share < 1)": (lambda: _at_edge(_scene("cattaneo-edge-approach",
                                                                     20, 200)), "C"),
    "square-pulsed C 2D still": (lambda: _scene("square-pulsed-cattaneo", 20, 20), "C"),
    "box C 3D moving": (lambda: _scene("square-path-cattaneo", 8, 20, box=True), "C"),
    "goldak J 3D (per-step inside the batch)": (lambda: _scene("goldak-weld-jeffreys", 8, 10),
                                                "J"),
}


def _systems(sc: Scene):
    d = discretise(sc, formulation="pairwise")
    system = build_cf_system(d.operators, sc.material)
    con = system.constraint
    # the per-step path: a plain callable and a constraint without batches
    plain = replace(system, load=lambda t, L=system.load: L(t),
                    constraint=replace(con, batch_values=None, batch_rates=None))
    return d, system, plain


def _close(a: np.ndarray, b: np.ndarray) -> float:
    scale = max(float(np.abs(a).max(initial=0.0)), 1e-300)
    return float(np.abs(a - b).max(initial=0.0)) / scale


@pytest.mark.parametrize("case", sorted(CASES))
def test_batched_march_equals_per_step_march(case):
    make, model = CASES[case]
    sc = make()
    d, system, plain = _systems(sc)
    assert load_batch.fully_batched(system), f"{case}: the discretiser's loads do not batch"
    assert not load_batch.fully_batched(plain)
    tau, F_T = sc.material.tau, sc.material.F_T
    assert {"F": tau == 0.0 or F_T == 1.0, "C": tau > 0.0 and F_T == 0.0,
            "J": tau > 0.0 and 0.0 < F_T < 1.0}[model], (case, tau, F_T)
    scheme = first_order_scheme(sc.integrator)
    steps = int(round(sc.time.end / sc.time.dt))
    runs = [integrate(s, scheme, sc.time.dt, steps, d.initial_T, probe_matrix=d.probe_matrix)
            for s in (system, plain)]
    a, b = runs
    for name in ("states", "probes", "power", "injected_energy"):
        err = _close(getattr(a, name), getattr(b, name))
        assert err <= RTOL, f"{case}: {name} differ by {err:.3g} (relative to max)"
    assert np.abs(a.power).max() > 0.0 or model != "J", f"{case}: no heat input to compare"


@pytest.mark.parametrize("case", sorted(CASES))
def test_batched_loads_equal_per_step_loads(case):
    sc = CASES[case][0]()
    _, system, _ = _systems(sc)
    times = sc.time.dt * np.arange(0, 60) + 0.37 * sc.time.dt
    per_step = np.array([system.load(t) for t in times])
    batch = load_batch.stack(system.load, times)
    err = _close(per_step, batch)
    assert err <= RTOL, f"{case}: loads differ by {err:.3g}"
    con = system.constraint
    if len(con.dofs):
        G = load_batch.constraint_rows(con, times)
        G1 = np.array([con.values(t) for t in times])
        assert _close(G1, G) <= RTOL, f"{case}: constraint values differ"


def test_comparison_fails_on_a_shifted_time():
    """The check above can fail: the loads of the moving source half a step late differ."""
    sc = CASES["square-path F 2D moving, cell averaged"][0]()
    _, system, _ = _systems(sc)
    times = sc.time.dt * np.arange(1, 30)
    per_step = np.array([system.load(t) for t in times])
    late = load_batch.stack(system.load, times + 0.5 * sc.time.dt)
    err = _close(per_step, late)
    assert err > 1e3 * RTOL, f"a half-step shift went unnoticed ({err:.3g})"


def test_positions_equal_position_at():
    src = SceneCatalogue().get("square-path-fourier").sources[0]
    times = np.linspace(-0.5, 5.0, 301)
    expected = np.array([src.position_at(float(t)) for t in times])
    got = source_batch.positions(src, times)
    assert np.array_equal(got, expected), f"max diff {np.abs(got - expected).max():.3g}"


@pytest.mark.parametrize("case", ["square-path F 2D moving, cell averaged", "carey-tsai C 1D"])
def test_step_by_step_loop_with_batched_loads(case):
    """With an `observe` hook the march steps one at a time (cfcore.step_loop.python_loop),
    still reading batched loads: the same run as the chunked loop, to round-off."""
    sc = CASES[case][0]()
    d, system, _ = _systems(sc)
    scheme = first_order_scheme(sc.integrator)
    steps = int(round(sc.time.end / sc.time.dt))
    seen = []
    runs = [integrate(system, scheme, sc.time.dt, steps, d.initial_T,
                      probe_matrix=d.probe_matrix, observe=obs)
            for obs in (None, lambda k, t, u: seen.append(k))]
    assert seen == list(range(steps + 1))
    for name in ("states", "probes", "power"):
        err = _close(getattr(runs[0], name), getattr(runs[1], name))
        assert err <= RTOL, f"{case}: {name} differ by {err:.3g}"
