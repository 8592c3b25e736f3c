"""The C/F two-field block system M u' + K u = F built from a discretisation's operators.

A discretisation (MPS particles, FEM mesh) supplies only matrices (docs/model.md#two-field-system,
docs/performance.md#condensation):

    mass_T  (nT x nT)  temperature weights: particle volumes or the P1 mass matrix
    mass_q  (nq x nq)  flux-space weights: particle volumes per component, pair or element weights
    grad    (nq x nT)  gradient from the temperature space to the flux space
    div     (nT x nq)  integrated divergence, so the energy row reads rho c mass_T T' + div q = S

and the builder returns, for u = [T, qC] (thesis eqs. (80)-(87), errata E1, E2 fixed):

    rho c mass_T T'                - F_T k L T     + div qC = S           (energy row, S only)
    tau mass_q qC' + (1 - F_T) k mass_q grad T    + mass_q qC = 0          (Cattaneo row)

with qF = -F_T k grad T eliminated, so L = div @ grad unless the discretisation gives a
compact `laplacian` (the pairwise formulation does). qC is dropped when F_T = 1 or tau = 0
(then the model is Fourier with the full k). In the source frame (velocity v) the
discretisation passes the integrated advection matrices (w, v . grad T) and (p, v . grad q);
the builder adds -rho c advect_T and -tau advect_q (d/dt|frame - v . grad).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore import csr
from cfcore.load_batch import batchable, stack
from cfcore.material import Material

Load = Callable[[float], np.ndarray]


def _zero_rates(values: Load) -> Load:
    """Rate of a constraint by a central difference of its values (exact for linear g)."""

    def rates(t: float) -> np.ndarray:
        h = 1e-7 * max(1.0, abs(t))
        return (values(t + h) - values(t - h)) / (2.0 * h)

    return rates


def _rows(vals: np.ndarray) -> Callable[[np.ndarray], np.ndarray]:
    """times -> the constant `vals` in every row."""
    return lambda times: np.repeat(vals[None, :], len(times), axis=0)  # a fresh array


def _joined(fa: Callable[[np.ndarray], np.ndarray] | None,
            fb: Callable[[np.ndarray], np.ndarray] | None):
    """times -> [fa(times), fb(times)] side by side; None unless both batch."""
    if fa is None or fb is None:
        return None
    return lambda times: np.hstack([fa(times), fb(times)])


def _at(fn: Callable[[float], float], times: np.ndarray) -> np.ndarray:
    """A scalar time function at each of the times."""
    return np.array([fn(float(t)) for t in times], dtype=float)


@dataclass(frozen=True)
class Constraint:
    """Essential values u[dofs] = values(t), rates d/dt values(t) (finite differences if None)."""

    dofs: np.ndarray
    values: Load
    rates: Load | None = None
    # the same at many times, (m,) -> (m, n_dofs), where known (`cfcore.load_batch`)
    batch_values: Callable[[np.ndarray], np.ndarray] | None = None
    batch_rates: Callable[[np.ndarray], np.ndarray] | None = None

    @classmethod
    def none(cls) -> Constraint:
        """No constraint (no dofs)."""
        return cls(np.zeros(0, dtype=np.int64), lambda t: np.zeros(0), lambda t: np.zeros(0),
                   _rows(np.zeros(0)), _rows(np.zeros(0)))

    @classmethod
    def constant(cls, dofs: np.ndarray, values: np.ndarray | float) -> Constraint:
        """Values fixed in time over `dofs` (zero rates)."""
        dofs = np.asarray(dofs, dtype=np.int64)
        vals = np.asarray(values, dtype=float)  # broadcast only when it must (5 us)
        vals = vals.copy() if vals.shape == dofs.shape else np.broadcast_to(
            vals, dofs.shape).copy()
        zeros = np.zeros_like(vals)
        return cls(dofs, lambda t: vals, lambda t: zeros, _rows(vals), _rows(zeros))

    @classmethod
    def timed(cls, dofs: np.ndarray, base: np.ndarray, terms) -> Constraint:
        """values(t) = base + sum_j f_j(t) w_j, rates sum_j f_j'(t) w_j, for terms (f_j, w_j)
        of time functions (`cfcore.timefunc.TimeFunction`) and weights over the dofs."""
        if not terms:
            return cls.constant(dofs, base)
        dofs = np.asarray(dofs, dtype=np.int64)
        base = np.asarray(base, dtype=float).copy()

        def values(times: np.ndarray) -> np.ndarray:  # the per-t sums in the same order
            return base + sum(_at(f.at, times)[:, None] * w for f, w in terms)

        def rates(times: np.ndarray) -> np.ndarray:
            return sum(_at(f.rate, times)[:, None] * w for f, w in terms) + np.zeros_like(base)

        return cls(dofs, lambda t: base + sum(f.at(t) * w for f, w in terms),
                   lambda t: sum(f.rate(t) * w for f, w in terms) + np.zeros_like(base),
                   values, rates)

    def rate(self, t: float) -> np.ndarray:
        """The rates d/dt values(t) (central differences when none were given)."""
        return (self.rates or _zero_rates(self.values))(t)

    def shifted(self, offset: int) -> Constraint:
        """The same constraint on dofs numbered from `offset` in a larger vector."""
        return Constraint(self.dofs + offset, self.values, self.rates, self.batch_values,
                          self.batch_rates)

    @staticmethod
    def join(a: Constraint, b: Constraint) -> Constraint:
        """Union of two constraints on disjoint dofs."""
        if len(b.dofs) == 0:
            return a
        if len(a.dofs) == 0:
            return b
        return Constraint(
            np.concatenate([a.dofs, b.dofs]),
            lambda t: np.concatenate([a.values(t), b.values(t)]),
            lambda t: np.concatenate([a.rate(t), b.rate(t)]),
            _joined(a.batch_values, b.batch_values), _joined(a.batch_rates, b.batch_rates),
        )


@dataclass(frozen=True)
class Operators:
    """What a discretisation hands to `build_cf_system` (all sparse, see module docstring)."""

    mass_T: sp.spmatrix
    mass_q: sp.spmatrix
    grad: sp.spmatrix
    div: sp.spmatrix
    load_T: Load
    laplacian: sp.spmatrix | None = None
    robin: sp.spmatrix | None = None
    advect_T: sp.spmatrix | None = None
    advect_q: sp.spmatrix | None = None
    load_q: Load | None = None
    constraint_T: Constraint = field(default_factory=Constraint.none)
    constraint_q: Constraint = field(default_factory=Constraint.none)
    flux_dim: int = 1
    # heat input beyond sum(load_T) [W]: the prescribed wall load minus the one the scheme
    # applies, where the two differ (collocated walls apply -V D b, not sum g A)
    power_offset: float = 0.0

    @property
    def n_T(self) -> int:
        """Number of temperature unknowns."""
        return self.mass_T.shape[0]

    @property
    def n_q(self) -> int:
        """Number of flux unknowns."""
        return self.mass_q.shape[0]


@dataclass(frozen=True)
class CFSystem:
    """First-order system M u' + K u = load(t), u = [T (n_T), qC (n_q or 0)]."""

    M: sp.csr_matrix
    K: sp.csr_matrix
    load: Load
    constraint: Constraint
    n_T: int
    n_q: int
    material: Material
    operators: Operators
    notes: tuple[str, ...] = ()

    @property
    def n(self) -> int:
        """Number of unknowns n_T + n_q."""
        return self.n_T + self.n_q

    @property
    def flux_dofs(self) -> np.ndarray:
        """Indices of the qC unknowns: the block `cfcore.march` tries to condense."""
        return np.arange(self.n_T, self.n, dtype=np.int64)

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """The temperature block T of a state (or of a stack of states)."""
        return u[..., : self.n_T]

    def cattaneo_flux(self, u: np.ndarray) -> np.ndarray:
        """The Cattaneo flux block qC of a state (or of a stack of states)."""
        return u[..., self.n_T :]

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """q = qF + qC on the flux space, qF = -F_T k grad T recovered from T (thesis eq. (10))."""
        mat = self.material
        k_F = mat.k if not mat.has_cattaneo_flux else mat.F_T * mat.k
        q = -k_F * (self.operators.grad @ self.temperature(u))
        if self.n_q:
            q = q + self.cattaneo_flux(u)
        return q

    def stored_energy(self, u: np.ndarray) -> float:
        """rho c 1^T mass_T T: the discrete thermal energy (J per unit thickness in 2D)."""
        mat = self.material
        return float(mat.rho * mat.c * np.sum(self.operators.mass_T @ self.temperature(u)))

    def power(self, t: float) -> float:
        """P(t) = sum of the energy-row load (+ `Operators.power_offset`): the prescribed
        heat entering the body per unit time."""
        return float(np.sum(self.operators.load_T(t))) + self.operators.power_offset

    def power_of_load(self, F: np.ndarray, t: float = 0.0) -> float:
        """P from an already evaluated load vector F (its energy rows + the offset)."""
        return float(np.sum(F[: self.n_T])) + self.operators.power_offset

    def power_of_loads(self, F: np.ndarray) -> np.ndarray:
        """`power_of_load` of each row of F (m, n)."""
        return np.sum(F[:, : self.n_T], axis=1) + self.operators.power_offset


