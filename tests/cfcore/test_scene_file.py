"""Scene files: validation messages name the key; TOML and dict round trips are exact."""

from __future__ import annotations

import copy
import math
import re
from pathlib import Path

import pytest

from cfcore.catalogue import SceneCatalogue
from cfcore.scene import WEIGHTS, DiscretizationChoice, SceneError
from cfcore.scene_file import (
    KEYS,
    load_scene,
    scene_from_dict,
    scene_from_toml,
    scene_to_dict,
    scene_to_toml,
)

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

BASE = {
    "id": "plate",
    "title": "square path",
    "material": {"k": 25.0, "rho": 7600.0, "c": 658.0, "tau": 5.0, "F_T": 0.0},
    "domain": {"shape": "rectangle", "size": [0.05, 0.05]},
    "boundary": [{"side": "all", "kind": "insulated"}],
    "source": [{"shape": "gaussian", "power": 100.0, "radius": 0.002,
                "position": [0.0375, 0.0125],
                "path": [[1.0, -0.025, 0.0], [2.0, 0.0, 0.025]]}],
    "time": {"end": 4.0, "dt": 0.005, "outputs": [1.0, 2.0], "probes": [[0.025, 0.025]]},
    "discretization": {"resolution": 50},
}


def base() -> dict:
    return copy.deepcopy(BASE)


def edit(path: str, value=None, delete: bool = False):
    """A mutation of BASE: dotted path with integer list indices."""

    def apply(d: dict) -> dict:
        parts = [int(p) if p.isdigit() else p for p in path.split(".")]
        node = d
        for p in parts[:-1]:
            if isinstance(node, dict) and p not in node:
                node[p] = {}
            node = node[p]
        if delete:
            del node[parts[-1]]
        else:
            node[parts[-1]] = value
        return d

    return apply


def combo(*edits):
    def apply(d):
        for e in edits:
            d = e(d)
        return d

    return apply


