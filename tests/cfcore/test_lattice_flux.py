"""The lattice flux step (cfcore.lattice_flux, with the lattice solve and with the CG) and the
folded step's sparse loads against the general kernels (CSR rows, dense loads) and the numpy
step; its fallbacks; the hand-over of the cached flux state between runs, chunks and
Python's checks."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import cg_step, condensed_fold, lattice_flux, sparse_loads, step_chunks
from cfcore import step_kernels as kern
from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.scene import Boundary, Leg
from tests.cf_cases import march_inputs as _case
from verification.bench.common import box_variant, scene_variant

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the fast paths are compiled")
# round-off of another summation order (observed <= 6.6e-16 over the cases below)
RTOL = 1e-13
OUTPUTS = [1, 7, 63, 64, 65, 90]  # both sides of the 64-step sparse chunks
STEPS = 90


def _crossing(sid: str, res: int = 16):
    """The square path's source entering across the left wall, then turning up."""
    sc = scene_variant(sid, res, "pairwise")
    return replace(sc, sources=tuple(replace(
        s, position=(-0.002, 0.0125), path=(Leg(0.2, (0.05, 0.0)), Leg(4.0, (0.0, 0.05))))
        for s in sc.sources))


CASES = {
    "cattaneo 2D, source across a wall": lambda: _crossing("square-path-cattaneo"),
    "jeffreys 2D, source across a wall": lambda: _crossing("square-path-jeffreys"),
    "cattaneo 2D 21 x 21": lambda: scene_variant("square-path-cattaneo", 20, "pairwise"),
    "cattaneo 3D box": lambda: box_variant("square-path-cattaneo", 6),
}


def _march(case, solver="lattice", kind="fast", steps=STEPS, outputs=OUTPUTS, u0=None, **kw):
    """A trajectory by the fast path, the general kernels ("general": no fold, dense loads)
    or the numpy step ("numpy"); the stepper and the chunked loop's parts."""
    system, u_init, dt, scheme, probes = case
    clear_cache()
    st = GS4Stepper(system, scheme, dt, solver=solver, steps=steps)
    if kind == "numpy":
        st._fused = False
    tr = integrate(system, scheme, dt, steps, u_init if u0 is None else u0,
                   probe_matrix=probes, stepper=st, output_steps=outputs, **kw)
    return tr, st


def _general(monkeypatch, case, **kw):
    with monkeypatch.context() as m:
        m.setattr(condensed_fold, "fold", lambda *a: None)
        m.setattr(sparse_loads, "prepare", lambda *a: None)
        return _march(case, kind="general", **kw)[0]


def _difference(a, b, n_T: int) -> float:
    """max |a - b| over T, over q and over the probes, each relative to the reference's
    largest value of its kind (probes: to T's), and of power and injected energy."""
    d = 0.0
    for x, y in ((a.states[:, :n_T], b.states[:, :n_T]), (a.states[:, n_T:], b.states[:, n_T:]),
                 (a.power, b.power), (a.injected_energy, b.injected_energy)):
        d = max(d, np.abs(x - y).max() / max(np.abs(y).max(), 1e-300))
    if b.probes.size:
        d = max(d, np.abs(a.probes - b.probes).max() / np.abs(b.states[:, :n_T]).max())
    return float(d)


def _spy(monkeypatch, name: str) -> list:
    """The calls of the chunk function `name` of `cfcore.step_chunks` (which kernels a
    march takes)."""
    calls: list = []
    original = getattr(step_chunks, name)

    def counted(*args):
        calls.append(1)
        return original(*args)

    monkeypatch.setattr(step_chunks, name, counted)
    return calls


@pytest.mark.parametrize("name", sorted(CASES))
def test_lattice_flux_step_equals_the_general_step(name, monkeypatch):
    case = _case(CASES[name]())
    with monkeypatch.context() as m:
        calls = _spy(m, "lattice_flux_chunk")
        fast, st = _march(case)
    lf = lattice_flux.of(st)
    assert lf is not None and calls, f"{name}: the pairwise lattice's fluxes are its edges"
    assert lf.stiff == name.startswith("jeffreys"), name  # Cattaneo's K_TT: stored zeros
    ref = _general(monkeypatch, case)
    numpy_, _ = _march(case, kind="numpy")
    n_T = case[0].n_T
    assert np.abs(ref.states[-1, :n_T]).max() > 0.0 and np.abs(ref.states[-1, n_T:]).max() > 0
    d_gen, d_np = _difference(fast, ref, n_T), _difference(fast, numpy_, n_T)
    assert d_gen < RTOL and d_np < RTOL, f"{name}: vs general {d_gen:.2e}, vs numpy {d_np:.2e}"


