"""Bad input through the CLI and TOML files: exit 1, one line naming the problem, no traceback."""

import subprocess
import sys

import pytest

from verification.driver.cli import main

BASE = {
    "id": "bar",
    "material": {"k": 1.0, "rho": 1.0, "c": 1.0, "tau": 0.01, "F_T": 0.0},
    "domain": {"shape": "interval", "size": [1.0]},
    "initial": {"T": 0.0, "bump_amplitude": 1.0, "bump_center": [0.5], "bump_width": 0.1},
    "boundary": [{"side": "all", "kind": "insulated"}],
    "time": {"end": 0.01, "dt": 0.001},
    "discretization": {"resolution": 20},
}
PLATE = {"shape": "gmsh", "file": "part.geo"}
GOOD_GEO = """Point(1) = {0,0,0}; Point(2) = {1,0,0}; Point(3) = {1,1,0}; Point(4) = {0,1,0};
Line(1) = {1,2}; Line(2) = {2,3}; Line(3) = {3,4}; Line(4) = {4,1};
Curve Loop(1) = {1,2,3,4}; Plane Surface(1) = {1};
"""
BAD_GEO = "Point(1) = {0,0,0,1}; Plane Surface(1) = {99};\n"
# two triangles of the unit square; node 5 duplicates node 1 (zero particle distance)
DUP_MSH = """$MeshFormat
2.2 0 8
$EndMeshFormat
$Nodes
5
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0 0 0
$EndNodes
$Elements
2
1 2 2 0 1 1 2 3
2 2 2 0 1 5 3 4
$EndElements
"""


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float) and v != v:
        return "nan"
    if isinstance(v, float) and abs(v) == float("inf"):
        return "inf" if v > 0 else "-inf"
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def dump(d: dict) -> str:
    """A minimal TOML writer (scalars, tables, arrays of tables) for the test scenes."""
    lines = [f"{k} = {_value(v)}" for k, v in d.items() if not isinstance(v, dict | list)
             or (isinstance(v, list) and not (v and isinstance(v[0], dict)))]
    for k, v in d.items():
        if isinstance(v, dict):
            lines += [f"[{k}]"] + [f"{kk} = {_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for row in v:
                lines += [f"[[{k}]]"] + [f"{kk} = {_value(vv)}" for kk, vv in row.items()]
    return "\n".join(lines) + "\n"


def scene(**changes) -> dict:
    """BASE with `table.key = value` changes (value None deletes the key)."""
    d = {k: (dict(v) if isinstance(v, dict) else [dict(r) for r in v] if isinstance(v, list)
             else v) for k, v in BASE.items()}
    for path, value in changes.items():
        parts = path.split("__")
        target = d
        for p in parts[:-1]:
            target = target[int(p)] if isinstance(target, list) else target.setdefault(p, {})
        if value is None:
            target.pop(parts[-1], None)
        else:
            target[parts[-1]] = value
    return d


def gmsh_scene(file: str, resolution: int = 8) -> dict:
    return scene(domain={"shape": "gmsh", "file": file}, initial__bump_center=[0.5, 0.5],
                 discretization__resolution=resolution)


source = {"shape": "gaussian", "power": 1.0, "radius": 0.05, "position": [0.5]}

# (case id, scene dict or raw TOML text, extra CLI args, words the message must contain)
TOML_CASES = [
    ("malformed-toml", "id = 'x'\n[material\nk = 1\n", [], ["invalid TOML"]),
    ("empty-file", "", [], ["id", "required"]),
    ("unknown-top-key", scene(colour="red"), [], ["unknown key", "colour"]),
    ("unknown-material-key", scene(material__kk=2.0), [], ["unknown key", "material.kk"]),
    ("missing-k", scene(material__k=None), [], ["material.k", "required"]),
    ("wrong-type-k", scene(material__k="one"), [], ["material.k", "unknown name 'one'"]),
    ("wrong-type-resolution", scene(discretization__resolution=2.5), [],
     ["discretization.resolution", "integer"]),
    ("k-zero", scene(material__k=0.0), [], ["material.k", "> 0"]),
    ("rho-negative", scene(material__rho=-1.0), [], ["material.rho", "> 0"]),
    ("c-zero", scene(material__c=0.0), [], ["material.c", "> 0"]),
    ("tau-negative", scene(material__tau=-0.1), [], ["material.tau", ">= 0"]),
    ("F_T-above-one", scene(material__F_T=1.5), [], ["material.F_T", "<= 1"]),
    ("F_T-below-zero", scene(material__F_T=-0.2), [], ["material.F_T", ">= 0"]),
    ("dpl-regime", scene(material={"k": 1.0, "rho": 1.0, "c": 1.0, "tau_q": 0.1,
                                   "tau_T": 0.2}), [], ["tau_T", "dual-phase-lag"]),
    ("nan-number", scene(material__k=float("nan")), [], ["material.k", "finite"]),
    ("inf-number", scene(time__end=float("inf")), [], ["time.end", "finite"]),
    ("rho_s-above-rho_inf", scene(integrator={"rho_inf": 0.5, "rho_s": 0.8}), [],
     ["rho_s", "rho_inf"]),
    ("rho_inf-above-one", scene(integrator={"rho_inf": 1.5}), [], ["rho_inf", "<= 1"]),
    ("unknown-preset", scene(integrator={"preset": "runge-kutta"}), [],
     ["integrator.preset", "runge-kutta"]),
    ("dt-zero", scene(time__dt=0.0), [], ["time.dt", "> 0"]),
    ("dt-beyond-end", scene(time__dt=1.0), [], ["time.dt", "time.end"]),
    ("dt-not-dividing-end", scene(time__dt=0.0003), [], ["time.end", "multiple of dt"]),
    ("resolution-one", scene(discretization__resolution=1), [],
     ["discretization.resolution", ">= 2"]),
    ("output-beyond-end", scene(time__outputs=[0.02]), [], ["time.outputs[0]", "end"]),
    ("output-off-grid", scene(time__outputs=[0.0015]), [], ["time.outputs[0]", "multiple"]),
    ("probe-outside", scene(time__probes=[[2.0]]), [], ["time.probes[0]", "outside"]),
    ("kernel-radius-isolated", scene(discretization__kernel_radius=1.0), [],
     ["kernel_radius", "without a neighbour", "of 21 particles"]),
    ("source-outside", scene(source=[source | {"position": [1.5]}]), [],
     ["source[0].position", "outside"]),
    ("source-radius-zero", scene(source=[source | {"radius": 0.0}]), [],
     ["source[0].radius", "> 0"]),
    ("path-non-increasing", scene(source=[source | {"path": [[0.005, 1.0], [0.004, -1.0]]}]),
     [], ["source[0].path[1]", "increase"]),
    ("path-leaves-domain", scene(source=[source | {"path": [[0.01, 100.0]]}]), [],
     ["source[0].path", "outside"]),
    ("unknown-side", scene(boundary=[{"side": "top", "kind": "insulated"}]), [],
     ["boundary[0].side", "'top'"]),
    ("side-twice", scene(boundary=[{"side": "left", "kind": "insulated"},
                                   {"side": "left", "kind": "insulated"}]), [],
     ["boundary[1].side", "twice"]),
    ("convection-h-zero", scene(boundary=[{"side": "all", "kind": "convection", "h": 0.0}]),
     [], ["boundary[0].h", "> 0"]),
    ("bad-id", scene(id="My Scene"), [], ["id", "[a-z0-9-]+"]),
    ("bump-width-zero", scene(initial__bump_width=0.0), [], ["initial.bump_width", "> 0"]),
    ("size-length", scene(domain__size=[1.0, 2.0]), [], ["domain.size", "component"]),
    ("supersonic-frame", scene(source=[source | {"path": [[0.01, 40.0]], "position": [0.2]}],
                               discretization__frame="source"), [],
     ["frame", "Mach"]),
    ("gmsh-missing", gmsh_scene("nope.geo"), [], ["domain.file", "nope.geo"]),
    ("gmsh-fails", gmsh_scene("bad.geo"), [], ["domain.file", "gmsh failed"]),
    ("gmsh-fails-fem", gmsh_scene("bad.geo"), ["--solver", "fem"],
     ["domain.file", "gmsh failed"]),
    ("duplicate-particles", gmsh_scene("dup.msh", 2), [], ["2 of 5 particles", "zero distance"]),
    ("exact-without-reference", scene(), ["--solver", "exact"], ["no analytic reference"]),
    ("cli-dt-negative", scene(), ["--dt", "-1"], ["--dt", "> 0"]),
    ("cli-dt-nan", scene(), ["--dt", "nan"], ["--dt", "finite"]),
    ("cli-dt-beyond-end", scene(), ["--dt", "1"], ["dt", "end time"]),
    ("cli-resolution-one", scene(), ["--resolution", "1"], ["resolution", ">= 2"]),
    ("cli-unknown-integrator", scene(), ["--integrator", "bogus"], ["bogus", "preset"]),
    ("cli-unknown-formulation", scene(), ["--formulation", "bogus"],
     ["formulation", "bogus"]),
    ("cli-out-is-file", scene(), ["--out", "{tmp}/afile"], ["--out", "is a file"]),
]
CLI_CASES = [
    ("unknown-scene-id", ["run", "no-such-scene"], ["unknown scene id", "no-such-scene"]),
    ("missing-scene-file", ["run", "{tmp}/missing.toml"], ["missing.toml", "does not exist"]),
    ("no-command", [], ["required", "command"]),
    ("unknown-command", ["frobnicate"], ["invalid choice", "frobnicate"]),
    ("unknown-option", ["stability", "--bogus"], ["unrecognized", "--bogus"]),
    ("unknown-solver", ["run", "erf-bar", "--solver", "fdm"], ["--solver", "fdm"]),
    ("jobs-zero", ["all", "--jobs", "0"], ["--jobs", ">= 1"]),
    ("all-out-is-file", ["all", "--quick", "--out", "{tmp}/afile"], ["--out", "is a file"]),
    ("bench-out-is-file", ["bench", "--out", "{tmp}/afile"], ["--out", "is a file"]),
    ("studies-no-match", ["all", "--quick", "--studies", "zzz", "--out", "{tmp}/r"],
     ["--studies", "zzz"]),
    ("show-unknown-id", ["show", "nope"], ["unknown scene id"]),
]


def _prepare(tmp_path):
    (tmp_path / "afile").write_text("x")
    (tmp_path / "part.geo").write_text(GOOD_GEO)
    (tmp_path / "bad.geo").write_text(BAD_GEO)
    (tmp_path / "dup.msh").write_text(DUP_MSH)


def _check(capsys, argv, words):
    code = main(argv)
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert code == 1, (code, out.err)
    assert len(lines) == 1 and lines[0].startswith("error: "), out.err
    assert "Traceback" not in out.err
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.mark.parametrize("name,data,extra,words", TOML_CASES, ids=[c[0] for c in TOML_CASES])
def test_bad_scene_file(tmp_path, capsys, name, data, extra, words):
    _prepare(tmp_path)
    path = tmp_path / f"{name}.toml"
    path.write_text(data if isinstance(data, str) else dump(data))
    argv = ["run", str(path), "--out", str(tmp_path / "out")]
    argv += [a.replace("{tmp}", str(tmp_path)) for a in extra]
    if "--out" in extra:
        argv = ["run", str(path)] + [a.replace("{tmp}", str(tmp_path)) for a in extra]
    _check(capsys, argv, words)


@pytest.mark.parametrize("name,argv,words", CLI_CASES, ids=[c[0] for c in CLI_CASES])
def test_bad_command_line(tmp_path, capsys, name, argv, words):
    _prepare(tmp_path)
    _check(capsys, [a.replace("{tmp}", str(tmp_path)) for a in argv], words)


def test_good_gmsh_file_runs(tmp_path, capsys):
    """The control: the same gmsh scene with a valid .geo runs (exit 0)."""
    _prepare(tmp_path)
    path = tmp_path / "ok.toml"
    path.write_text(dump(gmsh_scene("part.geo")))
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 0


@pytest.mark.parametrize("argv_kind", ["toml-nan", "unknown-id", "gmsh-fails"])
def test_subprocess_exit_code_and_one_line(tmp_path, argv_kind):
    """Through `python -m verification`: exit status 1, one stderr line, no traceback."""
    _prepare(tmp_path)
    if argv_kind == "unknown-id":
        argv, word = ["run", "no-such-scene"], "no-such-scene"
    else:
        data = scene(material__k=float("nan")) if argv_kind == "toml-nan" else \
            gmsh_scene("bad.geo")
        path = tmp_path / "s.toml"
        path.write_text(dump(data))
        argv = ["run", str(path), "--out", str(tmp_path / "o")]
        word = "material.k" if argv_kind == "toml-nan" else "gmsh failed"
    p = subprocess.run([sys.executable, "-m", "verification", *argv], capture_output=True,
                       text=True, timeout=60)
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 1, p.stderr
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in p.stderr, p.stderr
