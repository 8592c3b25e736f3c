"""GS4-2 time marching of M a + C v + K u = F(t), and the explicit variant's critical step.

Each step solves, with the effective matrix factorised once (docs/gs4.md#gs4-2,
docs/performance.md#cost-of-a-step; Zhou & Tamma 2004):

    (L6W1 M + L5W2 dt C + L3W3 dt^2 K) da = (1-W1) F_n + W1 F_{n+1} - M a_n
        - C (v_n + L4W1 dt a_n) - K (u_n + L1W1 dt v_n + L2W2 dt^2 a_n)
    u_{n+1} = u_n + lam1 dt v_n + lam2 dt^2 a_n + lam3 dt^2 da
    v_{n+1} = v_n + lam4 dt a_n + lam5 dt da,    a_{n+1} = a_n + da

starting from the consistent acceleration M a_0 = F_0 - C v_0 - K u_0. The explicit
variant (L3W3 = L5W2 = 0) is stable for dt < Omega_c / omega_max, omega_max^2 the largest
eigenvalue of K phi = omega^2 M phi (`critical_time_step`); `integrate_second` computes
it up front and refuses a larger dt unless forced, and stops at the first non-finite state.
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from cfcore.gs4 import IntegratorError
from cfcore.gs4_second import GS4SecondOrder, critical_omega
from cfcore.march import DivergenceError
from cfcore.system import Load


@dataclass(frozen=True)
class SecondOrderSystem:
    """M a + C v + K u = load(t) with sparse M, C, K (C = None: undamped)."""

    M: sp.spmatrix
    K: sp.spmatrix
    load: Load
    C: sp.spmatrix | None = None

    @property
    def n(self) -> int:
        """Number of unknowns."""
        return self.M.shape[0]

    def damping(self) -> sp.csr_matrix:
        """The damping matrix C as CSR (zeros when undamped)."""
        if self.C is None:
            return sp.csr_matrix(self.M.shape)
        return sp.csr_matrix(self.C)

    @classmethod
    def from_first_order(cls, M: sp.spmatrix, K: sp.spmatrix, load: Load) -> SecondOrderSystem:
        """Adapting formula (thesis Table 4): M u' + K u = F as M a + C v = F, C := K, K := 0."""
        n = M.shape[0]
        return cls(sp.csr_matrix(M), sp.csr_matrix((n, n)), load, C=sp.csr_matrix(K))


@dataclass
class SecondOrderTrajectory:
    """u, v, a at the output steps."""

    times: np.ndarray
    u: np.ndarray
    v: np.ndarray
    a: np.ndarray
    steps: int
    dt: float
    wall_time: float
    setup_time: float = field(default=0.0)


def consistent_acceleration(system: SecondOrderSystem, u0, v0, t0: float = 0.0) -> np.ndarray:
    """a_0 from M a_0 = F_0 - C v_0 - K u_0."""
    M = sp.csc_matrix(system.M)
    rhs = system.load(t0) - system.damping() @ v0 - sp.csr_matrix(system.K) @ u0
    d = M.diagonal()
    if M.nnz == np.count_nonzero(d):  # diagonal (lumped) mass
        return rhs / d
    return spla.splu(M).solve(rhs)


class GS4SecondStepper:
    """The factorised GS4-2 step of one (system, scheme, dt)."""

    def __init__(self, system: SecondOrderSystem, scheme: GS4SecondOrder, dt: float):
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt}")
        t0 = _time.perf_counter()
        self.system, self.s, self.dt = system, scheme, float(dt)
        self.M = sp.csr_matrix(system.M)
        self.C = system.damping()
        self.K = sp.csr_matrix(system.K)
        s, h = scheme, self.dt
        A = s.L6W1 * self.M + (s.L5W2 * h) * self.C + (s.L3W3 * h * h) * self.K
        self.lu = spla.splu(sp.csc_matrix(A))
        self.setup_time = _time.perf_counter() - t0

    def step(self, u, v, a, F_n, F_new):
        """One GS4-2 step; returns (u_{n+1}, v_{n+1}, a_{n+1})."""
        s, h = self.s, self.dt
        rhs = (1.0 - s.W1) * F_n + s.W1 * F_new - self.M @ a
        rhs -= self.C @ (v + (s.L4W1 * h) * a)
        rhs -= self.K @ (u + (s.L1W1 * h) * v + (s.L2W2 * h * h) * a)
        da = self.lu.solve(rhs)
        u_new = u + (s.lam1 * h) * v + (s.lam2 * h * h) * a + (s.lam3 * h * h) * da
        v_new = v + (s.lam4 * h) * a + (s.lam5 * h) * da
        return u_new, v_new, a + da


