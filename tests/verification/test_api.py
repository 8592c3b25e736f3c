"""The Python API (verification.driver.api): builder errors as the TOML reader's, the step
callback, the result accessors, and the example script run as written."""

import os
import re
import runpy
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cfcore.scene import SceneError
from cfcore.scene_file import scene_from_toml
from verification.driver.api import SceneBuilder, Simulation

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "python_api.py"


def bar() -> SceneBuilder:
    b = (SceneBuilder("api-bar").material(k=1.0, rho=1.0, c=1.0).interval(1.0)
         .boundary("left", "temperature", value=1.0).boundary("right", "insulated")
         .time(end=0.02, dt=0.002, outputs=[0.01], probes=[[0.25]]))
    return b


def test_builder_round_trips_through_toml():
    b = bar()
    scene = b.build()
    assert scene_from_toml(b.toml()) == scene
    assert scene.boundaries[0].value == 1.0 and scene.time.outputs == (0.01,)


@pytest.mark.parametrize("make, message", [
    (lambda: bar().material(k=-1.0, rho=1.0, c=1.0).build(), "material.k must be > 0, got -1"),
    (lambda: bar().material(k=1.0, rho=1.0, c=1.0, kk=2.0),
     "unknown key 'material.kk' (did you mean 'material.k'?)"),
    (lambda: bar().boundary("top", "flux", value=1.0).build(),
     "boundary[2].side must be one of left, right, all for a interval, got 'top'"),
    (lambda: bar().boundary("right", "flux", vaule=1.0),
     "unknown key 'boundary[2].vaule' (did you mean 'boundary[2].value'?)"),
    (lambda: bar().time(end=0.02, dt=0.003).build(),
     "time.end = 0.02 is not a multiple of dt = 0.003"),
    (lambda: SceneBuilder("Bad Id").build(), "id must match [a-z0-9-]+, got 'Bad Id'"),
])
def test_builder_errors_are_the_toml_readers(make, message):
    with pytest.raises(SceneError) as err:
        make()
    assert str(err.value) == message
    assert "\n" not in str(err.value)


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_callback_sees_the_steps_and_the_fields(solver):
    sim = Simulation(bar().build(), solver=solver, resolution=20)
    seen = {}
    result = sim.run(lambda k, t, T: seen.setdefault(k, (t, T.copy())), every=3)
    steps = sim.scene.time.steps
    assert sorted(seen) == list(range(0, steps, 3)) + [steps], sorted(seen)
    t_end, T_end = seen[steps]
    assert t_end == pytest.approx(0.02)
    # the callback's field at the last step is the result's end field, to round-off
    assert np.max(np.abs(T_end - result.field())) < 1e-12, np.max(np.abs(T_end - result.field()))
    assert result.field(0.01).shape == (len(sim.points),)
    times, probes = result.probes()
    assert probes.shape == (steps + 1, 1) and len(times) == steps + 1
    # the probe at x = 0.25 against the field there (a mesh/particle point at h = 0.05)
    i = int(np.argmin(np.abs(sim.points[:, 0] - 0.25)))
    assert abs(probes[-1, 0] - result.field()[i]) < 1e-9, (probes[-1, 0], result.field()[i])
    with pytest.raises(SceneError, match="not an output time"):
        result.field(0.003)


def test_callback_state_and_unobserved_run_agree():
    scene = bar().build()
    plain = Simulation(scene, "mps", resolution=20).run()
    sim = Simulation(scene, "mps", resolution=20)
    states = []
    watched = sim.run(lambda k, t, u: states.append(u.copy()), state=True)
    assert len(states) == sim.scene.time.steps + 1
    assert np.array_equal(plain.field(), watched.field())
    assert np.allclose(sim.temperature(states[-1]), watched.field(), rtol=0, atol=1e-12)


def test_write_produces_the_run_files(tmp_path):
    result = Simulation(bar().build(), "fem", resolution=10).run()
    summary = result.write(tmp_path / "out")
    for name in ("result.json", "fields.npz", "fields.xdmf", "fields.h5"):
        assert (tmp_path / "out" / name).is_file(), name
    assert "api-bar" in summary


def test_example_script_runs_as_written(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run([sys.executable, str(EXAMPLE), "--out", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "mps:" in proc.stdout and "fem:" in proc.stdout, proc.stdout
    for solver in ("mps", "fem"):
        assert (tmp_path / solver / "fields.xdmf").is_file()


def test_example_numbers(tmp_path):
    report = runpy.run_path(str(EXAMPLE))["main"](tmp_path)
    for solver, r in report.items():
        # erf-bar at h = 0.005, dt = 1e-4: measured 6.4e-5 (MPS), 8.9e-5 (FEM)
        assert r["relative_l2"] < 2e-4, (solver, r)
        # heat through the wall against 2 k T_s sqrt(t / (pi alpha)): 5.7e-5, 7.8e-5
        assert r["heat_error"] < 2e-4, (solver, r)
        assert r["callbacks"] == 6, (solver, r)


def test_python_api_page_code_runs():
    page = (ROOT / "docs" / "python-api.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", page, re.S)
    assert len(blocks) == 2, len(blocks)
    namespace: dict = {}
    exec(blocks[0], namespace)  # noqa: S102 (the page's own code, as a reader would run it)
    exec(blocks[1], namespace)  # noqa: S102
    heat, scene = namespace["heat"], namespace["scene"]
    assert len(heat) == scene.time.steps // 10 + 1, len(heat)
    assert heat[-1] > 0.0, heat[-1]
