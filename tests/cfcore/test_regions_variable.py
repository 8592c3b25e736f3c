"""[[regions]] with k(T), c(T): parsing, round trips, one-line errors, the material of a
region over a variable base (cfcore.regions, cfcore.properties)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from cfcore.nonlinear import nonlinear_scene
from cfcore.properties import VariableMaterial
from cfcore.regions import RegionMap
from cfcore.scene import SceneError
from cfcore.scene_file import scene_from_dict, scene_from_toml, scene_to_toml

SLAB = {
    "id": "slab",
    "material": {"k": 1.0, "rho": 1.0, "c": 1.0},
    "domain": {"shape": "interval", "size": [1.0]},
    "initial": {"T": 2.0},
    "time": {"end": 0.1, "dt": 0.01},
    "regions": [{"name": "hot", "box": [[0.5], [1.0]], "k": "4 + T",
                 "c": {"T": [0.0, 10.0], "values": [1.0, 3.0]}, "rho": 2.0}],
}


def slab(material=None, **region) -> dict:
    d = copy.deepcopy(SLAB)
    d["regions"][0] |= region
    d["regions"][0] = {k: v for k, v in d["regions"][0].items() if v is not None}
    if material:
        d["material"] |= material
    return d


def test_region_properties_of_T_and_their_values_at_the_initial_temperature():
    scene = scene_from_dict(slab())
    r = scene.regions[0]
    assert (r.k, r.c, r.T_ref) == (6.0, 1.4, 2.0), r
    m = r.material(scene.material)
    assert isinstance(m, VariableMaterial) and m.rho == 2.0
    np.testing.assert_allclose(m.conductivity()(np.array([0.0, 3.0])), [4.0, 7.0])
    np.testing.assert_allclose(m.capacity()(np.array([5.0])), [2.0])
    assert nonlinear_scene(scene)
    k = RegionMap(scene.material, scene.regions).property_of("k")
    assert k[0].is_constant and k[1](np.array([1.0]))[0] == 5.0


def test_a_constant_override_of_a_variable_base_replaces_its_k_of_T():
    scene = scene_from_dict(slab(material={"k": "1 + T"}, k=3.0, c=None))
    m = scene.regions[0].material(scene.material)  # constant k, the base's constant c
    assert not isinstance(m, VariableMaterial) and (m.k, m.c, m.rho) == (3.0, 1.0, 2.0), m
    inherit = scene_from_dict(slab(material={"k": "1 + T"}, k=None, c=None))
    m = inherit.regions[0].material(inherit.material)
    np.testing.assert_allclose(m.conductivity()(np.array([5.0])), [6.0])


def test_round_trip_keeps_expressions_and_tables():
    scene = scene_from_dict(slab())
    back = scene_from_toml(scene_to_toml(scene))
    a, b = scene.regions[0], back.regions[0]
    assert (b.k_of_T.text, b.c_of_T.temperatures, b.c_of_T.values) == \
        (a.k_of_T.text, a.c_of_T.temperatures, a.c_of_T.values)


@pytest.mark.parametrize("edits, message", [
    ({"k": "4 + q"}, "unknown name"),
    ({"k": "T - 5"}, "must be > 0"),
    ({"k": "1/(T - 2)"}, "division by zero"),
    ({"c": {"T": [1.0, 0.0], "values": [1.0, 2.0]}}, "strictly increasing"),
])
def test_bad_region_properties_are_one_line_errors(edits, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(slab(**edits))
    text = str(err.value)
    assert message in text and "\n" not in text and "regions[0]" in text, text


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_a_relaxing_region_with_k_of_T_is_refused_in_one_line(solver):
    """Regions with T-dependent properties are Fourier only (the C/F nonlinear block system
    of one material does not take regions): a one-line error when discretised."""
    from verification.driver.run import discretise

    d = slab(tau=0.1, F_T=0.5)
    d["boundary"] = [{"side": "all", "kind": "temperature", "value": 0.0}]
    d["discretization"] = {"resolution": 10, "formulation": "pairwise"}
    scene = scene_from_dict(d)
    with pytest.raises(SceneError) as err:
        discretise(scene, solver)
    assert "Fourier" in str(err.value) and "\n" not in str(err.value), err.value
