"""Plane pulse: energy conservation, image factor 2 (E5), far-end image, Gaussian start."""

import numpy as np
import pytest

from verification.exact._common import panel_quadrature
from verification.exact.pulse import infinite_pulse, initial_profile, plane_pulse

ALPHA, Q, L = 1.0, 1.0, 0.5  # plane-pulse scene


@pytest.mark.parametrize("sigma", [0.0, 0.02])
@pytest.mark.parametrize("t", [0.001, 0.01, 0.2])
def test_energy_conserved_insulated_bar(sigma, t):
    E = panel_quadrature(
        lambda x: plane_pulse(x, t, ALPHA, Q, L=L, sigma=sigma), [0.0], [L], panels=64
    )[0]
    assert abs(E - Q) < 1e-8, f"integral of T = {E!r}"


def test_surface_image_doubles():
    x = np.linspace(0.0, 0.3, 31)
    half = plane_pulse(x, 0.005, ALPHA, Q)
    err = np.max(np.abs(half - 2.0 * infinite_pulse(x, 0.005, ALPHA, Q)))
    assert err < 1e-13


def test_far_end_image_floor():
    # docs/references.md#pulse: without the far-end image, a 7.6e-4 relative-L2 floor at t = 0.01
    x = np.linspace(0.0, L, 2001)
    bar = plane_pulse(x, 0.01, ALPHA, Q, L=L)
    rel = np.linalg.norm(bar - plane_pulse(x, 0.01, ALPHA, Q)) / np.linalg.norm(bar)
    assert abs(rel - 7.6e-4) < 0.05e-4, f"far-image floor {rel:.3e}"


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
def test_gaussian_start_is_shifted_pulse(far_end):
    sigma, t = 0.03, 0.004
    x = np.linspace(0.0, L, 51)
    t0 = sigma**2 / (2 * ALPHA)  # variance sigma^2 reached by a point pulse at t0
    a = plane_pulse(x, t, ALPHA, Q, L, far_end, sigma=sigma)
    b = plane_pulse(x, t + t0, ALPHA, Q, L, far_end)
    assert np.max(np.abs(a - b)) < 1e-12
    start = initial_profile(x, Q, sigma, L, far_end)
    free = 2 * Q / np.sqrt(2 * np.pi * sigma**2) * np.exp(-(x**2) / (2 * sigma**2))
    assert np.max(np.abs(start - free)) < 1e-12


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
def test_bar_pde_and_boundaries(far_end):
    t, h, dt = 0.01, 1e-4, 1e-7
    x = np.linspace(0.05, 0.45, 9)

    def T(xx, tt):
        return plane_pulse(xx, tt, ALPHA, Q, L, far_end)

    T_t = (T(x, t + dt) - T(x, t - dt)) / (2 * dt)
    T_xx = (T(x + h, t) - 2 * T(x, t) + T(x - h, t)) / h**2
    res = np.max(np.abs(T_t - ALPHA * T_xx)) / np.max(np.abs(T_t))
    assert res < 1e-5, f"heat-equation residual {res:.2e}"
    slope0 = (T(h, t) - T(-h, t)) / (2 * h)
    assert abs(slope0) < 1e-8
    if far_end == "cold":
        assert abs(T(L, t)) < 1e-14
    else:
        assert abs((T(L + h, t) - T(L - h, t)) / (2 * h)) < 1e-8
