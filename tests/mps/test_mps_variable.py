"""Pairwise MPS with k(T), c(T) and radiation: conservative K(T), the edge mean, the faces."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.nonlinear import SIGMA
from cfcore.properties import Property, make_material
from cfcore.scene import Boundary, DiscretizationChoice, Domain, Initial, Scene, SceneError
from mps import discretise


def _scene(formulation="pairwise", shape="rectangle"):
    mat = make_material(Property.parse("2 + 0.01*T**2", "k"), Property.parse("1 + T/100", "c"),
                        3.0, 0.0, 1.0, 10.0)
    size = (1.0, 0.5) if shape == "rectangle" else (1.0,)
    return Scene("v", "v", mat, Domain(shape, size=size), Initial(10.0),
                 (Boundary("left", "radiation", emissivity=0.6, T_inf=5.0),),
                 discretization=DiscretizationChoice(resolution=8, formulation=formulation))


def test_conduction_is_conservative_symmetric_and_uses_the_arithmetic_mean():
    d = discretise(_scene())
    sysm = d.system
    T = 10.0 + np.random.default_rng(1).random(sysm.n)
    K = sysm.conduction(T)
    assert np.abs(np.asarray(K.sum(axis=0))).max() < 1e-12 * abs(K).max()
    assert abs(K - K.T).max() < 1e-13 * abs(K).max()
    i, j = np.flatnonzero(K[0].toarray()[0] < 0)[:1][0], 0
    a_over_l = d.operators.laplacian[i, j]  # the constant-k edge coefficient a / l
    k_e = 0.5 * ((2 + 0.01 * T[i] ** 2) + (2 + 0.01 * T[j] ** 2))
    assert K[i, j] == pytest.approx(-k_e * a_over_l, rel=1e-12)


def test_capacity_is_lumped_rho_c_of_T():
    d = discretise(_scene())
    T = np.linspace(10, 20, d.system.n)
    C = d.system.capacity(T).diagonal()
    assert np.allclose(C, 3.0 * (1 + T / 100) * d.operators.mass_T.diagonal(), rtol=1e-14)


def test_radiation_on_the_left_face():
    d = discretise(_scene())
    rad = d.system.radiation
    assert np.allclose(d.points[rad.nodes, 0], 0.0)
    assert rad.weights.sum() == pytest.approx(0.6 * SIGMA * 0.5, rel=1e-12)  # eps sigma |side|
    assert np.allclose(rad.T_inf, 5.0)


def test_collocated_is_refused():
    with pytest.raises(SceneError, match="formulation = 'pairwise'"):
        discretise(_scene("collocated"))


def _cf_scene(F_T=0.5):
    mat = make_material(Property.parse("2 + 0.01*T**2", "k"), Property.parse("1 + T/100", "c"),
                        3.0, Property.parse("0.1*(1 + T/50)", "tau"), F_T, 10.0)
    return Scene("v", "v", mat, Domain("rectangle", size=(1.0, 0.5)), Initial(10.0),
                 (Boundary("left", "radiation", emissivity=0.6, T_inf=5.0),),
                 discretization=DiscretizationChoice(resolution=8, formulation="pairwise"))


@pytest.mark.parametrize("F_T", [0.0, 0.5])
def test_cattaneo_blocks_on_the_edges(F_T):
    """C/F with k, c, tau of T: the qC rows carry the edge means of tau and (1 - F_T) k, the
    energy rows keep 1^T K = 0 (conduction and div), F_T k on the T block."""
    d = discretise(_cf_scene(F_T))
    sysm, ops = d.system, d.operators
    n_T, n_q = sysm.n_T, sysm.n_q
    assert n_q == ops.n_q > 0 and sysm.n == n_T + n_q
    T = 10.0 + np.random.default_rng(3).random(n_T)
    u = np.concatenate([T, np.zeros(n_q)])
    C, K = sysm.capacity(u), sysm.conduction(u)
    mean = abs(ops.grad).sign() * 0.5
    tau_e, k_e = mean @ (0.1 * (1 + T / 50)), mean @ (2 + 0.01 * T**2)
    V_e = ops.mass_q.diagonal()
    assert np.allclose(C.diagonal()[n_T:], tau_e * V_e, rtol=1e-14)
    coupling = (ops.mass_q @ sp.diags((1.0 - F_T) * k_e) @ ops.grad).toarray()
    assert np.allclose(K[n_T:, :n_T].toarray(), coupling, rtol=1e-13, atol=1e-14)
    energy_rows = K[:n_T]
    assert np.abs(np.asarray(energy_rows.sum(axis=0))).max() < 1e-12 * abs(energy_rows).max()
    F_block = K[:n_T, :n_T]
    lap = -(ops.div @ sp.diags(F_T * k_e) @ ops.grad)
    assert abs(F_block - lap).max() < 1e-12 * max(abs(lap).max(), 1e-300) + 1e-14


def test_steady_jeffreys_is_the_fourier_steady_state():
    """At steady state qC = -k_C grad T, so the total conductivity is k: the Jeffreys steady
    bar equals the Fourier one (the block Newton of `solve_steady_nonlinear`)."""
    from cfcore.newton import solve_steady_nonlinear
    from cfcore.scene import Source

    def bar(tau, F_T):
        mat = make_material(Property.parse("exp(0.5*T)", "k"), 1.0, 1.0, tau, F_T, 0.0)
        return Scene("s", "s", mat, Domain("interval", size=(1.0,)), Initial(0.0),
                     (Boundary("left", "temperature", 0.0),
                      Boundary("right", "temperature", 1.0)),
                     (Source("uniform", 4.0, (0.5,)),),
                     discretization=DiscretizationChoice(resolution=20,
                                                         formulation="pairwise"))

    four = discretise(bar(0.0, 1.0))
    jeff = discretise(bar(Property.parse("0.1*(1 + T)", "tau"), 0.5))
    a = solve_steady_nonlinear(four.system, four.initial_T)
    b = solve_steady_nonlinear(jeff.system, jeff.initial_T)
    assert jeff.system.n_q > 0 and np.abs(a - b[: len(a)]).max() < 1e-10, np.abs(
        a - b[: len(a)]).max()
