"""Baumeister-Hamill Cattaneo references: quadrature, images, energy, C/F series at F_T = 0."""

import numpy as np
import pytest
from scipy.special import i0e

from verification.exact._common import panel_quadrature
from verification.exact.cf_series import cf_slab_step
from verification.exact.hyperbolic import cattaneo_step_bar, phi_bh, theta_bh, theta_slab

# Carey-Tsai bar (docs/scenes.md#chapter-5): L = 1, k = 0.5, rho = c = 1, tau = 0.5, c_T = 1
K, RHO, C, TAU, L = 0.5, 1.0, 1.0, 0.5, 1.0


def test_quadrature_converged():
    eta = np.linspace(0.0, 4.0, 41)
    beta = np.full_like(eta, 6.0)
    diff = np.max(np.abs(theta_bh(eta, beta, order=24) - theta_bh(eta, beta, order=48)))
    assert diff < 1e-14, f"order 24 vs 48: {diff:.2e}"


@pytest.mark.parametrize("eta", [0.05, 0.5, 2.0])
def test_front_values(eta):
    # just behind the front theta and phi both equal e^-eta (the jump carried by the wave)
    beta = eta * (1 + 1e-9)
    assert abs(theta_bh(eta, beta) - np.exp(-eta)) < 1e-8
    assert abs(phi_bh(eta, beta) - np.exp(-eta)) < 1e-8
    assert theta_bh(eta, eta * (1 - 1e-9)) == 0.0


@pytest.mark.parametrize("beta", [0.3, 1.0, 3.0])
def test_energy_balance(beta):
    # int_0^beta theta d eta = int_0^beta phi(0, b) db: stored energy = wall heat input
    stored = panel_quadrature(
        lambda e: theta_bh(e, np.full_like(e, beta)), [0.0], [beta], panels=8
    )[0]
    injected = panel_quadrature(lambda b: i0e(b), [0.0], [beta], panels=8)[0]
    assert abs(stored - injected) < 1e-12, f"{stored} vs {injected}"


def test_insulated_wall_overshoot():
    # docs/references.md#hyperbolic: peak theta at the insulated wall ~1.42 (l = 0.5), 1.153
    # (carey-tsai)
    beta = np.linspace(0.01, 6.0, 6000)
    peak05 = theta_slab(np.full_like(beta, 0.5), beta, 0.5).max()
    peak1 = theta_slab(np.full_like(beta, 1.0), beta, 1.0).max()
    assert abs(peak05 - 1.42) < 5e-3 and abs(peak1 - 1.153) < 1e-3, (peak05, peak1)


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
@pytest.mark.parametrize("t", [0.5, 1.5, 2.6])
def test_images_match_cf_series_at_ft0(far_end, t):
    x = np.linspace(0.0, L, 81)
    ref = cattaneo_step_bar(x, t, K, RHO, C, TAU, L, 0.0, 1.0, far_end)
    ser = cf_slab_step(x, t, K, RHO, C, TAU, 0.0, L, 0.0, 1.0, far_end, n_modes=100000)
    # front (c_T = 1) at x = t mod reflections: stay 0.1 away
    front = np.minimum(np.abs(x - t % 2.0), np.abs(x - (2.0 - t % 2.0)))
    off = front > 0.1
    errT = np.max(np.abs(ref.T - ser.T)[off])
    errq = np.max(np.abs(ref.q - ser.q)[off]) / (K / np.sqrt(K * TAU))
    assert errT < 1e-5 and errq < 1e-5, f"BH vs series: T {errT:.2e}, q {errq:.2e}"


def test_dimensional_wrapper_scales():
    x = np.array([0.1, 0.3]) * 2.0
    f = cattaneo_step_bar(x, 0.4, 2.0, 1.0, 1.0, 0.5, np.inf, 10.0, 20.0)
    eta, beta = x / (2 * np.sqrt(2.0 * 0.5)), 0.4 / (2 * 0.5)
    assert np.allclose(f.T, 10.0 + 10.0 * theta_bh(eta, beta), rtol=0, atol=1e-13)
    assert np.allclose(f.q, 2.0 * 10.0 / np.sqrt(1.0) * phi_bh(eta, beta), rtol=0, atol=1e-13)
