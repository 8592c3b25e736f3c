"""Source sampling: renormalised power is exact, the thesis sampling drifts with resolution."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from cfcore.scene import Leg, SceneError, Source
from cfcore.sources import (
    SourceEvaluator,
    peak_to_power,
    power_profile,
    power_to_peak,
    pulse_deposit,
    shape_integral,
)

L, RS = 0.05, 0.002


def lattice(n: int, size=(L, L), thickness: float = 1.0):
    """Regular lattice with trapezoid (boundary-halved) volumes times the thickness."""
    axes = [np.linspace(0.0, s, n + 1) for s in size]
    grids = np.meshgrid(*axes, indexing="ij")
    points = np.column_stack([g.ravel() for g in grids])
    w = np.full(points.shape[0], thickness)
    for g, s in zip(grids, size):
        edge = np.isclose(g.ravel(), 0.0) | np.isclose(g.ravel(), s)
        w *= s / n
        w[edge] *= 0.5
    return points, w


@pytest.mark.parametrize("shape", ["gaussian", "truncated-gaussian", "uniform"])
@pytest.mark.parametrize("n", [25, 50, 100, 200])
def test_normalised_power_exact(shape, n):
    points, w = lattice(n, thickness=0.001)
    src = Source(shape, 628.3, (0.0251, 0.0243), RS)
    out = SourceEvaluator([src], points, w)(0.0)
    assert abs(out.sum() / 628.3 - 1.0) < 1e-12


@pytest.mark.parametrize("shape", ["truncated-gaussian", "uniform"])
def test_thesis_power_varies_with_resolution(shape):
    # thesis sampling q_max g(x_i) w_i: the discrete integral is not the stated power (E6)
    errors = []
    for n in (25, 50, 100, 200, 400):
        points, w = lattice(n)
        src = Source(shape, 10.0, (0.0251, 0.0243), RS)
        errors.append(SourceEvaluator([src], points, w, normalise=False)(0.0).sum() / 10 - 1)
    errors = np.array(errors)
    assert np.all(np.abs(errors) > 1e-5), errors
    assert np.ptp(errors) > 1e-2, errors


def test_thesis_gaussian_varies_with_resolution():
    # smooth profile: lattice sums converge fast, but h = r_s is still off by ~4e-5
    errors = []
    for n in (25, 100):
        points, w = lattice(n)
        src = Source("gaussian", 10.0, (0.0251, 0.0243), RS)
        errors.append(SourceEvaluator([src], points, w, normalise=False)(0.0).sum() / 10 - 1)
    assert abs(errors[0]) > 1e-5 and abs(errors[0] - errors[1]) > 1e-5, errors


@pytest.mark.parametrize("shape, factor", [("gaussian", 1.0),
                                           ("truncated-gaussian", 1 - math.exp(-1.0))])
def test_thesis_peak_from_stated_power(shape, factor):
    d = 0.001
    points, w = lattice(100, thickness=d)
    centre = (0.025, 0.025)  # a lattice point
    i = int(np.argmin(np.sum((points - centre) ** 2, axis=1)))
    out = SourceEvaluator([Source(shape, 628.3, centre, RS)], points, w, normalise=False,
                          thickness=d)(0.0)
    q_max = 628.3 / (math.pi * RS**2 * d * factor)  # docs/scenes.md#gaps conversion
    assert abs(out[i] / w[i] / q_max - 1.0) < 1e-12
    assert abs(power_to_peak(628.3, shape, RS, 2, d) / q_max - 1.0) < 1e-12


def test_source_at_edge_truncated_and_renormalised():
    points, w = lattice(100)
    src = Source("gaussian", 3.0, (0.0, 0.025), RS)
    assert abs(SourceEvaluator([src], points, w)(0.0).sum() - 3.0) < 1e-12
    thesis = SourceEvaluator([src], points, w, normalise=False)(0.0).sum()
    assert abs(thesis / 3.0 - 0.5) < 1e-3  # the thesis loses the half outside the plate


def square_path_source() -> Source:
    v = 0.025
    return Source("gaussian", 50.0, (0.0375, 0.0125), RS,
                  (Leg(1.0, (-v, 0.0)), Leg(2.0, (0.0, v)), Leg(3.0, (v, 0.0)),
                   Leg(4.0, (0.0, -v))))


@pytest.mark.parametrize("t", [0.0, 0.37, 1.0, 1.61, 2.5, 3.99])
def test_moving_gaussian_touches_only_its_reach(t):
    points, w = lattice(100)
    src = square_path_source()
    ev = SourceEvaluator([src], points, w)
    out = ev(t)
    c = src.position_at(t)
    r = np.sqrt(np.sum((points - c) ** 2, axis=1))
    reach = r <= 4 * RS
    assert ev.touched == int(reach.sum())
    # the disc of radius 4 r_s holds ~pi (4 r_s / h)^2 lattice points: 8% of the plate
    assert abs(ev.touched / (math.pi * (4 * RS / (L / 100)) ** 2) - 1.0) < 0.02
    assert ev.touched < 0.1 * points.shape[0]
    assert np.all(out[~reach] == 0.0)
    assert abs(out.sum() - 50.0) < 1e-12
    centroid = out @ points / out.sum()
    assert np.max(np.abs(centroid - c)) < 1e-9


def test_path_positions():
    src = square_path_source()
    corners = np.array([src.position_at(t) for t in (0.0, 1.0, 2.0, 3.0, 4.0, 5.0)])
    expect = [(0.0375, 0.0125), (0.0125, 0.0125), (0.0125, 0.0375), (0.0375, 0.0375),
              (0.0375, 0.0125), (0.0375, 0.0125)]
    assert np.max(np.abs(corners - np.array(expect))) < 1e-15


def test_window_and_power_profile():
    points, w = lattice(50)
    src = Source("gaussian", 7.0, (0.02, 0.03), RS, on=(1.0, 2.0))
    ev = SourceEvaluator([src], points, w)
    p = power_profile(ev, [0.5, 1.0, 1.5, 2.0, 2.5])
    assert np.max(np.abs(p - np.array([0.0, 7.0, 7.0, 7.0, 0.0]))) < 1e-12
    assert [ev.power(t) for t in (0.5, 1.5)] == [0.0, 7.0]
    ev(2.5)
    assert ev.touched == 0


def test_uniform_generation_density():
    points, w = lattice(20, size=(1.0, 0.5), thickness=0.01)
    src = Source("uniform", 3.0, (0.5, 0.25))
    ev = SourceEvaluator([src], points, w)
    assert np.array_equal(ev(0.0), 3.0 * w)
    assert abs(ev.power(0.0) - 3.0 * 0.5 * 0.01) < 1e-15


def test_uniform_disc_support():
    points, w = lattice(100)
    src = Source("uniform", 2.0, (0.02, 0.02), 0.005)
    out = SourceEvaluator([src], points, w)(0.0)
    inside = np.sum((points - 0.02) ** 2, axis=1) <= 0.005**2
    assert abs(out.sum() - 2.0) < 1e-12
    assert np.all(out[~inside] == 0.0) and np.ptp(out[inside] / w[inside]) < 1e-9


def test_narrow_source_falls_on_nearest_point():
    points, w = lattice(10)  # h = 5 mm, r_s = 0.1 mm: no point within the radius
    src = Source("truncated-gaussian", 1.5, (0.0051, 0.0049), 1e-4)
    out = SourceEvaluator([src], points, w)(0.0)
    assert np.count_nonzero(out) == 1 and out.sum() == 1.5
    assert np.allclose(points[np.argmax(out)], (0.005, 0.005))


def test_one_dimensional_points_and_stationary_cache():
    x = np.linspace(0.0, 1.0, 401)
    w = np.full(x.size, 0.0025)
    w[[0, -1]] *= 0.5
    ev = SourceEvaluator([Source("gaussian", 1.0, (0.3,), 0.02)], x, w)
    a, b = ev(0.0), ev(1.0)
    assert np.array_equal(a, b) and abs(a.sum() - 1.0) < 1e-12


def test_fem_quadrature_points():
    skfem = pytest.importorskip("skfem")
    errs = []
    for n in (20, 40):
        mesh = skfem.MeshTri.init_tensor(np.linspace(0, L, n + 1), np.linspace(0, L, n + 1))
        basis = skfem.Basis(mesh, skfem.ElementTriP1())
        qp = basis.mapping.F(basis.X)  # (2, elements, quadrature points)
        points = qp.reshape(2, -1).T
        weights = 0.002 * np.asarray(basis.dx).ravel()
        src = Source("gaussian", 9.0, (0.0213, 0.0301), RS)
        assert abs(SourceEvaluator([src], points, weights)(0.0).sum() - 9.0) < 1e-12
        thesis = SourceEvaluator([src], points, weights, normalise=False, thickness=0.002)
        errs.append(abs(thesis(0.0).sum() / 9.0 - 1.0))
    assert errs[0] > 1e-6 and errs[0] != errs[1], errs


@pytest.mark.parametrize("shape", ["gaussian", "truncated-gaussian", "uniform"])
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_shape_integral_against_quadrature(shape, dim):
    r = 0.3
    cut = np.inf if shape == "gaussian" else r
    g = (lambda s: 1.0) if shape == "uniform" else (lambda s: math.exp(-(s / r) ** 2))
    jac = {1: lambda s: 2.0, 2: lambda s: 2 * math.pi * s, 3: lambda s: 4 * math.pi * s**2}
    ref, _ = quad(lambda s: g(s) * jac[dim](s), 0.0, cut, epsabs=1e-14, epsrel=1e-13)
    assert abs(shape_integral(shape, r, dim) / ref - 1.0) < 1e-10
    assert abs(peak_to_power(2.0, shape, r, dim, 0.5) / (2.0 * ref * (0.5 if dim == 2 else 1))
               - 1.0) < 1e-10


def test_pulse_deposit_energy():
    x = np.linspace(0.0, 0.5, 501)
    w = np.full(x.size, 1e-3)
    w[[0, -1]] *= 0.5
    pulses = [Source("plane-pulse", 1.0, (0.0,)), Source("plane-pulse", 0.25, (0.10031,))]
    dT = pulse_deposit(pulses + [Source("gaussian", 5.0, (0.2,), 0.01)], x, w)
    assert abs(np.sum(w * dT) - 1.25) < 1e-15
    assert dT[0] == 1.0 / 5e-4 and dT[100] == 0.25 / 1e-3
    assert np.count_nonzero(dT) == 2


def test_pulse_later_than_zero_refused():
    with pytest.raises(SceneError, match="plane-pulse"):
        pulse_deposit([Source("plane-pulse", 1.0, (0.0,), on=(0.5, 1.0))], np.zeros((1, 1)),
                      np.ones(1))
