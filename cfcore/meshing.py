"""gmsh simplex meshes of discs, annuli and user .geo / .msh files: the one gmsh module.

Both solvers mesh through here: `mps.cloud` takes the nodes as particles, and
`fem_reference.meshes` the cells as elements (docs/fem.md#meshes). One set of rules:

- h = extent / resolution: a disc's or annulus's diameter, a file's longest bounding-box side;
- Mesh.MeshSizeMax = h, Mesh.MeshSizeFromCurvature = 0, no lower bound, so a file's own
  finer characteristic lengths are kept; a `.msh` file is read as it is, anything else gmsh
  opens (.geo, .brep, .step, ...) is meshed in its own dimension (2 or 3);
- boundary names: a disc's circle is `outer`, an annulus's hole `inner` (found by the
  curves' radii); a file's physical groups of dimension d - 1 by name (`boundary-<tag>` when
  unnamed);
- a file gmsh cannot read or mesh is a `SceneError` ("domain.file: gmsh failed: ..."),
  never a bare gmsh exception.

gmsh is imported when a mesh is made, so cfcore still imports without it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cfcore.scene import Domain, SceneError

_SIMPLEX = {2: 2, 3: 4}  # gmsh element types: 3-node triangle, 4-node tetrahedron


@dataclass(frozen=True)
class SimplexMesh:
    """points (N, d) used by the cells, numbered 0..N-1; cells (K, d+1) in gmsh's node order
    (not re-oriented); facets {side name: (F, d) node indices}; h the requested size."""

    points: np.ndarray
    cells: np.ndarray
    facets: dict[str, np.ndarray]
    h: float
    # {physical group name of dimension d: row indices into cells} (several materials)
    cell_groups: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def dim(self) -> int:
        """Spatial dimension d of the points."""
        return int(self.points.shape[1])

    def side_nodes(self) -> dict[str, np.ndarray]:
        """{side name: sorted unique node indices on it}."""
        return {name: np.unique(f) for name, f in self.facets.items()}


def is_mesh_file(domain: Domain) -> bool:
    """True when the domain is a ready .msh file (read as it is, not re-meshed)."""
    return domain.shape == "gmsh" and Path(domain.file).suffix.lower() == ".msh"


def _failed(what: str, exc: Exception) -> SceneError:
    return SceneError(f"{what}: gmsh failed: {' '.join(str(exc).split())}")


def _circles(gmsh: Any, domain: Domain) -> float:
    """Add the disc / annulus with named `outer` / `inner` curves; return h."""
    occ = gmsh.model.occ
    R, r_in = float(domain.radius), float(domain.inner_radius)
    outer = occ.addDisk(0.0, 0.0, 0.0, R, R)
    if domain.shape == "annulus":
        occ.cut([(2, outer)], [(2, occ.addDisk(0.0, 0.0, 0.0, r_in, r_in))])
    occ.synchronize()
    gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="domain")
    for name, radius in (("outer", R), ("inner", r_in)):
        curves = [t for _, t in gmsh.model.getEntities(1)
                  if abs(_curve_radius(gmsh, t) - radius) < 1e-6 * R]
        if curves and radius > 0.0:
            gmsh.model.addPhysicalGroup(1, curves, name=name)
    return domain.extent


def _curve_radius(gmsh: Any, tag: int) -> float:
    """Distance from the origin of a curve's parametric midpoint."""
    lo, hi = gmsh.model.getParametrizationBounds(1, tag)
    x = gmsh.model.getValue(1, tag, [0.5 * (lo[0] + hi[0])])
    return float(np.hypot(x[0], x[1]))


def _open_file(gmsh: Any, domain: Domain) -> float:
    """Open a user file; return its longest bounding-box side."""
    path = Path(domain.file)
    if not path.is_file():
        raise SceneError(f"domain.file: no such gmsh file {domain.file!r}")
    try:
        gmsh.open(str(path))
    except Exception as exc:  # gmsh raises a plain Exception for a file it cannot read
        raise _failed("domain.file", exc) from None
    bb = gmsh.model.getBoundingBox(-1, -1)
    return float(max(bb[3] - bb[0], bb[4] - bb[1], bb[5] - bb[2]))


