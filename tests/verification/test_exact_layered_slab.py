"""Layered-slab eigenfunction series (verification.exact.layered_slab) against independent
facts: the homogeneous slab, a fine finite-difference eigenproblem, Sturm counts, the
interface conditions and the steady limit."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as la

from verification.exact.erf import bar_step
from verification.exact.layered_slab import LayeredSlab

TWO = dict(edges=(0.0, 0.4, 1.0), k=(1.0, 5.0), rc=(1.0, 0.25))


def test_equal_layers_are_the_homogeneous_slab():
    s = LayeredSlab((0.0, 0.4, 1.0), (2.0, 2.0), (3.0, 3.0), 0.0, 1.0, 0.0, 40.0 / 1e-3)
    n = np.arange(1, s.lambdas.size + 1)
    assert np.allclose(s.lambdas, (n * np.pi) ** 2 * 2.0 / 3.0, rtol=1e-13)
    x = np.linspace(0.0, 1.0, 21)
    for t in (1e-3, 1e-2, 0.1):
        err = np.abs(s(x, t) - bar_step(x, t, 2.0 / 3.0, 1.0, 0.0, 1.0, "cold")).max()
        assert err < 1e-12, f"t = {t}: {err:.3e} against the image series"


def fd_eigenvalues(n: int, count: int) -> np.ndarray:
    """Lowest eigenvalues of the cell-centred-conductance FD problem on n cells."""
    x = np.linspace(0.0, 1.0, n + 1)
    mid = 0.5 * (x[1:] + x[:-1])
    k = np.where(mid < 0.4, 1.0, 5.0)
    rc = np.where(mid < 0.4, 1.0, 0.25) / n
    w = 1.0 / np.sqrt(0.5 * (rc[1:] + rc[:-1]))  # C^-1/2 A C^-1/2 stays tridiagonal
    diag = (k[:-1] + k[1:]) * n * w**2
    off = -k[1:-1] * n * w[1:] * w[:-1]
    return la.eigh_tridiagonal(diag, off, eigvals_only=True, select="i",
                               select_range=(0, count - 1))


def test_eigenvalues_against_a_fine_grid_at_second_order():
    s = LayeredSlab(**TWO, T_i=0.0, T_0=1.0, T_L=0.0, lambda_max=1e4)
    ns = np.array([500, 1000, 2000, 4000])
    fd = [fd_eigenvalues(n, 8) for n in ns]
    errs = [np.abs(f / s.lambdas[:8] - 1).max() for f in fd]
    slope = -np.polyfit(np.log(ns), np.log(errs), 1)[0]
    richardson = np.abs((4 * fd[-1] - fd[-2]) / 3 / s.lambdas[:8] - 1).max()
    assert slope > 1.9 and richardson < 1e-7, (
        f"FD relative errors {errs}, order {slope:.3f}, Richardson {richardson:.2e}")


def test_sturm_count_and_interface_conditions():
    s = LayeredSlab(**TWO, T_i=0.0, T_0=1.0, T_L=0.0, lambda_max=4e4)
    assert s.zeros_below(np.sqrt(4e4)) == s.omegas.size
    h = 1e-7
    for n, X in enumerate(s.modes(np.array([0.4 - 2 * h, 0.4 - h, 0.4, 0.4 + h, 0.4 + 2 * h]))):
        left = (3 * X[2] - 4 * X[1] + X[0]) / (2 * h)  # one-sided, second order
        right = (-3 * X[2] + 4 * X[3] - X[4]) / (2 * h)
        assert 1.0 * left == pytest.approx(5.0 * right, rel=1e-5, abs=1e-9), n


def test_steady_limit_and_initial_state():
    s = LayeredSlab(**TWO, T_i=0.0, T_0=1.0, T_L=0.0, lambda_max=40.0 / 1e-5)
    x = np.linspace(0.0, 1.0, 11)
    assert np.abs(s(x, 10.0) - s.steady(x)).max() < 1e-14
    q = 1.0 / (0.4 / 1.0 + 0.6 / 5.0)
    assert s.steady(np.array([0.4]))[0] == pytest.approx(1.0 - 0.4 * q, rel=1e-14)
    # at t = 1e-5 the heat has gone ~ sqrt(alpha t) = 3e-3 into the slab: T ~ 0 inside
    assert np.abs(s(np.array([0.2, 0.4, 0.7]), 1e-5)).max() < 1e-6


def test_too_early_a_time_is_refused():
    s = LayeredSlab(**TWO, T_i=0.0, T_0=1.0, T_L=0.0, lambda_max=800.0)
    with pytest.raises(ValueError, match="needs modes beyond"):
        s(np.array([0.5]), 1e-3)
