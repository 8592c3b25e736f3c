"""FEM P1 with k(T), c(T) and radiation: conservative K(T), quadrature properties, facets."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore.nonlinear import SIGMA
from cfcore.properties import Property, make_material
from cfcore.scene import Boundary, DiscretizationChoice, Domain, Initial, Scene, SceneError
from fem_reference import discretise


def _scene(k="2 + 0.01*T**2", c="1 + T/100"):
    mat = make_material(Property.parse(k, "k"), Property.parse(c, "c"), 3.0, 0.0, 1.0, 10.0)
    return Scene("v", "v", mat, Domain("rectangle", size=(1.0, 0.5)), Initial(10.0),
                 (Boundary("top", "radiation", emissivity=0.6, T_inf=5.0),),
                 discretization=DiscretizationChoice(resolution=8))


def test_conduction_is_conservative_and_reduces_to_the_constant_stiffness():
    d = discretise(_scene())
    T = 10.0 + np.random.default_rng(2).random(d.system.n)
    K = d.system.conduction(T)
    assert np.abs(np.asarray(K.sum(axis=0))).max() < 1e-12 * abs(K).max()
    const = discretise(_scene(k="7", c="1")).system
    lap = d.operators.div @ d.operators.grad  # the constant-k P1 stiffness is -div grad
    assert abs(const.conduction(T) + 7.0 * lap).max() < 1e-12 * abs(lap).max() * 7


def test_capacity_of_a_constant_c_is_the_p1_mass():
    d = discretise(_scene(c="2.5"))
    C = d.system.capacity(np.full(d.system.n, 30.0))
    assert abs(C - 3.0 * 2.5 * d.operators.mass_T).max() < 1e-14


def test_enthalpy_of_a_uniform_field():
    d = discretise(_scene(c="1 + T/100"))
    # H(T) = (T - 10) + (T^2 - 100) / 200 at T = 30 over the area 0.5, rho = 3
    H = 20.0 + (900.0 - 100.0) / 200.0
    assert d.system.stored_energy(np.full(d.system.n, 30.0)) == pytest.approx(3.0 * 0.5 * H,
                                                                             rel=1e-12)


def test_radiation_on_the_top_facets():
    d = discretise(_scene())
    rad = d.system.radiation
    assert np.allclose(d.points[rad.nodes, 1], 0.5)
    assert rad.weights.sum() == pytest.approx(0.6 * SIGMA * 1.0, rel=1e-12)


def test_p2_is_refused():
    with pytest.raises(SceneError, match="P1 only"):
        discretise(_scene(), element="P2")


@pytest.mark.parametrize("F_T", [0.0, 0.5])
def test_cattaneo_blocks_in_vector_p0(F_T):
    """C/F with k, c, tau of T: at a uniform T0 the qC rows are tau(T0) mass_q and
    (1 - F_T) k(T0) mass_q grad; at any T the energy rows keep 1^T K = 0."""
    mat = make_material(Property.parse("2 + 0.01*T**2", "k"), Property.parse("1 + T/100", "c"),
                        3.0, Property.parse("0.1*(1 + T/50)", "tau"), F_T, 10.0)
    d = discretise(replace(_scene(), material=mat))
    sysm, ops = d.system, d.operators
    n_T, n_q = sysm.n_T, sysm.n_q
    assert n_q == ops.n_q > 0
    u = np.concatenate([np.full(n_T, 30.0), np.zeros(n_q)])
    C, K = sysm.capacity(u), sysm.conduction(u)
    tau0, k0 = 0.1 * (1 + 30 / 50), 2 + 0.01 * 900
    assert abs(C[n_T:, n_T:] - tau0 * ops.mass_q).max() < 1e-13 * abs(ops.mass_q).max()
    coupling = (1.0 - F_T) * k0 * (ops.mass_q @ ops.grad)
    assert abs(K[n_T:, :n_T] - coupling).max() < 1e-12 * max(abs(coupling).max(), 1.0)
    T = 10.0 + np.random.default_rng(4).random(n_T)
    rows = sysm.conduction(np.concatenate([T, np.zeros(n_q)]))[:n_T]
    assert np.abs(np.asarray(rows.sum(axis=0))).max() < 1e-12 * abs(rows).max()


def test_steady_jeffreys_is_the_fourier_steady_state():
    """qC = -k_C grad T at steady state (P0 element means of k_C(T_h) grad T_h, the same
    quadrature as the stiffness): the Jeffreys steady bar equals the Fourier one."""
    from cfcore.newton import solve_steady_nonlinear
    from cfcore.scene import Source

    def bar(tau, F_T):
        mat = make_material(Property.parse("exp(0.5*T)", "k"), 1.0, 1.0, tau, F_T, 0.0)
        return Scene("s", "s", mat, Domain("interval", size=(1.0,)), Initial(0.0),
                     (Boundary("left", "temperature", 0.0),
                      Boundary("right", "temperature", 1.0)),
                     (Source("uniform", 4.0, (0.5,)),),
                     discretization=DiscretizationChoice(resolution=20))

    four, jeff = discretise(bar(0.0, 1.0)), discretise(bar(Property.parse("0.1*(1 + T)",
                                                                          "tau"), 0.5))
    a = solve_steady_nonlinear(four.system, four.initial_T)
    b = solve_steady_nonlinear(jeff.system, jeff.initial_T)
    assert jeff.system.n_q > 0 and np.abs(a - b[: len(a)]).max() < 1e-10, np.abs(
        a - b[: len(a)]).max()
