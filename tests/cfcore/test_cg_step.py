"""The chunk loop with Jacobi-CG compiled in (`cfcore.cg_step`): the states of the step called
from Python and of the numpy step, the solve's convergence check, the hand-over of a state."""

import numpy as np
import pytest

from cfcore import cg_step, condensed_step, step_kernels
from cfcore.linsolve import SolverError, clear_cache
from cfcore.march import DivergenceError, GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import box_variant, scene_variant

needs_numba = pytest.mark.skipif(not step_kernels.AVAILABLE, reason="numba not installed")
STEPS = 40
# CG stops at ||b - S y|| <= 1e-8 ||b|| a step: against the numpy step the states agreed to
# <= 2.0e-16 of their size over CASES, solves to 1e-6 left 9e-10 .. 3.9e-9 (measured)
TOL = 1e-10


def case(name: str):
    """(system, u0, dt, scheme, probes) of a small pairwise MPS scene, 2D or 3D."""
    model, dim = name.split("-")
    sid = f"square-path-{model}"
    sc = (scene_variant(sid, resolution=12, formulation="pairwise") if dim == "2d"
          else box_variant(sid, 5))
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    u0 = np.concatenate([d.initial_T, np.zeros(system.M.shape[0] - len(d.initial_T))])
    return system, u0, sc.time.dt, first_order_scheme(sc.integrator), d.probe_matrix


