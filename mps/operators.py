"""MPS differential operators as sparse matrices, assembled from neighbour pair lists.

Sums over neighbours j != i within r_e (docs/mps.md#operators; thesis eqs. (3)-(13)):

    raw gradient        grad phi_i = (d/n0) sum_j (phi_j - phi_i) r_ij w_ij / |r_ij|^2
    corrected gradient  grad phi_i = C_i (1/n0) sum_j (phi_j - phi_i) r_ij w_ij / |r_ij|^2,
                        C_i = [(1/n0) sum_j w_ij r_ij (x) r_ij / |r_ij|^2]^-1
    divergence          div u_i = sum_c (grad_c u_c)_i  (raw or corrected grad_c)
    MPS Laplacian       lap phi_i = (2d / (lambda n0)) sum_j (phi_j - phi_i) w_ij
    corrected Laplacian weighted least-squares quadratic fit about x_i,
                        phi_j - phi_i ~ g.r_ij + r_ij^T H r_ij / 2, lap phi_i = tr H

The corrected gradient is exact for linear fields and the corrected Laplacian for
quadratic fields on any cloud whose moment matrices are regular. Vector operators are
stacked component-major: a flux vector is [q_x (N), q_y (N), ...].
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from mps.neighbours import Neighbours


def pair_sum(nb: Neighbours) -> sp.csr_matrix:
    """S (N x P) with S[i, p] = 1 for pair p = (i, j): S @ values sums over neighbours."""
    p = np.arange(nb.i.size)
    return sp.csr_matrix((np.ones(p.size), (nb.i, p)), shape=(nb.n_points, p.size))


def _difference_matrix(nb: Neighbours, coeff: np.ndarray) -> sp.csr_matrix:
    """A phi_i = sum_j coeff_ij (phi_j - phi_i) as a sparse N x N matrix."""
    n = nb.n_points
    off = sp.csr_matrix((coeff, (nb.i, nb.j)), shape=(n, n))
    diag = np.bincount(nb.i, weights=coeff, minlength=n)
    return (off - sp.diags(diag)).tocsr()


def _batched_pinv(a: np.ndarray) -> np.ndarray:
    """Pseudo-inverse of symmetric (N, m, m) moment matrices (regular ones: the inverse)."""
    return np.linalg.pinv(a, hermitian=True)


def raw_gradient(nb: Neighbours, n0: float, dim: int) -> sp.csr_matrix:
    """Raw MPS gradient (N d x N): (d/n0) sum (phi_j - phi_i) r_ij w_ij / |r_ij|^2."""
    base = (dim / n0) * nb.w / nb.dist**2
    return sp.vstack([_difference_matrix(nb, base * nb.r[:, c]) for c in range(dim)]).tocsr()


def correction_matrices(nb: Neighbours, dim: int) -> np.ndarray:
    """C_i (N, d, d) = [sum_j w_ij r_ij r_ij^T / |r_ij|^2]^-1 (the 1/n0 factors cancel)."""
    outer = (nb.w / nb.dist**2)[:, None, None] * nb.r[:, :, None] * nb.r[:, None, :]
    moment = (pair_sum(nb) @ outer.reshape(-1, dim * dim)).reshape(-1, dim, dim)
    return _batched_pinv(moment)


def corrected_gradient(nb: Neighbours, dim: int) -> sp.csr_matrix:
    """Corrected MPS gradient (N d x N), exact for linear fields (C_i as above)."""
    C = correction_matrices(nb, dim)
    vec = (nb.w / nb.dist**2)[:, None] * nb.r
    g = np.einsum("pab,pb->pa", C[nb.i], vec)
    return sp.vstack([_difference_matrix(nb, g[:, c]) for c in range(dim)]).tocsr()


def divergence(grad: sp.spmatrix, n: int) -> sp.csr_matrix:
    """div u = sum_c grad_c u_c (N x N d) from a stacked gradient (N d x N)."""
    dim = grad.shape[0] // n
    return sp.hstack([grad[c * n : (c + 1) * n] for c in range(dim)]).tocsr()


def mps_laplacian(nb: Neighbours, n0: float, lam: float, dim: int) -> sp.csr_matrix:
    """MPS Laplacian (thesis eq. 8): (2d / (lambda n0)) sum_j (phi_j - phi_i) w_ij."""
    return _difference_matrix(nb, (2.0 * dim / (lam * n0)) * nb.w)


def _quadratic_basis(r: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Scaled monomials [r/h, r_a r_b / h^2 (a <= b)] per pair and the trace selector."""
    dim = r.shape[1]
    s = r / h
    cols, trace = [s[:, c] for c in range(dim)], [0.0] * dim
    for a in range(dim):
        for b in range(a, dim):
            cols.append(s[:, a] * s[:, b])
            # phi ~ ... + H_ab r_a r_b (a < b) + H_aa r_a^2 / 2: tr H = sum 2 c_aa
            trace.append(2.0 / h**2 if a == b else 0.0)
    return np.stack(cols, axis=1), np.asarray(trace)


def corrected_laplacian(nb: Neighbours, h: float) -> sp.csr_matrix:
    """Least-squares Laplacian (N x N), exact for quadratic fields (see module doc)."""
    p, trace = _quadratic_basis(nb.r, h)
    m = p.shape[1]
    wp = nb.w[:, None] * p
    moment = (pair_sum(nb) @ (wp[:, :, None] * p[:, None, :]).reshape(-1, m * m))
    z = _batched_pinv(moment.reshape(-1, m, m)) @ trace
    coeff = np.einsum("pm,pm->p", wp, z[nb.i])
    return _difference_matrix(nb, coeff)