def _extract(gmsh: Any, dim: int, h: float) -> SimplexMesh:
    """Nodes, simplices and named facet groups of the current gmsh model."""
    tags, coords, _ = gmsh.model.mesh.getNodes()
    types, elem_tags, conn = gmsh.model.mesh.getElements(dim)
    if _SIMPLEX[dim] not in list(types):
        raise SceneError("domain.file: the gmsh mesh has no triangles/tetrahedra "
                         "(simplices only)")
    lookup = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    lookup[tags.astype(np.int64)] = np.arange(tags.size)
    cells = lookup[np.asarray(conn[list(types).index(_SIMPLEX[dim])], dtype=np.int64)]
    cells = cells.reshape(-1, dim + 1)
    used = np.unique(cells)  # gmsh also returns geometry-only points
    renum = np.full(tags.size, -1, dtype=np.int64)
    renum[used] = np.arange(used.size)
    facets: dict[str, np.ndarray] = {}
    for gdim, gtag in gmsh.model.getPhysicalGroups(dim - 1):
        name = gmsh.model.getPhysicalName(gdim, gtag) or f"boundary-{gtag}"
        found = [np.zeros((0, dim), dtype=np.int64)]
        for entity in gmsh.model.getEntitiesForPhysicalGroup(gdim, gtag):
            etypes, _, enodes = gmsh.model.mesh.getElements(gdim, entity)
            for etype, en in zip(etypes, enodes, strict=True):
                per = gmsh.model.mesh.getElementProperties(etype)[3]
                f = renum[lookup[en.astype(np.int64)]].reshape(-1, per)[:, :dim]
                found.append(f[(f >= 0).all(axis=1)])
        facets[name] = np.concatenate(found)
    points = coords.reshape(-1, 3)[used, :dim].copy()
    groups = _cell_groups(gmsh, dim, np.asarray(elem_tags[list(types).index(_SIMPLEX[dim])],
                                                dtype=np.int64))
    return SimplexMesh(points, renum[cells], facets, float(h), groups)


def _cell_groups(gmsh: Any, dim: int, tags: np.ndarray) -> dict[str, np.ndarray]:
    """{name: cell rows} of the physical groups of dimension dim (`domain-<tag>` unnamed);
    tags are the simplices' gmsh element tags in the order of the cells."""
    row = np.full(int(tags.max()) + 1, -1, dtype=np.int64)
    row[tags] = np.arange(tags.size)
    out: dict[str, np.ndarray] = {}
    for gdim, gtag in gmsh.model.getPhysicalGroups(dim):
        name = gmsh.model.getPhysicalName(gdim, gtag) or f"domain-{gtag}"
        found = [np.zeros(0, dtype=np.int64)]
        for entity in gmsh.model.getEntitiesForPhysicalGroup(gdim, gtag):
            etypes, etags, _ = gmsh.model.mesh.getElements(gdim, entity)
            for etype, et in zip(etypes, etags, strict=True):
                if etype == _SIMPLEX[dim]:
                    found.append(row[np.asarray(et, dtype=np.int64)])
        out[name] = np.unique(np.concatenate(found))
    return out


def gmsh_mesh(domain: Domain, resolution: int) -> SimplexMesh:
    """Mesh a disc, an annulus or a gmsh file with h = extent / resolution (module doc)."""
    if int(resolution) < 1:
        raise SceneError(f"discretization.resolution must be >= 1, got {resolution}")
    if domain.shape not in ("disc", "annulus", "gmsh"):
        raise SceneError(f"domain.shape: gmsh meshes discs, annuli and files, not "
                         f"{domain.shape!r}")
    import gmsh

    # interruptible=False: gmsh's own SIGINT handler is set to SIG_DFL and never restored,
    # after which Ctrl-C killed the CLI with no message (measured on `run disc-fourier`)
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("domain")
        if domain.shape == "gmsh":
            h = _open_file(gmsh, domain) / int(resolution)
            dim = int(gmsh.model.getDimension())
            if dim not in (2, 3):
                raise SceneError(f"domain.file: {domain.file!r} has dimension {dim}, "
                                 "need 2 or 3")
        else:
            h = _circles(gmsh, domain) / int(resolution)
            dim = 2
        if not is_mesh_file(domain):
            gmsh.option.setNumber("Mesh.MeshSizeMax", h)
            gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
            try:
                gmsh.model.mesh.generate(dim)
            except Exception as exc:  # a geometry gmsh cannot mesh
                raise _failed("domain.file" if domain.shape == "gmsh" else "domain",
                              exc) from None
        return _extract(gmsh, dim, h)
    finally:
        gmsh.finalize()
