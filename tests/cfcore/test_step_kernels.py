"""The folded condensed step (`cfcore.condensed_step`) marches to the states of the general
fused kernels and of the numpy step, and hands over to the general kernels when its
assumptions (diagonal A_qq, M_Tq = M_qT = 0, T rows first) do not hold."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import condensed_fold, condensed_step, step_kernels
from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, LinearSystem, integrate
from cfcore.presets import first_order_scheme
from cfcore.reductions import max_abs
from cfcore.system import build_cf_system
from fem_reference import discretise as fem_discretise
from mps import discretise as mps_discretise
from verification.bench.common import box_variant, scene_variant

needs_numba = pytest.mark.skipif(not step_kernels.AVAILABLE, reason="numba not installed")
STEPS = 40
# direct solves: round-off of another summation order (observed <= 4e-16 over CASES)
TOL = 1e-13


def scene_case(name: str):
    """(system, initial state, dt, scheme, probes) of a small MPS pairwise or FEM scene."""
    mps = {"carey-1d": ("carey-tsai", 60), "jeffreys-1d": ("jeffreys-bar-ft02", 60),
           "cattaneo-2d": ("square-path-cattaneo", 12),
           "jeffreys-2d": ("square-path-jeffreys", 12)}
    if name in mps:
        sid, res = mps[name]
        sc = scene_variant(sid, resolution=res, formulation="pairwise")
        d = mps_discretise(sc)
    elif name == "cattaneo-3d":
        sc = box_variant("square-path-cattaneo", 5)
        d = mps_discretise(sc)
    else:  # FEM, P0 fluxes
        sid, res = {"fem-carey-1d": ("carey-tsai", 30), "fem-cattaneo-2d":
                    ("square-path-cattaneo", 8)}[name]
        sc = scene_variant(sid, resolution=res)
        d = fem_discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    n_q = system.M.shape[0] - len(d.initial_T)
    u0 = np.concatenate([d.initial_T, np.zeros(n_q)])
    return system, u0, sc.time.dt, first_order_scheme(sc.integrator), d.probe_matrix


def march(system, u0, dt, scheme, probes, solver, kind, monkeypatch, steps=STEPS,
          outputs=None):
    """A trajectory by the folded kernels ("folded_csr": with CSR rows, no ELL rows or
    unrolled pairs), the general ones or the numpy step."""
    clear_cache()
    with monkeypatch.context() as m:
        if kind == "general":
            m.setattr(condensed_fold, "fold", lambda *args: None)
        if kind == "folded_csr":
            m.setattr(condensed_fold, "WIDTHS", ())
            m.setattr(condensed_fold, "_as_pairs", lambda *args: None)
        st = GS4Stepper(system, scheme, dt, solver=solver, steps=steps)
        if kind == "numpy":
            st._fused = False
        else:
            assert st.fused()
            assert st._packed.folded == kind.startswith("folded"), kind
            if kind == "folded_csr":
                scal = st._packed.scal
                assert scal[condensed_step.WIDTH] == scal[condensed_step.PAIRS] == 0.0
        tr = integrate(system, scheme, dt, steps, u0, probe_matrix=probes, stepper=st,
                       output_steps=outputs or [steps // 4, steps // 2, steps])
    return tr, st


def difference(a, b, n_T: int | None = None) -> float:
    """max |a - b| over T relative to max |b_T|, over the fluxes (from n_T) relative to
    max |b_q|, and over the probes relative to max |b_T| (a probe in the far field of a
    source is ~1e-40: its own relative round-off is meaningless)."""
    n_T = a.states.shape[1] if n_T is None else n_T
    d = 0.0
    for block in (slice(0, n_T), slice(n_T, None)):
        x, y = a.states[:, block], b.states[:, block]
        if y.size:
            d = max(d, np.abs(x - y).max() / max(np.abs(y).max(), 1e-300))
    if b.probes.size:
        scale = max(np.abs(b.states[:, :n_T]).max(), 1e-300)
        d = max(d, np.abs(a.probes - b.probes).max() / scale)
    return float(d)


CASES = [("carey-1d", "auto"), ("carey-1d", "superlu"), ("jeffreys-1d", "auto"),
         ("cattaneo-2d", "superlu"), ("cattaneo-2d", "lattice"), ("jeffreys-2d", "superlu"),
         ("cattaneo-3d", "superlu"), ("fem-carey-1d", "auto"), ("fem-cattaneo-2d", "superlu")]


@needs_numba
@pytest.mark.parametrize("name,solver", CASES)
def test_folded_step_reaches_the_general_states(name, solver, monkeypatch):
    case = scene_case(name)
    folded, st = march(*case, solver, "folded", monkeypatch)
    general, _ = march(*case, solver, "general", monkeypatch)
    numpy_, _ = march(*case, solver, "numpy", monkeypatch)
    assert np.abs(folded.states[-1]).max() > 0.0  # a load moved the state
    n_T = case[0].n_T
    d_gen, d_np = difference(folded, general, n_T), difference(folded, numpy_, n_T)
    assert d_gen < TOL and d_np < TOL, f"{name} ({st.solve.method}): folded vs general " \
        f"{d_gen:.2e}, vs numpy {d_np:.2e}"


@needs_numba
@pytest.mark.parametrize("name,solver", [("carey-1d", "auto"), ("cattaneo-2d", "superlu"),
                                         ("cattaneo-3d", "superlu")])
def test_folded_csr_rows_reach_the_general_states(name, solver, monkeypatch):
    case = scene_case(name)
    csr_rows, st = march(*case, solver, "folded_csr", monkeypatch)
    general, _ = march(*case, solver, "general", monkeypatch)
    d = difference(csr_rows, general, case[0].n_T)
    assert d < TOL, f"{name}: folded CSR rows vs general {d:.2e}"
    _, st = march(*case, solver, "folded", monkeypatch)  # by default: the ELL rows
    assert st._packed.scal[condensed_step.WIDTH] in condensed_step.WIDTHS


@needs_numba
def test_folded_step_with_cg_to_its_tolerance(monkeypatch):
    case = scene_case("cattaneo-3d")
    folded, st = march(*case, "cg", "folded", monkeypatch)
    general, _ = march(*case, "cg", "general", monkeypatch)
    assert st.solve.method == "cg"
    d = difference(folded, general, case[0].n_T)
    assert d < 1e-6, f"folded vs general with Jacobi-CG: {d:.2e}"


@needs_numba
def test_a_wrong_fold_is_caught(monkeypatch):
    """beta scaled by 1.000001 fails the comparison the tests above make (6.3e-12: the
    beta r_q part of b is small beside its w_q part on this plate, measured)."""
    case = scene_case("cattaneo-2d")
    general, _ = march(*case, "superlu", "general", monkeypatch)
    original = condensed_fold.fold

    def wrong(*args):
        plan = original(*args)
        plan[1][condensed_step._BETA] = plan[1][condensed_step._BETA] * 1.000001
        return plan

    monkeypatch.setattr(condensed_fold, "fold", wrong)
    folded, _ = march(*case, "superlu", "folded", monkeypatch)
    d = difference(folded, general, case[0].n_T)
    assert d > 10 * TOL, f"a 1e-6 error in beta went unseen: {d:.2e} <= {10 * TOL:.0e}"


def flux_system(n_T: int = 40, load_q: bool = True, M_Tq: float = 0.0, block: bool = False,
                T_last: bool = False, wide: bool = False):
    """A Cattaneo-like chain: T rows (lumped mass, Laplacian + divergence), flux rows
    (tau q' + k G T + q = f_q); options break one assumption of the fold each, but `wide`
    (three entries in a row of K_qT: the CSR rows instead of the unrolled pairs)."""
    h = 1.0 / n_T
    G = sp.diags([-np.ones(n_T - 1), np.ones(n_T - 1)], [0, 1], (n_T - 1, n_T)) / h
    n_q = n_T - 1
    M_T, tau = sp.identity(n_T) * h, 0.05
    Mq = sp.identity(n_q) * h
    K_qq = Mq.tolil()
    if block:  # 2x2 blocks in the flux block: A_qq no longer diagonal
        for i in range(0, n_q - 1, 2):
            K_qq[i, i + 1] = K_qq[i + 1, i] = 0.3 * h
    G_q = G + (0.1 / h) * sp.eye(n_q, n_T, 2) if wide else G
    K = sp.bmat([[0.2 * h * G.T @ G, h * G.T], [-0.8 * Mq @ G_q, K_qq]], format="csr")
    M = sp.bmat([[M_T, M_Tq * h * G.T if M_Tq else None], [None, tau * Mq]], format="csr")
    x = np.linspace(0.0, 1.0, n_T)
    xq = 0.5 * (x[1:] + x[:-1])
    flux = np.arange(n_T, n_T + n_q)
    if T_last:  # fluxes first: the T rows are not the first rows
        order = np.concatenate([flux, np.arange(n_T)])
        K, M = K[order][:, order].tocsr(), M[order][:, order].tocsr()
        flux = np.arange(n_q)

    def load(t):
        f = np.concatenate([h * np.exp(-((x - 0.3 - 0.2 * t) / 0.1) ** 2),
                            (0.3 * h * np.sin(7.0 * xq) * np.cos(3.0 * t)) if load_q
                            else np.zeros(n_q)])
        return f[order] if T_last else f

    return LinearSystem(sp.csr_matrix(M), K, load, flux_dofs=flux)


@needs_numba
@pytest.mark.parametrize("breaks,folds", [({}, True), ({"load_q": False}, True),
                                          ({"wide": True}, True),
                                          ({"M_Tq": 0.5}, False), ({"block": True}, False),
                                          ({"T_last": True}, False)])
def test_fold_only_where_its_assumptions_hold(breaks, folds, monkeypatch):
    """Loads on the flux rows fold; M_Tq != 0, 2x2 flux blocks or fluxes first do not, and
    the general kernels then give the numpy states."""
    system = flux_system(**breaks)
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    u0 = np.zeros(system.M.shape[0])
    args = (system, u0, 1e-3, scheme, None, "superlu")
    clear_cache()
    st = GS4Stepper(system, scheme, 1e-3, solver="superlu")
    assert st.solve.condensed and st.fused()
    assert st._packed.folded == folds, breaks
    assert st._packed.scal[condensed_step.PAIRS] == (folds and not breaks.get("wide")), breaks
    fused, _ = march(*args, "folded" if folds else "general", monkeypatch)
    numpy_, _ = march(*args, "numpy", monkeypatch)
    d = difference(fused, numpy_, len(u0) - len(system.flux_dofs))
    assert np.abs(numpy_.states[-1]).max() > 0.0
    assert d < TOL, f"{breaks}: fused vs numpy {d:.2e}"


@needs_numba
def test_cached_flux_product_is_not_carried_between_runs(monkeypatch):
    """One stepper, two runs from different states and a run with many output steps (chunk
    boundaries): each equals a fresh stepper's run."""
    system, u0, dt, scheme, probes = scene_case("cattaneo-2d")
    clear_cache()
    st = GS4Stepper(system, scheme, dt, solver="superlu")
    first = integrate(system, scheme, dt, STEPS, 3.0 * u0 + 1.0, stepper=st,
                      output_steps=[STEPS])
    again = integrate(system, scheme, dt, STEPS, u0, stepper=st,
                      output_steps=list(range(1, STEPS + 1, 3)) + [STEPS])
    assert st._packed.folded
    fresh, _ = march(system, u0, dt, scheme, None, "superlu", "numpy", monkeypatch,
                     outputs=[STEPS])
    d = np.abs(again.states[-1] - fresh.states[-1]).max() / np.abs(fresh.states[-1]).max()
    assert d < TOL, f"second run of a stepper vs a fresh one: {d:.2e}"
    assert np.abs(first.states[-1] - again.states[-1]).max() > 1e-3


@pytest.mark.parametrize("n", [0, 1, 7, 1000])
def test_max_abs_matches_numpy(n):
    x = np.random.default_rng(n).standard_normal(n)
    assert max_abs(x) == (np.abs(x).max() if n else 0.0)
    assert max_abs(x[::2]) == (np.abs(x[::2]).max() if n else 0.0)  # a strided view
    assert max_abs(-np.abs(x)) == max_abs(x)
    for bad in (np.inf, -np.inf, np.nan, -np.nan) if n else ():
        y = x.copy()
        y[n // 2] = bad
        assert max_abs(y) == np.inf, bad


@pytest.mark.parametrize("compiled", [False, True] if step_kernels.AVAILABLE else [False])
def test_fold_match_compares_every_entry(compiled, monkeypatch):
    """condensed_fold._matches: B = diag(r) D diag(c) entry by entry (an explicit zero is no
    difference); a 1e-9 change of one entry or a misplaced entry is refused (numpy and
    compiled comparison)."""
    import scipy.sparse as sp

    from cfcore import condensed_fold as cf

    monkeypatch.setattr(cf, "AVAILABLE", compiled)

    rng = np.random.default_rng(3)
    D = sp.random(30, 20, density=0.2, random_state=4, format="csr")
    r, c = rng.uniform(0.5, 2.0, 30), rng.uniform(0.5, 2.0, 20)
    B = (sp.diags(r) @ D @ sp.diags(c)).tocsr()

    def parts(A):
        return A.indptr, A.indices, A.data

    assert cf._matches(parts(B), parts(D), D.shape, r, c)
    zero = B.tolil()
    zero[0, (set(range(20)) - set(B[0].indices)).pop()] = 0.0
    assert cf._matches(parts(zero.tocsr()), parts(D), D.shape, r, c)
    off = B.copy()
    off.data[5] *= 1.0 + 1e-9
    assert not cf._matches(parts(off), parts(D), D.shape, r, c)
    moved = B.copy()
    moved.indices[0] = (moved.indices[0] + 1) % 20
    assert not cf._matches(parts(moved), parts(D), D.shape, r, c)


@pytest.mark.parametrize("compiled", [False, True] if step_kernels.AVAILABLE else [False])
def test_fold_cut_splits_rows_at_a_column(compiled, monkeypatch):
    """condensed_fold._cut: rows lo..hi split at a column, numpy and compiled alike, equal
    to scipy's slices."""
    from cfcore import condensed_fold as cf

    monkeypatch.setattr(cf, "AVAILABLE", compiled)
    A = sp.random(40, 30, density=0.2, random_state=5, format="csr")
    (lp, li, lv), (rp, ri, rv) = cf._cut(A.indptr, A.indices, A.data, 5, 33, 12)
    left = sp.csr_matrix((lv, li, lp), shape=(28, 12))
    right = sp.csr_matrix((rv, ri, rp), shape=(28, 18))
    assert abs(left - A[5:33, :12]).max() == 0.0 and abs(right - A[5:33, 12:]).max() == 0.0
    assert left.nnz + right.nnz == A[5:33].nnz
