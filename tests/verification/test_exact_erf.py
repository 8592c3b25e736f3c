"""Fourier step references: erf half-space and the image-sum bar."""

import numpy as np
import pytest

from verification.exact.erf import (
    bar_step,
    bar_step_flux,
    semi_infinite_step,
    semi_infinite_step_flux,
)

ALPHA, K, L, TS = 10.0, 10.0, 1.0, 100.0


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
@pytest.mark.parametrize("t", [0.0005, 0.005])
def test_images_reduce_to_erf_for_long_bar(far_end, t):
    x = np.linspace(0.0, 1.0, 201)
    exact = semi_infinite_step(x, t, ALPHA, 0.0, TS)
    err = np.max(np.abs(bar_step(x, t, ALPHA, 100.0, 0.0, TS, far_end) - exact)) / TS
    assert err < 1e-14, f"long-bar image sum differs from erf by {err:.2e}"


def test_thesis_bar_is_not_semi_infinite():
    # docs/references.md#erf: plain erf has a ~9e-4 relative-L2 floor on the L = 1, t = 0.005 bar
    x = np.linspace(0.0, L, 401)
    bar = bar_step(x, 0.005, ALPHA, L, 0.0, TS)
    rel = np.linalg.norm(bar - semi_infinite_step(x, 0.005, ALPHA, 0.0, TS)) / np.linalg.norm(bar)
    assert 8e-4 < rel < 9.5e-4, f"erf floor on the thesis bar: {rel:.3e}"


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
@pytest.mark.parametrize("t", [0.01, 0.05, 0.5])
def test_bar_boundary_conditions(far_end, t):
    T0 = bar_step(0.0, t, ALPHA, L, 0.0, TS, far_end)
    assert abs(T0 - TS) < 1e-12
    if far_end == "insulated":
        qL = bar_step_flux(L, t, K, ALPHA, L, 0.0, TS, far_end)
        assert abs(qL) < 1e-12 * K * TS
    else:
        assert abs(bar_step(L, t, ALPHA, L, 0.0, TS, far_end)) < 1e-12 * TS


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
def test_bar_solves_heat_equation_and_flux_matches_gradient(far_end):
    x = np.linspace(0.1, 0.9, 9)
    t, h, dt = 0.02, 1e-4, 1e-6

    def T(xx, tt):
        return bar_step(xx, tt, ALPHA, L, 0.0, TS, far_end)

    T_t = (T(x, t + dt) - T(x, t - dt)) / (2 * dt)
    T_xx = (T(x + h, t) - 2 * T(x, t) + T(x - h, t)) / h**2
    res = np.max(np.abs(T_t - ALPHA * T_xx)) / np.max(np.abs(T_t))
    assert res < 1e-5, f"heat-equation residual {res:.2e}"
    q_fd = -K * (T(x + h, t) - T(x - h, t)) / (2 * h)
    q = bar_step_flux(x, t, K, ALPHA, L, 0.0, TS, far_end)
    err = np.max(np.abs(q - q_fd)) / np.max(np.abs(q))
    assert err < 1e-7, f"flux vs -k dT/dx: {err:.2e}"


@pytest.mark.parametrize("t", [1e-4, 1e-2])
def test_surface_flux_formula(t):
    q0 = semi_infinite_step_flux(0.0, t, K, ALPHA, 0.0, TS)
    assert abs(q0 - K * TS / np.sqrt(np.pi * ALPHA * t)) < 1e-12 * q0
