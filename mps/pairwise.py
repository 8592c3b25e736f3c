"""Pairwise (edge) fluxes with Voronoi two-point coefficients: a conservative C/F form.

The C-flux lives on particle pairs e = (i, j), i < j, antisymmetric (docs/mps.md#pairwise):

    tau dq_e/dt + q_e = -(1 - F_T) k (T_j - T_i) / l_e,     l_e = |x_j - x_i|
    V_i rho c dT_i/dt = -sum_e +-a_e q_e  + F_T k sum_j a_ij (T_j - T_i) / l_ij + S_i

with a_e the measure of the Voronoi face shared by cells i and j and V_i the cell
measure clipped to the domain. On a lattice these are the nearest-neighbour faces
(trapezoid-weighted at walls). On a simplex cloud a_e / l_e = -K_ij, the P1 stiffness
(in 2D the cotangent formula a_e = sum_K l_e cot(theta_K) / 2, the circumcentric dual
face clipped to the mesh), with the mesh-dual volumes. Since div = -B^T diag(a) and
grad = diag(1/l) B with the incidence B (e_j - e_i), 1^T div = 0: energy changes only
by sources and boundary-face fluxes. Edge volumes a_e l_e / d sum to |Omega|.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cfcore import csr
from mps.particles import ParticleSet


@dataclass(frozen=True)
class Edges:
    """Pairs i < j with face measure a (no thickness) and length l; count of dropped pairs."""

    i: np.ndarray
    j: np.ndarray
    a: np.ndarray
    length: np.ndarray
    n_points: int
    n_dropped: int = 0

    @property
    def n(self) -> int:
        """Number of edges."""
        return self.i.size

    def incidence(self) -> sp.csr_matrix:
        """B (n_edges x N): (B T)_e = T_j - T_i."""
        e = np.arange(self.n)
        return sp.csr_matrix(
            (np.r_[np.ones(self.n), -np.ones(self.n)], (np.r_[e, e], np.r_[self.j, self.i])),
            shape=(self.n, self.n_points),
        )


def lattice_edges(particles: ParticleSet) -> Edges:
    """Nearest-neighbour lattice pairs; a_e = product of the other axes' trapezoid weights."""
    counts, spacing = particles.shape, particles.spacing
    if particles.dim == 1:  # the chain (k, k + 1), unit faces: the arrays of the general
        k = np.arange(counts[0])  # build, in 3.4 instead of 14 us at 51 particles (CPU)
        return Edges(k, k + 1, np.ones(counts[0]), np.full(counts[0], spacing[0]),
                     particles.n)
    return _lattice_edges(particles)


def _lattice_edges(particles: ParticleSet) -> Edges:
    """`lattice_edges` in any dimension: per axis the pairs of neighbours along it."""
    counts, spacing, dim = particles.shape, particles.spacing, particles.dim
    index = np.arange(particles.n).reshape(tuple(c + 1 for c in counts))
    tw = []
    for n, s in zip(counts, spacing):
        w = np.full(n + 1, s)
        w[[0, -1]] = 0.5 * s
        tw.append(w)
    ii, jj, aa, ll = [], [], [], []
    for k in range(dim):
        lo = [slice(None)] * dim
        hi = [slice(None)] * dim
        lo[k], hi[k] = slice(0, -1), slice(1, None)
        grids = np.meshgrid(*[tw[m] if m != k else np.ones(counts[k]) for m in range(dim)],
                            indexing="ij")
        face = np.prod(np.stack([g for m, g in enumerate(grids) if m != k]), axis=0) \
            if dim > 1 else np.ones(counts[k])
        ii.append(index[tuple(lo)].ravel())
        jj.append(index[tuple(hi)].ravel())
        aa.append(face.ravel())
        ll.append(np.full(ii[-1].size, spacing[k]))
    return Edges(np.concatenate(ii), np.concatenate(jj), np.concatenate(aa),
                 np.concatenate(ll), particles.n)


