"""The 3D box image solution against an independent cosine series, its energy, Rosenthal."""

from __future__ import annotations

import math

import numpy as np
import pytest

from verification.exact.box3d import gaussian_box, goldak_box, rosenthal_3d
from verification.exact.moving import PiecewiseLinearPath

K, RHO, C = 25.0, 7600.0, 658.0
ALPHA = K / (RHO * C)
SIZE = (0.02, 0.01, 0.004)
P = 200.0
RADII = np.array([0.0015, 0.0015, 0.001]) / math.sqrt(3.0)  # the symmetric Goldak check


def _series(points, t, radii, path, n_modes=(90, 50, 30), nodes=600):
    """Independent: per axis a cosine series of the folded Gaussian, decayed mode by mode;
    the product of the three 1D series at each source time, then Gauss-Legendre in t'
    graded towards t' = t (no images, no ln w panels)."""
    x = np.atleast_2d(points)
    u, wu = np.polynomial.legendre.leggauss(nodes)
    s = t * ((u + 1.0) / 2.0) ** 3  # t - t', clustered at 0 where the kernel is sharpest
    ws = wu * t * 1.5 * ((u + 1.0) / 2.0) ** 2
    centres = path.position(t - s)
    prod = np.ones((x.shape[0], s.size))
    for k in range(3):
        L, r, n = SIZE[k], radii[k], np.arange(n_modes[k])
        kn = n * math.pi / L
        a = np.where(n == 0, 1.0, 2.0) * math.sqrt(math.pi) * r / L * np.exp(-(kn * r) ** 2 / 4)
        modes = a[:, None] * np.cos(kn[:, None] * centres[None, :, k]) \
            * np.exp(-ALPHA * kn[:, None] ** 2 * s[None, :])  # (n, nodes)
        prod *= np.cos(x[:, k : k + 1] * kn[None, :]) @ modes
    return P / (RHO * C * math.pi**1.5 * np.prod(radii)) * (prod @ ws)


def _probe_points():
    rng = np.random.default_rng(3)
    pts = rng.random((60, 3)) * SIZE
    pts[:10, 2] = SIZE[2]  # on the top face
    return pts


@pytest.mark.parametrize("moving", [False, True])
def test_images_match_the_cosine_series(moving):
    start = (0.005, 0.005, 0.004)
    v = (0.01, 0.0, 0.0) if moving else (0.0, 0.0, 0.0)
    path = PiecewiseLinearPath.straight(start, v, 1.0)
    pts = _probe_points()
    t = 0.6
    exact = gaussian_box(pts, t, K, RHO, C, P, RADII, path, SIZE)
    series = _series(pts, t, RADII, path)
    err = np.max(np.abs(exact - series)) / np.max(np.abs(series))
    assert err < 1e-10, f"max relative difference {err:.3e}"  # measured 1.1e-14


@pytest.mark.parametrize("t", [0.05, 0.5, 1.0])
def test_stored_energy_is_power_times_time(t):
    """rho c int_box T = P t (Gauss-Legendre product rule on the box, 48 x 24 x 16)."""
    path = PiecewiseLinearPath.straight((0.005, 0.005, 0.004), (0.01, 0.0, 0.0), 1.0)
    axes, weights = [], []
    for L, n in zip(SIZE, (48, 24, 16)):
        u, w = np.polynomial.legendre.leggauss(n)
        axes.append(0.5 * L * (u + 1.0))
        weights.append(0.5 * L * w)
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    wgt = np.einsum("i,j,k->ijk", *weights).ravel()
    T = goldak_box(grid, t, K, RHO, C, P, 0.0015, 0.001, 0.0015, path, SIZE)
    stored = RHO * C * float(wgt @ T)
    assert abs(stored / (P * t) - 1.0) < 1e-6, f"stored {stored!r} vs P t {P * t!r}"


def test_rosenthal_is_the_late_time_limit_far_from_the_source():
    """A small Gaussian in a large block after a long run: at 1.5-3 mm from the source (many
    radii, far from the walls) the image sum approaches the 3D Rosenthal solution."""
    size = (0.2, 0.1, 0.05)
    v, t = 0.01, 8.0
    start = (0.02, 0.05, 0.05)
    path = PiecewiseLinearPath.straight(start, (v, 0.0, 0.0), t)
    r = np.full(3, 1e-4)
    now = np.array([start[0] + v * t, 0.05, 0.05])
    offsets = np.array([[0.002, 0.0, 0.0], [-0.003, 0.0, 0.0], [0.0, 0.002, 0.0],
                        [0.0, 0.0, -0.0015], [-0.002, 0.001, -0.001]])
    pts = now + offsets
    exact = gaussian_box(pts, t, K, RHO, C, P, r, path, size)
    ros = rosenthal_3d(pts, now, (v, 0.0, 0.0), K, RHO, C, P)
    err = np.max(np.abs(exact - ros) / ros)
    assert err < 2e-2, f"max relative difference {err:.3e}: {exact} vs {ros}"


def test_references_wire_the_box_images_for_the_symmetric_check_only():
    from dataclasses import replace

    from cfcore.catalogue import SceneCatalogue
    from verification.exact.references import reference_for

    cat = SceneCatalogue()
    check = cat.get("goldak-check")
    ref = reference_for(check)
    pts = _probe_points()
    path = PiecewiseLinearPath.from_legs(check.sources[0].position, check.sources[0].path)
    direct = goldak_box(pts, 0.7, K, RHO, C, P, 0.0015, 0.001, 0.0015, path, SIZE)
    assert ref is not None and np.allclose(ref(pts, 0.7), direct, rtol=1e-13, atol=0.0)
    assert reference_for(cat.get("gaussian-block")) is not None
    for sid in ("goldak-weld-fourier", "goldak-weld-cattaneo"):  # c_f != c_r; Cattaneo
        assert reference_for(cat.get(sid)) is None, sid
    sunk = replace(check, sources=(replace(check.sources[0], position=(0.005, 0.005, 0.003)),))
    assert reference_for(sunk) is None  # below the face the half ellipsoid is not a Gaussian
