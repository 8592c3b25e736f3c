"""Pairwise MPS with several materials: series (harmonic) edge conductances, cell-share heat
capacities (`cfcore.regions`, docs/mps.md#regions).

An edge e = (i, j) of length l crossing materials with fractions f_m of its length carries
the series conductance of the segment (the two-point flux of the exact 1D steady profile):

    k_e = l / integral ds / k(s) = 1 / sum_m f_m / k_m,

which is the plain harmonic mean 2 k_i k_j / (k_i + k_j) for an interface at the edge's
midpoint (on the Voronoi face between two particles) and k of one material for an edge
inside it. In 2D and 3D that series value is averaged over the edge's Voronoi face (in
parallel across it): an edge running along an interface that halves its face gets
(k_1 + k_2) / 2 (measured: taking the edge's own line instead, k of one side, dropped the
rectangle MMS order to 1.40). A particle's heat capacity is the volume average of rho c
over its cell, rho c_i V_i = sum_m |cell_i cap Omega_m| rho c_m: on a lattice the clipped
box cell, on a cloud the mesh-dual shares |K| / (d + 1) of the cells K, each in the
material of its centroid. On a cloud the edge coefficient is the P1 stiffness with k per
cell, a_e k_e / l_e = -sum_K k_K K^K_ij, so k_e is that over the unweighted a_e / l_e.
Interfaces off the lattice's faces keep both rules (fractions of segments and cells); the
convergence studies measure what that costs (`verification.studies.matrix.region_studies`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore.region_system import Coefficients
from cfcore.regions import RegionMap
from cfcore.scene import Scene, SceneError
from mps.pairwise import Edges
from mps.particles import ParticleSet


def lattice_cells(points: np.ndarray, spacing, size) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper corners (N, d) of each lattice particle's box cell clipped to the
    domain [0, size]."""
    half = 0.5 * np.asarray(spacing, dtype=float)
    lo = np.maximum(points - half, 0.0)
    hi = np.minimum(points + half, np.asarray(size, dtype=float))
    return lo, hi


def _cell_index(rmap: RegionMap, particles: ParticleSet) -> np.ndarray:
    """Material of each cloud cell: box regions by its centroid, gmsh groups by its tag."""
    groups = particles.cell_groups or {}
    n_cells = len(particles.simplices)

    def group_of(name: str) -> np.ndarray:
        if name not in groups:
            raise SceneError(f"regions: no physical group {name!r} of cells in the mesh "
                             f"(groups: {', '.join(sorted(groups)) or 'none'})")
        mask = np.zeros(n_cells, dtype=bool)
        mask[groups[name]] = True
        return mask

    centroid = particles.points[particles.simplices].mean(axis=1)
    return rmap.index_of(centroid, group_of)


def cloud_parts(rmap: RegionMap, particles: ParticleSet, edges: Edges
                ) -> tuple[sp.csr_matrix, np.ndarray, np.ndarray]:
    """Q (n_edges x n_cells) with Q_eK = -K^K_ij (the P1 stiffness of cell K on edge e), the
    material of each cell and W (n x n_materials): particle i's mesh-dual volume in each
    material (|K| / (d + 1) of every cell K at i). a_e k_e / l_e = Q k_cell, a_e / l_e = Q 1."""
    x, cells = particles.points, particles.simplices
    d, n = x.shape[1], particles.n
    idx = _cell_index(rmap, particles)
    E = np.transpose(x[cells[:, 1:]] - x[cells[:, :1]], (0, 2, 1))
    inv = np.linalg.inv(E)
    grads = np.concatenate([-inv.sum(axis=1, keepdims=True), inv], axis=1)
    vol = np.abs(np.linalg.det(E)) / np.prod(np.arange(1, d + 1))
    a_loc, b_loc = np.triu_indices(d + 1, k=1)
    kij = vol[:, None] * np.einsum("kpd,kpd->kp", grads[:, a_loc], grads[:, b_loc])
    lo = np.minimum(cells[:, a_loc], cells[:, b_loc]).ravel()
    hi = np.maximum(cells[:, a_loc], cells[:, b_loc]).ravel()
    lookup = sp.csr_matrix((np.arange(edges.n) + 1.0, (edges.i, edges.j)), shape=(n, n))
    e = np.asarray(lookup[lo, hi]).ravel().astype(np.int64) - 1
    on = e >= 0
    owner = np.repeat(np.arange(len(cells)), len(a_loc))
    Q = sp.csr_matrix((-kij.ravel()[on], (e[on], owner[on])), shape=(edges.n, len(cells)))
    W = np.zeros((n, len(rmap.materials)))
    np.add.at(W, (cells.ravel(), np.repeat(idx, d + 1)), np.repeat(vol / (d + 1), d + 1))
    return Q, idx, W


