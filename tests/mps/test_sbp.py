"""mps.sbp's minimum-norm solve: CHOLMOD and the SuperLU fallbacks give the same SBP pairs."""

import sys

import numpy as np
import pytest
import scipy.sparse as sp

import mps.sbp as sbp
from cfcore.scene import Domain
from mps.cloud import gmsh_cloud
from mps.neighbours import find_neighbours
from mps.particles import lattice
from mps.sbp import sbp_pairs

CASES = {
    "disc cloud, galerkin": (lambda: gmsh_cloud(Domain("disc", radius=1.0), 12), "galerkin"),
    "box lattice, meshless": (lambda: lattice(Domain("box", size=[1.0, 1.0, 1.0]), 6),
                              "meshless"),
}


def _pairs(case):
    make, prior = CASES[case]
    p = make()
    return p, sbp_pairs(p, find_neighbours(p.points, 2.1 * p.h), prior)


def _no_cholmod(monkeypatch):
    monkeypatch.setitem(sys.modules, "sksparse.cholmod", None)  # import raises ImportError


def _cholmod_refuses(monkeypatch):
    cholmod = pytest.importorskip("sksparse.cholmod")

    def refuse(*args, **kwargs):
        raise cholmod.CholmodNotPositiveDefiniteError("forced by the test")

    monkeypatch.setattr(cholmod, "cholesky", refuse)


def _assert_sbp(p, pairs):
    """Q + Q^T diagonal, Q 1 = 0, Q x_c = V delta_kc to round-off."""
    scale = pairs.volumes.max()
    for k, Q in enumerate(pairs.Q):
        sym = (Q + Q.T).tocsr()
        assert abs(sym - sp.diags(sym.diagonal())).max() < 1e-12 * scale
        assert np.abs(Q @ np.ones(p.n)).max() < 1e-11 * scale
        for c in range(p.dim):
            err = np.abs(Q @ p.points[:, c] - pairs.volumes * (k == c)).max()
            assert err < 1e-11 * scale, (k, c, err)
    assert pairs.residual < 1e-10, pairs.residual


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("fallback", [_no_cholmod, _cholmod_refuses])
def test_fallback_factor_gives_the_same_pairs(case, fallback, monkeypatch):
    """The minimiser is unique: CHOLMOD and SuperLU (no scikit-sparse, or CHOLMOD refusing
    the factor) agree to round-off, and both satisfy the SBP identities."""
    p, fast = _pairs(case)
    _assert_sbp(p, fast)
    fallback(monkeypatch)
    _, slow = _pairs(case)
    _assert_sbp(p, slow)
    scale = max(abs(q).max() for q in fast.Q)
    diff = max(abs(a - b).max() for a, b in zip(fast.Q, slow.Q))
    assert diff < 1e-11 * scale, diff


def test_cholmod_is_used_when_available():
    """The shifted normal matrix goes to CHOLMOD (3x faster than SuperLU on the 3D box)."""
    pytest.importorskip("sksparse.cholmod")
    M = sp.csc_matrix(sp.diags([2.0, 3.0, 4.0]))
    solve = sbp._spd_solver(M)
    assert type(solve.__self__).__name__ == "Factor", solve
    assert np.allclose(solve(np.array([2.0, 3.0, 4.0])), 1.0)


def test_an_inexact_factor_is_caught(monkeypatch):
    """The identities test fails when the inner solve is wrong (a third of M^-1 r: the
    refinement stalls at a residual ~1e-5 after its 30 passes)."""
    exact = sbp._spd_solver
    monkeypatch.setattr(sbp, "_spd_solver", lambda M: (lambda r: exact(M)(r) / 3.0))
    p, pairs = _pairs("box lattice, meshless")
    assert pairs.residual > 1e-8, pairs.residual
    with pytest.raises(AssertionError):
        _assert_sbp(p, pairs)
