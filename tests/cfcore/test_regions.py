"""[[regions]]: parsing, one-line errors for bad input, round trips, lookups of points,
segments and cells (cfcore.regions)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from cfcore.material import Material
from cfcore.regions import Region, RegionMap
from cfcore.scene import SceneError
from cfcore.scene_file import load_scene, scene_from_dict, scene_from_toml, scene_to_toml

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

PLATE = {
    "id": "plate",
    "material": {"k": 1.0, "rho": 1.0, "c": 1.0},
    "domain": {"shape": "rectangle", "size": [1.0, 0.5]},
    "time": {"end": 0.1, "dt": 0.01},
    "regions": [{"name": "bead", "box": [[0.3, 0.3], [0.7, 0.5]], "k": 4.0, "rho": 3.0},
                {"name": "coat", "box": [[0.0, 0.0], [1.0, 0.1]], "c": 2.0, "tau": 0.1,
                 "F_T": 0.5}],
}


def plate(**edits) -> dict:
    d = copy.deepcopy(PLATE)
    for key, value in edits.items():
        i, name = key.split("__")
        if value is None:
            d["regions"][int(i[1:])].pop(name)
        else:
            d["regions"][int(i[1:])][name] = value
    return d


def test_regions_parse_and_override():
    scene = scene_from_dict(plate())
    bead, coat = scene.regions
    assert bead.material(scene.material) == Material(4.0, 3.0, 1.0)
    assert coat.material(scene.material) == Material(1.0, 1.0, 2.0, 0.1, 0.5)


def test_toml_round_trip():
    scene = scene_from_dict(plate())
    text = scene_to_toml(scene)
    assert "[[regions]]" in text
    assert scene_from_toml(text) == scene


def test_example_loads_and_round_trips():
    scene = load_scene(EXAMPLES / "weld-bead.toml")
    assert [r.name for r in scene.regions] == ["bead"]
    assert scene_from_toml(scene_to_toml(scene)) == scene


BAD = [
    (dict(r1__box=[[0.5, 0.3], [0.8, 0.5]], r1__name="b2"), "overlaps region 'bead'"),
    (dict(r0__box=[[0.3, 0.3], [1.2, 0.5]]), "reaches outside the rectangle"),
    (dict(r0__box=[[0.7, 0.3], [0.3, 0.5]]), "must lie below the upper corner"),
    (dict(r0__box=[[0.3], [0.7]]), "with 2 coordinate(s) each"),
    (dict(r0__group="weld"), "needs exactly one of 'box' and 'group'"),
    (dict(r0__box=None), "needs exactly one of 'box' and 'group'"),
    (dict(r1__name="bead"), "must be a unique non-empty name"),
    (dict(r0__k=-1.0), "k must be > 0"),
    (dict(r0__F_T=2.0), "F_T must lie in [0, 1]"),
    (dict(r0__kk=1.0), "unknown key 'regions[0].kk'"),
    (dict(r0__k="1 + q"), "regions[0].k"),  # k(T) is allowed (test_regions_variable)
    (dict(r0__rho="1 + T"), "regions[0].rho must be a number"),
]


@pytest.mark.parametrize("edits, message", BAD)
def test_bad_regions_are_one_line_errors(edits, message):
    with pytest.raises(SceneError) as err:
        scene_from_dict(plate(**edits))
    text = str(err.value)
    assert message in text and "\n" not in text, text


def test_group_needs_gmsh_domain():
    d = plate(r0__box=None, r0__group="weld")
    with pytest.raises(SceneError, match="physical groups need a gmsh domain"):
        scene_from_dict(d)


def test_touching_boxes_allowed():
    d = plate(r1__box=[[0.0, 0.0], [1.0, 0.3]])  # shares the face y = 0.3 with the bead
    assert len(scene_from_dict(d).regions) == 2


def test_lookups():
    base = Material(1.0, 1.0, 1.0)
    rmap = RegionMap(base, (Region("a", ((0.4,), (1.0,)), k=4.0, rho=2.0),))
    assert rmap.index_of(np.array([[0.1], [0.5]])).tolist() == [0, 1]
    # a segment [0.3, 0.5] is half in each material: series conductance 1/(0.5/1 + 0.5/4)
    frac = rmap.segment_fractions(np.array([[0.3], [0.5]]), np.array([[0.5], [0.3]]))
    assert np.allclose(frac, [[0.5, 0.5], [0.5, 0.5]])
    cells = rmap.cell_fractions(np.array([[0.35]]), np.array([[0.45]]))
    assert np.allclose(cells, [[0.5, 0.5]])
    assert np.allclose(rmap.values("rc"), [1.0, 2.0])


def test_region_with_no_cell_is_an_error():
    base = Material(1.0, 1.0, 1.0)
    rmap = RegionMap(base, (Region("thin", ((0.41,), (0.42,)), k=4.0),))
    with pytest.raises(SceneError, match="contains no cell"):
        rmap.index_of(np.array([[0.3], [0.5]]))
