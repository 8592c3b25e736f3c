"""Goldak double ellipsoid: its formula integrates to P, the samples are renormalised to P,
q is continuous at xi = 0 for the default fractions, and bad scene keys are one-line errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cfcore import goldak
from cfcore.catalogue.ch3d import BLOCK, WELD_START, goldak_source
from cfcore.scene import Leg, SceneError, Source
from cfcore.scene_file import scene_from_toml, scene_to_toml, validate_scene
from cfcore.sources import SourceEvaluator
from mps.particles import lattice

P = 200.0


def _goldak_scene(**source) -> str:
    row = {"shape": '"goldak"', "power": "200.0", "position": "[0.005, 0.005, 0.004]",
           "width": "0.0015", "depth": "0.001", "front": "0.001", "rear": "0.003",
           "path": "[[1.0, 0.01, 0.0, 0.0]]"} | source
    lines = "\n".join(f"{k} = {v}" for k, v in row.items() if v is not None)
    return f"""id = "g"
[material]
k = 25.0
rho = 7600.0
c = 658.0
[domain]
shape = "box"
size = [0.02, 0.01, 0.004]
[time]
end = 1.0
dt = 0.02
[[source]]
{lines}
"""


def _fem_points(res: int):
    from skfem import CellBasis, ElementTetP1

    from fem_reference.loads import quadrature_points
    from fem_reference.meshes import build_mesh

    basis = CellBasis(build_mesh(BLOCK, res), ElementTetP1())
    return quadrature_points(basis, 1.0)


def _lattice_points(res: int):
    p = lattice(BLOCK, res)
    return p.points, p.volumes


@pytest.mark.parametrize("where", ["lattice", "fem"])
def test_formula_integrates_to_power_and_samples_are_renormalised(where):
    """Unnormalised sum -> P under refinement (the formula's own normalisation over the
    half ellipsoid), renormalised sum = P at every resolution and time."""
    src = goldak_source(front=0.001, rear=0.003)
    raw_err = []
    for res in ((20, 40, 80) if where == "lattice" else (10, 20, 40)):
        points, w = (_lattice_points if where == "lattice" else _fem_points)(res)
        raw = SourceEvaluator([src], points, w, normalise=False)
        ev = SourceEvaluator([src], points, w)
        raw_err.append(abs(raw(0.5).sum() / P - 1.0))
        for t in (0.0, 0.37, 1.0):
            total = ev(t).sum()
            assert abs(total / P - 1.0) < 1e-13, f"{where} res {res} t {t}: {total!r}"
    # the trapezoid lattice sum of a smooth profile converges fast; FEM quadrature likewise
    assert raw_err[-1] < 2e-3 and raw_err[-1] < raw_err[0], f"{where} raw errors {raw_err}"


def test_box_share_is_one_on_a_centred_face_and_matches_quadrature_near_a_wall():
    src = goldak_source(front=0.001, rear=0.003, start=WELD_START)
    share_start = goldak.box_share(src, src.position, BLOCK.size)
    assert abs(share_start - 1.0) < 1e-7, f"share at the weld start {share_start!r}"
    check = goldak_source()  # the symmetric check source, 5 mm from the left face
    assert abs(goldak.box_share(check, check.position, BLOCK.size) - 1.0) < 1e-12
    # 0.8 mm from the left wall, travelling +x: part of the 3 mm rear lies outside
    centre = (0.0008, 0.005, 0.004)
    share = goldak.box_share(src, centre, BLOCK.size)
    n = 100  # midpoint rule on the box (independent of the erf products)
    axes = [(np.arange(k) + 0.5) * L / k for k, L in zip((4 * n, n, n // 2), BLOCK.size)]
    x, y, z = np.meshgrid(*axes, indexing="ij")
    pts = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    dv = np.prod([a[1] - a[0] for a in axes])
    numeric = float(goldak.profile(src, pts, np.array(centre), 0.0).sum() * dv)
    assert 0.5 < share < 0.95, f"share {share}"
    assert abs(share - numeric) < 2e-4, f"erf share {share} vs midpoint {numeric}"


@pytest.mark.parametrize("front, rear", [(0.001, 0.003), (0.002, 0.002), (0.003, 0.0005)])
def test_default_fractions_make_q_continuous_at_xi_zero(front, rear):
    src = goldak_source(front=front, rear=rear)
    eps = 1e-12
    pts = np.array([[0.005 + eps, 0.0052, 0.0035], [0.005 - eps, 0.0052, 0.0035]])
    q = goldak.profile(src, pts, np.array(src.position), 0.0)
    assert abs(q[0] - q[1]) < 1e-9 * q[0], f"ahead {q[0]!r} behind {q[1]!r}"
    ff, fr = goldak.fractions(src)
    assert abs(ff + fr - 2.0) < 1e-15 and abs(ff / front - fr / rear) < 1e-9 * ff / front


def test_stated_fractions_jump_and_keep_the_power():
    src = goldak_source(front=0.001, rear=0.003, fractions=(0.6, 1.4), start=WELD_START)
    pts = np.array([[0.007 + 1e-12, 0.005, 0.0039], [0.007 - 1e-12, 0.005, 0.0039]])
    q = goldak.profile(src, pts, np.array(src.position), 0.0)
    assert abs(q[0] / q[1] - (0.6 / 0.001) / (1.4 / 0.003)) < 1e-9, q
    assert abs(goldak.box_share(src, src.position, BLOCK.size) - 1.0) < 1e-7


def test_direction_follows_the_leg_and_is_plus_x_at_rest():
    src = Source("goldak", P, (0.01, 0.005, 0.004), path=(Leg(0.5, (0.0, -0.02, 0.0)),),
                 width=0.001, depth=0.001, front=0.001, rear=0.003)
    assert np.allclose(goldak.direction(src, 0.2), [0.0, -1.0, 0.0])
    assert np.allclose(goldak.direction(src, 0.7), [1.0, 0.0, 0.0])
    c = np.array(src.position)
    ahead = goldak.profile(src, np.array([[0.01, 0.0035, 0.004]]), c, 0.2)  # 1.5 mm along -y
    behind = goldak.profile(src, np.array([[0.01, 0.0065, 0.004]]), c, 0.2)
    assert ahead[0] < behind[0], "the short front must lie ahead (along -y)"
    above = goldak.profile(src, np.array([[0.01, 0.005, 0.0041]]), c, 0.2)
    assert above[0] == 0.0


def test_scene_file_round_trip():
    sc = scene_from_toml(_goldak_scene(fractions="[0.5, 1.5]"))
    s = sc.sources[0]
    assert (s.width, s.depth, s.front, s.rear, s.fractions) == (0.0015, 0.001, 0.001, 0.003,
                                                                (0.5, 1.5))
    assert scene_from_toml(scene_to_toml(sc)) == sc
    assert validate_scene(sc) == sc


@pytest.mark.parametrize("change, message", [
    ({"width": "0.0"}, "source[0].width must be > 0"),
    ({"rear": None}, "source[0].rear is required"),
    ({"fractions": "[1.0, 0.5]"}, "f_front + f_rear = 2"),
    ({"fractions": "[1.0, 0.5, 0.5]"}, "source[0].fractions must have 2 component(s)"),
    ({"fractions": "[-1.0, 3.0]"}, "source[0].fractions[0] must be >= 0"),
    ({"radius": "0.001"}, "source[0].radius does not apply to shape 'goldak'"),
    ({"path": "[[1.0, 0.01, 0.0]]"}, "source[0].path[0] must be [until, vx, vy, vz]"),
])
def test_bad_goldak_keys_are_one_line_errors(change, message):
    with pytest.raises(SceneError) as err:
        scene_from_toml(_goldak_scene(**change))
    text = str(err.value)
    assert message in text and "\n" not in text, text


def test_goldak_needs_a_box():
    text = _goldak_scene().replace('shape = "box"\nsize = [0.02, 0.01, 0.004]',
                                   'shape = "rectangle"\nsize = [0.02, 0.01]')
    text = text.replace("[0.005, 0.005, 0.004]", "[0.005, 0.005]").replace(
        "[[1.0, 0.01, 0.0, 0.0]]", "[[1.0, 0.01, 0.0]]")
    with pytest.raises(SceneError, match="needs a box domain"):
        scene_from_toml(text)


def test_reach_holds_the_profile():
    src = goldak_source(front=0.001, rear=0.003)
    assert math.isclose(src.reach, 4.0 * 0.003 / math.sqrt(3.0))


def test_source_frame_needs_a_goldak_leg_along_plus_x():
    frame = "\n[discretization]\nframe = \"source\"\n"
    assert scene_from_toml(_goldak_scene() + frame).discretization.frame == "source"
    with pytest.raises(SceneError, match="its leg must run along \\+x"):
        scene_from_toml(_goldak_scene(path="[[1.0, -0.01, 0.0, 0.0]]",
                                      position="[0.015, 0.005, 0.004]") + frame)
