"""GS4Stepper.with_dt: a stepper at another dt sharing every dt-free part and the ordering
of its factor (cfcore.march, cfcore.linsolve, the adaptive ladder of cfcore.step_error)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import banded
from cfcore import step_error as se
from cfcore.gs4 import GS4FirstOrder
from cfcore.linsolve import FactorisedSolve, clear_cache
from cfcore.march import GS4Stepper, LinearSystem
from cfcore.system import Constraint

GEAR = GS4FirstOrder.from_spectral_radii(0.0, 0.0)


def laplacian(n: int, dim: int) -> sp.csr_matrix:
    L = sp.diags([-1.0, 2.0, -1.0], [-1, 0, 1], shape=(n, n))
    if dim == 1:
        return sp.csr_matrix(L)
    eye = sp.identity(n)
    return sp.csr_matrix(sp.kron(L, eye) + sp.kron(eye, L))


def system(dim: int, lumped: bool) -> LinearSystem:
    """1D (banded) or 2D (SuperLU after RCM: half-bandwidth 14 > 8) heat equation with the
    two ends / first row held at sin t."""
    K = laplacian(15, dim)
    n = K.shape[0]
    M = sp.identity(n, format="csr") if lumped else sp.csr_matrix(
        sp.identity(n) + 0.1 * laplacian(15, dim) / 4.0)
    held = np.array([0, n - 1])
    con = Constraint(held, lambda t: np.full(2, np.sin(t)), lambda t: np.full(2, np.cos(t)))
    return LinearSystem(M, K, lambda t: np.full(n, 1.0 + t), con)


@pytest.mark.parametrize("dim, lumped, method", [(1, True, "banded"), (2, True, "superlu"),
                                                 (2, False, "superlu")])
def test_with_dt_steps_like_a_fresh_stepper_and_reuses_the_ordering(dim, lumped, method):
    if method == "banded" and not banded.AVAILABLE:
        pytest.skip("the banded LU needs numba (without it the 1D system takes SuperLU)")
    sysm = system(dim, lumped)
    clear_cache()
    first = GS4Stepper(sysm, GEAR, 0.5)
    assert first.solve.method == method, first.solve.method
    clear_cache()
    moved = first.with_dt(0.0625)
    clear_cache()
    fresh = GS4Stepper(sysm, GEAR, 0.0625)
    assert moved.dt == 0.0625 and moved.M_ff is first.M_ff  # shared selections
    if method == "banded":
        assert moved.solve.band is first.solve.band
    else:  # the first one's RCM and column orders composed: no new search, the same fill
        assert moved.solve.inner.permc_spec == "NATURAL", moved.solve.inner.permc_spec
        assert moved.solve.factor_nnz == fresh.solve.factor_nnz
    rng = np.random.default_rng(1)
    n = len(fresh.f)
    u, v, R0, R1 = (rng.standard_normal(n) for _ in range(4))
    for _ in range(3):  # a few steps: the same numbers to round-off
        a = fresh.step(u, v, R0, R1)
        b = moved.step(u, v, R0, R1)
        diff = max(np.abs(a[0] - b[0]).max(), np.abs(a[1] - b[1]).max())
        assert diff < 1e-12 * max(1.0, np.abs(a[0]).max()), diff
        u, v = a
    assert first.dt == 0.5  # the original is unchanged


def test_a_different_pattern_is_factorised_from_scratch():
    A = sp.csr_matrix(laplacian(15, 2) + sp.identity(225))
    B = sp.csr_matrix(laplacian(15, 2) + sp.identity(225) + sp.diags([0.5], [20], (225, 225)))
    like = FactorisedSolve(A)
    other = FactorisedSolve(B, like=like)
    assert other.inner.perm is not like.inner.perm
    r = np.arange(225.0)
    assert np.abs(B @ other(r) - r).max() < 1e-10


def test_with_dt_refuses_a_bad_dt():
    with pytest.raises(ValueError, match="dt must be > 0"):
        GS4Stepper(system(1, True), GEAR, 0.5).with_dt(0.0)


def test_ladder_levels_after_the_first_come_from_with_dt():
    lad = se.Ladder(system(2, True), GEAR, 1.0, levels=4)
    top, next_ = lad.at(0), lad.at(2)
    assert next_.M_ff is top.M_ff and next_.solve.inner.permc_spec == "NATURAL"
    assert lad.factorisations == 2 and next_.dt == 0.25
