"""The command line: list, show, run, stability; bad input exits 1 with one line."""

import json
import subprocess
import sys

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue
from verification.driver.cli import main

CATALOGUE_IDS = """steady-square steady-square-cattaneo erf-bar carey-tsai jeffreys-bar-ft0
jeffreys-bar-ft02 jeffreys-bar-ft1 disc-fourier disc-cattaneo disc-jeffreys annulus-cattaneo
annulus-jeffreys square-case-a square-case-b steady-generation plane-pulse glass-flux-bar
glass-source-bar disc-source-fourier disc-source-cattaneo disc-source-jeffreys
square-pulsed-fourier square-pulsed-cattaneo square-pulsed-jeffreys resendiz-plate
square-path-fourier square-path-cattaneo square-path-jeffreys two-sources-fourier
two-sources-cattaneo two-sources-jeffreys cattaneo-edge-approach fourier-edge-approach
goldak-check gaussian-block goldak-weld-fourier goldak-weld-cattaneo goldak-weld-jeffreys
thin-plate-2d thin-plate-3d laser-film-fourier laser-film-cattaneo
""".split()  # the last row: 3D, beyond the thesis (chapter 8 of the catalogue)


def test_list_json_has_every_design_scene(capsys):
    assert main(["list", "--json"]) == 0
    entries = json.loads(capsys.readouterr().out)
    ids = [e["id"] for e in entries]
    assert sorted(ids) == sorted(CATALOGUE_IDS)
    for e in entries:
        assert e["model"] in ("fourier", "cattaneo", "jeffreys")
        assert e["dim"] in (1, 2, 3) and isinstance(e["references"], list)
        assert e["chapter"] in (5, 6, 7, 8)
    edge = {e["id"]: e for e in entries if e["id"].endswith("edge-approach")}
    assert {k: e["model"] for k, e in edge.items()} == {"cattaneo-edge-approach": "cattaneo",
                                                       "fourier-edge-approach": "fourier"}
    assert all("Fig. 50" in e["thesis_ref"] and "code" in e["readings"] for e in edge.values())


@pytest.mark.parametrize("sid", SceneCatalogue().ids())
def test_show_is_the_catalogue_scene(sid, capsys):
    """`show` prints the scene that tests/cfcore/test_catalogue_thesis.py holds to the thesis."""
    from cfcore.scene_file import scene_from_toml

    assert main(["show", sid]) == 0
    assert scene_from_toml(capsys.readouterr().out) == SceneCatalogue().get(sid)


def test_show_prints_parameters_and_notes(capsys):
    assert main(["show", "erf-bar"]) == 0
    out = capsys.readouterr().out
    assert 'id = "erf-bar"' in out and "k = 10" in out and "E7" in out


