"""Loads as base + a moving source's entries (cfcore.sparse_loads) against the dense rows."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import lattice_step, source_batch, sparse_loads
from cfcore import step_kernels as kern
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from cfcore.timefunc import TimeFunction
from mps import discretise
from verification.bench.common import box_variant, scene_variant

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the sparse rows are compiled")
RTOL = 1e-13  # round-off: the entries are summed in another order than the dense rows


def _ramped(sc):
    """The source's power as P (1 + 10 t), switched on at t = 0.02 s."""
    return replace(sc, sources=tuple(replace(
        s, power=TimeFunction.parse(f"{float(s.power)!r}*(1 + 10*t)", "power"),
        on=(0.02, 1e30)) for s in sc.sources))


CASES = {  # a cell-averaged truncated gaussian, a point-sampled gaussian, flux walls
    "square path 2D": lambda: scene_variant("square-path-fourier", 30, "pairwise"),
    "square path 2D ramped, switched on": lambda: _ramped(
        scene_variant("square-path-fourier", 30, "pairwise")),
    "thin plate 2D gaussian": lambda: scene_variant("thin-plate-2d", 30, "pairwise"),
    "resendiz 2D flux walls (base != 0)": lambda: scene_variant("resendiz-plate", 40,
                                                                "pairwise"),
    "box 3D": lambda: box_variant("square-path-fourier", 10),
}


def _setup(case: str, steps: int = 24):
    sc = CASES[case]()
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    scheme = first_order_scheme(sc.integrator)
    stepper = GS4Stepper(system, scheme, sc.time.dt, solver="lattice", steps=steps)
    return sc, d, system, scheme, stepper


@pytest.mark.parametrize("case", sorted(CASES))
def test_entries_equal_dense_rows(case):
    sc, d, system, scheme, stepper = _setup(case)
    sl = sparse_loads.prepare(stepper, system)
    assert sl is not None, f"{case}: one moving source, no timed terms, nothing constrained"
    times = sc.time.dt * np.arange(24)
    E = sl.rows(times)
    dense = np.zeros((len(times), stepper.n))
    system.load.batch_fill(times, dense)
    rows = np.array([sl.dense(*E[:3], j) for j in range(len(times))])
    scale = np.abs(dense).max()
    err = np.abs(rows - dense).max() / scale
    assert err <= RTOL, f"{case}: entries vs dense rows {err:.3g} x max |F|"
    P = system.power_of_loads(dense)
    assert np.abs(E[3] - P).max() <= RTOL * np.abs(P).max(), (E[3], P)
    # the comparison can fail: the largest entry of a row off by 1e-9
    j = int(np.argmax(np.abs(dense).max(axis=1)))
    E[1][j, np.argmax(np.abs(E[1][j]))] *= 1.0 + 1e-9
    assert np.abs(sl.dense(*E[:3], j) - dense[j]).max() / scale > 1e3 * RTOL


@pytest.mark.parametrize("case", sorted(CASES))
def test_sparse_march_equals_dense_march(case, monkeypatch):
    sc, d, system, scheme, stepper = _setup(case)
    steps = 24

    def march():
        return integrate(system, scheme, sc.time.dt, steps, d.initial_T,
                         output_steps=[steps // 3, steps], probe_matrix=d.probe_matrix,
                         stepper=stepper)

    fast = march()
    monkeypatch.setattr(sparse_loads, "prepare", lambda *a: None)
    ref = march()
    assert lattice_step.of(stepper) is not None
    scale = np.abs(ref.states[-1]).max()
    err = max(np.abs(a - b).max() for a, b in zip(fast.states, ref.states)) / scale
    assert err <= RTOL, f"{case}: states differ by {err:.3g} x max |T|"
    assert np.allclose(fast.power, ref.power, rtol=RTOL, atol=RTOL * np.abs(ref.power).max())
    assert np.allclose(fast.injected_energy, ref.injected_energy, rtol=RTOL,
                       atol=RTOL * np.abs(ref.injected_energy).max())
    assert np.array_equal(stepper.last_load.shape, (stepper.n,))


def test_two_sources_or_timed_terms_stay_dense():
    sc = scene_variant("two-sources-fourier", 20, "pairwise")
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    stepper = GS4Stepper(system, first_order_scheme(sc.integrator), sc.time.dt,
                         solver="lattice", steps=10)
    assert not source_batch.sparse_applies(system.load.source)
    assert sparse_loads.prepare(stepper, system) is None