def cloud_edges(particles: ParticleSet, tol: float = 1e-12) -> Edges:
    """Edges of the simplex mesh with a_e = -K_ij l_e (P1 stiffness); a_e <= 0 dropped."""
    x, cells = particles.points, particles.simplices
    d = x.shape[1]
    E = np.transpose(x[cells[:, 1:]] - x[cells[:, :1]], (0, 2, 1))  # columns = edge vectors
    inv = np.linalg.inv(E)  # rows: gradients of barycentric coordinates 1..d
    grads = np.concatenate([-inv.sum(axis=1, keepdims=True), inv], axis=1)
    vol = np.abs(np.linalg.det(E)) / np.prod(np.arange(1, d + 1))
    a_loc, b_loc = np.triu_indices(d + 1, k=1)
    kij = vol[:, None] * np.einsum("kpd,kpd->kp", grads[:, a_loc], grads[:, b_loc])
    pi, pj = cells[:, a_loc].ravel(), cells[:, b_loc].ravel()
    lo, hi = np.minimum(pi, pj), np.maximum(pi, pj)
    key, inv_key = np.unique(np.stack([lo, hi], axis=1), axis=0, return_inverse=True)
    coeff = -np.bincount(inv_key.ravel(), kij.ravel())  # a_e / l_e
    length = np.linalg.norm(x[key[:, 1]] - x[key[:, 0]], axis=1)
    a = coeff * length
    keep = a > tol * particles.h ** (d - 1)
    return Edges(key[keep, 0], key[keep, 1], a[keep], length[keep], particles.n,
                 int(np.sum(~keep)))


def edges_for(particles: ParticleSet) -> Edges:
    """Lattice or simplex-mesh edges, as the particle set is."""
    return lattice_edges(particles) if particles.is_lattice else cloud_edges(particles)


@dataclass(frozen=True)
class PairwiseOperators:
    """mass_T, mass_q, grad, div, laplacian of the edge formulation (thickness included)."""

    mass_T: sp.csr_matrix
    mass_q: sp.csr_matrix
    grad: sp.csr_matrix
    div: sp.csr_matrix
    laplacian: sp.csr_matrix


def pairwise_operators(particles: ParticleSet, edges: Edges, thickness: float
                       ) -> PairwiseOperators:
    """grad = diag(1/l) B, div = -B^T diag(a), L = div grad (compact two-point Laplacian).

    grad (two entries a row, i < j) and div (its transposed pattern) straight from their
    arrays (`cfcore.csr`); L_ij = a_e / l_e, L_ii = -sum_e a_e / l_e from its entries up to
    `csr.SORT_MAX` edges, by scipy's compiled product above. The scipy build (incidence,
    diags, three products) took 0.60 ms against 0.063 ms at 51 particles, and its COO
    incidence alone 0.4-1.0 s of a 1e6-particle 3D set-up (CPU, measured)."""
    i, j, n = edges.i, edges.j, edges.n_points
    a = edges.a * thickness
    inv_l = 1.0 / edges.length
    mass_q = csr.diagonal(a * edges.length / particles.dim)
    mass_T = csr.diagonal(particles.volumes * thickness)
    grad = csr.two_point_rows(i, j, -inv_l, inv_l, n)
    if edges.n > csr.SORT_MAX:
        div = sp.csr_matrix(csr.two_point_rows(i, j, a, -a, n).T)  # compiled transpose
        div.has_sorted_indices = True  # CSC -> CSR by counting sort: rows in order
        lap = (div @ grad).tocsr()
        lap.sort_indices()
        return PairwiseOperators(mass_T, mass_q, grad, div, lap)
    if _is_chain(edges):
        return _chain_operators(mass_T, mass_q, grad, a, a * inv_l, n)
    e = np.arange(edges.n)
    ends = np.concatenate([i, j])
    div = csr.from_entries(ends, np.concatenate([e, e]), np.concatenate([a, -a]),
                           (n, edges.n))
    ww = np.tile(a * inv_l, 2)
    ar = np.arange(n)
    lap = csr.from_entries(np.concatenate([ends, ar]), np.concatenate([j, i, ar]),
                           np.concatenate([ww, -np.bincount(ends, ww, minlength=n)]), (n, n))
    return PairwiseOperators(mass_T, mass_q, grad, div, lap)


def _is_chain(edges: Edges) -> bool:
    """True for the edges (k, k + 1), k = 0 .. N - 2 in this order (a 1D lattice)."""
    m = edges.n
    return m > 0 and m == edges.n_points - 1 and bool(
        np.array_equal(edges.i, np.arange(m)) and np.array_equal(edges.j, edges.i + 1))