BAD = [
    (edit("titel", "x"), "unknown key 'titel'"),
    (edit("boundary.0.sid", "left"), "unknown key 'boundary[0].sid'"),
    (edit("material.kk", 1.0), "unknown key 'material.kk'"),
    (edit("material.k", -1), "material.k must be > 0, got -1"),
    (edit("material.rho", 0.0), "material.rho must be > 0"),
    (edit("material.c", True), "material.c must be a number"),
    (edit("material.k", [25]), "material.k must be a number"),  # a string: k(T) (issue 16)
    (edit("material.k", math.nan), "material.k must be finite"),
    (edit("material.tau", -0.1), "material.tau must be >= 0"),
    (edit("material.F_T", 1.5), "material.F_T must be <= 1"),
    (edit("material", {"k": 1.0, "rho": 1.0, "c": 1.0, "tau_q": 0.05, "tau_T": 0.1}),
     "dual-phase-lag regime"),
    (edit("material.tau_q", 0.05), "material.tau cannot be combined"),
    (edit("material.k", None, delete=True), "material.k is required"),
    (edit("material", [1, 2]), "material must be a table"),
    (edit("id", "My_Plate"), "id must match [a-z0-9-]+"),
    (edit("domain.shape", "sphere"), "domain.shape must be one of"),
    (edit("domain.radius", 0.1), "domain.radius does not apply to shape 'rectangle'"),
    (edit("domain.size", [0.05]), "domain.size must have 2 component(s)"),
    (edit("domain.thickness", -1.0), "domain.thickness must be > 0"),
    (edit("boundary.0.kind", "robin"), "boundary[0].kind must be one of"),
    (edit("boundary.0.side", "outer"), "boundary[0].side must be one of"),
    (edit("boundary.0.value", 3.0), "boundary[0].value must be 0 for kind 'insulated'"),
    (edit("boundary", {"side": "all", "kind": "insulated"}), "boundary must be an array"),
    (edit("boundary", [{"side": "left", "kind": "convection"}]), "boundary[0].h is required"),
    (edit("time.dt", 0.0), "time.dt must be > 0"),
    (edit("time.dt", math.inf), "time.dt must be finite"),
    (edit("time.dt", 5.0), "time.dt = 5 must be <= time.end"),
    (edit("time.dt", 0.003), "time.end = 4 is not a multiple of dt"),
    (edit("time.outputs", [1.0, 5.0]), "time.outputs[1] = 5 lies outside"),
    (edit("time.outputs", [0.0012]), "time.outputs[0] = 0.0012 is not a multiple of dt"),
    (edit("time.probes", [[0.06, 0.01]]), "time.probes[0]"),
    (edit("time.steady", "yes"), "time.steady must be true or false"),
    (edit("discretization.resolution", 1), "discretization.resolution must be >= 2"),
    (edit("discretization.resolution", 100.0), "discretization.resolution must be an integer"),
    (edit("discretization.kernel_radius", 0.9), "discretization.kernel_radius must be >= 1"),
    (edit("discretization.formulation", "upwind"), "discretization.formulation must be one"),
    (edit("discretization.frame", "moving"), "discretization.frame must be one of"),
    (edit("discretization.weight", "cubic"),
     "discretization.weight must be one of thesis, quadratic, got 'cubic'"),
    (edit("source.0.shape", "cone"), "source[0].shape must be one of"),
    (edit("source.0.position", [0.06, 0.01]), "source[0].position"),
    (edit("source.0.position", [0.01]), "source[0].position must have 2 component(s)"),
    (edit("source.0.radius", 0.0), "source[0].radius must be > 0"),
    (edit("source.0.power", math.inf), "source[0].power must be finite"),
    (edit("source.0.path", [[1.0, -0.025, 0.0], [1.0, 0.0, 0.025]]),
     "source[0].path[1]: until-times must increase"),
    (edit("source.0.path", [[1.0, -0.025]]), "source[0].path[0] must be [until, vx, vy]"),
    (edit("source.0.path", [[2.0, -0.025, 0.0]]), "source[0].path takes the source outside"),
    (edit("source.0.on", [3.0, 1.0]), "source[0].on must be [start, stop]"),
    (edit("source.0", {"shape": "plane-pulse", "power": 1.0, "position": [0.0, 0.0],
                       "radius": 0.1}), "source[0].radius does not apply"),
    (edit("integrator", {"rho_inf": 0.5, "rho_s": 0.8}), "integrator.rho_s = 0.8 must be <="),
    (edit("integrator", {"rho_inf": 1.5}), "integrator.rho_inf must be <= 1"),
    (edit("integrator", {"preset": "gear", "rho_inf": 0.5}),
     "integrator.preset and integrator.rho_inf are both given"),
    (edit("integrator", {"rho_s": 0.5}), "integrator.rho_s needs integrator.rho_inf"),
    (edit("integrator", {"preset": "euler-forward"}), "integrator.preset"),
    (combo(edit("discretization.frame", "source"),
           edit("source.0.path", [[4.0, -0.005, 0.0]])),
     "discretization.frame = 'source' refused: thermal Mach 5"),
    (combo(edit("discretization.frame", "source"), edit("material.tau", 0.0)),
     "discretization.frame = 'source' needs one straight leg"),
    (edit("references", ["erf"]), "references[0]"),
    (edit("initial.bump_width", 0.01), "initial.bump_width needs a nonzero"),
    (edit("domain", {"shape": "gmsh", "file": "no-such-part.geo"}), "domain.file"),
    (edit("domain", {"shape": "annulus", "radius": 0.1, "inner_radius": 0.2}),
     "domain.inner_radius must be < radius"),
]


def test_base_is_valid():
    scene = scene_from_dict(base())
    assert scene.material.model == "cattaneo"
    assert scene.time.steps == 800
    assert scene.discretization.resolution == 50


