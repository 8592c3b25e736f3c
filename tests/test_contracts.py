"""The pipeline's contracts (cfcore.protocols): every system class and both discretisers conform.

This module is also type-checked by mypy (pyproject [tool.mypy] files), so the assignments
to the protocol types below are checked statically as well as at run time.
"""

import inspect
from types import SimpleNamespace

import numpy as np
import pytest
import scipy.sparse as sp

import fem_reference
import mps
from cfcore.march import LinearSystem
from cfcore.protocols import Discretiser, FirstOrderSystem
from cfcore.system import CFSystem, build_cf_system
from fem_reference.dual import DualSystem

MPS_DISCRETISE: Discretiser = mps.discretise
FEM_DISCRETISE: Discretiser = fem_reference.discretise


def _static_conformance(a: CFSystem, b: DualSystem, c: LinearSystem) -> list[FirstOrderSystem]:
    """Never called: mypy checks that each class is a FirstOrderSystem."""
    return [a, b, c]


def _systems(tiny_scene) -> dict[str, object]:
    """One system of each class, built from the same tiny scene."""
    scene = tiny_scene(shape="rectangle", tau=0.5, F_T=0.3)
    d = mps.discretise(scene, 6)
    fem = fem_reference.discretise(scene, 6, formulation="dual")
    eye = sp.identity(3, format="csr")
    return {
        "CFSystem": build_cf_system(d.operators, scene.material),
        "DualSystem": fem_reference.build_system(fem, scene.material),
        "LinearSystem": LinearSystem(eye, eye, lambda t: np.ones(3)),
    }


@pytest.mark.parametrize("name", ["CFSystem", "DualSystem", "LinearSystem"])
def test_system_classes_conform(tiny_scene, name):
    system = _systems(tiny_scene)[name]
    assert isinstance(system, FirstOrderSystem), f"{type(system).__name__} lacks a member"
    F = system.load(0.0)
    assert system.power_of_load(F, 0.0) == pytest.approx(system.power(0.0), rel=1e-12)
    n = system.M.shape[0]
    assert system.temperature(np.zeros(n)).shape == (system.n_T,)


def test_a_bare_matrix_bundle_does_not_conform():
    """The protocol has teeth: M, K, load and constraint alone are not a system."""
    bare = SimpleNamespace(M=None, K=None, load=None, constraint=None)
    assert not isinstance(bare, FirstOrderSystem)


@pytest.mark.parametrize("discretise", [MPS_DISCRETISE, FEM_DISCRETISE], ids=["mps", "fem"])
def test_discretisers_share_one_signature(discretise):
    """scene, resolution (positional or keyword) and formulation (keyword); the rest default."""
    params = list(inspect.signature(discretise).parameters.values())
    assert [p.name for p in params[:2]] == ["scene", "resolution"], params
    names = {p.name: p for p in params}
    assert "formulation" in names and names["formulation"].default is None, params
    extra = [p for p in params[2:] if p.default is inspect.Parameter.empty]
    assert not extra, f"parameters without defaults beyond the contract: {extra}"
