"""Meshless diagonal-norm summation-by-parts (SBP) derivative pairs, exact for linear fields.

For each direction k an N x N matrix Q_k = S_k + E_k / 2 with (Hicken-Zingg, Kwan-Gorelik
style meshless SBP, degree 1)

    S_k skew-symmetric on an edge graph,  E_k = diag(sum_s A_is n_is,k)  (boundary faces),
    Q_k + Q_k^T = E_k                      (discrete integration by parts)
    Q_k 1 = 0,  Q_k x_c = V delta_kc       (G_k = V^-1 Q_k exact on linear fields)

The skew pair values s_e (S_ij = s_e = -S_ji, e = (i, j), i < j) are the solution of
these 1 + d linear conditions per particle closest to a prior s0 in the norm
sum_e (s_e - s0_e)^2 / omega_e, omega_e = (1 - l_e / r_e)_+^2 + 1e-3:

    s = s0 + Omega A^T lambda,   (A Omega A^T) lambda = b - A s0.

Edges: the kernel pairs l_e < r_e plus the mesh (cloud) or nearest-neighbour (lattice)
edges, so the conditions stay solvable at r_e = 1.05 h. Prior: zero ('meshless') or the
P1-Galerkin skew pairs (C_ij - C_ji) / 2, C_k,ij = int phi_i d_k phi_j ('galerkin', clouds).
Existence needs the discrete divergence theorem on products m of two linear monomials,
sum_i V_i d_k m(x_i) = sum_s A_s n_s,k m(x_s); `compatible_measures` enforces it by the
smallest relative change of volumes and face measures (a no-op on lattices, discs, annuli).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations_with_replacement

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from mps.neighbours import Neighbours
from mps.particles import ParticleSet

PRIORS = ("meshless", "galerkin")


@dataclass(frozen=True)
class SBPPairs:
    """Q_k (N x N, no thickness), the volumes and face measures they are built on."""

    Q: tuple[sp.csr_matrix, ...]
    volumes: np.ndarray
    face_measure: np.ndarray
    residual: float  # max |A s - b| relative to max |b|
    n_edges: int


def _monomial_products(x: np.ndarray):
    """(m, grad m) at points x for every product of two monomials of {1, x_1, .., x_d}."""
    n, d = x.shape
    basis = [np.ones(n)] + [x[:, c] for c in range(d)]
    dbasis = [np.zeros((n, d))] + [np.tile(np.eye(d)[c], (n, 1)) for c in range(d)]
    for a, b in combinations_with_replacement(range(d + 1), 2):
        yield basis[a] * basis[b], dbasis[a] * basis[b][:, None] + dbasis[b] * basis[a][:, None]


def compatible_measures(particles: ParticleSet) -> tuple[np.ndarray, np.ndarray, float]:
    """(V, A, defect): volumes and face measures meeting the quadratic divergence theorem.

    Rows c . [V; A] = 0; if the largest defect exceeds 1e-12 of the total measure the
    weighted projection z <- z - Z C^T (C Z C^T)^+ C z, Z = diag(z^2), is applied.
    """
    x = particles.points
    centre = 0.5 * (x.max(axis=0) + x.min(axis=0))
    scale = max(float(np.ptp(x, axis=0).max()), 1e-300)
    xs = (x - centre) / scale
    faces = particles.faces
    xf = xs[faces.index]
    rows = []
    for (_, dm), (mf, _) in zip(_monomial_products(xs), _monomial_products(xf)):
        for k in range(x.shape[1]):
            rows.append(np.r_[dm[:, k], -scale * faces.normal[:, k] * mf])
    C = np.asarray(rows)
    z = np.r_[particles.volumes, faces.measure]
    defect = float(np.abs(C @ z).max() / particles.volumes.sum())
    if defect > 1e-12:
        CZ = C * z**2
        z = z - CZ.T @ (np.linalg.pinv(CZ @ C.T) @ (C @ z))
    return z[: particles.n], z[particles.n :], defect


def sbp_edges(particles: ParticleSet, nb: Neighbours, two_ring: bool = False
              ) -> tuple[np.ndarray, np.ndarray]:
    """Pairs i < j: the kernel pairs plus the mesh (and its two-ring) or lattice edges."""
    pairs = [np.stack([nb.i, nb.j], axis=1)]
    if particles.simplices is not None:
        cells = particles.simplices
        for a, b in combinations_with_replacement(range(cells.shape[1]), 2):
            if a != b:
                pairs.append(cells[:, [a, b]])
        if two_ring:
            p = np.concatenate(pairs)
            adj = sp.csr_matrix((np.ones(len(p)), (p[:, 0], p[:, 1])),
                                shape=(particles.n, particles.n))
            adj = ((adj + adj.T) @ (adj + adj.T)).tocoo()
            pairs.append(np.stack([adj.row, adj.col], axis=1)[adj.row != adj.col])
    elif particles.is_lattice:
        from mps.pairwise import lattice_edges

        e = lattice_edges(particles)
        pairs.append(np.stack([e.i, e.j], axis=1))
    p = np.concatenate(pairs)
    p = np.unique(np.sort(p, axis=1), axis=0)
    return p[:, 0], p[:, 1]


def galerkin_prior(particles: ParticleSet, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """(n_edges, d): P1-Galerkin skew pairs (C_ij - C_ji) / 2 (zero off the mesh edges)."""
    x, cells = particles.points, particles.simplices
    n, d = x.shape
    Ed = np.transpose(x[cells[:, 1:]] - x[cells[:, :1]], (0, 2, 1))
    inv = np.linalg.inv(Ed)
    grads = np.concatenate([-inv.sum(axis=1, keepdims=True), inv], axis=1)  # (K, d+1, d)
    vol = np.abs(np.linalg.det(Ed)) / np.prod(np.arange(1, d + 1))
    key = i.astype(np.int64) * n + j
    order = np.argsort(key)
    out = np.zeros((i.size, d))
    for a in range(d + 1):
        for b in range(d + 1):
            if a == b:
                continue
            # C_ab = |K| / (d + 1) d_k phi_b; pair (lo, hi) receives +-1/2 of it
            ca, cb = cells[:, a], cells[:, b]
            val = 0.5 * (vol / (d + 1))[:, None] * grads[:, b]
            sign = np.where(ca < cb, 1.0, -1.0)
            k2 = np.minimum(ca, cb) * n + np.maximum(ca, cb)
            pos = order[np.searchsorted(key[order], k2)]
            np.add.at(out, pos, sign[:, None] * val)
    return out


def _min_norm_correction(A: sp.csr_matrix, omega: np.ndarray, s0: np.ndarray,
                         b: np.ndarray) -> np.ndarray:
    """s = s0 + Omega A^T lambda with A s = b ((A Omega A^T) singular but consistent).

    Shifted factor of A Omega A^T (shift 1e-12 of its mean diagonal, `_spd_solver`) with
    refinement on s itself: refining lambda instead stalls at |A s - b| ~ 3e-13 (|lambda| ~
    1e3 cancels). Every update lies in the range of Omega A^T, so s is the unique minimiser
    whatever factor is used (CHOLMOD and SuperLU agree to 1e-13 relative, measured).
    """
    N = (A @ sp.diags(omega) @ A.T).tocsc()
    shift = 1e-12 * float(N.diagonal().mean())
    solve = _spd_solver((N + shift * sp.identity(N.shape[0])).tocsc())
    s = s0.copy()
    scale = np.abs(b).max(axis=0) + 1e-300
    for _ in range(30):
        res = b - A @ s
        if np.all(np.abs(res).max(axis=0) <= 1e-15 * scale):
            break
        s = s + omega[:, None] * (A.T @ solve(res))
    return s


def _spd_solver(M: sp.csc_matrix):
    """x = M^-1 r for the shifted, symmetric positive definite A Omega A^T: CHOLMOD's
    supernodal Cholesky (METIS order), SuperLU (COLAMD) without scikit-sparse or when the
    factor finds a non-positive pivot. CPU s (fill) on one core: 3D box lattice 16^3
    (19.7k rows, 65 a row) SuperLU 19.6 (4.8e7), CHOLMOD 7.4 (1.9e7); 24^3 (62.5k rows)
    CHOLMOD 100 (1.0e8), SuperLU over 13 min; 2D disc / annulus / rectangle MMS at 80
    SuperLU 3.6 / 2.6 / 0.92, CHOLMOD 0.81 / 0.39 / 0.58."""
    try:
        from sksparse.cholmod import CholmodError, cholesky
    except ImportError:
        return spla.splu(M).solve
    try:
        return cholesky(M).solve_A
    except CholmodError:  # a pivot lost to round-off on the near-null space: SuperLU
        return spla.splu(M).solve


def sbp_pairs(particles: ParticleSet, nb: Neighbours, prior: str = "meshless",
              measures: tuple[np.ndarray, np.ndarray] | None = None) -> SBPPairs:
    """Q_k for every direction (module doc); kernel radius nb.r_e, prior 'meshless'/'galerkin';
    `measures`: (V, A) of `compatible_measures` when already computed."""
    if prior not in PRIORS:
        raise ValueError(f"SBP prior must be one of {PRIORS}, got {prior!r}")
    V, A_f = compatible_measures(particles)[:2] if measures is None else measures
    out = _sbp_on_edges(particles, nb, prior, V, A_f, *sbp_edges(particles, nb))
    if out.residual > 1e-10 and particles.simplices is not None:
        # the mesh edges alone leave the 3N conditions over-determined (about 3N - N_b
        # edges; residual 2e-5 on the disc at 1.05 h): add the mesh two-ring
        out = _sbp_on_edges(particles, nb, prior, V, A_f, *sbp_edges(particles, nb, True))
    return out


def _sbp_on_edges(particles: ParticleSet, nb: Neighbours, prior: str, V: np.ndarray,
                  A_f: np.ndarray, i: np.ndarray, j: np.ndarray) -> SBPPairs:
    x, n, d, h = particles.points, particles.n, particles.dim, particles.h
    ne = i.size
    r = (x[j] - x[i]) / h
    length = np.linalg.norm(r, axis=1) * h
    omega = np.maximum(1.0 - length / nb.r_e, 0.0) ** 2 + 1e-3
    # rows: sum condition (0), moment conditions (1..d), node-major blocks of d + 1
    e = np.arange(ne)
    rows = [np.r_[i * (d + 1), j * (d + 1)]]
    cols = [np.r_[e, e]]
    vals = [np.r_[np.ones(ne), -np.ones(ne)]]
    for c in range(d):
        rows.append(np.r_[i * (d + 1) + 1 + c, j * (d + 1) + 1 + c])
        cols.append(np.r_[e, e])
        vals.append(np.r_[r[:, c], r[:, c]])
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                      shape=(n * (d + 1), ne))
    faces = particles.faces
    scale = h ** (d - 1)  # unknowns sigma = s / h^(d-1)
    b = np.zeros((n * (d + 1), d))
    for k in range(d):
        Ek = np.bincount(faces.index, A_f * faces.normal[:, k], minlength=n)
        b[0::d + 1, k] = -0.5 * Ek / scale
        b[1 + k::d + 1, k] = V / (h * scale)
    s0 = np.zeros((ne, d))
    if prior == "galerkin":
        if particles.simplices is None:
            raise ValueError("the 'galerkin' SBP prior needs a simplex cloud")
        s0 = galerkin_prior(particles, i, j) / scale
    s = _min_norm_correction(A, omega, s0, b)
    residual = float(np.abs(A @ s - b).max() / np.abs(b).max())
    Q = []
    for k in range(d):
        S = sp.csr_matrix((np.r_[s[:, k], -s[:, k]] * scale, (np.r_[i, j], np.r_[j, i])),
                          shape=(n, n))
        Ek = np.bincount(faces.index, A_f * faces.normal[:, k], minlength=n)
        Q.append((S + sp.diags(0.5 * Ek)).tocsr())
    return SBPPairs(tuple(Q), V, A_f, residual, ne)
