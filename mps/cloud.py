"""gmsh node clouds for discs, annuli and gmsh .geo/.msh files, with mesh-dual volumes.

The mesh comes from `cfcore.meshing.gmsh_mesh` (sizes, side names, errors as SceneError).

Volumes are barycentric (mesh-dual): V_i = sum over cells K touching i of |K| / (d + 1),
so sum_i V_i = |mesh|. On a disc or annulus the polygonal mesh misses the circular
segments between each boundary chord and its arc, |seg| = rho^2 (theta - sin theta) / 2,
theta = 2 arcsin(l / (2 rho)); half of each is added to (outer) or removed from (inner)
the chord's two nodes, so sum_i V_i = pi (R^2 - R_i^2) to round-off, and boundary faces
carry the arc length rho theta / 2 per node with the exact radial normal.
"""

from __future__ import annotations

import math

import numpy as np

from cfcore.meshing import gmsh_mesh
from cfcore.scene import Domain
from mps.particles import BoundaryFaces, ParticleSet


def _simplex_measure(x: np.ndarray) -> np.ndarray:
    """Measure of simplices with vertices x (K, m+1, d): sqrt(det(E^T E)) / m!."""
    e = x[:, 1:, :] - x[:, :1, :]
    gram = np.einsum("kad,kbd->kab", e, e)
    m = e.shape[1]
    return np.sqrt(np.maximum(np.linalg.det(gram), 0.0)) / math.factorial(m)


def boundary_facets(points: np.ndarray, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Facets (F, d) used by one cell only, and their outward unit normals (F, d)."""
    d = points.shape[1]
    local = [np.delete(np.arange(d + 1), k) for k in range(d + 1)]
    facets = np.concatenate([cells[:, loc] for loc in local])
    opposite = np.concatenate([cells[:, k] for k in range(d + 1)])
    key = np.sort(facets, axis=1)
    _, inv, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    once = counts[inv.ravel()] == 1
    facets, opposite = facets[once], opposite[once]
    x = points[facets]
    if d == 2:
        t = x[:, 1] - x[:, 0]
        n = np.stack([t[:, 1], -t[:, 0]], axis=1)
    else:
        n = np.cross(x[:, 1] - x[:, 0], x[:, 2] - x[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    inward = np.einsum("fd,fd->f", points[opposite] - x[:, 0], n) > 0.0
    n[inward] *= -1.0
    return facets, n


def gmsh_cloud(domain: Domain, resolution: int) -> ParticleSet:
    """Nodes of a gmsh mesh of size h = extent / resolution as particles (see module doc)."""
    mesh = gmsh_mesh(domain, resolution)
    points, cells, side_nodes, h = mesh.points, mesh.cells, mesh.side_nodes(), mesh.h
    n, d = points.shape
    measure = _simplex_measure(points[cells])
    volumes = np.bincount(cells.ravel(), np.repeat(measure / (d + 1), d + 1), minlength=n)

    facets, fnormal = boundary_facets(points, cells)
    fmeasure = _simplex_measure(points[facets])
    names = list(side_nodes) or ["boundary"]
    member = {k: np.isin(facets, v).all(axis=1) for k, v in side_nodes.items()}
    fside = np.full(len(facets), "boundary", dtype=object)
    for k in names[::-1]:
        if k in member:
            fside[member[k]] = k
    if domain.shape in ("disc", "annulus"):
        rho = np.linalg.norm(points[facets[:, 0]], axis=1)
        theta = 2.0 * np.arcsin(np.minimum(fmeasure / (2.0 * rho), 1.0))
        seg = 0.5 * rho**2 * (theta - np.sin(theta))
        sign = np.where(fside == "inner", -1.0, 1.0)
        volumes += np.bincount(facets.ravel(), np.repeat(sign * seg / d, d), minlength=n)
        fmeasure = rho * theta  # arc length

    # one row per (node, side): measure = sum of facet shares, normal = area-weighted mean
    node = facets.ravel()
    side = np.repeat(fside, d).astype(str)
    share = np.repeat(fmeasure / d, d)
    vec = np.repeat(fnormal * fmeasure[:, None], d, axis=0)
    key, inv = np.unique(np.stack([node.astype(str), side]), axis=1, return_inverse=True)
    inv = inv.ravel()
    idx = key[0].astype(np.int64)
    meas = np.bincount(inv, share)
    nvec = np.stack([np.bincount(inv, vec[:, c]) for c in range(d)], axis=1)
    if domain.shape in ("disc", "annulus"):
        radial = points[idx] / np.linalg.norm(points[idx], axis=1)[:, None]
        nvec = np.where((key[1] == "inner")[:, None], -radial, radial)
    nvec /= np.linalg.norm(nvec, axis=1)[:, None]
    faces = BoundaryFaces(idx, key[1].astype(str), nvec, meas)
    notes = (f"gmsh cloud: {n} nodes, {len(cells)} simplices, mesh size h = {h:g}",)
    return ParticleSet(points, volumes, h, faces, None, None, cells, notes,
                       mesh.cell_groups or None)