class JoinedLoad:
    """[load_T(t), load_q(t)] (zeros for a missing flux load), per time or added into the
    rows of an array (`cfcore.load_batch`)."""

    def __init__(self, load_T: Load, load_q: Load | None, n_q: int):
        """Prepare from the arguments (see the class docstring)."""
        self.load_T, self.load_q, self.zeros_q = load_T, load_q, np.zeros(n_q)
        n_T = getattr(load_T, "size", None)
        # only when each part batches: a plain callable keeps its one call per step
        if n_T is not None and batchable(load_T) and (load_q is None or batchable(load_q)):
            self.size, self.n_T = int(n_T) + n_q, int(n_T)
            self.batch_add, self.batch_fill = self._batch_add, self._batch_fill

    def __call__(self, t: float) -> np.ndarray:
        """The load at t."""
        f_q = self.load_q(t) if self.load_q is not None else self.zeros_q
        return np.concatenate([self.load_T(t), f_q])

    def _batch_fill(self, times: np.ndarray, out: np.ndarray) -> None:
        stack(self.load_T, times, out[:, : self.n_T])
        if self.load_q is None:
            out[:, self.n_T:] = 0.0
        else:
            stack(self.load_q, times, out[:, self.n_T:])

    def _batch_add(self, times: np.ndarray, out: np.ndarray) -> None:
        self.load_T.batch_add(times, out[:, : self.n_T])  # type: ignore[attr-defined]
        if self.load_q is not None:
            self.load_q.batch_add(times, out[:, self.n_T:])  # type: ignore[attr-defined]