def test_stability_json(capsys):
    assert main(["stability", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    names = {r["preset"] for r in rows}
    assert {"crank-nicolson", "gear", "newmark"} <= names
    for r in rows:
        assert set(r) >= {"preset", "system_order", "rho_inf", "rho_s",
                          "spectral_radius_inf", "observed_order"}
        assert abs(r["observed_order"] - 2.0) < 0.05, r
        if r["system_order"] == 1:
            assert abs(r["spectral_radius_inf"] - r["rho_inf"]) < 1e-4, r


def test_run_writes_contract_files(tmp_path):
    out = tmp_path / "erf"
    assert main(["run", "erf-bar", "--solver", "mps", "--out", str(out)]) == 0
    res = json.loads((out / "result.json").read_text())
    for key in ("scene", "solver", "resolution", "dt", "integrator", "formulation", "unknowns",
                "steps", "wall_time", "errors", "energy", "power", "mach", "probes"):
        assert key in res, key
    assert res["steps"] == 50 and res["resolution"] == 400  # eq. (96): dt = 1e-4
    assert res["errors"]["relative_l2"] < 1e-3, res["errors"]["relative_l2"]
    with np.load(out / "fields.npz") as f:
        assert f["points"].shape == (401, 1) and f["T"].shape == (3, 401)
        assert abs(f["weights"].sum() - 1.0) < 1e-12
        assert f["q"].shape == (3, 401, 1)
    assert (out / "fields.xdmf").exists() and (out / "fields.h5").exists()
    import meshio

    with meshio.xdmf.TimeSeriesReader(str(out / "fields.xdmf")) as reader:
        reader.read_points_cells()
        assert reader.num_steps == 3


def test_run_exact_solver(tmp_path):
    assert main(["run", "carey-tsai", "--solver", "exact", "--out", str(tmp_path)]) == 0
    with np.load(tmp_path / "fields.npz") as f:
        assert abs(f["T"][-1, 0] - 1.0) < 1e-12  # the wall holds T_s = 1


BAD = [
    (["run", "no-such-scene"], "unknown scene id"),
    (["run", "erf-bar", "--dt", "3e-4"], "not a multiple of dt"),
    (["run", "erf-bar", "--dt", "-1"], "expected a finite number > 0"),
    (["run", "erf-bar", "--dt", "nan"], "expected a finite number > 0"),
    (["run", "erf-bar", "--dt", "1.0"], "exceeds the end time"),
    (["run", "erf-bar", "--resolution", "1"], "resolution must be >= 2"),
    (["run", "erf-bar", "--resolution", "abc"], "whole number"),
    (["run", "erf-bar", "--integrator", "leapfrog"], "leapfrog"),
    (["run", "erf-bar", "--integrator", "newmark"], "second-order"),
    (["run", "erf-bar", "--solver", "magic"], "invalid choice"),
    (["run", "missing.toml"], "does not exist"),
    (["show", "erf-barr"], "erf-bar"),
    (["frobnicate"], "invalid choice"),
]


@pytest.mark.parametrize("argv,message", BAD)
def test_bad_input_exits_1_with_one_line(argv, message, capsys):
    assert main(argv) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert message.lower() in err.lower(), err


def test_out_path_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["run", "erf-bar", "--out", str(f)]) == 1
    assert "is a file" in capsys.readouterr().err


def test_module_entry_point_exit_code():
    proc = subprocess.run([sys.executable, "-m", "verification", "run", "nope"],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "Traceback" not in proc.stderr
    assert len(SceneCatalogue().ids()) == len(CATALOGUE_IDS)


def _raise_import_error_from_ctrl_c(args):
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as exc:  # what a C extension's failed initialisation looks like
        raise ImportError("initialization failed") from exc


def _raise_plain_import_error(args):
    raise ImportError("no module named nowhere")


def test_ctrl_c_inside_an_import_is_an_interrupt(monkeypatch, capsys):
    """A Ctrl-C during a lazy import of a C extension arrives as ImportError from it."""
    from verification.driver import cli

    monkeypatch.setitem(cli.COMMANDS, "list", _raise_import_error_from_ctrl_c)
    assert main(["list"]) == 130
    assert capsys.readouterr().err == "interrupted\n"
    monkeypatch.setitem(cli.COMMANDS, "list", _raise_plain_import_error)
    with pytest.raises(ImportError, match="nowhere"):  # a real import error stays one
        main(["list"])


STEEP = """id = "steep-jeffreys"
[material]
k = "20*exp((T - 1000)/3)"
c = 500
tau = 2
F_T = 0.5
rho = 7800
[domain]
shape = "interval"
size = [0.1]
[initial]
T = 1000
[[boundary]]
side = "left"
kind = "radiation"
emissivity = 0.8
T_inf = 300
[[boundary]]
side = "right"
kind = "insulated"
[time]
end = 100
dt = 50
[discretization]
resolution = 10
formulation = "pairwise"
"""


@pytest.mark.parametrize("k,tau,message", [
    ("20*exp((T - 1000)/3)", "2", "did not converge"),
    ("20*log(T - 995)", "2", "cannot be evaluated"),
    ("20", '"0.1*(T - 999)"', "must stay > 0"),
    ("20", "{ T = [990, 1000], values = [-1, 2] }", "must stay > 0")])
def test_a_failing_nonlinear_step_exits_1_with_one_line(k, tau, message, tmp_path, capsys):
    """A NewtonError (steep k(T) at dt = 50 s; log(T - 995) once T falls below 996 K) was a
    traceback from `run`, and a tau(T) expression or table falling to <= 0 (below 999 K,
    993.3 K) ran on silently (review of issue 16)."""
    scene = tmp_path / "steep.toml"
    text = STEEP.replace("tau = 2", f"tau = {tau}")
    scene.write_text(text.replace('"20*exp((T - 1000)/3)"',
                                  k if k.startswith("{") else f'"{k}"'))
    assert main(["run", str(scene), "--out", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