@pytest.mark.parametrize("segment", ["_G", "_D", "_INV_A"])
def test_a_wrong_edge_value_is_caught(segment, monkeypatch):
    """One value of every edge class of the lattice flux step scaled by 1.000001: the
    comparison above fails (as it does for beta in tests/cfcore/test_step_kernels.py)."""
    case = _case(CASES["cattaneo 2D, source across a wall"]())
    ref = _general(monkeypatch, case)
    original = lattice_flux.prepare

    def wrong(stepper):
        lf = original(stepper)
        te = lf.te.copy()
        te[:, getattr(lattice_flux, segment)] *= 1.000001
        return replace(lf, te=te)

    monkeypatch.setattr(lattice_flux, "prepare", wrong)
    fast, _ = _march(case)
    d = _difference(fast, ref, case[0].n_T)
    assert d > 10 * RTOL, f"a 1e-6 error in {segment} went unseen: {d:.2e}"


FALLBACK = {  # (scene, solver): the folded step without the lattice flux step
    "convection walls": (lambda: replace(scene_variant("square-path-cattaneo", 12, "pairwise"),
                                         boundaries=(Boundary("all", "convection", h=50.0,
                                                              T_inf=20.0),)), "auto"),
    "cloud (collocated)": (lambda: scene_variant("square-path-cattaneo", 12, "collocated"),
                           "auto"),
    "lattice, SuperLU": (lambda: scene_variant("square-path-cattaneo", 12, "pairwise"),
                         "superlu"),
}


@pytest.mark.parametrize("name", sorted(FALLBACK))
def test_fallbacks_reach_the_general_states(name, monkeypatch):
    make, solver = FALLBACK[name]
    case = _case(make())
    with monkeypatch.context() as m:
        flux, sparse = _spy(m, "lattice_flux_chunk"), _spy(m, "folded_sparse_chunk")
        fast, st = _march(case, solver)
    assert lattice_flux.of(st) is None and not flux, name
    if name == "lattice, SuperLU":  # the folded step with the loads as entries, b permuted
        assert st._packed.folded and sparse and st._packed.scal[6] == 0.0, name
    ref = _general(monkeypatch, case, solver=solver)
    d = _difference(fast, ref, case[0].n_T)
    assert np.abs(ref.states[-1]).max() > 0.0
    assert d < RTOL, f"{name}: fast vs general {d:.2e}"


def test_non_diagonal_flux_block_is_refused():
    """A 2x2 block in A_qq (the fold refuses it): no folded step, so no lattice flux step."""
    case = _case(CASES["cattaneo 2D 21 x 21"]())
    clear_cache()
    st = GS4Stepper(case[0], case[3], case[2], solver="lattice", steps=10)
    assert st.fused() and lattice_flux.prepare(st) is not None
    st._packed.folded = False
    assert lattice_flux.prepare(st) is None


def _after_another_run(solver: str):
    """The Jeffreys crossing case, a stepper on `solver` that has marched it from another
    state (3 u0 + 1), that run, and output steps at every third step (chunk boundaries)."""
    case = _case(CASES["jeffreys 2D, source across a wall"]())
    system, u0, dt, scheme, _ = case
    clear_cache()
    st = GS4Stepper(system, scheme, dt, solver=solver, steps=STEPS)
    first = integrate(system, scheme, dt, STEPS, 3.0 * u0 + 1.0, stepper=st,
                      output_steps=[STEPS])
    return case, st, first, list(range(1, STEPS + 1, 3)) + [STEPS]


