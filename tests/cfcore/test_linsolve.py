"""Every inner solver (SuperLU, CHOLMOD, SA-AMG CG) and the fused step reach the same answer."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import step_kernels
from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import FactorisedSolve, clear_cache
from cfcore.march import GS4Stepper, LinearSystem, integrate
from cfcore.solvers import (
    AMG_RTOL,
    AMGSolve,
    JacobiCGSolve,
    SolverError,
    cholmod_available,
    choose_method,
    effective_dimension,
    is_symmetric,
)
from cfcore.system import Constraint


def laplacian(m: int, dim: int) -> sp.csr_matrix:
    one = sp.diags([2.0 * np.ones(m), -np.ones(m - 1), -np.ones(m - 1)], [0, 1, -1])
    eye = sp.identity(m)
    L = one
    for _ in range(dim - 1):
        L = sp.kron(L, eye) + sp.kron(sp.identity(L.shape[0]), one)
    return sp.csr_matrix(L)


def cattaneo_like(m: int):
    """An SPD T block coupled to a diagonal flux block (the condensable structure)."""
    n_T = m * m
    A_TT = laplacian(m, 2) + sp.identity(n_T)
    G = sp.random(2 * n_T, n_T, 2.0 / n_T, random_state=4)
    A = sp.bmat([[A_TT, G.T], [-G, 5.0 * sp.identity(2 * n_T)]], format="csr")
    return A, np.arange(n_T, 3 * n_T)


METHODS = ["superlu", "amg", "cg"] + (["cholmod"] if cholmod_available() else [])


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_every_solver_reaches_the_same_answer(method, dim):
    m = {1: 400, 2: 40, 3: 12}[dim]
    A = (laplacian(m, dim) + 0.1 * sp.identity(m**dim)).tocsr()
    r = np.random.default_rng(dim).standard_normal(A.shape[0])
    ref = sp.linalg.spsolve(A.tocsc(), r)
    x = FactorisedSolve(A, method=method)(r)
    res = np.linalg.norm(A @ x - r) / np.linalg.norm(r)
    err = np.linalg.norm(x - ref) / np.linalg.norm(ref)
    if method in ("amg", "cg"):  # to the solver tolerance: its residual, error <= cond x
        assert res <= 10 * AMG_RTOL and err < 1e-4, f"{method} {dim}D: res {res:.2e} err {err:.2e}"
    else:
        assert err < 1e-12, f"{method} {dim}D: relative error {err:.2e}"


@pytest.mark.parametrize("method", METHODS)
def test_condensed_solvers_agree(method):
    A, local = cattaneo_like(20)
    r = np.random.default_rng(1).standard_normal(A.shape[0])
    cond = FactorisedSolve(A, local, method=method)
    assert cond.condensed
    res = np.linalg.norm(A @ cond(r) - r) / np.linalg.norm(r)
    assert res < (1e-11 if method not in ("amg", "cg") else 1e-5), f"{method}: residual {res:.2e}"


def test_amg_raises_when_not_converged():
    A = laplacian(60, 2)
    solver = AMGSolve(A, rtol=1e-30)
    with pytest.raises(SolverError, match="relative residual"):
        solver(np.ones(A.shape[0]))


@pytest.mark.parametrize("dim,m", [(1, 3000), (2, 60), (3, 18)])
def test_effective_dimension_from_the_pattern(dim, m):
    assert effective_dimension(laplacian(m, dim)) == dim


def test_cost_model_picks_iterative_for_big_3d_and_direct_for_small():
    assert choose_method(laplacian(30, 1), 100, True) == "superlu"
    big3d = laplacian(60, 3)  # 216k unknowns, 7-point: a factor fills badly
    assert choose_method(big3d, 100, True) == "amg"


def heat_system(m: int = 30):
    """2D heat equation with a lumped mass, one fixed edge and a time-dependent load."""
    n = m * m
    K = laplacian(m, 2) * float(m * m)
    M = sp.identity(n, format="csr")
    x = np.random.default_rng(0).random(n)
    con = Constraint(np.arange(m), lambda t: np.full(m, np.sin(t)),
                     lambda t: np.full(m, np.cos(t)))
    return LinearSystem(M, K, lambda t: x * np.cos(3.0 * t), con)


@pytest.mark.parametrize("method", METHODS)
def test_fused_step_matches_numpy_step(method):
    """The compiled loops (numba) and the numpy step march to the same states."""
    system = heat_system()
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    probe = sp.random(3, system.M.shape[0], 0.05, random_state=2, format="csr")
    runs = []
    for fused in (True, False):
        clear_cache()
        st = GS4Stepper(system, scheme, 1e-3, solver=method)
        if not fused:
            st._fused = False
        runs.append(integrate(system, scheme, 1e-3, 40, np.zeros(system.M.shape[0]),
                              output_steps=[20, 40], probe_matrix=probe, stepper=st))
    a, b = runs
    tol = 1e-12 if method not in ("amg", "cg") else 1e-6
    scale = np.abs(b.states).max()
    assert np.abs(a.states - b.states).max() < tol * scale, method
    assert np.abs(a.probes - b.probes).max() < tol * max(np.abs(b.probes).max(), 1.0)
    if step_kernels.AVAILABLE:
        assert GS4Stepper(system, scheme, 1e-3, solver=method).fused()


def test_cost_model_picks_jacobi_cg_when_strongly_diagonally_dominant():
    A = (sp.identity(60**3) + 0.1 * laplacian(60, 3)).tocsr()  # alpha dt / h^2 = 0.1
    assert choose_method(A, 100, True) == "cg"


def unsorted(A: sp.csr_matrix) -> sp.csr_matrix:
    """A with every row's column indices reversed (the same matrix, unsorted storage)."""
    A = sp.csr_matrix(A)
    ind, dat = A.indices.copy(), A.data.copy()
    for i in range(A.shape[0]):
        lo, hi = A.indptr[i], A.indptr[i + 1]
        ind[lo:hi], dat[lo:hi] = ind[lo:hi][::-1], dat[lo:hi][::-1]
    out = sp.csr_matrix((dat, ind, A.indptr.copy()), shape=A.shape)
    out.has_sorted_indices = False
    return out


