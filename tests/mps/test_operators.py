"""MPS operators: corrected gradient exact for linear fields, the thesis's raw-gradient error,
Laplacians of quadratics."""

import numpy as np
import pytest

from cfcore.scene import Domain
from mps import operators as op
from mps.geometry import particles_for
from mps.kernels import reference_density
from mps.neighbours import find_neighbours

CLOUDS = [
    (Domain("interval", (1.0,)), 40),
    (Domain("rectangle", (1.0, 0.5)), 20),
    (Domain("box", (1.0, 1.0, 1.0)), 6),
    (Domain("disc", radius=0.1), 16),
    (Domain("annulus", radius=0.1, inner_radius=0.05), 20),
]


@pytest.mark.parametrize("domain,res", CLOUDS)
@pytest.mark.parametrize("r_e", [1.05, 2.1])
@pytest.mark.parametrize("kind", ["thesis", "quadratic"])
def test_corrected_gradient_exact_for_linear(domain, res, r_e, kind):
    p = particles_for(domain, res)
    if r_e == 1.05 and not p.is_lattice:
        pytest.skip("r_e = 1.05 h leaves cloud particles with collinear neighbours")
    nb = find_neighbours(p.points, r_e * p.h, kind)
    a = np.array([0.3, -1.2, 0.7])[: p.dim]
    g = (op.corrected_gradient(nb, p.dim) @ (p.points @ a + 2.0)).reshape(p.dim, -1).T
    err = np.abs(g - a).max()  # every particle, boundary ones included
    assert err < 1e-12, err


@pytest.mark.parametrize("r_e,expected", [(1.05, 4.0 / 3.0), (2.1, None)])
def test_raw_gradient_two_row_strip(r_e, expected):
    """Thesis quasi-1D strip, n0 = max n_i: d/dx of x comes out 4/3 at r_e = 1.05 h."""
    h = 0.1
    pts = np.array([[x, y] for x in np.arange(41) * h for y in (0.0, h)])
    nb = find_neighbours(pts, r_e * h)
    g = (op.raw_gradient(nb, nb.density().max(), 2) @ pts[:, 0])[: len(pts)]
    inner = (pts[:, 0] > 1.0) & (pts[:, 0] < 3.0)
    if expected is None:
        # closed form at r_e = 2.1 h: neighbours at h, 2h (row) and h sqrt2, h sqrt5 > r_e
        w = lambda r: r_e / r - 1.0  # noqa: E731
        row = 2 * w(1.0) + 2 * w(2.0)
        dxx = 2 * w(1.0) + 2 * w(2.0) + 2 * w(np.sqrt(2.0)) * 0.5
        n_max = row + w(1.0) + 2 * w(np.sqrt(2.0))
        expected = 2.0 * dxx / n_max
    assert np.abs(g[inner] - expected).max() < 1e-12, g[inner]
    corrected = (op.corrected_gradient(nb, 2) @ pts[:, 0])[: len(pts)]
    assert np.abs(corrected - 1.0).max() < 1e-12


@pytest.mark.parametrize("domain,res", CLOUDS[:3])
def test_mps_laplacian_quadratic_interior_lattice(domain, res):
    """lap(|x|^2) = 2d exactly where the kernel is untruncated (n0, lambda of the lattice).

    Bound: 1e-9 relative (round-off amplified by 1/h^2)."""
    p = particles_for(domain, res)
    r_e = 2.1 * p.h
    nb = find_neighbours(p.points, r_e)
    n0, lam = reference_density(p.h, r_e, p.dim)
    phi = np.sum(p.points**2, axis=1) + 0.5 * p.points[:, 0]
    lap = op.mps_laplacian(nb, n0, lam, p.dim) @ phi
    size = np.asarray(domain.size)
    interior = np.all((p.points > r_e) & (p.points < size - r_e), axis=1)
    assert interior.sum() > 0
    err = np.abs(lap[interior] - 2 * p.dim).max() / (2 * p.dim)
    assert err < 1e-9, err
    # next to walls the MPS Laplacian is not consistent: the error is O(1/h)
    assert np.abs(lap[~interior] - 2 * p.dim).max() > 1.0


@pytest.mark.parametrize("domain,res", CLOUDS[:4])
def test_corrected_laplacian_exact_for_quadratics(domain, res):
    """Least-squares Laplacian: exact on all particles; bound 1e-9 relative (round-off / h^2)."""
    p = particles_for(domain, res)
    nb = find_neighbours(p.points, 2.1 * p.h)
    x = p.points / p.h / res  # O(1) coordinates
    phi = np.sum(x**2, axis=1) + (x[:, 0] * x[:, -1] if p.dim > 1 else 0.0) + x[:, 0]
    scale = (p.h * res) ** 2
    lap = (op.corrected_laplacian(nb, p.h) @ phi) * scale
    err = np.abs(lap - 2 * p.dim).max() / (2 * p.dim)
    assert err < 1e-9, err


def test_number_density_reference():
    n0, lam = reference_density(1.0, 2.1, 2)
    # 4 neighbours at 1 (w = 1.1), 4 at sqrt2, 4 at 2 (w = 0.05)
    w2 = 2.1 / np.sqrt(2.0) - 1.0
    assert abs(n0 - (4 * 1.1 + 4 * w2 + 4 * 0.05)) < 1e-14
    assert abs(lam - (4 * 1.1 + 8 * w2 + 16 * 0.05) / n0) < 1e-14
