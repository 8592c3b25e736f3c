"""cfcore.meshing: the one gmsh mesher of both solvers (sizes, side names, errors)."""

import ast
from pathlib import Path

import numpy as np
import pytest

from cfcore.meshing import gmsh_mesh, is_mesh_file
from cfcore.scene import Domain, SceneError
from fem_reference.meshes import build_mesh
from mps.geometry import particles_for

ROOT = Path(__file__).resolve().parents[2]
SQUARE = """Point(1) = {0,0,0%s}; Point(2) = {1,0,0}; Point(3) = {1,1,0}; Point(4) = {0,1,0};
Line(1) = {1,2}; Line(2) = {2,3}; Line(3) = {3,4}; Line(4) = {4,1};
Curve Loop(1) = {1,2,3,4}; Plane Surface(1) = {1};
Physical Curve("bottom-right") = {1, 2}; Physical Curve(7) = {3, 4};
"""


@pytest.mark.parametrize("domain,names", [
    (Domain("disc", radius=0.1), {"outer"}),
    (Domain("annulus", radius=0.1, inner_radius=0.05), {"outer", "inner"}),
])
def test_circles_named_by_radius(domain, names):
    m = gmsh_mesh(domain, 20)
    assert set(m.facets) == names
    assert m.h == pytest.approx(0.2 / 20, rel=1e-15)
    for name, radius in (("outer", 0.1), ("inner", 0.05)):
        if name in names:
            r = np.linalg.norm(m.points[m.side_nodes()[name]], axis=1)
            assert np.abs(r - radius).max() < 1e-12 * radius, (name, np.abs(r - radius).max())


@pytest.mark.parametrize("domain", [Domain("disc", radius=0.1),
                                    Domain("annulus", radius=0.1, inner_radius=0.05)])
def test_particles_and_elements_share_the_nodes(domain):
    """One mesher: the MPS cloud is exactly the FEM mesh's vertex set."""
    p = particles_for(domain, 16)
    mesh = build_mesh(domain, 16)
    assert np.array_equal(p.points, mesh.p.T), (p.points.shape, mesh.p.shape)
    assert set(p.faces.sides) == set(mesh.boundaries)


def test_unnamed_group_and_local_sizes(tmp_path):
    """An unnamed group is 'boundary-<tag>'; boundary edges never exceed h; a file's finer
    local size (0.01 at the origin) is kept: the old MPS lower bound 0.5 h would clamp it."""
    plain, fine = tmp_path / "plain.geo", tmp_path / "fine.geo"
    plain.write_text(SQUARE % "")
    fine.write_text(SQUARE % ", 0.01")
    a = gmsh_mesh(Domain("gmsh", file=str(plain)), 8)
    b = gmsh_mesh(Domain("gmsh", file=str(fine)), 8)
    assert set(a.facets) == {"bottom-right", "boundary-7"}
    for m in (a, b):
        f = np.concatenate(list(m.facets.values()))
        edge = np.linalg.norm(m.points[f[:, 1]] - m.points[f[:, 0]], axis=1)
        assert edge.max() <= a.h * (1 + 1e-6), edge.max()
    f = np.concatenate(list(b.facets.values()))
    at_origin = (np.linalg.norm(b.points[f], axis=2) < 1e-12).any(axis=1)
    shortest = np.linalg.norm(b.points[f[at_origin, 1]] - b.points[f[at_origin, 0]], axis=1)
    assert shortest.max() < 0.5 * b.h, (shortest, b.h)  # measured 0.050, 0.028 at h = 0.125


def test_msh_file_is_read_as_it_is(tmp_path):
    import meshio

    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    path = tmp_path / "two.msh"
    meshio.write(path, meshio.Mesh(pts, [("triangle", np.array([[0, 1, 2], [0, 2, 3]]))]),
                 file_format="gmsh22", binary=False)
    dom = Domain("gmsh", file=str(path))
    assert is_mesh_file(dom)
    m = gmsh_mesh(dom, 50)  # a resolution that would re-mesh finely
    assert m.points.shape == (4, 2) and m.cells.shape == (2, 3)


@pytest.mark.parametrize("build", [particles_for, build_mesh], ids=["mps", "fem"])
def test_gmsh_failures_are_scene_errors(tmp_path, build):
    bad = tmp_path / "bad.geo"
    bad.write_text("Point(1) = {0,0,0,1}; Plane Surface(1) = {99};\n")
    with pytest.raises(SceneError, match="domain.file: gmsh failed"):
        build(Domain("gmsh", file=str(bad)), 8)
    with pytest.raises(SceneError, match="no such gmsh file"):
        build(Domain("gmsh", file=str(tmp_path / "nope.geo")), 8)


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def test_one_module_imports_gmsh():
    users = sorted(str(p.relative_to(ROOT)) for pkg in ("cfcore", "mps", "fem_reference",
                                                         "verification", "reports")
                   for p in (ROOT / pkg).rglob("*.py") if "gmsh" in _imports(p))
    assert users == ["cfcore/meshing.py"], users


def test_particles_do_not_import_the_cloud():
    assert not {"mps.cloud", "mps.geometry"} & _imports(ROOT / "mps" / "particles.py")