@pytest.mark.parametrize("compiled", [True, False])
def test_jacobi_cg_paths_reach_the_answer(compiled):
    """The compiled loop and scipy's cg reach the tolerance from a warm start, and the
    compiled one survives its source matrix being sorted in place afterwards."""
    if compiled and not step_kernels.AVAILABLE:
        pytest.skip("numba absent")
    S = unsorted(sp.identity(900) + 0.2 * laplacian(30, 2))
    solver = JacobiCGSolve(S)
    solver.compiled = compiled
    abs(S)  # scipy sorts S's index arrays (and data) in place here
    rng = np.random.default_rng(3)
    for _ in range(3):
        r = rng.standard_normal(900)
        x = solver(r)
        res = np.linalg.norm(S @ x - r) / np.linalg.norm(r)
        assert res <= 10 * AMG_RTOL, f"compiled={compiled}: residual {res:.2e}"
    assert max(solver.iterations) < 40, solver.iterations


def test_jacobi_cg_raises_when_not_converged():
    A = (sp.identity(900) + 0.2 * laplacian(30, 2)).tocsr()
    with pytest.raises(SolverError, match="relative residual"):
        JacobiCGSolve(A, rtol=1e-30)(np.ones(900))


@pytest.mark.parametrize("case,want", [("symmetric", True), ("perturbed", False),
                                       ("one-sided", False), ("stored-zero", True),
                                       ("unsorted", True)])
def test_is_symmetric(case, want):
    """Values compared to 1e-12 of the largest entry; an absent A_ji counts as 0."""
    S = (laplacian(20, 2) + sp.identity(400)).tocsr()
    if case == "perturbed":
        S = S.copy()
        S.data[S.indptr[7]] *= 1 + 1e-9  # A_(7,6): off the diagonal
    elif case == "one-sided":
        S = (S + sp.csr_matrix(([0.5], ([3], [200])), shape=S.shape)).tocsr()
    elif case == "stored-zero":
        S = (S + sp.csr_matrix(([1e-20], ([3], [200])), shape=S.shape)).tocsr()
    elif case == "unsorted":
        S = unsorted(S)
    assert is_symmetric(S) is want, case