def march(c, kind: str, u0=None, stepper=None, outputs=None, growth_limit="auto"):
    """(trajectory, stepper): "compiled" the CG in the chunk loop, "python" the same solve
    called from Python (`solve_chunk`), "numpy" the numpy step around it."""
    system, u0_case, dt, scheme, probes = c
    if stepper is None:
        clear_cache()
        stepper = GS4Stepper(system, scheme, dt, solver="cg", steps=STEPS)
        if kind == "numpy":
            stepper._fused = False
        else:
            assert stepper.fused()
        if kind == "python":  # a wrapper in the solve's place: called from Python
            own = stepper._packed.solve
            stepper._packed.solve = lambda b: own(b)
    assert stepper.solve.method == "cg"
    tr = integrate(system, scheme, dt, STEPS, u0_case if u0 is None else u0,
                   probe_matrix=probes, stepper=stepper, growth_limit=growth_limit,
                   output_steps=outputs or [STEPS // 4, STEPS // 2, STEPS])
    return tr, stepper


def difference(a, b) -> float:
    """max |a - b| over the states and probes, relative to max |b|."""
    d = np.abs(a.states - b.states).max() / np.abs(b.states).max()
    if b.probes.size:
        d = max(d, np.abs(a.probes - b.probes).max() / np.abs(b.states).max())
    return float(d)


CASES = ["cattaneo-2d", "jeffreys-2d", "cattaneo-3d", "jeffreys-3d", "fourier-3d"]


@needs_numba
@pytest.mark.parametrize("name", CASES)
def test_compiled_cg_chunk_reaches_the_states_of_the_other_paths(name):
    c = case(name)
    compiled, st = march(c, "compiled")
    assert cg_step.of(st) is not None, name
    assert st._packed.folded == (not name.startswith("fourier")), name  # general kernels
    assert len(st.solve.inner.iterations) == STEPS, "every solve recorded"
    python, _ = march(c, "python")
    numpy_, _ = march(c, "numpy")
    assert np.abs(compiled.states[-1]).max() > 0.0
    same = difference(compiled, python)
    d = difference(compiled, numpy_)
    # the same kernels in the same order: equal, not just close
    assert same == 0.0, f"{name}: compiled vs called from Python {same:.2e}"
    assert d < TOL, f"{name}: compiled vs numpy step {d:.2e} >= {TOL:.0e}"


@needs_numba
def test_a_loose_solve_is_caught():
    """The comparison above fails when the compiled path solves to 1e-6 instead of 1e-8."""
    c = case("cattaneo-3d")
    numpy_, _ = march(c, "numpy")
    clear_cache()
    st = GS4Stepper(c[0], c[3], c[2], solver="cg", steps=STEPS)
    st.solve.inner.rtol = 1e-6
    loose, _ = march(c, "compiled", stepper=st)
    d = difference(loose, numpy_)
    assert d > TOL, f"a 1e-6 solve went unseen: {d:.2e} <= {TOL:.0e}"


@needs_numba
@pytest.mark.parametrize("kind", ["compiled", "python"])
def test_a_solve_that_misses_its_tolerance_raises(kind):
    c = case("cattaneo-2d")
    clear_cache()
    st = GS4Stepper(c[0], c[3], c[2], solver="cg", steps=STEPS)
    st.solve.inner.rtol = 1e-30  # below round-off: the recurrence stalls, the check fails
    assert st.fused()
    if kind == "python":
        own = st._packed.solve
        st._packed.solve = lambda b: own(b)
    with pytest.raises(SolverError, match="relative residual"):
        march(c, kind, stepper=st)
    assert len(st.solve.inner.iterations) == 1, "the first step raised"
    assert st.solve.inner.last is None, "no warm start from a failed solve"


def chunk_without_reset(I, io, F, fo, work, wo, S, inv_diag, y, cg_work, rtol, its, res, u, v,
                        R, G, rate_w, scal, gp, rates, big, probe_parts, probes, j0):
    """`cg_chunk` from Python without clearing scal[CACHED] first (a deliberate error)."""
    from cfcore.cg_kernel import jacobi_cg
    from cfcore.step_chunks import after_solve

    b = work[wo[2]:wo[3]]
    for j in range(j0, R.shape[0] - 1):
        rate = step_kernels.rhs_reduced(I, io, F, fo, work, wo, u, v, R[j], R[j + 1], rate_w,
                                        scal)
        its[j], res[j] = jacobi_cg(*S, inv_diag, b, y, rtol, 300, cg_work, True)
        if not after_solve(I, io, F, fo, work, wo, y, u, v, G, scal, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return R.shape[0] - 1


def sparse_chunk_without_reset(I, io, F, fo, work, wo, S, inv_diag, y, cg_work, rtol, its, res,
                               u, v, base, base_q, base_rate, inv_perm, E_idx, E_val, E_cnt, G,
                               rate_w, scal, gp, rates, big, probe_parts, probes, j0):
    """`cg_sparse_chunk` from Python without clearing scal[CACHED] first (the same error)."""
    from cfcore.cg_kernel import jacobi_cg
    from cfcore.step_chunks import after_solve

    b = work[wo[2]:wo[3]]
    for j in range(j0, E_cnt.shape[0] - 1):
        rate = condensed_step.rhs_folded_sparse(I, io, F, fo, work, wo, u, v, base, base_q,
                                                base_rate, rate_w, scal, E_idx, E_val, E_cnt,
                                                j, inv_perm)
        its[j], res[j] = jacobi_cg(*S, inv_diag, b, y, rtol, 300, cg_work, True)
        if not after_solve(I, io, F, fo, work, wo, y, u, v, G, scal, gp, rates, big,
                           probe_parts, probes, j, rate):
            return j
    return E_cnt.shape[0] - 1


@needs_numba
@pytest.mark.parametrize("reset", [True, False])
def test_a_state_handed_over_is_not_taken_for_the_last_steps(reset, monkeypatch):
    """One stepper, a run, then a run from another state with chunk boundaries: it equals a
    fresh stepper's run; without the scal[CACHED] reset of `cg_chunk` it does not."""
    c = case("cattaneo-2d")
    _, st = march(c, "compiled", u0=3.0 * c[1] + 1.0, outputs=[STEPS])
    assert st._packed.scal[condensed_step.CACHED] == 1.0  # the last step left its q part
    if not reset:
        monkeypatch.setattr(cg_step, "cg_chunk", chunk_without_reset)
        monkeypatch.setattr(cg_step, "cg_sparse_chunk", sparse_chunk_without_reset)
    again, _ = march(c, "compiled", stepper=st,
                     outputs=list(range(1, STEPS + 1, 3)) + [STEPS])
    fresh, _ = march(c, "numpy", outputs=list(range(1, STEPS + 1, 3)) + [STEPS])
    d = difference(again, fresh)
    if reset:
        assert d < TOL, f"second run of a stepper vs a fresh one: {d:.2e}"
    else:
        assert d > 1e-3, f"a stale q part went unseen: {d:.2e}"


@needs_numba
@pytest.mark.parametrize("stale", [False, True])
def test_a_warm_start_from_elsewhere_gets_its_own_product(stale):
    """`last` assigned (a warm start the solve did not produce): the compiled path forms
    S y_0 first and equals the path called from Python; taken as known, the product left
    from before is wrong and the residual check raises."""
    c = case("cattaneo-3d")
    start = np.random.default_rng(5).standard_normal(216)  # the 6^3 particles of the box
    runs = []
    for kind in ("compiled", "python"):
        clear_cache()
        st = GS4Stepper(c[0], c[3], c[2], solver="cg", steps=STEPS)
        assert st.fused() and st.solve.inner.y.shape == start.shape
        st.solve.inner.last = start
        st.solve.inner.known = stale  # the deliberate error: S y_0 taken as the zeros kept
        if kind == "python":
            own = st._packed.solve
            st._packed.solve = lambda b, own=own: own(b)
        if stale:
            with pytest.raises(SolverError, match="relative residual"):
                march(c, kind, stepper=st)
            return
        runs.append(march(c, kind, stepper=st)[0])
    d = difference(*runs)
    assert d == 0.0, f"compiled vs called from Python from an assigned warm start: {d:.2e}"


@needs_numba
def test_the_growth_guard_stops_both_paths_at_the_same_step():
    c = case("cattaneo-3d")
    errors = []
    for kind in ("compiled", "python"):
        with pytest.raises(DivergenceError) as info:
            march(c, kind, growth_limit=1e-3)
        errors.append(info.value)
    a, b = errors
    assert (a.step, str(a)) == (b.step, str(b)), (str(a), str(b))
    assert 0 < a.step < STEPS


@needs_numba
def test_steps_handed_back_to_the_guard_resume(monkeypatch):
    """A fixed bound tight on one quiet dof: every step past it goes to Python's check,
    which passes it, and the chunk resumes; the states equal those of an unbounded run."""
    c = case("cattaneo-3d")
    every = list(range(STEPS + 1))
    free, _ = march(c, "compiled", outputs=every, growth_limit=np.inf)
    quiet = int(np.argmin(np.abs(free.states).max(axis=0)))
    limit = np.full(c[0].M.shape[0], np.inf)
    limit[quiet] = 2.0 * np.abs(free.states[:, quiet]).max() + 1e-300
    assert np.abs(free.states).max() > 10 * limit[quiet], "the bound is below max |u|"
    starts = []

    def counted(compiled):
        def chunk(*args):
            starts.append(args[-1])  # j0
            return compiled(*args)
        return chunk

    for name in ("cg_chunk", "cg_sparse_chunk"):  # dense or sparse loads: the one serving
        monkeypatch.setattr(cg_step, name, counted(getattr(cg_step, name)))
    bounded, st = march(c, "compiled", outputs=[STEPS], growth_limit=limit)  # long chunks
    assert sum(j0 > 0 for j0 in starts) > 0, f"no step was handed back: {starts}"
    assert len(st.solve.inner.iterations) == STEPS
    d = float(np.abs(bounded.states[-1] - free.states[-1]).max() / np.abs(free.states).max())
    assert d < TOL, f"resumed chunks vs an unbounded run: {d:.2e}"