def integrate_second(
    system: SecondOrderSystem,
    scheme: GS4SecondOrder,
    dt: float,
    steps: int,
    u0: np.ndarray,
    v0: np.ndarray | None = None,
    a0: np.ndarray | None = None,
    output_steps: Sequence[int] | None = None,
    t0: float = 0.0,
    force: bool = False,
) -> SecondOrderTrajectory:
    """March `steps` GS4-2 steps from (u0, v0) at t0 (a0 consistent unless given).

    An explicit scheme above its critical step is refused (IntegratorError) unless `force`.
    """
    dt_crit = check_explicit_step(system, scheme, dt, force)
    stepper = GS4SecondStepper(system, scheme, dt)
    wall0 = _time.perf_counter()
    u = np.array(u0, dtype=float, copy=True)
    v = np.zeros_like(u) if v0 is None else np.array(v0, dtype=float, copy=True)
    a = consistent_acceleration(system, u, v, t0) if a0 is None else np.array(a0, dtype=float)
    keep = set(range(steps + 1)) if output_steps is None else {int(k) for k in output_steps}
    if keep and max(keep) > steps:
        raise ValueError(f"output step {max(keep)} beyond the last step {steps}")
    out_t, out_u, out_v, out_a = [], [], [], []

    def record(k: int) -> None:
        if k in keep:
            out_t.append(t0 + k * dt)
            out_u.append(u.copy())
            out_v.append(v.copy())
            out_a.append(a.copy())

    record(0)
    F = system.load(t0)
    for k in range(1, steps + 1):
        F_new = system.load(t0 + k * dt)
        u, v, a = stepper.step(u, v, a, F, F_new)
        F = F_new
        if not (np.isfinite(u).all() and np.isfinite(a).all()):
            cause = "became NaN/Inf"
            if dt > dt_crit:
                cause += (f"; explicit scheme forced above its critical step: dt = {dt:.3g} > "
                          f"dt_crit = {dt_crit:.3g}")
            raise DivergenceError(k, t0 + k * dt, "u", cause)
        record(k)
    n = len(u)
    return SecondOrderTrajectory(
        times=np.array(out_t), u=np.array(out_u).reshape(-1, n),
        v=np.array(out_v).reshape(-1, n), a=np.array(out_a).reshape(-1, n),
        steps=steps, dt=float(dt), wall_time=_time.perf_counter() - wall0 + stepper.setup_time,
        setup_time=stepper.setup_time,
    )


def largest_frequency(M: sp.spmatrix, K: sp.spmatrix) -> float:
    """omega_max = sqrt of the largest eigenvalue of K phi = omega^2 M phi (M SPD)."""
    M, K = sp.csr_matrix(M), sp.csr_matrix(K)
    n = M.shape[0]
    if n <= 2:  # ARPACK needs k < n; a 1x1 or 2x2 pencil is solved directly
        lam = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)
    else:
        lam = spla.eigsh(K, k=1, M=M, which="LA", return_eigenvectors=False, tol=1e-12)
    return math.sqrt(max(float(np.max(lam)), 0.0))


def critical_time_step(scheme: GS4SecondOrder, M: sp.spmatrix, K: sp.spmatrix) -> float:
    """dt_crit = Omega_c / omega_max of the (explicit) scheme on (M, K), inf if unconditional."""
    omega_c = critical_omega(scheme)
    if math.isinf(omega_c):
        return math.inf
    w = largest_frequency(M, K)
    return math.inf if w == 0.0 else omega_c / w


def check_explicit_step(system: SecondOrderSystem, scheme: GS4SecondOrder, dt: float,
                        force: bool = False) -> float:
    """dt_crit of an explicit scheme on (M, K) (inf if implicit or K = 0); raise
    IntegratorError when dt > dt_crit unless forced. Undamped estimate: C is not included."""
    if not scheme.is_explicit or sp.csr_matrix(system.K).count_nonzero() == 0:
        return math.inf
    dt_crit = critical_time_step(scheme, system.M, system.K)
    if dt > dt_crit and not force:
        raise IntegratorError(
            f"explicit {scheme.name or 'GS4-2'}: dt = {dt:.6g} exceeds the critical step "
            f"dt_crit = {dt_crit:.6g} (Omega_c = {critical_omega(scheme):.4g} / omega_max); "
            "use dt <= dt_crit, an implicit scheme, or force=True")
    return dt_crit