def _as_csr(A: sp.spmatrix) -> sp.csr_matrix:
    """A as a CSR matrix (itself when it is one)."""
    return A if type(A) is sp.csr_matrix else sp.csr_matrix(A)


def _times(c: float, A: sp.spmatrix) -> sp.spmatrix:
    """c A; a CSR operand is scaled in its arrays (`cfcore.csr`: one object, not three)."""
    return csr.scaled(c, A) if type(A) is sp.csr_matrix and A.has_sorted_indices else c * A


def build_cf_system(ops: Operators, material: Material) -> CFSystem:
    """Assemble M, K, load for the fields the model needs (qF eliminated, qC only if tau > 0)."""
    rc = material.rho * material.c
    notes: list[str] = []
    lap = ops.laplacian if ops.laplacian is not None else (ops.div @ ops.grad)
    if material.has_cattaneo_flux:
        k_F = material.F_T * material.k
    else:
        k_F = material.k
        if material.tau == 0.0 and material.F_T < 1.0:
            notes.append(material.note())
    K_TT = _times(-k_F, lap)
    if ops.robin is not None:
        K_TT = K_TT + ops.robin
    if ops.advect_T is not None:
        K_TT = K_TT - rc * ops.advect_T
    M_TT = _times(rc, ops.mass_T)

    if not material.has_cattaneo_flux:
        return CFSystem(
            _as_csr(M_TT), _as_csr(K_TT), ops.load_T, ops.constraint_T,
            ops.n_T, 0, material, ops, tuple(notes),
        )

    tau, k_C = material.tau, (1.0 - material.F_T) * material.k
    M_qq = tau * ops.mass_q
    K_qq = ops.mass_q
    if ops.advect_q is not None:
        K_qq = K_qq - tau * ops.advect_q
    K_qT = k_C * (ops.mass_q @ ops.grad)
    M = sp.block_diag([M_TT, M_qq], format="csr")
    K = sp.bmat([[K_TT, ops.div], [K_qT, K_qq]], format="csr")
    n_T, n_q = ops.n_T, ops.n_q
    load = JoinedLoad(ops.load_T, ops.load_q, n_q)
    constraint = Constraint.join(ops.constraint_T, ops.constraint_q.shifted(n_T))
    return CFSystem(M, K, load, constraint, n_T, n_q, material, ops, tuple(notes))
