"""The banded LU and the compiled time loop: same answers and same verdicts as the Python loop."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cfcore import step_kernels
from cfcore.banded import BandedSolve, banded_order
from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import FactorisedSolve, clear_cache
from cfcore.march import DivergenceError, GS4Stepper, LinearSystem, integrate
from cfcore.system import Constraint

needs_numba = pytest.mark.skipif(not step_kernels.AVAILABLE, reason="numba not installed")


def banded_matrix(n: int, kl: int, ku: int, seed: int) -> sp.csr_matrix:
    """A well-conditioned nonsymmetric band matrix (kl, ku) with small diagonal entries:
    rows 2i, 2i+1 of a diagonally dominant band (kl-1, ku-1) swapped, so LU must pivot."""
    rng = np.random.default_rng(seed)
    offsets = list(range(-(kl - 1), ku))
    diags = [0.5 * rng.standard_normal(n - abs(k)) for k in offsets]
    diags[kl - 1] = 4.0 + rng.random(n)
    B = sp.diags(diags, offsets, format="csr")
    swap = np.arange(n).reshape(-1, 2)[:, ::-1].ravel()
    return B[swap].tocsr()


@needs_numba
@pytest.mark.parametrize("kl,ku", [(1, 1), (2, 3), (4, 1), (1, 3)])
def test_banded_lu_matches_superlu(kl, ku):
    A = banded_matrix(200, kl, ku, seed=kl + 10 * ku)
    order = banded_order(A)
    assert order is not None
    b = np.random.default_rng(1).standard_normal(200)
    x = BandedSolve(A, order)(b)
    ref = spla.splu(A.tocsc()).solve(b)
    err = np.abs(x - ref).max() / np.abs(ref).max()
    assert err < 1e-11, f"kl={kl} ku={ku}: relative difference {err:.2e}"
    # backward stable (partial pivoting): residual ~ eps |A| |x| however ill-conditioned A is
    backward = np.abs(A @ x - b).max() / (abs(A).sum(axis=1).max() * np.abs(x).max())
    assert backward < 1e-14, f"kl={kl} ku={ku}: backward error {backward:.2e}"


@needs_numba
def test_wide_band_not_taken():
    n = 30
    A = sp.identity(n * n) + sp.kron(sp.identity(n), sp.diags([1.0, 1.0], [-1, 1], (n, n)))
    A = A + sp.kron(sp.diags([1.0, 1.0], [-1, 1], (n, n)), sp.identity(n))
    assert banded_order(A) is None  # 2D lattice: half-bandwidth 30 after RCM
    assert FactorisedSolve(sp.csr_matrix(A)).method != "banded"


def bar_system(n: int = 120, source=None):
    """1D heat chain, left end held at sin(t), a load f(x) cos(2t) (or `source(t)`)."""
    h = 1.0 / (n - 1)
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    K = sp.csr_matrix(sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1]) / h**2)
    M = sp.diags(np.full(n, h), format="csr")
    x = np.linspace(0.0, 1.0, n)
    con = Constraint(np.array([0]), lambda t: np.array([np.sin(t)]),
                     lambda t: np.array([np.cos(t)]))
    load = source or (lambda t: h * np.exp(-x) * np.cos(2.0 * t))
    return LinearSystem(M, K, load, con), x


def march(system, n_steps, hooks: bool, outputs=(25, 60), growth_limit="auto"):
    """integrate with (hooks: the Python loop) or without a per-step hook (compiled loop)."""
    clear_cache()
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    st = GS4Stepper(system, scheme, 1e-3)
    n = system.M.shape[0]
    probe = sp.random(3, n, 0.1, random_state=4, format="csr")
    probe = (probe + sp.csr_matrix(([1.0], ([0], [0])), shape=(3, n))).tocsr()  # a fixed dof
    calls = []
    tr = integrate(system, scheme, 1e-3, n_steps, np.zeros(n), output_steps=list(outputs),
                   probe_matrix=probe, stepper=st, growth_limit=growth_limit,
                   on_step=(lambda k, s: calls.append(k)) if hooks else None)
    assert len(calls) == (n_steps if hooks else 0)
    return tr, st


@needs_numba
def test_compiled_loop_matches_python_loop():
    system, _ = bar_system()
    compiled, st = march(system, 60, hooks=False)
    assert st.solve.method == "banded"
    python, _ = march(system, 60, hooks=True)
    for name in ("states", "probes", "power", "injected_energy", "times"):
        a, b = getattr(compiled, name), getattr(python, name)
        diff = np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)
        assert diff < 1e-13, f"{name}: relative difference {diff:.2e}"


@needs_numba
@pytest.mark.parametrize("limit", [0.05, "auto"])
def test_compiled_loop_raises_as_python_loop(limit):
    """The same step and message from both loops: a tight fixed bound, a load turning NaN."""
    def source(t):
        return np.full(120, np.nan if t > 0.0305 else 1e-2)

    system, _ = bar_system(source=None if limit != "auto" else source)
    errors = []
    for hooks in (False, True):
        with pytest.raises(DivergenceError) as info:
            march(system, 100, hooks=hooks, growth_limit=limit)
        errors.append(info.value)
    a, b = errors
    assert (a.step, a.field_name, str(a)) == (b.step, b.field_name, str(b)), (str(a), str(b))
    assert a.step == (31 if limit == "auto" else a.step) and a.step < 100
