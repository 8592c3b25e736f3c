"""Uniform side flux on a Fourier slab / rectangle: energy, flux conditions, PDE, start."""

import numpy as np
import pytest

from verification.exact.edge_flux import rectangle_all_sides, slab_both_ends

K, RHO, C, G, L = 25.0, 7600.0, 658.0, -1000.0, 0.05  # resendiz-plate's steel and loss


@pytest.mark.parametrize("t", [0.5, 5.0, 45.0])
def test_slab_energy_and_end_fluxes(t):
    x = np.linspace(0.0, L, 20001)
    u = slab_both_ends(x, t, K, RHO, C, G, L)
    stored = RHO * C * np.trapezoid(u, x)
    assert abs(stored - 2 * G * t) < 1e-6 * abs(2 * G * t), f"stored {stored}, in {2 * G * t}"
    h = 1e-7
    du0 = (slab_both_ends(h, t, K, RHO, C, G, L) - slab_both_ends(0.0, t, K, RHO, C, G, L)) / h
    duL = (slab_both_ends(L, t, K, RHO, C, G, L) - slab_both_ends(L - h, t, K, RHO, C, G, L)) / h
    assert abs(-K * du0 - G) < 1e-3 * abs(G) and abs(K * duL - G) < 1e-3 * abs(G), (du0, duL)


def test_slab_pde_and_start():
    x, t, dt, dx = np.linspace(0.005, 0.045, 9), 3.0, 1e-4, 1e-4
    alpha = K / (RHO * C)
    u_t = (slab_both_ends(x, t + dt, K, RHO, C, G, L)
           - slab_both_ends(x, t - dt, K, RHO, C, G, L)) / (2 * dt)
    u_xx = (slab_both_ends(x + dx, t, K, RHO, C, G, L) - 2 * slab_both_ends(x, t, K, RHO, C, G, L)
            + slab_both_ends(x - dx, t, K, RHO, C, G, L)) / dx**2
    res = np.abs(u_t - alpha * u_xx).max() / np.abs(u_t).max()
    assert res < 1e-4, f"PDE residual {res:.2e} (finite differences; measured 1.9e-5)"
    start = np.abs(slab_both_ends(x, 0.0, K, RHO, C, G, L, n_modes=20000)).max()
    assert start < 1e-6 * abs(G) * L / K, f"u(x, 0) = {start:.3e}"


def test_rectangle_is_the_sum_of_both_axes():
    p = np.array([[0.01, 0.02], [0.07, 0.005]])
    u = rectangle_all_sides(p, 4.0, K, RHO, C, G, (0.1, 0.05))
    ref = [slab_both_ends(x, 4.0, K, RHO, C, G, 0.1) + slab_both_ends(y, 4.0, K, RHO, C, G, 0.05)
           for x, y in p]
    assert np.allclose(u, ref, rtol=0, atol=1e-14)
