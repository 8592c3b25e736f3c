"""The start of a march from the first chunk's entries (cfcore.march_start) against the dense
start, and what is kept on the stepper between runs (refreshed when its inputs change)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import march_start, sparse_loads
from cfcore import step_kernels as kern
from cfcore.march import DivergenceError, GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import box_variant, scene_variant

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the sparse rows are compiled")
RTOL = 1e-13  # round-off: the entries are summed in another order than the dense rows

SCENES = {  # a cell-averaged truncated gaussian, a point-sampled gaussian, flux walls, 3D
    "square path 2D": lambda: scene_variant("square-path-fourier", 30, "pairwise"),
    "thin plate 2D gaussian": lambda: scene_variant("thin-plate-2d", 30, "pairwise"),
    "resendiz 2D flux walls (base != 0)": lambda: scene_variant("resendiz-plate", 40,
                                                                "pairwise"),
    "box 3D": lambda: box_variant("square-path-fourier", 10),
}


def _setup(sc):
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    scheme = first_order_scheme(sc.integrator)
    return d, system, scheme


def _stepper(sc, system, scheme, steps=12):
    return GS4Stepper(system, scheme, sc.time.dt, solver="lattice", steps=steps)


def _march(sc, d, system, scheme, stepper, u0, steps=12, **kw):
    return integrate(system, scheme, sc.time.dt, steps, u0, probe_matrix=d.probe_matrix,
                     stepper=stepper, **kw)


def _difference(a, b) -> float:
    """Largest difference of states, probes, powers and injected energies, each relative to
    the reference's largest value of its kind (probes: to the states')."""
    scale = max(np.abs(b.states).max(), 1e-300)
    d = float(np.abs(a.states - b.states).max() / scale)
    if b.probes.size:
        d = max(d, float(np.abs(a.probes - b.probes).max() / scale))
    for x, y in ((a.power, b.power), (a.injected_energy, b.injected_energy)):
        d = max(d, float(np.abs(x - y).max() / max(np.abs(y).max(), 1e-300)))
    return d


def _dense_reference(sc, d, system, scheme, u0, monkeypatch, **kw):
    """The same march with the dense loads (and so the dense start), on a fresh stepper."""
    with monkeypatch.context() as m:
        m.setattr(sparse_loads, "prepare", lambda *a: None)
        return _march(sc, d, system, scheme, _stepper(sc, system, scheme), u0, **kw)


@pytest.mark.parametrize("u0_kind", ["at rest", "warm"])
@pytest.mark.parametrize("start", ["consistent", "zero"])
@pytest.mark.parametrize("case", sorted(SCENES))
def test_start_from_entries_equals_the_dense_start(case, start, u0_kind, monkeypatch):
    """All states (so v0 shows in step 1), probes, powers (P(t0) too) and energies; at rest:
    T0 = 0, warm: a nonzero T0, whose K u0 the consistent start takes by the dense product."""
    sc = SCENES[case]()
    d, system, scheme = _setup(sc)
    u0 = np.zeros_like(d.initial_T) if u0_kind == "at rest" else \
        d.initial_T + 1.0 + 1e-3 * np.arange(len(d.initial_T))
    st = _stepper(sc, system, scheme)
    assert sparse_loads.prepare(st, system) is not None
    fast = _march(sc, d, system, scheme, st, u0, output_steps=None, start=start)
    ref = _dense_reference(sc, d, system, scheme, u0, monkeypatch, output_steps=None,
                           start=start)
    diff = _difference(fast, ref)
    assert diff <= 10 * RTOL, f"{case}, {start}, {u0_kind}: {diff:.3g}"
    # F(t0) is read back from the entries when asked for
    F_end = system.load(12 * sc.time.dt)
    assert np.abs(st.last_load - F_end).max() <= RTOL * np.abs(F_end).max()


def test_a_start_without_the_source_at_t0_is_seen(monkeypatch):
    """The comparison above fails when v0 and P(t0) miss the source's entries at t0."""
    sc = SCENES["square path 2D"]()
    d, system, scheme = _setup(sc)
    ref = _dense_reference(sc, d, system, scheme, d.initial_T, monkeypatch,
                           output_steps=None)
    start = march_start.sparse_start

    def without_t0(loop, u, at_rest, E, how, rate_w):
        E0 = (E[0], E[1], E[2].copy())
        E0[2][0] = 0
        return start(loop, u, at_rest, E0, how, rate_w)

    monkeypatch.setattr(march_start, "sparse_start", without_t0)
    fast = _march(sc, d, system, scheme, _stepper(sc, system, scheme), d.initial_T,
                  output_steps=None)
    assert _difference(fast, ref) > 1e6 * RTOL


def test_entries_of_a_row_are_distinct_points():
    """`march_start` sets v0 point by point from row 0: one entry a point."""
    for case in sorted(SCENES):
        sc = SCENES[case]()
        d, system, scheme = _setup(sc)
        sl = sparse_loads.prepare(_stepper(sc, system, scheme), system)
        assert sl is not None
        E_idx, _, E_cnt, _ = sl.rows(sc.time.dt * np.arange(40))
        for j in range(len(E_cnt)):
            row = E_idx[j, :E_cnt[j]]
            assert len(np.unique(row)) == len(row), (case, j)


