"""Compact-minus-wide damping of the collocated C-part: a PSD, second-order consistent term.

The collocated Cattaneo coupling acts, once qC has relaxed (t >> tau), as the wide
Laplacian -Q^T V^-1 Q (2h stencil, odd-even blind). With the P1 objects of a simplex mesh,
K the stiffness, C_k,ij = int phi_i d_k phi_j and M_L the lumped mass,

    D = K - sum_k C_k^T W^-1 C_k,     W = max(V, M_L)  (elementwise)

is positive semi-definite on ANY mesh: C^T M^-1 C <= K (the consistent-mass L2 projection
of grad T_h has norm <= |grad T_h|) and M <= M_L <= W. Adding k_C D to the energy row turns
the relaxed C-part into the compact K, like Rhie-Chow's compact-minus-interpolated pressure
gradient. On a 1D lattice D = (h^2 / 4) K V^-1 K in the interior (symbols 4 s^4 / h with
s = sin(theta / 2)). Lattices are split into simplices here (right triangles in 2D, so K
is the five-point stencil; Kuhn's six tetrahedra per cube in 3D).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import scipy.sparse as sp

from mps.particles import ParticleSet


def lattice_simplices(particles: ParticleSet) -> np.ndarray:
    """(K, d+1) simplices of a lattice: segments, two right triangles per square, Kuhn cubes."""
    counts, d = particles.shape, particles.dim
    index = np.arange(particles.n).reshape(tuple(c + 1 for c in counts))
    base = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"), -1)
    base = base.reshape(-1, d)
    cells = []
    for perm in itertools.permutations(range(d)):
        corner = base.copy()
        verts = [index[tuple(corner.T)]]
        for axis in perm:  # Kuhn path: step one axis at a time
            corner = corner.copy()
            corner[:, axis] += 1
            verts.append(index[tuple(corner.T)])
        cells.append(np.stack(verts, axis=1))
    return np.concatenate(cells)


def p1_matrices(points: np.ndarray, cells: np.ndarray
                ) -> tuple[sp.csr_matrix, list[sp.csr_matrix], np.ndarray]:
    """P1 stiffness K, Galerkin C_k (int phi_i d_k phi_j) and lumped mass on a simplex mesh."""
    n, d = points.shape
    E = np.transpose(points[cells[:, 1:]] - points[cells[:, :1]], (0, 2, 1))
    inv = np.linalg.inv(E)
    grads = np.concatenate([-inv.sum(axis=1, keepdims=True), inv], axis=1)  # (K, d+1, d)
    vol = np.abs(np.linalg.det(E)) / math.factorial(d)
    rows = np.repeat(cells, d + 1, axis=1).ravel()
    cols = np.tile(cells, (1, d + 1)).ravel()
    kloc = vol[:, None, None] * np.einsum("kad,kbd->kab", grads, grads)
    K = sp.csr_matrix((kloc.ravel(), (rows, cols)), shape=(n, n))
    C = []
    for k in range(d):
        cloc = (vol / (d + 1))[:, None, None] * np.broadcast_to(
            grads[:, None, :, k], (len(cells), d + 1, d + 1))
        C.append(sp.csr_matrix((cloc.ravel(), (rows, cols)), shape=(n, n)))
    lumped = np.bincount(cells.ravel(), np.repeat(vol / (d + 1), d + 1), minlength=n)
    return K, C, lumped


def compact_minus_wide(particles: ParticleSet, volumes: np.ndarray) -> sp.csr_matrix:
    """D = K - sum_k C_k^T max(V, M_L)^-1 C_k (module doc), no thickness; PSD by construction."""
    cells = particles.simplices if particles.simplices is not None else \
        lattice_simplices(particles)
    K, C, lumped = p1_matrices(particles.points, cells)
    winv = sp.diags(1.0 / np.maximum(volumes, lumped))
    D = K - sum((c.T @ winv @ c) for c in C)
    return ((D + D.T) * 0.5).tocsr()
