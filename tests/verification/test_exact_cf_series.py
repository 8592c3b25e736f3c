"""C/F slab sine series: modal ODE solver, Fourier limit against the erf image bar."""

import mpmath as mp
import numpy as np
import pytest

from verification.exact.cf_series import cf_slab_step, mode_response
from verification.exact.erf import bar_step, bar_step_flux


def _mode_mp(mu2, t, alpha, tau, F_T, a0):
    """Reference a(t), a'(t) at 50 digits (plain two-exponential form, no branches)."""
    with mp.workdps(50):
        b = 1 + alpha * tau * F_T * mu2
        sD = mp.sqrt(mp.mpc(b * b - 4 * tau * alpha * mu2))
        r1, r2 = (-b + sD) / (2 * tau), (-b - sD) / (2 * tau)
        da0 = -alpha * F_T * mu2 * a0
        A = (da0 - r2 * a0) / (r1 - r2)
        B = a0 - A
        a = A * mp.exp(r1 * t) + B * mp.exp(r2 * t)
        da = A * r1 * mp.exp(r1 * t) + B * r2 * mp.exp(r2 * t)
        return float(mp.re(a)), float(mp.re(da))


@pytest.mark.parametrize("F_T", [0.0, 0.2, 0.7])
@pytest.mark.parametrize("scale", [1e-3, 0.999999999, 1.0 + 1e-12, 1.3, 50.0, 1e6])
def test_mode_response_against_high_precision(F_T, scale):
    alpha, tau, t = 0.8, 0.5, 0.37
    # scale 1 = critical damping for F_T = 0 (b^2 = 4 tau alpha mu^2 with b = 1)
    mu2 = scale / (4 * tau * alpha)
    if F_T > 0.0:
        b = 1 + alpha * tau * F_T * mu2
        if abs(b * b - 4 * tau * alpha * mu2) < 1e-30:
            pytest.skip("exactly critical")
    a, da = mode_response(np.array([mu2]), t, alpha, tau, F_T, np.array([1.0]))
    a_ref, da_ref = _mode_mp(mu2, t, alpha, tau, F_T, 1.0)
    assert abs(a[0] - a_ref) < 1e-12 and abs(da[0] - da_ref) < 1e-12 * max(1.0, abs(da_ref)), (
        a[0] - a_ref,
        da[0] - da_ref,
    )


def test_mode_response_exactly_critical():
    alpha, tau, t = 0.8, 0.5, 0.37
    mu2 = 1.0 / (4 * tau * alpha)
    a, da = mode_response(np.array([mu2]), t, alpha, tau, 0.0, np.array([1.0]))
    # a = e^{mt}(1 - m t) with m = -1/(2 tau), a'(0) = 0
    m = -1.0 / (2 * tau)
    assert abs(a[0] - np.exp(m * t) * (1 - m * t)) < 1e-14
    assert abs(da[0] - (-(m**2) * t * np.exp(m * t))) < 1e-14


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
@pytest.mark.parametrize("tau", [0.0, 0.05, 0.3])
def test_ft1_equals_erf_image_bar(far_end, tau):
    # erf-bar scene: k = 10, rho = c = 1, L = 1, T_s = 100, t = 0.005
    x = np.linspace(0.0, 1.0, 41)
    f = cf_slab_step(x, 0.005, 10.0, 1.0, 1.0, tau, 1.0, 1.0, 0.0, 100.0, far_end, 2000)
    T = bar_step(x, 0.005, 10.0, 1.0, 0.0, 100.0, far_end)
    q = bar_step_flux(x, 0.005, 10.0, 10.0, 1.0, 0.0, 100.0, far_end)
    errT = np.max(np.abs(f.T - T)) / 100.0
    errq = np.max(np.abs(f.q - q)[1:]) / np.max(np.abs(q[1:]))
    assert errT < 1e-12 and errq < 1e-11, f"T {errT:.2e}, q {errq:.2e}"


def test_series_boundary_values():
    t = 0.7
    f = cf_slab_step(np.array([1.0]), t, 1.0, 1.0, 1.0, 0.5, 0.3, 1.0, 0.0, 1.0, "insulated")
    g = cf_slab_step(np.array([1.0]), t, 1.0, 1.0, 1.0, 0.5, 0.3, 1.0, 0.0, 1.0, "cold")
    assert abs(f.q[0]) < 1e-12 and abs(g.T[0]) < 1e-12


@pytest.mark.parametrize("far_end", ["insulated", "cold"])
def test_history_equals_step_at_each_time(far_end):
    """The batched evaluation (every step of a run at once) is the per-time series."""
    from verification.exact.cf_series import cf_slab_history

    x = np.linspace(0.0, 1.0, 37)
    times = np.array([0.01, 0.2, 0.7])
    args = (1.0, 1.0, 1.0, 0.5, 0.2, 1.0, 0.0, 1.0, far_end)
    H = cf_slab_history(x, times, *args, n_modes=3000)
    ref = np.array([cf_slab_step(x, t, *args, n_modes=3000).T for t in times])
    assert np.abs(H - ref).max() < 1e-13, np.abs(H - ref).max()
