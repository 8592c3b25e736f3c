"""Meshes for the scene domains: scikit-fem built-ins, gmsh discs, annuli and user files.

resolution = elements along the longest extent, h = extent / resolution
(docs/output-contract.md#cli), a disc's extent being its diameter. Boundaries carry the scene's
side names (left/right/bottom/top/front/back, outer/inner, or a gmsh file's physical names); gmsh
meshes come from `cfcore.meshing.gmsh_mesh`, shared with the MPS clouds.
"""

from __future__ import annotations

import numpy as np
from skfem import Mesh, MeshLine1, MeshTet, MeshTri

from cfcore.meshing import gmsh_mesh
from cfcore.scene import Domain, SceneError

CELL_TYPES = {MeshLine1: "line", MeshTri: "triangle", MeshTet: "tetra"}


def cell_type(mesh: Mesh) -> str:
    """meshio cell type name of a scikit-fem mesh."""
    return CELL_TYPES[type(mesh)]


def _divisions(length: float, h: float) -> int:
    return max(1, int(round(length / h)))


def _tensor_mesh(domain: Domain, resolution: int) -> Mesh:
    """Interval, rectangle or box with about `resolution` elements along the longest side."""
    size = tuple(float(s) for s in domain.size)
    h = domain.extent / resolution
    axes = [np.linspace(0.0, s, _divisions(s, h) + 1) for s in size]
    tol = 1e-9 * domain.extent
    mesh = {1: MeshLine1, 2: MeshTri, 3: MeshTet}[len(axes)].init_tensor(*axes)
    # side pairs (low, high) per axis: left/right, bottom/top, front/back
    names = (("left", "right"), ("bottom", "top"), ("front", "back"))
    tests = {}
    for k, (low, high) in enumerate(names[: len(axes)]):
        tests[low] = lambda x, k=k: x[k] < tol
        tests[high] = lambda x, k=k: x[k] > size[k] - tol
    return mesh.with_boundaries(tests)


def _gmsh_mesh(domain: Domain, resolution: int) -> Mesh:
    """The `cfcore.meshing` mesh of a disc, annulus or gmsh file as a scikit-fem mesh, its
    facet groups matched to the mesh's facets by their sorted node tuples."""
    sm = gmsh_mesh(domain, resolution)
    dim = sm.dim
    p = np.ascontiguousarray(sm.points.T)
    t = np.ascontiguousarray(sm.cells.T)
    mesh = _orient((MeshTri if dim == 2 else MeshTet)(p, t))
    facets = np.sort(mesh.facets, axis=0)
    n = mesh.p.shape[1]
    keys = facets[0].astype(np.int64)
    for row in facets[1:]:
        keys = keys * n + row
    order = np.argsort(keys)
    boundaries = {}
    for name, group in sm.facets.items():
        if not len(group):
            continue
        f = np.sort(group, axis=1).T
        fkeys = f[0].astype(np.int64)
        for row in f[1:]:
            fkeys = fkeys * n + row
        pos = order[np.searchsorted(keys, fkeys, sorter=order)]
        boundaries[name] = np.unique(pos)
    mesh = mesh.with_boundaries(boundaries)
    # physical groups of cells: element rows (same order as sm.cells), for material regions
    return mesh.with_subdomains(sm.cell_groups) if sm.cell_groups else mesh


def _orient(mesh: Mesh) -> Mesh:
    """Reorder cell nodes so every element has a positive Jacobian (gmsh may flip some)."""
    p, t = mesh.p, mesh.t.copy()
    edges = [p[:, t[i]] - p[:, t[0]] for i in range(1, t.shape[0])]
    if mesh.dim() == 2:
        det = edges[0][0] * edges[1][1] - edges[0][1] * edges[1][0]
    else:
        det = np.einsum("ij,ij->j", edges[0], np.cross(edges[1], edges[2], axis=0))
    flip = det < 0
    t[[1, 2]] = np.where(flip, t[[2, 1]], t[[1, 2]])
    return type(mesh)(p, np.ascontiguousarray(t))


def build_mesh(domain: Domain, resolution: int) -> Mesh:
    """The scikit-fem mesh of a scene domain with named boundaries."""
    if resolution < 1:
        raise SceneError(f"discretization.resolution must be >= 1, got {resolution}")
    if domain.shape in ("interval", "rectangle", "box"):
        return _tensor_mesh(domain, resolution)
    if domain.shape in ("disc", "annulus", "gmsh"):
        return _gmsh_mesh(domain, resolution)
    raise SceneError(f"domain.shape: unknown shape {domain.shape!r}")


def mesh_size(mesh: Mesh) -> float:
    """Largest element edge length h."""
    edges = mesh.facets if mesh.dim() == 2 else getattr(mesh, "edges", mesh.facets)
    if mesh.dim() == 1:
        return float(np.max(np.abs(np.diff(mesh.p[0, mesh.t], axis=0))))
    d = mesh.p[:, edges[0]] - mesh.p[:, edges[1]]
    return float(np.max(np.linalg.norm(d, axis=0)))
