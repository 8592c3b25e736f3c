"""The GS4-1 stepper: constraints, algebraic rows, condensation, energy recursion."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import FactorisedSolve, block_diagonal_inverse
from cfcore.march import DivergenceError, LinearSystem, injected_energy, integrate, solve_steady
from cfcore.system import Constraint

GRID = [(1.0, 1.0), (0.0, 0.0), (0.5, 0.5), (0.8, 0.3), (1.0, 0.0)]


def dae_system():
    """u' + u - w = 0, 0 = w - sin t (index-1): u = (sin t - cos t)/2 + 3/2 e^-t for u0 = 1."""
    M = sp.csr_matrix(np.array([[1.0, 0.0], [0.0, 0.0]]))
    K = sp.csr_matrix(np.array([[1.0, -1.0], [0.0, 1.0]]))
    return LinearSystem(M, K, lambda t: np.array([0.0, np.sin(t)]))


def dae_exact(t):
    return 0.5 * (np.sin(t) - np.cos(t)) + 1.5 * np.exp(-t)


@pytest.mark.parametrize("rho_inf,rho_s", GRID)
def test_algebraic_row_second_order(rho_inf, rho_s):
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_s)
    ns = np.array([20, 40, 80, 160])
    errs = []
    for n in ns:
        tr = integrate(dae_system(), scheme, 2.0 / n, n, np.array([1.0, 0.0]), output_steps=[n])
        errs.append(abs(tr.states[-1, 0] - dae_exact(2.0)))
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert abs(slope - 2.0) < 0.1, f"observed order {slope:.3f} with errors {errs}"


@pytest.mark.parametrize("rho_inf", [1.0, 0.5, 0.0])
def test_algebraic_error_not_propagated(rho_inf):
    """An inconsistent algebraic start w0 = 5 is gone after one step (no -rho_inf^n ringing)."""
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_inf)
    dt = 0.01
    tr = integrate(dae_system(), scheme, dt, 50, np.array([1.0, 5.0]))
    w_err = np.abs(tr.states[1:, 1] - np.sin(tr.times[1:]))
    assert w_err.max() < 1e-13, f"algebraic residual {w_err.max():.2e}"


def heat_chain(n=30, kappa=1.0):
    """Three-point heat equation on [0, 1] (interior dofs + both ends as unknowns)."""
    h = 1.0 / (n - 1)
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    K = kappa / h**2 * sp.diags([main, -np.ones(n - 1), -np.ones(n - 1)], [0, 1, -1])
    return sp.identity(n, format="csr"), sp.csr_matrix(K), np.linspace(0.0, 1.0, n)


@pytest.mark.parametrize("rho_inf,rho_s", GRID)
def test_time_dependent_dirichlet_exact(rho_inf, rho_s):
    """u = x t + t^2/2 ... solves u_t = u_xx with u(0) = g0(t), u(1) = g1(t) if linear in x.

    u(x, t) = a(t) + b(t) x with a' = 0, b' = 0 is trivial; use u = t + x^2/2 (u_t = 1 =
    u_xx): the three-point stencil is exact for it and GS4 integrates linear-in-t exactly.
    """
    M, K, x = heat_chain()
    exact = lambda t: t + 0.5 * x**2  # noqa: E731
    con = Constraint(np.array([0, len(x) - 1]), lambda t: exact(t)[[0, -1]],
                     lambda t: np.ones(2))
    system = LinearSystem(M, K, lambda t: np.zeros(len(x)), con)
    # interior rows: u_t - u_xx = 0 holds with this K since u_xx = 1 = u_t
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_s)
    tr = integrate(system, scheme, 0.01, 40, exact(0.0))
    err = np.abs(tr.states[-1] - exact(0.4)).max()
    assert err < 1e-10, f"max error {err:.2e}"


