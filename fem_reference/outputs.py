"""Output maps of a FEM discretisation: vertex values, lumped weights, probes, vertex fluxes.

fields.npz holds P1 vertex values with lumped P1 weights m_i = sum_j (phi_i, phi_j) d
(docs/fem.md#outputs, docs/output-contract.md#fields-npz); element quantities reach the vertices as
volume-weighted means T_i = sum_{e ∋ i} |e| T_e / sum_{e ∋ i} |e|.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import scipy.sparse as sp
from skfem import CellBasis, Mesh

PROBE_CHUNK = 2000


def element_volumes(mesh: Mesh) -> np.ndarray:
    """|e| of every element (length, area, volume)."""
    p, t = mesh.p, mesh.t
    d = mesh.dim()
    if d == 1:
        return np.abs(p[0, t[1]] - p[0, t[0]])
    J = np.stack([p[:, t[i]] - p[:, t[0]] for i in range(1, d + 1)], axis=-1)  # (d, n_el, d)
    return np.abs(np.linalg.det(np.moveaxis(J, 0, 1))) / math.factorial(d)


def lumped_vertex_weights(mesh: Mesh, scale: float) -> np.ndarray:
    """Row-summed P1 mass: each element gives |e| d / (dim + 1) to each of its vertices."""
    vol = element_volumes(mesh) * scale
    nv = mesh.t.shape[0]
    return np.bincount(mesh.t.ravel(), weights=np.tile(vol / nv, nv), minlength=mesh.p.shape[1])


def element_to_vertex(mesh: Mesh) -> sp.csr_matrix:
    """(N_vertices, n_elements) volume-weighted averaging of element values to vertices."""
    vol = element_volumes(mesh)
    nv, n_el = mesh.t.shape
    A = sp.csr_matrix(
        (np.tile(vol, nv), (mesh.t.ravel(), np.tile(np.arange(n_el), nv))),
        shape=(mesh.p.shape[1], n_el),
    )
    return sp.csr_matrix(sp.diags(1.0 / np.asarray(A.sum(axis=1)).ravel()) @ A)


def vertex_selection(basis: CellBasis) -> sp.csr_matrix:
    """(N_vertices, n_T) picking each vertex's dof of a Lagrange basis (identity for P1)."""
    dofs = basis.nodal_dofs[0]
    n = len(dofs)
    return sp.csr_matrix((np.ones(n), (np.arange(n), dofs)), shape=(n, basis.N))


def probe_matrix(basis: CellBasis, points) -> sp.csr_matrix:
    """(n_probes, n_T) interpolation at probe points, located in chunks (Basis.probes
    allocates points x candidate elements at once)."""
    pts = np.asarray(points, dtype=float).reshape(len(points), -1) if len(points) else None
    if pts is None:
        return sp.csr_matrix((0, basis.N))
    d = basis.mesh.dim()
    pts = pts[:, :d]
    blocks = [
        sp.csr_matrix(basis.probes(np.ascontiguousarray(pts[i : i + PROBE_CHUNK].T)))
        for i in range(0, len(pts), PROBE_CHUNK)
    ]
    return sp.csr_matrix(sp.vstack(blocks))


def vertex_field_transfer(points, cells, targets) -> sp.csr_matrix:
    """(n_targets, N_vertices) evaluation of a P1 vertex field (the points and cells of its
    mesh, as in fields.npz) with its own basis at the targets: on the element e holding y
    the P1 basis functions are e's barycentric coordinates, phi_v(y) = lambda_v(y), so the
    row is lambda(y) on e's vertices (the same numbers as `Basis.probes`, whose element
    finder took 9 s for 2000 points on a 100 x 100 mesh). Targets at a vertex take its value;
    targets outside the mesh take `cfcore.transfer`'s linear fit on the nearest vertices."""
    from cfcore.transfer import transfer_matrix

    points = np.asarray(points, dtype=float).reshape(len(points), -1)
    targets = np.asarray(targets, dtype=float).reshape(len(targets), -1)[:, : points.shape[1]]
    return transfer_matrix(points, targets, simplices=np.asarray(cells, dtype=np.int64))


def element_means(basis_q: CellBasis, q: np.ndarray) -> np.ndarray:
    """(n_elements, d) element means of a vector field on the flux space."""
    val = np.asarray(basis_q.interpolate(q))  # (d, n_elements, n_qp)
    dx = basis_q.dx
    return (np.sum(val * dx[None], axis=2) / dx.sum(axis=1)[None]).T


def flux_to_vertices(basis_q: CellBasis) -> Callable[[np.ndarray], np.ndarray]:
    """q on the flux space -> (N_vertices, d) volume-weighted vertex means of element means."""
    A = element_to_vertex(basis_q.mesh)

    def at_points(q: np.ndarray) -> np.ndarray:
        return A @ element_means(basis_q, np.asarray(q, dtype=float))

    return at_points


def meshio_cells(mesh: Mesh, cell_type: str) -> list:
    """meshio cell blocks of the vertex mesh."""
    return [(cell_type, np.ascontiguousarray(mesh.t.T))]
