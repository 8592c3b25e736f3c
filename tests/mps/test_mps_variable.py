"""Pairwise MPS with k(T), c(T) and radiation: conservative K(T), the edge mean, the faces."""

from __future__ import annotations

import numpy as np
import pytest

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