def test_condensed_solve_matches_full():
    rng = np.random.default_rng(3)
    n_T, n_q = 40, 60
    A_TT = sp.random(n_T, n_T, 0.2, random_state=1) + 8 * sp.identity(n_T)
    A_Tq = sp.random(n_T, n_q, 0.1, random_state=2)
    A_qT = sp.random(n_q, n_T, 0.1, random_state=3)
    blocks = [rng.random((3, 3)) + 4 * np.eye(3) for _ in range(n_q // 3)]
    A = sp.bmat([[A_TT, A_Tq], [A_qT, sp.block_diag(blocks)]], format="csr")
    r = rng.random(n_T + n_q)
    cond = FactorisedSolve(A, np.arange(n_T, n_T + n_q))
    full = FactorisedSolve(A)
    assert cond.condensed and not full.condensed
    assert np.abs(cond(r) - full(r)).max() < 1e-12
    assert np.abs(A @ cond(r) - r).max() < 1e-12


def test_block_inverse_refuses_wide_blocks():
    A = sp.diags([np.full(100, 4.0), np.ones(99), np.ones(99)], [0, 1, -1], format="csr")
    assert block_diagonal_inverse(A) is None


@pytest.mark.parametrize("rho_inf,rho_s", GRID)
def test_injected_energy_recursion(rho_inf, rho_s):
    """Constant power: I_n = P t_n exactly; P = 1 + t: I -> t + t^2/2 at second order."""
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_s)
    t = 0.05 * np.arange(41)
    assert np.abs(injected_energy(np.full(41, 2.5), scheme, 0.05) - 2.5 * t).max() < 1e-13
    ns = np.array([10, 20, 40, 80])
    errs = []
    for n in ns:
        t = np.arange(n + 1) / n
        errs.append(np.abs(injected_energy(1.0 + t, scheme, 1.0 / n) - (t + 0.5 * t**2)).max())
    if max(errs) < 1e-13:  # Crank-Nicolson integrates a linear power exactly
        return
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    assert abs(slope - 2.0) < 0.05, f"observed order {slope:.3f}"


def test_consistent_start_vs_zero_start():
    """Step temperature on a stiff heat chain, Gear: v0 = 0 (thesis, erratum E4) costs
    accuracy, the consistent start does not (measured 3.5e-4 vs 6.3e-3 here)."""
    M, K, x = heat_chain(41)
    con = Constraint.constant(np.array([0]), np.array([1.0]))
    system = LinearSystem(M, K, lambda t: np.zeros(len(x)), con)
    gear = GS4FirstOrder.from_spectral_radii(0.0, 0.0)
    ref = integrate(system, gear, 1e-5, 10000, np.zeros(len(x)), output_steps=[10000])
    errs = {}
    for start in ("consistent", "zero"):
        tr = integrate(system, gear, 0.005, 20, np.zeros(len(x)), output_steps=[20],
                       start=start)
        errs[start] = np.abs(tr.states[-1] - ref.states[-1]).max()
    assert errs["consistent"] < 1e-3, errs
    assert errs["zero"] > 10 * errs["consistent"], errs


def test_divergence_detected():
    system = LinearSystem(sp.csr_matrix([[1.0]]), sp.csr_matrix([[-50.0]]),
                          lambda t: np.zeros(1))
    scheme = GS4FirstOrder.from_spectral_radii(1.0, 1.0)
    with pytest.raises(DivergenceError, match="growth bound"):
        integrate(system, scheme, 0.1, 100, np.ones(1), growth_limit=1e6)


def test_steady_solve_with_constraint():
    M, K, x = heat_chain()
    con = Constraint.constant(np.array([0, len(x) - 1]), np.array([1.0, 3.0]))
    u = solve_steady(LinearSystem(M, K, lambda t: np.zeros(len(x)), con))
    assert np.abs(u - (1.0 + 2.0 * x)).max() < 1e-12


@pytest.mark.parametrize("rho_inf", [1.0, 0.0])
def test_consistent_start_solves_algebraic_unknowns(rho_inf):
    """An inconsistent algebraic start (w0 = 5, not sin 0 = 0) is projected before v0 is
    computed, so the differential unknown's whole trajectory is the consistent one."""
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_inf)
    good = integrate(dae_system(), scheme, 0.05, 40, np.array([1.0, 0.0]))
    bad = integrate(dae_system(), scheme, 0.05, 40, np.array([1.0, 5.0]))
    assert np.abs(good.states[:, 0] - bad.states[:, 0]).max() < 1e-14


def test_observe_sees_every_step_with_constraints():
    """observe(k, t, u) runs at k = 0..steps with the constrained values imposed, and the
    states it sees at the output steps are the ones kept."""
    M, K, x = heat_chain()
    exact = lambda t: t + 0.5 * x**2  # noqa: E731
    con = Constraint(np.array([0, len(x) - 1]), lambda t: exact(t)[[0, -1]],
                     lambda t: np.ones(2))
    system = LinearSystem(M, K, lambda t: np.zeros(len(x)), con)
    seen = {}
    tr = integrate(system, GS4FirstOrder.from_spectral_radii(0.5, 0.5), 0.01, 40, exact(0.0),
                   output_steps=[0, 17, 40],
                   observe=lambda k, t, u: seen.setdefault(k, (t, u.copy())))
    assert sorted(seen) == list(range(41))
    assert all(abs(t - 0.01 * k) < 1e-15 for k, (t, _) in seen.items())
    assert max(abs(u[-1] - exact(t)[-1]) for t, u in seen.values()) < 1e-14
    for t, u in zip(tr.times, tr.states):
        assert np.array_equal(seen[round(t / 0.01)][1], u)


def test_free_mass_block_of_a_mass_with_diagonal_columns_but_not_diagonal():
    """M stores entry k in column k for every k, yet row 1 holds (1, 1), (1, 2) and row 2
    (an unknown without mass) none: the stepper's free block must be M[f][:, f] (taken as a
    lumped diagonal, M[1, 2] = 0.5 landed on (2, 2): max difference 0.5, measured)."""
    from cfcore import csr
    from cfcore.march import GS4Stepper

    M = csr.wrap(np.array([1.0, 2.0, 0.5, 4.0]), np.arange(4), np.array([0, 1, 3, 3, 4]),
                 (4, 4))
    K = sp.csr_matrix(np.array([[2.0, -1.0, 0.0, -1.0], [-1.0, 2.0, -1.0, 0.0],
                                [0.0, -1.0, 3.0, 0.0], [-1.0, 0.0, 0.0, 2.0]]))
    system = LinearSystem(M, K, lambda t: np.array([0.0, 1.0, 0.0, 0.0]),
                          constraint=Constraint(np.array([3]), lambda t: np.array([1.0])))
    st = GS4Stepper(system, GS4FirstOrder.from_spectral_radii(0.5, 0.5), 0.01,
                    solver="superlu")
    want = M.toarray()[np.ix_(st.f, st.f)]
    d = np.abs(st.M_ff.toarray() - want).max()
    assert d == 0.0, f"free mass block off by {d}:\n{st.M_ff.toarray()}\nvs\n{want}"
    assert st.M_diag is None
