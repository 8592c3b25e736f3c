"""FEM P1 with k(T), c(T) and radiation: conservative K(T), quadrature properties, facets."""

from __future__ import annotations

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
