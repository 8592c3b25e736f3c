"""Finite-difference semi-discretisations of the peer problems: u' = A u + b + g(t).

What a user of an ODE-integrator library (PETSc TS) writes for the time-to-error problems,
on the node lattice of `verification.bench.peers_problems.axes`:

- Fourier: the three-point second difference per axis, alpha (u_{i-1} - 2 u_i + u_{i+1})/h^2,
  summed over the axes (Kronecker sum); an insulated end by its mirrored neighbour
  (2 u_1 - 2 u_0)/h^2; the erf bar's wall node held at T_s and eliminated into b.
- Cattaneo (carey-tsai): T on the nodes, q on the faces between them (staggered),

      rho c T_i' = -(q_{i+1/2} - q_{i-1/2}) / h,   tau q' + q = -k (T_i - T_{i-1}) / h,

  the insulated end's half cell with q = 0 beyond it, T_0 = T_s eliminated into b.

Assembly is vectorised scipy (its time is charged to the peer as its set-up).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from verification.bench.peers_problems import axes, lattice, trapezoid


@dataclass
class FDProblem:
    """u' = A u + b (+ the source at `points`): A, b, u0 and how to rebuild the node field."""

    A: sp.csr_matrix
    b: np.ndarray
    u0: np.ndarray
    points: np.ndarray  # (N, dim) nodes of the output field
    weights: np.ndarray
    free: np.ndarray  # output nodes carried by u[: len(free)]
    fixed_value: float | None  # the held wall value at the nodes not in free

    def field(self, u: np.ndarray) -> np.ndarray:
        """The node temperatures from the state u."""
        T = np.full(len(self.points), self.fixed_value if self.fixed_value is not None
                    else np.nan)
        T[self.free] = u[: len(self.free)]
        return T


def _neumann_1d(n: int, h: float) -> sp.csr_matrix:
    """Second difference on n nodes with mirrored (insulated) ends."""
    main = np.full(n, -2.0)
    up, lo = np.ones(n - 1), np.ones(n - 1)
    up[0] = lo[-1] = 2.0
    return (sp.diags([lo, main, up], [-1, 0, 1]) / h**2).tocsr()


def fourier_fd(scene, res: int) -> FDProblem:
    """The Fourier problem of a bar or insulated box on the lattice of resolution res."""
    ax = axes(scene, res)
    alpha = scene.material.alpha
    ops = [_neumann_1d(x.size, x[1] - x[0]) for x in ax]
    eyes = [sp.identity(x.size, format="csr") for x in ax]
    A = None
    for k in range(len(ax)):
        term = ops[k] if k == 0 else eyes[0]
        for j in range(1, len(ax)):
            term = sp.kron(term, ops[j] if j == k else eyes[j], format="csr")
        A = term if A is None else A + term
    A = (alpha * A).tocsr()
    pts, w = lattice(ax), trapezoid(ax)
    n = len(pts)
    left = scene.boundary_on("left") if scene.dim == 1 else None
    if left is not None and left.kind == "temperature":
        free = np.arange(1, n)
        b = np.asarray(A[free][:, [0]].todense()).ravel() * left.value
        return FDProblem(A[free][:, free].tocsr(), b, np.full(n - 1, scene.initial.T), pts,
                         w, free, float(left.value))
    return FDProblem(A, np.zeros(n), np.full(n, scene.initial.T), pts, w, np.arange(n), None)


def cattaneo_fd(scene, res: int) -> FDProblem:
    """Carey-tsai: the staggered T-q system of the module docstring, state (T_1..T_n, q)."""
    (x,) = axes(scene, res)
    m = scene.material
    n, h = x.size - 1, x[1] - x[0]
    Ts = scene.boundary_on("left").value
    rc, k, tau = m.rho * m.c, m.k, m.tau
    # energy rows: T_i' = -(q_{i+1} - q_i) / (rc h_i), q_{n+1} = 0, h_n = h / 2
    hi = np.full(n, h)
    hi[-1] = h / 2
    rows = np.arange(n)
    E = sp.csr_matrix((np.concatenate([1.0 / (rc * hi), -1.0 / (rc * hi[:-1])]),
                       (np.concatenate([rows, rows[:-1]]), np.concatenate([rows, rows[1:]]))),
                      shape=(n, n))
    # flux rows: q_i' = -(q_i + k (T_i - T_{i-1}) / h) / tau, T_0 = Ts
    G = sp.diags([np.full(n, -k / (h * tau)), np.full(n - 1, k / (h * tau))], [0, -1])
    A = sp.bmat([[None, E], [G, -sp.identity(n) / tau]], format="csr")
    b = np.zeros(2 * n)
    b[n] = k * Ts / (h * tau)
    w = np.full(n + 1, h)
    w[[0, -1]] *= 0.5
    return FDProblem(A, b, np.zeros(2 * n), x[:, None], w, np.arange(1, n + 1), float(Ts))