def test_kept_loads_follow_the_system(monkeypatch):
    """A stepper marched with another system (twice the source power) takes that system's
    loads: the kept sparse loads are keyed on the system; with the key left out (the first
    system's loads served) the march differs."""
    sc = SCENES["resendiz 2D flux walls (base != 0)"]()
    d, system, scheme = _setup(sc)
    sc2 = replace(sc, sources=tuple(replace(s, power=2.0 * float(s.power))
                                    for s in sc.sources))
    d2, system2, _ = _setup(sc2)
    st = _stepper(sc, system, scheme)
    _march(sc, d, system, scheme, st, d.initial_T, output_steps=[12])
    kept = st._sparse_loads[2]
    other = _march(sc2, d2, system2, scheme, st, d2.initial_T, output_steps=[12])
    fresh = _march(sc2, d2, system2, scheme, _stepper(sc2, system2, scheme), d2.initial_T,
                   output_steps=[12])
    assert _difference(other, fresh) <= 10 * RTOL
    assert st._sparse_loads[2] is not kept
    st._sparse_loads = (system2, system2.load, kept)  # what a cache without the key serves
    stale = _march(sc2, d2, system2, scheme, st, d2.initial_T, output_steps=[12])
    assert _difference(stale, fresh) > 0.1


def test_kept_products_follow_their_arrays():
    """sum w |F_0| and F_0 / M are made again for another weight or mass array."""
    sc = SCENES["resendiz 2D flux walls (base != 0)"]()
    d, system, scheme = _setup(sc)
    sl = sparse_loads.prepare(_stepper(sc, system, scheme), system)
    assert sl is not None and np.any(sl.base)
    n = len(sl.base)
    w1, w2 = np.ones(n), np.linspace(1.0, 3.0, n)
    assert sl.base_rate(w1) == kern.weighted_abs_sum(w1, sl.base)
    assert sl.base_rate(w2) == kern.weighted_abs_sum(w2, sl.base) != sl.base_rate(w1)
    m1, m2 = np.full(n, 2.0), np.full(n, 4.0)
    assert np.array_equal(sl.base_over_M(m1), sl.base / 2.0)
    assert np.array_equal(sl.base_over_M(m2), sl.base / 4.0)


def test_states_are_not_shared_between_runs():
    """The last state is the march's own array and v0 a buffer kept on the stepper: a later
    run on the same stepper must leave an earlier run's states as they were."""
    sc = SCENES["square path 2D"]()
    d, system, scheme = _setup(sc)
    st = _stepper(sc, system, scheme)
    one = _march(sc, d, system, scheme, st, d.initial_T, output_steps=[12])
    many = _march(sc, d, system, scheme, st, d.initial_T, output_steps=[4, 12])
    kept = (one.states.copy(), many.states.copy())
    _march(sc, d, system, scheme, st, d.initial_T + 5.0, output_steps=[12])
    _march(sc, d, system, scheme, st, d.initial_T, output_steps=[4, 12], start="zero")
    assert np.array_equal(one.states, kept[0]) and np.array_equal(many.states, kept[1])
    assert np.array_equal(one.states[-1], many.states[-1])
    assert np.abs(one.states[-1]).max() > 0.0


@pytest.mark.parametrize("kind", ["growth", "nan"])
def test_the_guard_still_fires_from_a_sparse_start(kind, monkeypatch):
    """A tight fixed bound and a NaN in T0 raise at the same step, with the same message,
    from the sparse start as from the dense one."""
    sc = SCENES["square path 2D"]()
    d, system, scheme = _setup(sc)
    u0 = d.initial_T.copy()
    kw: dict = {"output_steps": [12]}
    if kind == "growth":
        kw["growth_limit"] = 1e-3
    else:
        u0[7] = np.nan
    errors = []
    for dense in (False, True):
        with monkeypatch.context() as m:
            if dense:
                m.setattr(sparse_loads, "prepare", lambda *a: None)
            with pytest.raises(DivergenceError) as info:
                _march(sc, d, system, scheme, _stepper(sc, system, scheme), u0, **kw)
        errors.append(info.value)
    a, b = errors
    assert (a.step, a.field_name, str(a)) == (b.step, b.field_name, str(b)), (str(a), str(b))
    assert a.step < 12


@pytest.mark.parametrize("compiled", [True, False])
def test_free_state_copies_and_tests_for_zero(compiled, monkeypatch):
    """The compiled copy with its zero test and the numpy one (CFHEAT_NUMBA=0)."""
    sc = SCENES["square path 2D"]()
    d, system, scheme = _setup(sc)
    st = _stepper(sc, system, scheme)
    monkeypatch.setattr(march_start, "AVAILABLE", compiled)
    for u0, rest in ((np.zeros(st.n), True), (np.eye(1, st.n, st.n - 1)[0], False),
                     (np.full(st.n, np.nan), False), (np.zeros(st.n - 3), True)):
        u_full, u, at_rest = march_start.free_state(st, system, u0, 0.0)
        assert u_full is None and at_rest == rest and u.shape == (st.n,)
        assert u is not u0 and np.array_equal(u[:len(u0)], u0, equal_nan=True)
        assert not np.any(u[len(u0):])


def test_free_state_refuses_too_many_values():
    """u0 longer than the unknowns (or not a vector) is refused before the compiled copy."""
    sc = SCENES["square path 2D"]()
    d, system, scheme = _setup(sc)
    st = _stepper(sc, system, scheme)
    for bad in (np.zeros(st.n + 1), np.zeros((2, st.n))):
        with pytest.raises(ValueError, match="u0 must hold"):
            march_start.free_state(st, system, bad, 0.0)
