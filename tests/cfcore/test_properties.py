"""T-dependent properties: parsing, derivatives, enthalpy, scene-file keys and bad input."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import quad

from cfcore.properties import Property, VariableMaterial
from cfcore.scene import SceneError
from cfcore.scene_file import scene_from_dict, scene_from_toml, scene_to_toml

T = np.array([280.0, 310.0, 450.0, 799.0, 1200.0])  # off the table knots (one-sided there)
CASES = ["1 + 0.01*T", "2*exp(-T/500) + sqrt(T)/10", "max(T/100, 4) + 20/(1 + T^2/1e5)",
         {"T": [300, 500, 800], "values": [50, 40, 30]}, 45.0]


@pytest.mark.parametrize("data", CASES, ids=str)
def test_derivative_matches_a_central_difference(data):
    p = Property.parse(data, "material.k")
    f, df = p.evaluate(T)
    h = 1e-4
    fd = (p(T + h) - p(T - h)) / (2 * h)
    assert np.all(f > 0)
    assert np.allclose(df, fd, rtol=1e-6, atol=1e-9), f"{df} vs {fd}"


@pytest.mark.parametrize("data", CASES, ids=str)
def test_enthalpy_is_the_integral_of_the_property(data):
    p = Property.parse(data, "material.c")
    H = p.integral(300.0, T)
    ref = [quad(lambda s: float(p(np.array([s]))[0]), 300.0, x, limit=200,
                points=[400.0, 500.0, 800.0])[0]
           for x in T]
    kink = isinstance(data, str) and "max" in data  # a kink at T = 400 inside a panel
    rtol = 2e-5 if kink else 1e-11  # the kink: 1.3e-5 measured (cfcore.properties.PANELS)
    assert np.allclose(H, ref, rtol=rtol, atol=1e-8), f"{H} vs {ref}"


def test_table_is_linear_between_knots_and_constant_beyond():
    p = Property.parse({"T": [300, 800], "values": [50, 30]}, "k")
    assert np.allclose(p(np.array([0.0, 300.0, 550.0, 800.0, 2000.0])), [50, 50, 40, 30, 30])


@pytest.mark.parametrize("data, message", [
    ("1 + x", "unknown name 'x'"), ("1 + (T", "expected ')'"), ("1 +* T", "unexpected"),
    ("1/(T - 300)", "cannot be evaluated at the initial temperature"),
    ("log(T - 400)", "cannot be evaluated"), ("1 - T/100", "must be > 0"),
    ({"T": [300, 300], "values": [1, 2]}, "strictly increasing"),
    ({"T": [300], "values": [1, 2]}, "as many values"), ({"t": [1], "values": [1]}, "unknown"),
])
def test_bad_expressions_are_one_line_errors(data, message):
    d = _scene_dict(k=data)
    with pytest.raises(SceneError) as err:
        scene_from_dict(d)
    text = str(err.value)
    assert message in text and "\n" not in text and "material.k" in text, text


def _scene_dict(k=1.0, c=1.0, boundary=None, **material) -> dict:
    return {"id": "p", "material": {"k": k, "rho": 1.0, "c": c} | material,
            "domain": {"shape": "interval", "size": [1.0]}, "initial": {"T": 300.0},
            "boundary": boundary or [], "time": {"end": 1.0, "dt": 0.1}}


def test_scene_keys_round_trip():
    d = _scene_dict(k="1 + 0.01*T", c={"T": [300, 800], "values": [450, 600]},
                    boundary=[{"side": "left", "kind": "radiation", "emissivity": 0.8,
                               "T_inf": 290.0}])
    scene = scene_from_dict(d)
    assert isinstance(scene.material, VariableMaterial)
    assert scene.material.k == pytest.approx(4.0) and scene.material.c == pytest.approx(450.0)
    assert scene.boundaries[0].emissivity == 0.8
    assert scene_from_toml(scene_to_toml(scene)) == scene


@pytest.mark.parametrize("material, model", [
    ({"tau": 1e-3, "F_T": 0.5}, "jeffreys"),
    ({"tau_q": 1e-3, "tau_T": 0.0}, "cattaneo"),
    ({"tau": "1e-3*(1 + 0.002*T)", "F_T": 0.0}, "cattaneo"),
    ({"tau": {"T": [300, 800], "values": [1e-3, 2e-3]}, "F_T": 0.5}, "jeffreys"),
])
def test_cattaneo_and_jeffreys_take_variable_properties(material, model):
    scene = scene_from_dict(_scene_dict(k="1 + 0.01*T", **material))
    mat = scene.material
    assert isinstance(mat, VariableMaterial) and mat.model == model, mat
    assert mat.tau == pytest.approx(1e-3 * (1 + 0.6) if isinstance(material.get("tau"), str)
                                    else 1e-3), mat.tau  # tau at T_ref = 300
    assert scene_from_toml(scene_to_toml(scene)) == scene


@pytest.mark.parametrize("material, message", [
    ({"tau": "1e-3*(1 + 0.002*T)"}, "needs the relaxing flux"),
    ({"tau": "1e-3*(T - 300)", "F_T": 0.0}, "must be > 0, got 0 at T = 300"),
    ({"tau": "1e-3*Q", "F_T": 0.0}, "unknown name"),
    ({"tau": -1.0, "F_T": 0.0}, "must be >= 0"),
    ({"tau": "1e-3", "tau_q": 1e-3, "tau_T": 0.0}, "cannot be combined"),
])
def test_bad_variable_relaxation_is_a_one_line_error(material, message):
    with pytest.raises(SceneError, match=message) as err:
        scene_from_dict(_scene_dict(k="1 + 0.01*T", **material))
    assert "\n" not in str(err.value), err.value


@pytest.mark.parametrize("row, message", [
    ({"emissivity": 1.5, "T_inf": 300.0}, "must be <= 1"),
    ({"emissivity": 0.0, "T_inf": 300.0}, "must be > 0"),
    ({"T_inf": 300.0}, "emissivity is required"),
    ({"emissivity": 0.5, "T_inf": -1.0}, "must be >= 0"),
    ({"emissivity": 0.5, "h": 3.0}, "does not apply"),
])
def test_bad_radiation_sides(row, message):
    d = _scene_dict(boundary=[{"side": "left", "kind": "radiation"} | row])
    with pytest.raises(SceneError, match=message):
        scene_from_dict(d)


@pytest.mark.parametrize("data", ["0.01*(T - 990)", {"T": [900.0, 1000.0], "values": [-1.0, 1.0]}])
def test_a_property_leaving_its_positive_range_raises(data):
    """Checked > 0 at T_ref = 1000 only: at 950 K the run must stop, not go on with a
    negative tau or k (review of issue 16)."""
    from cfcore.properties import PropertyRangeError

    p = Property.parse(data, "material.tau")
    p.check(np.array([1000.0]), "material.tau")
    with pytest.raises(PropertyRangeError, match="must stay > 0") as err:
        p(np.array([1000.0, 950.0]))
    assert "950" in str(err.value) and "\n" not in str(err.value), err.value


def test_a_property_range_error_is_a_scene_error():
    """Outside a Newton step (outputs: the FEM nodal flux) it still reaches the command line
    as one line, as every SceneError does."""
    from cfcore.properties import PropertyRangeError

    with pytest.raises(SceneError, match="must stay > 0"):
        Property.parse("T - 1", "material.k")(np.array([0.5]))
    assert issubclass(PropertyRangeError, SceneError)
