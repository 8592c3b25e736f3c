"""Meshes (skfem built-ins, gmsh disc / annulus / .geo) and the Discretisation output maps."""

import meshio
import numpy as np
import pytest

from cfcore.march import solve_steady
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Scene, TimeSettings
from fem_reference import build_system, discretise
from fem_reference.meshes import build_mesh

GEO = """
SetFactory("OpenCASCADE");
Rectangle(1) = {0, 0, 0, 2, 1};
Physical Surface("body") = {1};
Physical Curve("hot") = {4};
Physical Curve("cold") = {2};
"""


@pytest.mark.parametrize("domain,res,n_el_min", [
    (Domain("interval", (2.0,)), 50, 50),
    (Domain("rectangle", (2.0, 1.0)), 20, 2 * 20 * 10),
    (Domain("box", (1.0, 1.0, 0.5)), 4, 6 * 4 * 4 * 2),
])
def test_tensor_mesh_resolution(domain, res, n_el_min):
    mesh = build_mesh(domain, res)
    assert mesh.t.shape[1] == n_el_min  # resolution spacings along the longest side
    assert set(mesh.boundaries) == set(domain.sides)


@pytest.mark.parametrize("shape", ["disc", "annulus"])
def test_gmsh_circles(shape):
    dom = Domain(shape, radius=0.1, inner_radius=0.05 if shape == "annulus" else 0.0)
    mesh = build_mesh(dom, 20)
    assert set(mesh.boundaries) == set(dom.sides)
    for side, r in (("outer", 0.1), ("inner", 0.05)):
        if side in mesh.boundaries:
            pts = mesh.p[:, mesh.facets[:, mesh.boundaries[side]]]
            assert np.allclose(np.hypot(pts[0], pts[1]), r, rtol=1e-9)
    covered = np.concatenate(list(mesh.boundaries.values()))
    assert np.array_equal(np.sort(covered), mesh.boundary_facets())
    h = np.linalg.norm(np.diff(mesh.p[:, mesh.facets], axis=1), axis=0)
    assert 0.5 * 0.01 < np.median(h) < 1.5 * 0.01  # h = diameter / resolution


def test_user_geo_file_linear_solution(tmp_path):
    """.geo with physical names: T = 1 on 'hot' (x = 0), 0 on 'cold' (x = 2) gives 1 - x/2."""
    geo = tmp_path / "plate.geo"
    geo.write_text(GEO)
    mat = Material(3.0, 1.0, 1.0)
    scene = Scene("g", "g", mat, Domain("gmsh", file=str(geo)),
                  boundaries=(Boundary("hot", "temperature", 1.0),
                              Boundary("cold", "temperature", 0.0)),
                  time=TimeSettings(1.0, 1.0, probes=((0.3, 0.4), (1.7, 0.9))))
    disc = discretise(scene, 10)
    u = solve_steady(build_system(disc, mat))
    assert np.abs(disc.probe_matrix @ u - np.array([0.85, 0.15])).max() < 1e-12
    # flux -k dT/dx = 1.5 everywhere, at the vertices too
    q = disc.flux_at_points(build_system(disc, mat).total_flux(u))
    assert np.abs(q - np.array([1.5, 0.0])).max() < 1e-12


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_output_maps(element, tmp_path):
    scene = Scene("o", "o", Material(1.0, 1.0, 1.0), Domain("rectangle", (1.0, 0.5)),
                  boundaries=(Boundary("left", "temperature", value=lambda p: 2 * p[:, 1]),
                              Boundary("right", "temperature", value=lambda p: 3 + 2 * p[:, 1]),
                              Boundary("top", "flux", 2.0), Boundary("bottom", "flux", -2.0)),
                  time=TimeSettings(1.0, 1.0, probes=tuple((x, 0.2) for x in
                                                           np.linspace(0, 1, 4500))))
    disc = discretise(scene, 8, element=element)
    u = solve_steady(build_system(disc, scene.material))
    exact = 3 * disc.points[:, 0] + 2 * disc.points[:, 1]  # T = 3x + 2y is in P1
    assert np.abs(disc.point_values @ u - exact).max() < 1e-12
    assert disc.probe_matrix.shape == (4500, len(u))  # located in chunks of 2000
    assert np.abs(disc.probe_matrix @ u - (3 * np.linspace(0, 1, 4500) + 0.4)).max() < 1e-12
    mesh = meshio.Mesh(disc.points, disc.cells, point_data={"T": disc.point_values @ u})
    mesh.write(tmp_path / "t.vtu")
    back = meshio.read(tmp_path / "t.vtu")
    assert back.cells[0].data.shape == (2 * 8 * 4, 3)
    assert disc.info["n_elements"] == 64 and disc.info["element"] == element


@pytest.mark.parametrize("domain", [Domain("rectangle", (1.0, 0.5)), Domain("disc", radius=0.1),
                                    Domain("interval", (1.0,))])
@pytest.mark.parametrize("element", ["P1", "P2"])
def test_probe_at_a_vertex_reads_the_vertex(domain, element):
    """FE probes evaluate the basis: at a vertex they return its value."""
    sc = Scene("v", "v", Material(1.0, 1.0, 1.0), domain, time=TimeSettings(1.0, 1.0))
    points = discretise(sc, 12, element=element).points
    idx = np.random.default_rng(5).choice(len(points), min(25, len(points)), replace=False)
    sc = Scene("v", "v", sc.material, domain,
               time=TimeSettings(1.0, 1.0, probes=tuple(map(tuple, points[idx]))))
    disc = discretise(sc, 12, element=element)
    u = np.random.default_rng(6).random(disc.probe_matrix.shape[1])
    err = np.abs(disc.probe_matrix @ u - (disc.point_values @ u)[idx]).max()
    assert err < 1e-9, f"{domain.shape} {element}: probe at vertices off by {err:.3e}"


@pytest.mark.parametrize("domain", [Domain("rectangle", (1.0, 0.5)), Domain("disc", radius=0.1)])
def test_vertex_field_transfer_is_the_p1_basis(domain):
    """A P1 vertex field (points + cells, as cached) evaluated at targets: equal to the
    basis' own probes inside, the node value at nodes, linear fields exact everywhere."""
    from fem_reference.outputs import vertex_field_transfer

    sc = Scene("v", "v", Material(1.0, 1.0, 1.0), domain,
               time=TimeSettings(1.0, 1.0, probes=((0.05, 0.02),)))
    disc = discretise(sc, 10)
    cells = disc.cells[0][1]
    rng = np.random.default_rng(8)
    lo, hi = disc.points.min(axis=0), disc.points.max(axis=0)
    y = lo + (hi - lo) * rng.random((300, 2))
    if domain.shape == "disc":
        y = y[np.linalg.norm(y, axis=1) < 0.1]
    y = np.concatenate([[[0.05, 0.02]], y])
    W = vertex_field_transfer(disc.points, cells, np.concatenate([y, disc.points[:7]]))
    u = rng.random(len(disc.points))
    assert np.abs((W @ u)[-7:] - u[:7]).max() < 1e-12
    lin = disc.points @ [2.0, -3.0] + 1.0
    err = np.abs((W @ lin)[:-7] - (y @ [2.0, -3.0] + 1.0)).max()
    assert err < 1e-12, f"linear field off by {err:.3e}"
    assert np.abs(W[:1] @ u - disc.probe_matrix @ u).max() < 1e-12