def _cloud(rmap: RegionMap, particles: ParticleSet, edges: Edges
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """(rho c V per particle, conductance per edge, material per edge, {}) on a cloud."""
    Q, idx, W = cloud_parts(rmap, particles, edges)
    k_e = (Q @ rmap.values("k")[idx]) / (Q @ np.ones(len(idx)))
    if np.any(k_e <= 0.0):
        raise SceneError(f"regions: {int(np.sum(k_e <= 0))} cloud edge(s) get a non-positive "
                         "conductance at an interface (obtuse cells); refine the mesh there")
    # an edge's relaxation data: the material of a cell touching its first end
    mat_p = np.zeros(particles.n, dtype=np.int64)
    cells = particles.simplices
    mat_p[cells.ravel()] = np.repeat(idx, cells.shape[1])
    return W @ rmap.values("rc"), k_e, mat_p[edges.i], {}


def strip_fractions(rmap: RegionMap, particles: ParticleSet, edges: Edges, size
                    ) -> list[np.ndarray]:
    """Fractions (n_edges, n_materials) of M^(d-1) segments parallel to each lattice edge,
    through the midpoints of M equal strips per transverse axis of its (clipped) Voronoi
    face (M = 8 in 2D, 4 in 3D: a face split at its middle, an interface on a lattice line,
    is averaged exactly); in 1D the edge itself."""
    x, d = particles.points, particles.dim
    a, b = x[edges.i], x[edges.j]
    if d == 1:
        return [rmap.segment_fractions(a, b)]
    axis = np.argmax(np.abs(b - a), axis=1)
    half, size = 0.5 * np.asarray(particles.spacing), np.asarray(size, dtype=float)
    lo, hi = np.maximum(a - half, 0.0), np.minimum(a + half, size)
    M = 8 if d == 2 else 4
    mids = (np.arange(M) + 0.5) / M
    out = []
    for offsets in np.stack(np.meshgrid(*[mids] * (d - 1), indexing="ij"), -1).reshape(-1,
                                                                                        d - 1):
        shift = np.zeros_like(a)
        for e_axis in range(d):
            others = [m for m in range(d) if m != e_axis]
            on = axis == e_axis
            for m, o in zip(others, offsets):
                shift[on, m] = lo[on, m] + o * (hi[on, m] - lo[on, m]) - a[on, m]
        out.append(rmap.segment_fractions(a + shift, b + shift))
    return out


def series_mean(strips: list[np.ndarray], inv_k: np.ndarray) -> np.ndarray:
    """Face average of the strips' series conductances 1 / sum_m f_m / k_m (inv_k: 1 / k_m
    per material, or per edge and material)."""
    return sum(1.0 / np.sum(F * inv_k, axis=1) for F in strips) / len(strips)


def _edge_conductance(rmap: RegionMap, particles: ParticleSet, edges: Edges, size
                      ) -> tuple[np.ndarray, np.ndarray]:
    """Series conductance along each lattice edge averaged over its Voronoi face
    (`strip_fractions`), and the fractions of the edge itself in each material."""
    x = particles.points
    frac = rmap.segment_fractions(x[edges.i], x[edges.j])
    strips = strip_fractions(rmap, particles, edges, size)
    return series_mean(strips, 1.0 / rmap.values("k")), frac


def _lattice(rmap: RegionMap, particles: ParticleSet, edges: Edges, size
             ) -> tuple[np.ndarray, np.ndarray, np.ndarray, dict]:
    """(rho c V per particle, face-averaged series conductance per edge, majority material
    per edge, counts of cells split and edges cut by an interface)."""
    if not rmap.has_boxes_only:
        raise SceneError("regions: a gmsh physical group needs a gmsh domain")
    cell = lattice_shares(rmap, particles, size)
    rcV = cell @ rmap.values("rc") * particles.volumes
    k_e, frac = _edge_conductance(rmap, particles, edges, size)
    counts = {"split_cells": int(np.sum(cell.max(axis=1) < 1.0 - 1e-12)),
              "cut_edges": int(np.sum(frac.max(axis=1) < 1.0 - 1e-12)),
              "spacing": [float(s) for s in particles.spacing]}
    return rcV, k_e, np.argmax(frac, axis=1), counts


def lattice_shares(rmap: RegionMap, particles: ParticleSet, size) -> np.ndarray:
    """(n, n_materials) volume fraction of each lattice particle's clipped box cell."""
    return rmap.cell_fractions(*lattice_cells(particles.points, particles.spacing, size))


def pairwise_coefficients(scene: Scene, particles: ParticleSet, edges: Edges,
                          thickness: float) -> tuple[Coefficients, dict]:
    """Per-dof coefficients of the pairwise formulation and facts for result.json."""
    rmap = RegionMap(scene.material, scene.regions)
    if particles.is_lattice:
        rcV, k_e, mat_e, counts = _lattice(rmap, particles, edges, scene.domain.size)
    else:
        rcV, k_e, mat_e, counts = _cloud(rmap, particles, edges)
    co = Coefficients.from_materials(sp.diags(rcV * thickness), rmap.materials, mat_e, k_e)
    return co, {"regions": [r.name for r in scene.regions]} | counts