def test_cached_flux_state_is_not_carried_between_runs(monkeypatch):
    """One stepper, a run from another state, then a run with output steps at every third
    step (chunk boundaries) and one handed back to Python's checks at every step: each
    equals the general kernels' run."""
    case, st, first, every = _after_another_run("lattice")
    system, u0, dt, scheme, probes = case
    n_T = system.n_T
    again = integrate(system, scheme, dt, STEPS, u0, stepper=st, output_steps=every,
                      probe_matrix=probes)
    ref = _general(monkeypatch, case, outputs=every)
    # the smallest fixed limit is the compiled trigger: 1e-30 on a dof the front never
    # reaches hands every step back to Python's checks, which pass it
    far = int(np.argmin(np.abs(ref.states).max(axis=0)))
    assert np.abs(ref.states[:, far]).max() < 1e-35
    limit = np.full(len(u0), 1e30)
    limit[far] = 1e-30
    handed = integrate(system, scheme, dt, STEPS, u0, stepper=st, output_steps=every,
                       probe_matrix=probes, growth_limit=limit)
    assert lattice_flux.of(st) is not None
    for name, tr in (("second run", again), ("handed back", handed)):
        d = _difference(tr, ref, n_T)
        assert d < RTOL, f"{name} of one stepper vs the general kernels: {d:.2e}"
    assert np.abs(first.states[-1] - again.states[-1]).max() > 1e-3
    # the check can fail: the same runs with a chunk that keeps the flag it is handed
    monkeypatch.setattr(step_chunks, "lattice_flux_chunk", _keeping_the_flag)
    integrate(system, scheme, dt, STEPS, 3.0 * u0 + 1.0, stepper=st, output_steps=[STEPS])
    stale = integrate(system, scheme, dt, STEPS, u0, stepper=st, output_steps=every,
                      probe_matrix=probes)
    d = _difference(stale, ref, n_T)
    assert d > 1e3 * RTOL, f"a stale flux cache went unseen: {d:.2e}"


def _keeping_the_flag(p, lf, base, base_T, base_q, base_rate, E, u, v, G, rate_w, gp, rates,
                      big, probe_parts, probes, j0) -> int:
    """`step_chunks.lattice_flux_chunk` without its clearing of scal[CACHED] (the state
    hand-over rule broken on purpose)."""
    E_idx, E_val, E_cnt = E
    m = E_cnt.shape[0] - 1
    for j in range(j0, m):
        rate = lattice_flux.rhs(lf.runs_e, lf.te, lf.runs_p, lf.tp, lf.rest, lf.stiff,
                                p.I, p.io, p.F, p.fo, p.work, p.wo, u, v, base, base_T, base_q,
                                base_rate, rate_w, p.scal, E_idx, E_val, E_cnt, j)
        y = lf.solve.core(p.b)
        if not step_chunks.back_finish(lf.runs_e, lf.te, p.work, p.wo, y, u, v,
                                       p.scal, G, gp, rates, big, probe_parts, probes, j,
                                       rate):
            return j
    return m


def test_classes_and_runs_of_a_lattice():
    """The edge classes of a 4 x 5 lattice hold every edge's values; one edge's value off
    by 1e-15 relative (a second material) is refused; the runs cover every edge once with
    consecutive lo and hi."""
    from cfcore import lattice_edges as le

    shape = (4, 5)
    lo, hi = le.edges(shape)
    assert len(lo) == 3 * 5 + 4 * 4 and np.all(hi - lo == np.where(np.arange(len(lo)) < 15,
                                                                   5, 1))
    keys = le.edge_keys(shape)
    values = np.stack([1.0 + (keys % 3 == 1), np.full(len(keys), 2.0)], axis=1)
    cls, table = le.classes(values, keys)
    assert np.array_equal(table[cls], values) and len(table) == 2
    bad = values.copy()
    bad[7, 0] *= 1.0 + 1e-15
    assert le.classes(bad, keys) is None
    runs = le.runs_of(cls, lo, hi)
    covered = np.concatenate([np.arange(r[0], r[0] + r[3]) for r in runs])
    assert np.array_equal(covered, np.arange(len(lo)))
    for e, a, b, n, k in runs:
        assert np.array_equal(lo[e:e + n], a + np.arange(n)) and np.all(cls[e:e + n] == k)
        assert np.array_equal(hi[e:e + n], b + np.arange(n))


def test_entries_in_the_permuted_order(monkeypatch):
    """The folded step around SuperLU adds the entries at b's rows inv_perm[p]: with perm
    itself in place of its inverse the states differ from the general kernels'."""
    from cfcore import step_loop

    case = _case(FALLBACK["lattice, SuperLU"][0]())
    ref = _general(monkeypatch, case, solver="superlu")
    monkeypatch.setattr(step_loop, "_inverse_perm", lambda packed, perm: perm)
    wrong, _ = _march(case, "superlu")
    d = _difference(wrong, ref, case[0].n_T)
    assert d > 1e3 * RTOL, f"entries at perm[p] instead of inv_perm[p] went unseen: {d:.2e}"