@pytest.mark.parametrize("mutate, message", BAD, ids=[m for _, m in BAD])
def test_bad_input_names_the_key(mutate, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(mutate(base()), base_dir=Path(__file__).parent)
    text = str(err.value)
    assert message in text, text
    assert "\n" not in text


@pytest.mark.parametrize("weight", ["cubic", "Thesis", ""])
def test_discretization_choice_refuses_an_unknown_weight(weight):
    """Built in code, not read from a file: the same one-line refusal listing the options."""
    with pytest.raises(SceneError) as err:
        DiscretizationChoice(weight=weight)
    text = str(err.value)
    assert text == f"discretization.weight must be one of thesis, quadratic, got {weight!r}"


@pytest.mark.parametrize("weight", WEIGHTS)
def test_every_listed_weight_is_accepted_and_built(weight):
    """Each listed option is one the MPS kernel computes (no list drifts from the solver)."""
    import numpy as np

    from mps.kernels import weight as kernel

    assert DiscretizationChoice(weight=weight).weight == weight
    w = kernel(np.array([0.5, 1.0, 2.5]), 2.1, weight)
    assert w[0] > w[1] > 0.0 == w[2], w


def test_distinct_bad_inputs_count():
    assert len({m for _, m in BAD}) >= 25


@pytest.mark.parametrize("text, where", [
    ('id = "x"\n[material]\nk = \n', "line 3"),
    ('id = "x"\n[material\nk = 1\n', "line 2"),
    ('id = "x"\nid = "y"\n', "line 2"),
])
def test_malformed_toml_keeps_line(text, where):
    with pytest.raises(SceneError) as err:
        scene_from_toml(text, name="bad.toml")
    assert "bad.toml: invalid TOML" in str(err.value)
    assert where in str(err.value)
    assert "\n" not in str(err.value)


def test_lags_give_F_T():
    d = base()
    d["material"] = {"k": 1.0, "rho": 1.0, "c": 1.0, "tau_q": 0.025, "tau_T": 0.005}
    m = scene_from_dict(d).material
    assert m.tau == 0.025
    assert abs(m.F_T - 0.2) < 1e-15


def test_spectral_radii_by_hand():
    d = base()
    d["integrator"] = {"rho_inf": 0.5}
    ig = scene_from_dict(d).integrator
    assert (ig.preset, ig.rho_inf, ig.rho_s) == ("", 0.5, 0.5)


def test_subsonic_source_frame_accepted():
    d = base()
    d["material"]["tau"] = 5.0
    d["source"][0]["path"] = [[4.0, -0.0005, 0.0]]  # Mach ~0.5 (c_T ~ 1e-3 m/s)
    d["discretization"]["frame"] = "source"
    scene = scene_from_dict(d)
    c_T = math.sqrt(25.0 / (7600.0 * 658.0 * 5.0))
    assert abs(scene.mach_numbers()[0] - 0.0005 / c_T) < 1e-12
    assert scene.discretization.frame == "source"


def test_gmsh_path_resolved_against_toml_folder(tmp_path):
    (tmp_path / "parts").mkdir()
    geo = tmp_path / "parts" / "plate.geo"
    geo.write_text("// empty\n")
    d = base()
    d["domain"] = {"shape": "gmsh", "file": "parts/plate.geo", "thickness": 0.002}
    d["source"] = []
    d["time"]["probes"] = []
    toml = tmp_path / "scene.toml"
    scene = scene_from_dict(d, base_dir=tmp_path)
    toml.write_text(scene_to_toml(scene).replace(str(geo.resolve()), "parts/plate.geo"))
    loaded = load_scene(toml)
    assert Path(loaded.domain.file) == geo.resolve()
    assert loaded == scene


def test_missing_file_is_scene_error(tmp_path):
    with pytest.raises(SceneError, match="cannot read scene file"):
        load_scene(tmp_path / "nope.toml")


def test_toml_round_trip_of_base():
    scene = scene_from_dict(base())
    again = scene_from_toml(scene_to_toml(scene))
    assert again == scene
    assert scene_from_dict(scene_to_dict(again)) == scene


def test_initial_bump_and_boundary_profile():
    d = base()
    d["initial"] = {"T": 1.0, "bump_amplitude": 2.0, "bump_center": [0.025, 0.025],
                    "bump_width": 0.005}
    d["boundary"] = [{"side": "bottom", "kind": "temperature", "value": 0.0,
                      "gradient": [1.0, 0.0]}, {"side": "all", "kind": "temperature"}]
    scene = scene_from_toml(scene_to_toml(scene_from_dict(d)))
    assert scene.initial.evaluate([[0.025, 0.025]])[0] == 3.0
    assert scene.boundary_on("bottom").value_at([[0.3, 0.0]])[0] == 0.3
    assert scene.boundary_on("top").kind == "temperature"


@pytest.mark.parametrize("name", ["square-path.toml", "erf-bar.toml", "ramp-bar.toml"])
def test_examples_load(name):
    scene = load_scene(EXAMPLES / name)
    assert scene_from_toml(scene_to_toml(scene)) == scene


def test_erf_example_matches_catalogue():
    mine, ref = load_scene(EXAMPLES / "erf-bar.toml"), SceneCatalogue().get("erf-bar")
    for attr in ("material", "domain", "boundaries", "time", "integrator", "discretization"):
        assert getattr(mine, attr) == getattr(ref, attr), attr


def test_square_path_example_mentions_every_key():
    text = (EXAMPLES / "square-path.toml").read_text()
    keys = {k for table in KEYS.values() for k in table} | {"id", "title", "chapter",
                                                            "thesis_ref", "notes", "references"}
    missing = sorted(k for k in keys if not re.search(rf"\b{k}\b\s*=", text))
    assert missing == []


def test_insulated_value_zero_accepted():
    """The example of docs/output-contract.md#scene-file writes value = 0.0 on an insulated side:
    that is accepted."""
    from cfcore.scene_file import scene_from_toml

    text = """id = "ok"
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "interval"
size = [1.0]
[[boundary]]
side = "all"
kind = "insulated"
value = 0.0
[time]
end = 0.1
dt = 0.01
"""
    assert scene_from_toml(text).boundaries[0].kind == "insulated"
