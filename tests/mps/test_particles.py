"""Particle sets: counts, volumes summing to the domain measure, tagged faces and normals."""

import numpy as np
import pytest

from cfcore.scene import Domain
from mps.geometry import particles_for
from mps.particles import lattice

LATTICES = [
    (Domain("interval", (1.0,)), 400, 401),
    (Domain("rectangle", (1.0, 0.5)), 20, 21 * 11),
    (Domain("box", (0.3, 0.2, 0.1)), 6, 7 * 5 * 3),
]


@pytest.mark.parametrize("domain,res,count", LATTICES)
def test_lattice_counts_volumes_faces(domain, res, count):
    p = lattice(domain, res)
    assert p.n == count
    assert abs(p.volumes.sum() / domain.measure - 1.0) < 1e-12
    for k, side in enumerate(domain.sides):
        # each side's face measures add up to the side's measure (product of other lengths)
        other = np.prod([L for m, L in enumerate(domain.size) if m != k // 2])
        rows = p.faces.on(side)
        assert abs(p.faces.measure[rows].sum() - other) < 1e-12 * other
        assert np.allclose(np.abs(p.faces.normal[rows][:, k // 2]), 1.0)


@pytest.mark.parametrize("n", [1, 2, 7, 50, 401])
def test_lattice_axis_is_linspace(n):
    """The lattice's axes are np.linspace(0, L, n + 1) bitwise (the same operations)."""
    from mps.particles import _axis

    for L in np.random.default_rng(n).uniform(1e-3, 1e3, 100).tolist() + [1.0, 0.37, 1e-300]:
        got, ref = _axis(L, n), np.linspace(0.0, L, n + 1)
        bad = np.flatnonzero(got != ref)
        assert bad.size == 0, f"L = {L!r}, n = {n}: {got[bad[:3]].tolist()} vs " \
            f"{ref[bad[:3]].tolist()}"


@pytest.mark.parametrize("domain,res,count", LATTICES)
def test_lattice_faces_point_outwards(domain, res, count):
    """Every face row's normal is -e_k on the low side of axis k and +e_k on the high one,
    its particle on that side, one row per (particle, side)."""
    p = lattice(domain, res)
    f = p.faces
    assert p.points.shape == (count, domain.dim) and f.side.dtype.kind == "U"
    for k, side in enumerate(domain.sides):
        axis, sign = k // 2, (-1.0 if k % 2 == 0 else 1.0)
        rows = f.on(side)
        expect = np.zeros((int(rows.sum()), domain.dim))
        expect[:, axis] = sign
        assert np.array_equal(f.normal[rows], expect), f"{side}: normals"
        edge = 0.0 if sign < 0 else domain.size[axis]
        assert np.all(p.points[f.index[rows], axis] == edge), f"{side}: off the side"
    assert len(set(zip(f.index.tolist(), f.side.tolist()))) == len(f.index)


def test_interval_spacing():
    p = lattice(Domain("interval", (1.0,)), 400)
    assert abs(p.h - 0.0025) < 1e-15
    assert np.allclose(np.diff(p.points[:, 0]), 0.0025, atol=1e-15)


@pytest.mark.parametrize("domain", [
    Domain("disc", radius=0.1),
    Domain("annulus", radius=0.1, inner_radius=0.05),
])
def test_gmsh_cloud_volumes_and_normals(domain):
    p = particles_for(domain, 20)
    # barycentric volumes plus the circular segments: exact to round-off (brief asks 1e-3)
    assert abs(p.volumes.sum() / domain.measure - 1.0) < 1e-12
    assert np.all(p.volumes > 0.0)
    radial = p.points[p.faces.index] / np.linalg.norm(p.points[p.faces.index], axis=1)[:, None]
    outward = np.einsum("md,md->m", p.faces.normal, radial)
    sign = np.where(p.faces.side == "inner", -1.0, 1.0)
    assert np.allclose(outward * sign, 1.0, atol=1e-12)
    for side, rho in (("outer", domain.radius), ("inner", domain.inner_radius)):
        rows = p.faces.on(side)
        if rho > 0:
            assert abs(p.faces.measure[rows].sum() / (2 * np.pi * rho) - 1.0) < 1e-12


def test_gmsh_geo_file_sides(tmp_path):
    geo = tmp_path / "plate.geo"
    geo.write_text(
        "Point(1) = {0, 0, 0}; Point(2) = {2, 0, 0}; Point(3) = {2, 1, 0};\n"
        "Point(4) = {0, 1, 0};\n"
        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
        "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
        'Physical Curve("hot") = {4}; Physical Curve("walls") = {1, 2, 3};\n'
        'Physical Surface("plate") = {1};\n'
    )
    p = particles_for(Domain("gmsh", file=str(geo)), 20)
    assert abs(p.volumes.sum() / 2.0 - 1.0) < 1e-12
    assert set(p.faces.sides) == {"hot", "walls"}
    hot = p.faces.on("hot")
    assert np.allclose(p.points[p.faces.index[hot], 0], 0.0, atol=1e-12)
    assert abs(p.faces.measure[hot].sum() - 1.0) < 1e-12
    assert np.allclose(p.faces.normal[hot], [-1.0, 0.0], atol=1e-12)
    assert abs(p.h - 0.1) < 1e-15
