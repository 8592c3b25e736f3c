"""Divergence: every step is checked (NaN/Inf, growth bound); the CLI reports one line."""

import pickle

import numpy as np
import pytest
import scipy.sparse as sp

import verification.driver.run as run_module
from cfcore.gs4 import GS4FirstOrder, IntegratorError
from cfcore.march import DivergenceError, GrowthBound, LinearSystem, integrate
from cfcore.scene_file import scene_from_dict, scene_to_toml
from verification.diagnostics.stress import explicit_runs, random_scene_dict
from verification.driver.cli import main


def _unstable(n=5, lam=100.0):
    return LinearSystem(sp.identity(n, format="csr"), -lam * sp.identity(n, format="csr"),
                        lambda t: np.zeros(n))


@pytest.mark.parametrize("rho_inf", [0.0, 0.5, 1.0])
def test_unstable_system_stopped_early_with_step_time_field_cause(rho_inf):
    """u' = 100 u from u0 = 1: the bound (1e3 x the energy bound 1) trips within ~10 steps."""
    with pytest.raises(DivergenceError) as info:
        integrate(_unstable(), GS4FirstOrder.from_spectral_radii(rho_inf, rho_inf), 0.01, 500,
                  np.ones(5))
    e = info.value
    assert 1 <= e.step <= 20, e.step
    assert e.t == pytest.approx(0.01 * e.step)
    assert e.field_name == "T"
    assert "growth bound" in str(e) and "grows x" in str(e) and "\n" not in str(e)


def test_nan_load_is_named():
    n = 3

    def load(t):
        return np.full(n, np.nan) if t > 0.025 else np.zeros(n)

    system = LinearSystem(sp.identity(n, format="csr"), sp.identity(n, format="csr"), load)
    with pytest.raises(DivergenceError) as info:
        integrate(system, GS4FirstOrder.from_spectral_radii(0, 0), 0.01, 10, np.ones(n))
    assert (info.value.step, info.value.field_name) == (3, "load")


def test_divergence_error_survives_pickling():
    """A study worker's DivergenceError reaches the parent process whole (it broke the pool
    as BrokenProcessPool before `__reduce__`: unpickling called __init__ with one argument)."""
    e = DivergenceError(7, 0.07, "T", "is not finite")
    back = pickle.loads(pickle.dumps(e))
    got = (type(back), back.step, back.t, back.field_name, back.cause, str(back))
    assert got == (DivergenceError, 7, 0.07, "T", "is not finite", str(e)), got


@pytest.mark.parametrize("dim,F_T,solver", [(1, 0.0, "mps"), (2, 0.0, "mps"), (2, 0.5, "fem"),
                                            (2, 1.0, "mps"), (1, 0.3, "fem")])
def test_bound_holds_without_safety_factor_on_physical_runs(monkeypatch, dim, F_T, solver):
    """The derived bound is a true bound: with SAFETY = 1 a physical run still passes."""
    monkeypatch.setattr(GrowthBound, "SAFETY", 1.0)
    p = {"dim": dim, "k": 2.0, "rho": 3.0, "c": 5.0, "tau": 0.05, "F_T": F_T, "dt": 0.01,
         "steps": 60, "resolution": 10, "rho_inf": 1.0, "T0": 0.0, "power": 7.0,
         "radius": 0.08, "position": [0.3, 0.3]}
    r = run_module.run_scene(scene_from_dict(random_scene_dict(p)), solver=solver)
    assert r.steps == 60 and np.isfinite(r.T).all()
    assert r.energy["conservation_error"] < 1e-9, r.energy


def test_cli_prints_divergence_in_one_line(monkeypatch, tmp_path, capsys):
    """A run stopped by the guard exits 1 with 'run diverged at step ...' and no traceback."""
    def tight(*args, **kwargs):
        return integrate(*args, **(kwargs | {"growth_limit": 1e-3}))

    monkeypatch.setattr(run_module, "integrate", tight)
    p = {"dim": 1, "k": 1.0, "rho": 1.0, "c": 1.0, "tau": 0.0, "F_T": 1.0, "dt": 0.01,
         "steps": 20, "resolution": 10, "rho_inf": 0.0, "T0": 0.0, "power": 100.0,
         "radius": 0.1, "position": [0.5, 0.5]}
    path = tmp_path / "s.toml"
    path.write_text(scene_to_toml(scene_from_dict(random_scene_dict(p))))
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: run diverged at step 1 "), err


def test_explicit_gs4_2_refused_above_critical_step_unless_forced():
    below, above = explicit_runs(600)
    assert below["refused"] is False and below["amplitude"] < 1.5, below
    assert above["refused"] is True and "critical step" in above["message"], above
    assert above["amplitude"] > 1e3 or "diverged" in above, above
    assert above["dt"] / above["dt_crit"] == pytest.approx(1.02)


def test_explicit_refusal_is_an_integrator_error():
    from cfcore.march_second import SecondOrderSystem, integrate_second
    from cfcore.presets import get_preset

    M, K = sp.identity(3, format="csr"), sp.diags([4.0, 9.0, 16.0]).tocsr()
    scheme = get_preset("newmark").scheme.explicit()  # central differences: dt_crit = 2 / 4
    with pytest.raises(IntegratorError, match="dt_crit = 0.5"):
        integrate_second(SecondOrderSystem(M, K, lambda t: np.zeros(3)), scheme, 0.51, 5,
                         np.ones(3))
    tr = integrate_second(SecondOrderSystem(M, K, lambda t: np.zeros(3)), scheme, 0.49, 5,
                          np.ones(3))
    assert np.isfinite(tr.u).all()
