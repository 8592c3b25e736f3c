"""The thesis scene catalogue: complete, valid, round-trips, and carries the thesis values."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue, catalogue_entry_json
from cfcore.scene import SceneError
from cfcore.scene_file import REFERENCES, scene_from_toml, scene_to_toml, validate_scene

IDS = {
    5: ["steady-square", "steady-square-cattaneo", "erf-bar", "carey-tsai", "jeffreys-bar-ft0",
        "jeffreys-bar-ft02", "jeffreys-bar-ft1", "disc-fourier", "disc-cattaneo",
        "disc-jeffreys", "annulus-cattaneo", "annulus-jeffreys", "square-case-a",
        "square-case-b"],
    6: ["steady-generation", "plane-pulse", "glass-flux-bar", "glass-source-bar",
        "disc-source-fourier",
        "disc-source-cattaneo", "disc-source-jeffreys", "square-pulsed-fourier",
        "square-pulsed-cattaneo", "square-pulsed-jeffreys"],
    7: ["resendiz-plate", "square-path-fourier", "square-path-cattaneo", "square-path-jeffreys",
        "two-sources-fourier", "two-sources-cattaneo", "two-sources-jeffreys",
        "cattaneo-edge-approach", "fourier-edge-approach"],
    8: ["goldak-check", "gaussian-block", "goldak-weld-fourier", "goldak-weld-cattaneo",
        "goldak-weld-jeffreys", "thin-plate-2d", "thin-plate-3d", "laser-film-fourier",
        "laser-film-cattaneo"],  # 3D, beyond the thesis (cfcore.catalogue.ch3d)
}
CHAPTER = {sid: ch for ch, ids in IDS.items() for sid in ids}
CAT = SceneCatalogue()


def test_ids_complete_and_ordered():
    assert len(CAT) == 33 + len(IDS[8])
    assert list(CAT.ids()) == IDS[5] + IDS[6] + IDS[7] + IDS[8]
    assert [s.id for s in CAT] == list(CAT.ids())


@pytest.mark.parametrize("sid", list(CHAPTER))
def test_scene_validates_and_round_trips(sid):
    scene = CAT.get(sid)
    assert validate_scene(scene) == scene
    assert scene_from_toml(scene_to_toml(scene)) == scene
    assert scene.chapter == CHAPTER[sid]
    assert scene.references and set(scene.references) <= set(REFERENCES)
    assert scene.thesis_ref and scene.title and scene.notes
    steps = scene.time.output_steps()
    assert steps[-1] == scene.time.steps
    entry = catalogue_entry_json(scene)
    assert json.loads(json.dumps(entry))["id"] == sid
    assert {"id", "chapter", "model", "dim", "references", "title"} <= set(entry)
    assert entry["model"] in ("fourier", "cattaneo", "jeffreys")


@pytest.mark.parametrize("sid, model, dim", [
    ("erf-bar", "fourier", 1), ("carey-tsai", "cattaneo", 1), ("jeffreys-bar-ft0", "cattaneo", 1),
    ("jeffreys-bar-ft02", "jeffreys", 1), ("jeffreys-bar-ft1", "fourier", 1),
    ("disc-jeffreys", "jeffreys", 2), ("steady-square-cattaneo", "cattaneo", 2),
    ("glass-flux-bar", "cattaneo", 1), ("square-path-jeffreys", "jeffreys", 2),
])
def test_model_and_dimension(sid, model, dim):
    entry = catalogue_entry_json(CAT.get(sid))
    assert (entry["model"], entry["dim"]) == (model, dim)


def test_steady_scenes():
    assert {s.id for s in CAT if s.time.steady} == {"steady-square", "steady-square-cattaneo",
                                                     "steady-generation"}


def test_erf_bar_thesis_values():
    s = CAT.get("erf-bar")
    assert s.domain.size == (1.0,) and s.material.alpha == 10.0
    assert s.domain.extent / s.discretization.resolution == 0.0025
    assert s.time.dt == 1e-4 and s.time.output_steps() == (5, 10, 50)  # Figs. 12-13: n
    assert any("2.5e-4" in n for n in s.notes)


def test_carey_tsai_wave_speed():
    assert abs(CAT.get("carey-tsai").material.wave_speed - 1.0) < 1e-15


@pytest.mark.parametrize("sid", ["disc-jeffreys", "annulus-jeffreys"])
def test_jeffreys_disc_lags(sid):
    m = CAT.get(sid).material
    assert (m.tau, m.F_T) == (0.025, 0.2) and abs(m.tau_T - 0.005) < 1e-15


def test_square_path_closes_clockwise():
    src = CAT.get("square-path-cattaneo").sources[0]
    corners = np.array([src.position_at(float(t)) for t in range(5)])
    assert np.max(np.abs(corners[-1] - corners[0])) < 1e-15
    x, y = corners[:4].T
    signed_area = 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y)
    assert abs(signed_area + 0.025**2) < 1e-15  # negative: clockwise, side 25 mm


def test_two_sources_split_the_square():
    a, b = CAT.get("two-sources-fourier").sources
    assert b.position == (0.0125, 0.0375)
    assert np.allclose(a.position_at(2.0), b.position, atol=1e-15)
    assert np.allclose(b.position_at(2.0), a.position, atol=1e-15)


TRUNCATED = 1.0 - math.exp(-1.0)  # eq. (156): the Gaussian cut at r_s keeps 1 - 1/e


def test_source_powers_in_watts():
    # Table 25: 50 W/mm^3 over pi (2 mm)^2 through 1 mm, computed in mm units
    P = CAT.get("square-path-fourier").sources[0].power
    assert abs(P - 50 * math.pi * 4 * TRUNCATED) < 1e-9, P
    # Resendiz-Flores: 5e9 W/m^3 * pi (2e-3 m)^2 * 1e-3 m
    P = CAT.get("resendiz-plate").sources[0].power
    assert abs(P - 5e9 * math.pi * 4e-6 * 1e-3 * TRUNCATED) < 1e-9, P
    P = CAT.get("disc-source-cattaneo").sources[0].power
    assert abs(P - 10 * math.pi * 1e-4 * TRUNCATED) < 1e-15, P


@pytest.mark.parametrize("sid, v, alpha, tau", [
    ("square-path-cattaneo", 0.025, 25 / (7600 * 658), 5.0),
    ("two-sources-jeffreys", 0.025, 25 / (7600 * 658), 5.0),
    ("cattaneo-edge-approach", 0.01, 100 / (100 * 100), 10.0),  # Table 27, code's SI units
])
def test_mach_numbers(sid, v, alpha, tau):
    expect = v / math.sqrt(alpha / tau)
    for m in CAT.get(sid).mach_numbers():
        assert abs(m / expect - 1.0) < 1e-12


def test_resendiz_path_stays_on_plate():
    s = CAT.get("resendiz-plate")
    end = s.sources[0].position_at(s.time.end)
    assert abs(end[0] - 0.1) < 1e-15 and s.domain.contains(end)
    assert s.initial.T == 20.0 and s.time.steps == 450


def test_square_case_b_choice_noted():
    s = CAT.get("square-case-b")
    assert s.boundary_on("right").kind == "insulated"
    assert [s.boundary_on(x).value for x in ("left", "top", "bottom")] == [1.0, 1.0, 1.0]
    assert any("eq. (114)" in n for n in s.notes)
    other = CAT.reading("square-case-b", "top-insulated")
    assert other.boundary_on("top").kind == "insulated"
    assert [other.boundary_on(x).kind for x in ("left", "right", "bottom")] == ["temperature"] * 3


def test_adiabatic_scenes_have_energy_balance():
    for s in CAT:
        if "energy-balance" in s.references:
            assert s.adiabatic, s.id


def test_unknown_id_lists_close_matches():
    with pytest.raises(SceneError) as err:
        CAT.get("erf-bars")
    assert "erf-bar" in str(err.value) and "\n" not in str(err.value)
    assert "erf-bar" in CAT and "nope" not in CAT
