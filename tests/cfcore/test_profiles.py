"""cfcore.profiles and cfcore.space_expr: column, laser and expression sources; polylines.

Known answers: the laser's and the column's in-box shares against scipy's nested quadrature of
the formulas written out here; a user's expression equal to the built-in Gaussian gives the
built-in's field to round-off; a straight two-point polyline is the equivalent velocity leg.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import tplquad

from cfcore.profiles import box_share
from cfcore.scene import Domain, Leg, SceneError, Source
from cfcore.scene_file import scene_from_dict, scene_to_dict
from cfcore.sources import SourceEvaluator
from cfcore.space_expr import check, evaluate, parse
from verification.driver.run import run_scene

BOX = Domain("box", size=(0.002, 0.001, 0.0001))


@pytest.mark.parametrize("centre, alpha", [((0.001, 0.0005, 0.0001), 2e4),
                                           ((0.0002, 0.0005, 0.0001), 2e4),
                                           ((0.001, 0.0, 0.00008), 5e4)])
def test_laser_share_is_the_integral_of_its_profile(centre, alpha):
    w = 2e-4
    s = Source("laser", 1.0, centre, w, absorption=alpha)
    cx, cy, cz = centre

    def q(z, y, x):  # 2/(pi w^2) exp(-2 rho^2/w^2) alpha exp(-alpha (c_z - z)), z <= c_z
        rho2 = (x - cx) ** 2 + (y - cy) ** 2
        zeta = cz - z
        return (2.0 / (math.pi * w**2) * math.exp(-2.0 * rho2 / w**2) * alpha
                * math.exp(-alpha * zeta)) if zeta >= 0.0 else 0.0

    Lx, Ly, Lz = BOX.size
    ref, _ = tplquad(q, 0.0, Lx, 0.0, Ly, 0.0, min(cz, Lz), epsabs=1e-12, epsrel=1e-10)
    got = box_share(s, centre, BOX)
    assert abs(got - ref) <= 1e-8 * ref, f"share {got!r} vs quadrature {ref!r}"


def test_column_share_is_the_plan_erf_product():
    s = Source("gaussian-column", 1.0, (0.0, 0.0005, 0.00005), 2e-4)
    half = 0.5 * math.erf(0.0005 / 2e-4) * 2.0 * 0.5  # y: symmetric; x: centre on the edge
    got = box_share(s, s.position, BOX)
    assert abs(got - half) < 1e-15, (got, half)


def test_laser_points_receive_its_share():
    """SourceEvaluator renormalises the sampled laser to P x share at any resolution."""
    g = np.stack(np.meshgrid(np.linspace(0, 0.002, 21), np.linspace(0, 0.001, 11),
                             np.linspace(0, 0.0001, 3), indexing="ij"), -1).reshape(-1, 3)
    s = Source("laser", 2.0, (0.0005, 0.0005, 0.0001), 2e-4, (Leg(1.0, (0.01, 0, 0)),),
               absorption=2e4)
    ev = SourceEvaluator([s], g, np.full(len(g), 1e-14), domain=BOX)
    for t in (0.0, 0.05):
        want = 2.0 * box_share(s, s.position_at(t), BOX)
        assert abs(ev(t).sum() - want) < 1e-13 * want, (t, ev(t).sum(), want)
    assert abs(want / 2.0 - (1.0 - math.exp(-2.0))) < 1e-5  # the film absorbs 1 - e^-2


@pytest.mark.parametrize("text, bad", [("exp(-x^2", "unexpected end"),
                                       ("foo(x)", "unknown name 'foo'"),
                                       ("1/x", "not finite"), ("x", "negative")])
def test_bad_profiles_are_one_line_errors(text, bad):
    rel = np.array([[0.0, 0.0], [-1.0, 0.5]])
    with pytest.raises(SceneError, match=bad) as err:
        check(text, "source[0].profile", rel)
    assert "\n" not in str(err.value)


def test_expression_evaluates_on_arrays():
    rel = np.array([[1.0, 2.0, 3.0], [0.5, 0.0, -1.0]])
    g = evaluate(parse("max(x, y) * step(z) + 2^t + pi", "p"), rel, 1.0)
    assert np.allclose(g, [2.0 + 2.0 + math.pi, 0.0 + 2.0 + math.pi]), g


def _plate(source: dict) -> dict:
    return {"id": "p", "material": {"k": 25.0, "rho": 7600.0, "c": 658.0},
            "domain": {"shape": "rectangle", "size": [0.02, 0.01], "thickness": 0.001},
            "boundary": [{"side": "all", "kind": "insulated"}],
            "source": [{"power": 50.0, **source}],
            "time": {"end": 0.8, "dt": 0.02, "outputs": [0.4]},
            "discretization": {"resolution": 80, "formulation": "pairwise"}}


def test_expression_equal_to_the_gaussian_gives_its_field():
    r = 5e-4  # 10 r from every side: the Gaussian's in-plate share is 1 to round-off
    legs = [[0.8, 0.01, 0.0]]
    gauss = scene_from_dict(_plate({"shape": "gaussian", "radius": r, "position": [0.006, 0.005],
                                    "path": legs}))
    expr = scene_from_dict(_plate({"shape": "expression", "radius": 4 * r,
                                   "profile": f"exp(-(x^2 + y^2) / {r!r}^2)",
                                   "position": [0.006, 0.005], "path": legs}))
    a, b = run_scene(gauss, "mps").T[-1], run_scene(expr, "mps").T[-1]
    diff = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    assert diff < 1e-13, f"max relative difference {diff:.3e}"


def test_straight_polyline_is_the_equivalent_leg():
    leg = scene_from_dict(_plate({"shape": "gaussian", "radius": 1e-3,
                                  "position": [0.006, 0.005], "path": [[0.8, 0.01, 0.0]]}))
    poly = scene_from_dict(_plate({"shape": "gaussian", "radius": 1e-3, "path": {
        "points": [[0.006, 0.005], [0.014, 0.005]], "speed": 0.01}}))
    s, p = leg.sources[0], poly.sources[0]
    for t in np.linspace(0.0, 0.8, 9):
        assert np.allclose(s.position_at(t), p.position_at(t), rtol=0, atol=1e-17), t
    a, b = run_scene(leg, "mps").T[-1], run_scene(poly, "mps").T[-1]
    diff = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    assert diff < 1e-12, f"max relative difference {diff:.3e}"
    assert scene_from_dict(scene_to_dict(poly)) == poly  # written back as its legs


def test_polyline_segments_speeds_and_start():
    scene = scene_from_dict(_plate({"shape": "gaussian", "radius": 1e-3, "path": {
        "points": [[0.004, 0.004], [0.008, 0.004], [0.008, 0.007]],
        "speed": [0.02, 0.01], "start": 0.1}}))
    s = scene.sources[0]
    assert [leg.until for leg in s.path] == pytest.approx([0.1, 0.3, 0.6], abs=1e-15)
    assert np.allclose(s.position_at(0.1), [0.004, 0.004])
    assert np.allclose(s.position_at(0.3), [0.008, 0.004])
    assert np.allclose(s.position_at(0.6), [0.008, 0.007])
    assert np.allclose(s.velocity_at(0.4), [0.0, 0.01])


@pytest.mark.parametrize("path, bad", [
    ({"points": [[0.004, 0.004]], "speed": 0.01}, "at least 2 points"),
    ({"points": [[0.004, 0.004], [0.004, 0.004]], "speed": 0.01}, "repeats"),
    ({"points": [[0.004, 0.004], [0.006, 0.004]], "speed": [0.01, 0.02]}, "one per segment"),
    ({"points": [[0.004, 0.004], [0.006, 0.004]], "speed": -1.0}, "must be > 0"),
    ({"points": [[0.004, 0.004], [0.03, 0.004]], "speed": 0.1}, "outside the domain"),
    ({"points": [[0.004, 0.004], [0.006, 0.004]], "speed": 1.0, "v": 1}, "unknown key"),
])
def test_bad_polylines_are_one_line_errors(path, bad):
    with pytest.raises(SceneError, match=bad) as err:
        scene_from_dict(_plate({"shape": "gaussian", "radius": 1e-3, "path": path}))
    assert "\n" not in str(err.value)


def test_position_must_start_the_polyline():
    with pytest.raises(SceneError, match="first point"):
        scene_from_dict(_plate({"shape": "gaussian", "radius": 1e-3, "position": [0.005, 0.005],
                                "path": {"points": [[0.004, 0.004], [0.006, 0.004]],
                                         "speed": 0.01}}))


def test_laser_needs_a_box_and_an_absorption():
    with pytest.raises(SceneError, match="needs a box"):
        scene_from_dict(_plate({"shape": "laser", "radius": 1e-3, "absorption": 1e3,
                                "position": [0.005, 0.005]}))
    s = Source("laser", 1.0, (0.001, 0.0005, 0.0001), 2e-4)
    with pytest.raises(SceneError, match="absorption must be > 0"):
        SourceEvaluator([s], np.zeros((1, 3)), np.ones(1))
    assert replace(s, absorption=1.0).reach == pytest.approx(4 * 2e-4 / math.sqrt(2))


def test_a_profile_moving_in_t_equals_a_moving_source():
    """A stationary expression whose spot moves with t (no cached profile) against the
    built-in Gaussian on the same leg: equal up to the built-in's cut at 4 r_s (e^-16)."""
    r, legs = 5e-4, [[0.8, 0.01, 0.0]]
    gauss = scene_from_dict(_plate({"shape": "gaussian", "radius": r, "position": [0.006, 0.005],
                                    "path": legs}))
    expr = scene_from_dict(_plate({"shape": "expression",
                                   "profile": f"exp(-((x - 0.01*t)^2 + y^2) / {r!r}^2)",
                                   "position": [0.006, 0.005]}))
    a, b = run_scene(gauss, "mps").T[-1], run_scene(expr, "mps").T[-1]
    diff = float(np.max(np.abs(a - b)) / np.max(np.abs(a)))
    assert diff < 1e-6, f"max relative difference {diff:.3e}"


@pytest.mark.parametrize("source", [
    {"shape": "expression", "profile": "exp(-(x^2 + y^2)/0.001^2) * (1 + 0*t)", "radius": 0.004,
     "position": [0.006, 0.005]},
    {"shape": "gaussian", "radius": 1e-3, "path": {"points": [[0.004, 0.004], [0.008, 0.006]],
                                                   "speed": [0.01]}}])
def test_new_sources_round_trip_through_toml(source):
    from cfcore.scene_file import scene_from_toml, scene_to_toml

    scene = scene_from_dict(_plate(source))
    assert scene_from_toml(scene_to_toml(scene)) == scene


def test_laser_round_trips_through_toml():
    from cfcore.catalogue import SceneCatalogue
    from cfcore.scene_file import scene_from_toml, scene_to_toml

    scene = SceneCatalogue().get("laser-film-cattaneo")
    back = scene_from_toml(scene_to_toml(scene))
    assert back.sources == scene.sources and back.sources[0].absorption == 2e4