def _chain_operators(mass_T, mass_q, grad, a: np.ndarray, w: np.ndarray, n: int
                     ) -> PairwiseOperators:
    """div and L of a chain of edges (k, k + 1) straight from their rows: row r of div holds
    -a_{r-1}, a_r; L is tridiagonal, L_r,r = -(w_r + w_{r-1}), w = a / l: the entries of the
    general build from the same products, bitwise (its bincount adds w_r, then w_{r-1}, to
    0.0, as here). The general build's two sorts took 18 of 59 us at 51 particles (CPU)."""
    m = n - 1
    ptr = np.empty(n + 1, dtype=np.int64)  # one entry in the end rows, two inside
    ptr[0], ptr[1:n], ptr[n] = 0, np.arange(1, 2 * m, 2), 2 * m
    vals = np.empty(2 * m)
    vals[0::2], vals[1::2] = a, -a
    div = csr.wrap(vals, np.repeat(np.arange(m), 2), ptr, (n, m))
    diag = np.zeros(n)
    diag[:-1] += w
    diag[1:] += w
    rows = np.empty((n, 3))  # (L_r,r-1, L_r,r, L_r,r+1) per row, the two ends trimmed
    rows[1:, 0], rows[:, 1], rows[:-1, 2] = w, -diag, w
    cols = np.arange(-1, 2) + np.arange(n)[:, None]
    lap_ptr = np.empty(n + 1, dtype=np.int64)
    lap_ptr[0], lap_ptr[1:n], lap_ptr[n] = 0, np.arange(2, 3 * m, 3), 3 * n - 2
    lap = csr.wrap(rows.ravel()[1:-1], cols.ravel()[1:-1], lap_ptr, (n, n))
    return PairwiseOperators(mass_T, mass_q, grad, div, lap)


def upwind_dissipation(ops: PairwiseOperators, edges: Edges, rc: float, nu: float,
                       fixed: np.ndarray) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Characteristic dissipation nu = c_T h / 2 on both rows (pairwise-upwind, docs/mps.md).

    In 1D with Q = q / (rho c c_T) this is the Rusanov flux of T_t + c_T Q_x = 0,
    Q_t + c_T T_x = -Q / tau on the staggered pair (T on particles, q on edges):

        T row, face e:       c_T Q_e - (c_T / 2) (T_j - T_i)
        q row, particle i:   c_T T_i - (c_T / 2) (Q_e+ - Q_e-)

    Energy row: + rho c nu L T (returned as the K-matrix term -rho c nu L, PSD); flux row:
    + tau nu grad(div q) = tau nu G V^-1 D q, returned as mass_q G V^-1 D for `advect_q`
    (the builder adds -tau advect_q to K_qq; mass_q G V^-1 D = -diag(a/d) B V^-1 B^T diag(a)
    is negative semi-definite, so the term dissipates). At a particle of fixed temperature
    the q-row face value c_T T_i is known exactly (the characteristic boundary flux), so its
    dissipation term is zero: (div q)_i := 0 there (V^-1 zeroed), while the free end of the
    edge keeps its term. Dropping the whole dissipation on wall edges instead leaves a
    central edge next to the wall: the front then overshoots (1.019 at 400 particles in the
    semi-discrete limit, any time integrator); with the wall face treated as here the
    carey-tsai front stays in [0, 1] with backward Euler, Gear and Crank-Nicolson.
    """
    free_p = np.ones(edges.n_points)
    free_p[fixed] = 0.0
    vinv = sp.diags(free_p / ops.mass_T.diagonal())
    k_T = (-rc * nu) * ops.laplacian
    adv_q = nu * (ops.mass_q @ ops.grad @ vinv @ ops.div)
    return k_T.tocsr(), adv_q.tocsr()


def flux_reconstruction(particles: ParticleSet, edges: Edges) -> sp.csr_matrix:
    """R (N d x n_edges): q_i = M_i^-1 sum_e w_e t_e q_e, least squares of t_e . q_i = q_e."""
    n, d = particles.n, particles.dim
    t = (particles.points[edges.j] - particles.points[edges.i]) / edges.length[:, None]
    w = edges.a * edges.length
    ends = np.r_[edges.i, edges.j]
    tt = np.r_[t, t]
    ww = np.r_[w, w]
    moment = np.zeros((n, d, d))
    np.add.at(moment, ends, ww[:, None, None] * tt[:, :, None] * tt[:, None, :])
    minv = np.linalg.pinv(moment, hermitian=True)
    coef = np.einsum("pab,pb->pa", minv[ends], ww[:, None] * tt)
    e = np.r_[np.arange(edges.n), np.arange(edges.n)]
    rows = np.concatenate([c * n + ends for c in range(d)])
    return sp.csr_matrix((coef.T.ravel(), (rows, np.tile(e, d))), shape=(n * d, edges.n))
