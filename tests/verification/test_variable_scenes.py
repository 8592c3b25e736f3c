"""Scene files with k(T), c(T) and radiation through `run` (both solvers)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cfcore.scene_file import load_scene, scene_from_dict
from verification.driver.run import run_scene
from verification.exact.kirchhoff import kirchhoff_exp

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_example_radiating_bar(solver):
    """examples/radiating-bar.toml: the bar cools, the MPS and FEM ends agree, and the
    enthalpy balance (c(T)) closes to its O(dt^2) defect (measured 1.76e-5 MPS, 1.96e-5
    FEM at dt = 2 s)."""
    r = run_scene(load_scene(ROOT / "examples" / "radiating-bar.toml"), solver=solver)
    T = r.T[-1]
    assert 954.0 < T.min() < 955.0 and T.max() < 1000.0, (T.min(), T.max())
    assert r.energy["conservation_error"] < 2.5e-5, r.energy


def test_steady_kirchhoff_scene_file():
    d = {"id": "kirchhoff", "material": {"k": "exp(0.5*T)", "rho": 1.0, "c": 1.0},
         "domain": {"shape": "interval", "size": [1.0]},
         "boundary": [{"side": "left", "kind": "temperature", "value": 0.0},
                      {"side": "right", "kind": "temperature", "value": 1.0}],
         "source": [{"shape": "uniform", "power": 4.0}],
         "time": {"end": 1.0, "dt": 1.0, "steady": True},
         "discretization": {"resolution": 40, "formulation": "pairwise"}}
    r = run_scene(scene_from_dict(d), solver="mps")
    exact = kirchhoff_exp(r.points[:, 0], 1.0, 0.5, 4.0, 1.0, 0.0, 1.0)
    err = np.abs(r.T[0] - exact).max()
    assert err < 3.0e-5, err  # 2.95e-5 measured at 40 divisions (the matrix's study)


def test_bad_expression_through_the_cli(tmp_path):
    text = (ROOT / "examples" / "radiating-bar.toml").read_text()
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('"20*(1 + 5e-4*(T - 1000))"', '"20/(T - 1000)"'))
    out = subprocess.run([sys.executable, "-m", "verification", "run", str(bad)],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    lines = [x for x in out.stderr.strip().splitlines() if x]
    assert out.returncode != 0 and len(lines) == 1, out.stderr
    assert "material.k" in lines[0] and "division by zero" in lines[0], lines


def test_example_jeffreys_bar_both_solvers():
    """examples/jeffreys-bar.toml (k, c, tau of T, F_T = 0.5): MPS and FEM agree (end fields
    954.299 / 954.288 K at the radiating end), the relaxing flux delays the cooling of the
    far end against the Fourier bar (999.986 vs 999.979 K, MPS), and the enthalpy balance
    closes to its O(dt^2) defect (1.89e-5 MPS, 2.19e-5 FEM at dt = 2 s, measured)."""
    scene = load_scene(ROOT / "examples" / "jeffreys-bar.toml")
    assert scene.material.model == "jeffreys"
    runs = {s: run_scene(scene, solver=s) for s in ("mps", "fem")}
    fourier = run_scene(load_scene(ROOT / "examples" / "radiating-bar.toml"), solver="mps")
    T_mps, T_fem = runs["mps"].T[-1], runs["fem"].T[-1]
    assert np.abs(T_mps - T_fem).max() < 0.05, np.abs(T_mps - T_fem).max()
    assert 954.0 < T_mps.min() < 955.0, T_mps.min()
    assert T_mps.max() > fourier.T[-1].max() + 0.005, (T_mps.max(), fourier.T[-1].max())
    for r in runs.values():
        assert r.energy["conservation_error"] < 2.5e-5, r.energy


@pytest.mark.parametrize("example", ["radiating-bar", "jeffreys-bar"])
def test_adaptive_steps_refuse_a_nonlinear_scene_in_one_line(example):
    from cfcore.scene import SceneError

    with pytest.raises(SceneError, match="not available with T-dependent") as err:
        run_scene(load_scene(ROOT / "examples" / f"{example}.toml"), solver="mps", rtol=1e-4)
    assert "\n" not in str(err.value)