# the lattice flux step with the compiled Jacobi-CG (`cfcore.cg_step.cg_flux_chunk`): the CG
# stops at its tolerance, so the paths agree to a multiple of it, not to round-off
CG_TOL = 1e-9  # 100 x the CG's AMG_RTOL (observed: below, in the assertion messages)


def _spy_cg(monkeypatch) -> list:
    calls: list = []
    original = cg_step.cg_flux_chunk

    def counted(*args):
        calls.append(args[-1])
        return original(*args)

    monkeypatch.setattr(cg_step, "cg_flux_chunk", counted)
    return calls


@pytest.fixture
def any_run(monkeypatch):
    """The CG takes the edges at any run length (the small cases' runs are short)."""
    monkeypatch.setattr(lattice_flux, "MIN_CG_RUN", 0.0)


@pytest.mark.parametrize("name", sorted(CASES))
def test_cg_flux_step_equals_the_general_step(name, monkeypatch, any_run):
    case = _case(CASES[name]())
    with monkeypatch.context() as m:
        calls = _spy_cg(m)
        fast, st = _march(case, solver="cg")
    lf = lattice_flux.of(st)
    assert st.solve.method == "cg" and lf is not None and lf.solve is None and calls, name
    ref = _general(monkeypatch, case, solver="cg")
    numpy_, _ = _march(case, solver="cg", kind="numpy")
    n_T = case[0].n_T
    assert np.abs(ref.states[-1, n_T:]).max() > 0.0
    d_gen, d_np = _difference(fast, ref, n_T), _difference(fast, numpy_, n_T)
    assert d_gen < CG_TOL and d_np < CG_TOL, f"{name}: vs general {d_gen:.2e}, vs numpy {d_np:.2e}"


def test_a_wrong_edge_value_is_caught_on_the_cg(monkeypatch, any_run):
    """One edge class's G scaled by 1.000001: the comparison above fails."""
    case = _case(CASES["cattaneo 2D, source across a wall"]())
    ref = _general(monkeypatch, case, solver="cg")
    original = lattice_flux.prepare

    def wrong(stepper):
        lf = original(stepper)
        te = lf.te.copy()
        te[:, lattice_flux._G] *= 1.000001
        return replace(lf, te=te)

    monkeypatch.setattr(lattice_flux, "prepare", wrong)
    fast, _ = _march(case, solver="cg")
    d = _difference(fast, ref, case[0].n_T)
    assert d > 10 * CG_TOL, f"a 1e-6 error in G went unseen: {d:.2e}"


def test_a_cg_run_after_another_state_equals_a_fresh_run(monkeypatch, any_run):
    """One stepper, a run from another state, then the case's run with chunk boundaries at
    every third step: it equals the general kernels' run (the flux cache and the CG's warm
    start handed over)."""
    case, st, first, every = _after_another_run("cg")
    system, u0, dt, scheme, probes = case
    with monkeypatch.context() as m:
        calls = _spy_cg(m)
        again = integrate(system, scheme, dt, STEPS, u0, stepper=st, output_steps=every,
                          probe_matrix=probes)
    assert len(calls) > 1, f"chunks of the CG flux step: {calls}"
    ref = _general(monkeypatch, case, solver="cg", outputs=every)
    d = _difference(again, ref, system.n_T)
    assert d < CG_TOL, f"second run of one CG stepper vs the general kernels: {d:.2e}"
    assert np.abs(first.states[-1] - again.states[-1]).max() > 1e-3


@pytest.mark.parametrize("make, taken", [
    (lambda: scene_variant("square-path-cattaneo", 40, "pairwise"), True),  # 41^2: ~27 edges
    (lambda: box_variant("square-path-cattaneo", 6), False),  # 7^3: runs of 3.7 edges
])
def test_the_cg_takes_the_edges_where_runs_are_long(make, taken):
    case = _case(make())
    clear_cache()
    st = GS4Stepper(case[0], case[3], case[2], solver="cg", steps=10)
    lf = lattice_flux.of(st)
    assert (lf is not None) == taken, f"CG flux step taken: {lf is not None}, expected {taken}"
