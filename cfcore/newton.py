"""The nonlinear GS4-1 step: modified Newton on the GS4 residual (docs/gs4.md#nonlinear-step).

For C(T) T' + N(T) = F(t), N(T) = K(T) T + r(T) (`cfcore.nonlinear`), a step solves for dv
(thesis eqs. (22)-(26) with the state terms weighted like the load)

    G(dv) = C(u_W) v_W + (1 - W1) N(u_n) + W1 N(u_{n+1}) - (1 - W1) F_n - W1 F_{n+1} = 0
    u_{n+1} = u_n + lam4 dt v_n + lam5 dt dv,   v_W = v_n + L6W1 dv,
    u_W = (1 - W1) u_n + W1 u_{n+1}   (= u_n + L4W1 dt v_n + L5W2 dt dv, the linear GS4 point)

which is the linear GS4-1 step when C, N are linear. Iteration: dv <- dv - A^-1 G(dv) with
A = L6W1 C + L5W2 dt (K + diag r') at the state of the last factorisation (the derivative
of C and K in T is left out: modified Newton). The factor is reused across iterations and
steps while the updates contract by at least `CONTRACTION` per iteration (and for at most
8 iterations); otherwise it is rebuilt at the current iterate, once per step, and updates
that then grow fail the step. Converged when, in every field (T, and qC for Cattaneo and
Jeffreys: the fields have different units, so each is judged on its own), the update is
below `RTOL` times the step's change of that field (plus `ATOL` times its max |u|): the
tolerance follows the step. Non-convergence is a one-line `NewtonError`. With
1^T K(T) T = 0 (conservative conduction) and constant C, 1^T of G is the GS4 recursion of
E' = P with
P_n = 1^T F_n - 1^T r(u_n), so stored - injected closes to the Newton tolerance.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cfcore.divergence import NewtonError
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import Trajectory, injected_energy
from cfcore.nonlinear import NonlinearSystem
from cfcore.properties import PropertyRangeError

RTOL = 1e-9  # update / step change: far below GS4's O(dt^3) local error
ATOL = 1e-11  # times max |u|: the round-off floor (1e-13 stalled at 2e-13 K, measured)
CONTRACTION = 0.5  # slower than this: rebuild the factor
MAX_ITERATIONS = 30


@dataclass
class NonlinearTrajectory(Trajectory):
    """A `Trajectory` plus the radiated power per step and the Newton counts."""

    radiated: np.ndarray | None = None
    iterations: int = 0
    max_iterations: int = 0
    factorisations: int = 0


class NewtonStepper:
    """GS4-1 steps of one nonlinear system at one dt (module docstring)."""

    def __init__(self, system: NonlinearSystem, scheme: GS4FirstOrder, dt: float):
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        self.system, self.s, self.dt = system, scheme, float(dt)
        con = system.constraint
        self.c = np.asarray(con.dofs, dtype=np.int64)
        mask = np.ones(system.n, dtype=bool)
        mask[self.c] = False
        self.f = np.flatnonzero(mask)
        self.blocks = _blocks(system, self.f)
        self.solve = None
        self.iterations = self.max_iterations = self.factorisations = 0

    def factorise(self, u_W: np.ndarray, u_new: np.ndarray) -> None:
        """A = L6W1 C(u_W) + L5W2 dt (K(u_new) + diag r'(u_new)) on the free dofs."""
        s, sysm, f = self.s, self.system, self.f
        K = sp.csr_matrix(sysm.conduction(u_new))
        if sysm.radiation is not None:
            rad = sysm.radiation
            K = K + sp.csr_matrix((rad.tangent(u_new), (rad.nodes, rad.nodes)), shape=K.shape)
        A = s.L6W1 * sp.csr_matrix(sysm.capacity(u_W)) + (s.L5W2 * self.dt) * K
        self.solve = spla.factorized(sp.csc_matrix(A[f][:, f]))
        self.factorisations += 1

    def initial_rate(self, u: np.ndarray, t: float) -> np.ndarray:
        """v0 from C(u0) v0 = F(t0) - N(u0) on the free rows, v0 = g'(t0) on the fixed."""
        sysm, f, c = self.system, self.f, self.c
        v = np.zeros(sysm.n)
        v[c] = sysm.constraint.rate(t)
        C = sp.csr_matrix(sysm.capacity(u))
        rhs = (sysm.load(t) - sysm.residual_terms(u) - C @ v)[f]
        v[f] = spla.spsolve(sp.csc_matrix(C[f][:, f]), rhs)
        return v

    def step(self, k: int, t: float, u: np.ndarray, v: np.ndarray, N_n: np.ndarray,
             F_n: np.ndarray, guess: np.ndarray) -> tuple[np.ndarray, ...]:
        """(u_{n+1}, v_{n+1}, N(u_{n+1}), F_{n+1}, dv) of the step from t to t + dt."""
        with evaluable(k, t + self.dt):
            return self._iterate(k, t, u, v, N_n, F_n, guess)

    def _iterate(self, k: int, t: float, u: np.ndarray, v: np.ndarray, N_n: np.ndarray,
                 F_n: np.ndarray, guess: np.ndarray) -> tuple[np.ndarray, ...]:
        s, dt, sysm, f, c = self.s, self.dt, self.system, self.f, self.c
        t1 = t + dt
        con = sysm.constraint
        F_1 = sysm.load(t1)
        F_W = (1.0 - s.W1) * F_n + s.W1 * F_1
        dv = guess.copy()
        dv[c] = con.rate(t1) - v[c]
        g1 = con.values(t1)
        base = u + (s.lam4 * dt) * v
        previous, rebuilt, it = np.inf, False, 0
        while True:
            u1 = base + (s.lam5 * dt) * dv
            u1[c] = g1
            u_W = (1.0 - s.W1) * u + s.W1 * u1
            N_1 = sysm.residual_terms(u1)
            G = sp.csr_matrix(sysm.capacity(u_W)) @ (v + s.L6W1 * dv) \
                + (1.0 - s.W1) * N_n + s.W1 * N_1 - F_W
            if self.solve is None:
                self.factorise(u_W, u1)
            assert self.solve is not None  # factorise sets it
            delta = self.solve(G[f])
            dv[f] -= delta
            it += 1
            u1 = base + (s.lam5 * dt) * dv  # the updated iterate: its change sets the tolerance
            u1[c] = g1
            ratio, size, tol, unit = _measure(self.blocks, s.lam5 * dt * delta, u1, u)
            if not np.isfinite(size):
                self._fail(k, t1, size, tol, unit, it, "the update became NaN/Inf")
            if ratio <= 1.0:
                break
            if rebuilt and ratio > previous:
                self._fail(k, t1, size, tol, unit, it, "the updates grew with a fresh tangent")
            if it >= MAX_ITERATIONS:
                self._fail(k, t1, size, tol, unit, it, "too many iterations")
            if not rebuilt and (ratio > CONTRACTION * previous or it >= 8):
                self.factorise((1.0 - s.W1) * u + s.W1 * u1, u1)  # at the current iterate
                rebuilt = True
            previous = ratio
        u1 = base + (s.lam5 * dt) * dv
        u1[c] = g1
        self.iterations += it
        self.max_iterations = max(self.max_iterations, it)
        return u1, v + dv, sysm.residual_terms(u1), F_1, dv

    @staticmethod
    def _fail(k: int, t: float, size: float, tol: float, unit: str, it: int, why: str):
        raise NewtonError(f"Newton step {k} (t = {t:.6g}) did not converge: {why} (update "
                          f"{size:.3g} {unit} > tolerance {tol:.3g} after {it} iterations); "
                          "reduce dt")


@contextmanager
def evaluable(k: int, t: float) -> Iterator[None]:
    """A property expression failing at the temperatures a step reaches (log or sqrt of a
    negative, overflow: `cfcore.properties` raises FloatingPointError; a value <= 0:
    `PropertyRangeError`) as a one-line `NewtonError` instead of a traceback or a silent run
    (the scene check sees only the initial state)."""
    try:
        yield
    except (FloatingPointError, ZeroDivisionError, OverflowError, PropertyRangeError) as err:
        raise NewtonError(f"Newton step {k} (t = {t:.6g}): a T-dependent property cannot be "
                          f"evaluated at the temperatures of the step ({err}); check its "
                          "expression or table over the range the run reaches, or reduce "
                          "dt") from None


def _blocks(system, f: np.ndarray) -> list[tuple[slice, np.ndarray, str]]:
    """Per field: (its slice of u, its positions among the free dofs f, its unit)."""
    n_T = system.n_T
    out = [(slice(0, n_T), np.flatnonzero(f < n_T), "K")]
    if system.n - n_T:
        out.append((slice(n_T, system.n), np.flatnonzero(f >= n_T), "W/m^2 (qC)"))
    return out


def _measure(blocks, update: np.ndarray, u1: np.ndarray, u: np.ndarray):
    """(max over fields of update / tolerance, and that field's update, tolerance, unit);
    tolerance = RTOL max |u1 - u| + ATOL max |u1| on the field."""
    worst = (-1.0, 0.0, 0.0, "K")
    for sl, pos, unit in blocks:
        size = float(np.max(np.abs(update[pos]), initial=0.0))
        change = float(np.max(np.abs(u1[sl] - u[sl]), initial=0.0))
        tol = RTOL * change + ATOL * max(float(np.max(np.abs(u1[sl]), initial=0.0)), 1e-300)
        ratio = size / tol if np.isfinite(size) else np.inf
        if not ratio <= worst[0] or not np.isfinite(size):
            worst = (ratio, size, tol, unit)
    return worst


def integrate_nonlinear(
    system: NonlinearSystem, scheme: GS4FirstOrder, dt: float, steps: int, u0: np.ndarray,
    output_steps: Sequence[int] | None = None, start: str = "consistent",
    probe_matrix: sp.spmatrix | None = None, on_step: Callable[[int, int], None] | None = None,
    t0: float = 0.0, observe: Callable[[int, float, np.ndarray], None] | None = None,
) -> NonlinearTrajectory:
    """March `steps` nonlinear GS4-1 steps (the arguments of `cfcore.march.integrate` that a
    Newton step reads; a linear stepper or growth limit is refused, not silently dropped)."""
    wall0 = _time.perf_counter()
    st = NewtonStepper(system, scheme, dt)
    keep = set(range(steps + 1)) if output_steps is None else {int(k) for k in output_steps}
    u = np.zeros(system.n)
    u[: len(u0)] = u0  # a temperature-only u0 starts qC at 0 (as `cfcore.march`)
    con = system.constraint
    u[st.c] = con.values(t0)
    if start == "consistent":
        with evaluable(0, t0):
            v = st.initial_rate(u, t0)
    else:
        v = np.zeros(system.n)
        v[st.c] = con.rate(t0)
    P = None if probe_matrix is None or probe_matrix.shape[0] == 0 else sp.csr_matrix(
        probe_matrix)
    probes = np.zeros((steps + 1, 0 if P is None else P.shape[0]))
    power, radiated = np.zeros(steps + 1), np.zeros(steps + 1)
    out_t, out_u = [], []
    F = system.load(t0)
    N = system.residual_terms(u)
    dv = np.zeros(system.n)
    for k in range(steps + 1):
        t = t0 + k * dt
        if k:
            u, v, N, F, dv = st.step(k, t - dt, u, v, N, F, dv)
        radiated[k] = system.radiated_power(u)
        power[k] = system.power_of_load(F, t) - radiated[k]
        if P is not None:
            probes[k] = P @ u[: P.shape[1]]
        if k in keep:
            out_t.append(t)
            out_u.append(u.copy())
        if observe is not None:
            observe(k, t, u)
        if on_step is not None and k:
            on_step(k, steps)
    wall = _time.perf_counter() - wall0
    return NonlinearTrajectory(
        times=np.array(out_t), states=np.array(out_u).reshape(len(out_u), system.n),
        probe_times=t0 + dt * np.arange(steps + 1), probes=probes, power=power,
        injected_energy=injected_energy(power, scheme, dt), steps=steps, dt=float(dt),
        wall_time=wall, setup_time=0.0, condensed=False, unknowns=system.n,
        radiated=radiated, iterations=st.iterations, max_iterations=st.max_iterations,
        factorisations=st.factorisations)


def solve_steady_nonlinear(system: NonlinearSystem, u0: np.ndarray, t: float = 0.0,
                           rtol: float = 1e-12) -> np.ndarray:
    """N(T) = F(t) with T = g(t) on the fixed dofs: Newton with the frozen-property tangent
    K(T) + diag r'(T), rebuilt every iteration (converges linearly at the rate of the
    neglected K'(T) T term; 50 iterations at most, then a one-line `NewtonError`)."""
    con = system.constraint
    c = np.asarray(con.dofs, dtype=np.int64)
    f = np.setdiff1d(np.arange(system.n), c)
    blocks = _blocks(system, f)
    u = np.zeros(system.n)
    u[: len(u0)] = u0
    u[c] = con.values(t)
    F = system.load(t)
    with evaluable(0, t):
        return _steady_iterations(system, u, F, f, blocks, rtol)


def _steady_iterations(system: NonlinearSystem, u: np.ndarray, F: np.ndarray, f: np.ndarray,
                       blocks, rtol: float) -> np.ndarray:
    """The iterations of `solve_steady_nonlinear` (a one-line `NewtonError` after 50)."""
    size = np.inf
    for _ in range(50):
        K = sp.csr_matrix(system.conduction(u))
        if system.radiation is not None:
            rad = system.radiation
            K = K + sp.csr_matrix((rad.tangent(u), (rad.nodes, rad.nodes)), shape=K.shape)
        G = (system.residual_terms(u) - F)[f]
        delta = spla.spsolve(sp.csc_matrix(K[f][:, f]), G)
        u[f] -= delta
        size = float(np.max(np.abs(delta), initial=0.0))
        if all(np.max(np.abs(delta[pos]), initial=0.0) <= rtol * max(
                float(np.max(np.abs(u[sl]), initial=0.0)), 1e-300) for sl, pos, _ in blocks):
            return u  # every field (T, qC) to rtol of its own size
        if not np.isfinite(size):
            break
    raise NewtonError(f"steady Newton did not converge: update {size:.3g} after 50 "
                      "iterations (T-dependent data too steep for the frozen tangent)")
