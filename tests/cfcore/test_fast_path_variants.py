"""The chunked fast paths against their fallbacks on scene variants the other tests do not
reach: the lattice stencil step with sparse loads (sources outside or crossing a wall,
switched on between steps, a leg change inside a chunk, output steps at odd positions) and
the folded Cattaneo step (a march handed back to Python's guard every step, per-step hooks,
a stepper from `with_dt`, W1 < 1, Robin and held walls, collocated MPS)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import condensed_fold, lattice_step, sparse_loads
from cfcore import step_kernels as kern
from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.scene import Boundary, IntegratorChoice, Leg
from tests.cf_cases import march_inputs as _case
from verification.bench.common import scene_variant

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the fast paths are compiled")
# round-off of another summation order; observed <= 7.3e-16 over every case below
RTOL = 1e-13
OUTPUTS = [1, 7, 63, 64, 65, 66, 127, 150]  # both sides of the 64-step sparse chunks


def _path(**src):
    sc = scene_variant("square-path-fourier", 24, "pairwise")
    return replace(sc, sources=tuple(replace(s, **src) for s in sc.sources))


LATTICE = {
    "enters across a wall": lambda: _path(position=(-0.003, 0.0125),
                                          path=(Leg(4.0, (0.025, 0.0)),)),
    "leaves the domain": lambda: _path(position=(0.045, 0.0125),
                                       path=(Leg(4.0, (0.05, 0.0)),)),
    "out through a corner": lambda: _path(position=(0.048, 0.048),
                                          path=(Leg(4.0, (0.01, 0.01)),)),
    "on and off between steps": lambda: _path(on=(0.0123, 0.3133)),
    "legs change inside a chunk": lambda: _path(path=(Leg(0.17, (-0.05, 0.0)),
                                                      Leg(0.33, (0.0, 0.05)),
                                                      Leg(4.0, (0.05, 0.02)))),
}


def _march(case, solver, steps=150, outputs=OUTPUTS, with_dt=False, **kw):
    system, u0, dt, scheme, probes = case
    clear_cache()
    st = GS4Stepper(system, scheme, dt, solver=solver, steps=steps)
    if with_dt:
        st = st.with_dt(0.5 * dt).with_dt(dt)
    tr = integrate(system, scheme, dt, steps, u0, probe_matrix=probes, stepper=st,
                   output_steps=outputs, **kw)
    return tr, st


def _difference(a, b) -> float:
    """max |a - b| of states and probes, of power and injected energy, each relative to
    the reference's largest value of its kind (probes: to the states')."""
    scale = max(np.abs(b.states).max(), 1e-300)
    d = np.abs(a.states - b.states).max() / scale
    if b.probes.size:
        d = max(d, np.abs(a.probes - b.probes).max() / scale)
    for x, y in ((a.power, b.power), (a.injected_energy, b.injected_energy)):
        d = max(d, np.abs(x - y).max() / max(np.abs(y).max(), 1e-300))
    return float(d)


@pytest.mark.parametrize("name", sorted(LATTICE))
def test_lattice_sparse_step_equals_the_general_step(name, monkeypatch):
    case = _case(LATTICE[name]())
    fast, st = _march(case, "lattice")
    assert lattice_step.of(st) is not None and sparse_loads.prepare(st, case[0]) is not None
    monkeypatch.setattr(lattice_step, "of", lambda *a: None)
    monkeypatch.setattr(sparse_loads, "prepare", lambda *a: None)
    ref, _ = _march(case, "lattice")
    assert np.abs(ref.states[-1]).max() > 0.0, name
    d = _difference(fast, ref)
    assert d < RTOL, f"{name}: lattice/sparse vs CSR/dense {d:.2e}"


def test_a_sparse_load_one_step_late_is_seen(monkeypatch):
    """The comparison above fails when the entries lag by one step (dt late)."""
    case = _case(LATTICE["legs change inside a chunk"]())
    ref, _ = _march(case, "lattice")
    chunk = sparse_loads.SparseLoads.chunk

    def late(self, t0, dt, k, end, power, **kw):
        return chunk(self, t0 - dt, dt, k, end, power, **kw)

    monkeypatch.setattr(sparse_loads.SparseLoads, "chunk", late)
    fast, _ = _march(case, "lattice")
    d = _difference(fast, ref)
    assert d > 1e6 * RTOL, f"a load one step late went unseen: {d:.2e}"


def _cattaneo(form="pairwise", bc=None, preset=None):
    sc = scene_variant("square-path-cattaneo", 12, form)
    if bc is not None:
        sc = replace(sc, boundaries=bc)
    if preset is not None:
        sc = replace(sc, integrator=IntegratorChoice(*preset))
    return sc


FOLD = {
    "handed back every step": (_cattaneo, {"limit": True}),
    "on_step hook": (_cattaneo, {"on_step": lambda k, n: None}),
    "observe hook": (_cattaneo, {"observe": lambda k, t, u: None}),
    "with_dt stepper": (_cattaneo, {"with_dt": True}),
    "crank-nicolson (W1 = 1/2)": (lambda: _cattaneo(preset=("crank-nicolson",)), {}),
    "gear rho 0.5 (W1 = 2/3)": (lambda: _cattaneo(preset=("gear", 0.5)), {}),
    "robin walls": (lambda: _cattaneo(bc=(Boundary("all", "convection", h=50.0,
                                                   T_inf=20.0),)), {}),
    "held walls": (lambda: _cattaneo(bc=(Boundary("all", "temperature", value=0.0),)), {}),
    "collocated": (lambda: _cattaneo("collocated"), {}),
}


@pytest.mark.parametrize("name", sorted(FOLD))
def test_folded_step_equals_the_general_step(name, monkeypatch):
    make, kw = FOLD[name]
    case = _case(make())
    kw = dict(kw)
    if kw.pop("limit", False):  # the smallest fixed limit is the compiled trigger: 1e-30
        n = len(case[1])
        kw["growth_limit"] = np.r_[1e-30, np.full(n - 1, 1e30)]
    fast, st = _march(case, "superlu", steps=60, outputs=[1, 17, 60], **kw)
    assert st._packed.folded, name
    assert len(st.c) > 0 if name == "held walls" else st.all_free, name
    monkeypatch.setattr(condensed_fold, "fold", lambda *a: None)
    ref, st = _march(case, "superlu", steps=60, outputs=[1, 17, 60], **kw)
    assert not st._packed.folded
    assert np.abs(ref.states[-1]).max() > 0.0
    d = _difference(fast, ref)
    assert d < RTOL, f"{name}: folded vs general {d:.2e}"
