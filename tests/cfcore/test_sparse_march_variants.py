"""Marches whose loads go as entries (cfcore.sparse_loads, the start from the first chunk's
row: cfcore.march_start) against the same marches on the dense loads: a leg change between
two steps and inside a chunk, an `on` window opening and closing between steps (inside a
chunk), pulsed and ramped powers, output steps at 0 and at odd places."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import sparse_loads
from cfcore import step_kernels as kern
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from cfcore.timefunc import TimeFunction
from mps import discretise
from verification.bench.common import scene_variant

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the sparse rows are compiled")
RTOL = 1e-13  # round-off: the entries are summed in another order than the dense rows
DT = 0.0047  # the legs end at 1, 2, .. s: between steps 212 and 213, ...
ON = (0.1234, 1.3021)  # between steps 26 | 27 and 277 | 278
POWERS = {
    "pulsed": TimeFunction.table((0.0, 0.4, 0.4001, 0.9, 0.9001, 4.0),
                                 (60.0, 60.0, 0.0, 0.0, 90.0, 90.0), "power"),
    "ramped": TimeFunction.parse("60*(1 + 2*t)", "power"),
}


def _march(sid: str, power: str, dense: bool, on=ON, monkeypatch=None):
    sc = scene_variant(sid, 16, "pairwise", dt=DT, end=1.5)
    sc = replace(sc, sources=tuple(replace(s, on=on, power=POWERS[power])
                                   for s in sc.sources))
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    scheme = first_order_scheme(sc.integrator)
    steps = int(sc.time.end / DT)
    with monkeypatch.context() as m:
        if dense:
            m.setattr(sparse_loads, "prepare", lambda *a: None)
        st = GS4Stepper(system, scheme, DT, steps=steps, solver="lattice")
        tr = integrate(system, scheme, DT, steps, d.initial_T, probe_matrix=d.probe_matrix,
                       stepper=st, output_steps=[0, 13, 199, steps])
    kept = getattr(st, "_sparse_loads", (None, None, None))[2]
    assert (kept is None) == dense, "the march must take the path asked for"
    return tr


def _difference(a, b) -> float:
    return max(float(np.abs(x - y).max() / np.abs(y).max())
               for x, y in ((a.states, b.states), (a.power, b.power),
                            (a.injected_energy, b.injected_energy)))


@pytest.mark.parametrize("power", sorted(POWERS))
@pytest.mark.parametrize("sid", ["square-path-fourier", "square-path-cattaneo"])
def test_entries_march_as_the_dense_loads(sid, power, monkeypatch):
    fast = _march(sid, power, False, monkeypatch=monkeypatch)
    ref = _march(sid, power, True, monkeypatch=monkeypatch)
    on = np.flatnonzero(ref.power > 0.0)
    assert (on[0], on[-1]) == (27, 277), (on[0], on[-1])
    err = _difference(fast, ref)
    assert err <= RTOL, f"{sid} {power}: {err:.3g}"


def test_a_window_one_step_late_is_seen(monkeypatch):
    """The comparison fails when the window opens one step later in the reference."""
    fast = _march("square-path-fourier", "pulsed", False, monkeypatch=monkeypatch)
    late = _march("square-path-fourier", "pulsed", True, on=(ON[0] + DT, ON[1]),
                  monkeypatch=monkeypatch)
    assert _difference(fast, late) > 1e-3
