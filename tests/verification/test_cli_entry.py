"""`python -m verification` and the `cf-heat` console script work from a folder holding
folders or modules named like the project's packages (./mps holding a run's outputs, say),
with the editable install `make` creates and with a regular install.

`python -m` puts the working directory first on sys.path; with setuptools' editable finder a
plain ./mps folder then shadowed the installed package (TypeError: 'module' object is not
callable) and a ./mps.py shadowed it with any install. The installs are made in a temporary
venv from a copy of this tree (dependencies from the running environment, no downloads
beyond setuptools), unless the running interpreter already has this tree installed editable
with the console script, as after `make test`.
"""

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("cfcore", "mps", "fem_reference", "reports", "verification")


def _env() -> dict:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "CF_HEAT_STUDIES")}
    return env | {"PYTHONDONTWRITEBYTECODE": "1"}


def _installed_from(python: Path, where: Path, tree: Path = ROOT) -> bool:
    """True when `python` imports `tree`'s verification from a neutral folder."""
    proc = subprocess.run([str(python), "-c", "import verification; print(verification.__file__)"],
                          cwd=where, env=_env(), capture_output=True, text=True)
    return proc.returncode == 0 and Path(proc.stdout.strip()).parent == tree / "verification"


def _make_venv(base: Path, editable: bool) -> Path:
    """A venv with this tree installed (a copy of it), the running environment's packages
    visible through a .pth line; return its bin folder."""
    src = base / "src"
    src.mkdir(parents=True)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, src / pkg, ignore=shutil.ignore_patterns("__pycache__"))
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    python = venv / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig."
                              "get_paths()['purelib'])"], capture_output=True, text=True,
                             check=True).stdout.strip()
    Path(purelib, "_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    cmd = [sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--no-deps",
           *(["-e"] if editable else []), str(src)]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=_env())
    assert proc.returncode == 0, proc.stderr[-3000:]
    return venv / "bin"


@pytest.fixture(scope="module", params=["editable", pytest.param("regular",
                                                                 marks=pytest.mark.slow)])
def install(request, tmp_path_factory) -> Path:
    """The bin folder of an install of this tree: its python and its cf-heat."""
    here = Path(sys.executable).parent
    neutral = tmp_path_factory.mktemp("neutral")
    if request.param == "editable" and (here / "cf-heat").exists() \
            and _installed_from(here / "python", neutral):
        return here  # `make`'s own install
    base = tmp_path_factory.mktemp(request.param)
    bin_dir = _make_venv(base, request.param == "editable")
    purelib = Path(subprocess.run([str(bin_dir / "python"), "-c", "import sysconfig; print("
                                   "sysconfig.get_paths()['purelib'])"], capture_output=True,
                                  text=True).stdout.strip())
    tree = base / "src" if request.param == "editable" else purelib
    assert _installed_from(bin_dir / "python", neutral, tree)
    return bin_dir


def _shadowing_folder(base: Path, kind: str) -> Path:
    base.mkdir()
    for name in PACKAGES:
        if kind == "folders":
            (base / name).mkdir()
        elif name == "verification":  # a ./verification.py is what `python -m` itself runs
            (base / name).write_text("not a module\n")
        else:
            (base / f"{name}.py").write_text("raise SystemExit('shadowed')\n")
    return base


def _entry_points(bin_dir: Path) -> dict[str, list[str]]:
    return {"python -m": [str(bin_dir / "python"), "-m", "verification"],
            "cf-heat": [str(bin_dir / "cf-heat")]}


def _ok(cmd: list[str], cwd: Path) -> str:
    proc = subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, (cmd, proc.stderr[-3000:])
    return proc.stdout


@pytest.mark.parametrize("kind", ["folders", "modules"])
def test_run_from_a_shadowing_folder(install, kind, tmp_path):
    cwd = _shadowing_folder(tmp_path / kind, kind)
    eps = _entry_points(install)
    out = "mps" if kind == "folders" else "out"  # the case: outputs named after a solver
    for name, ep in eps.items():  # the second writes into the folder the first wrote
        text = _ok(ep + ["run", "erf-bar", "--solver", "mps", "--out", out], cwd)
        assert f"written: {out}/result.json" in text, (name, text)
    _ok(eps["python -m"] + ["run", "erf-bar", "--solver", "mps"], cwd)
    assert (cwd / "build" / "runs" / "erf-bar-mps" / "fields.xdmf").is_file()


def test_all_from_a_shadowing_folder(install, tmp_path):
    cwd = _shadowing_folder(tmp_path / "folders", "folders")
    eps = _entry_points(install)
    args = ["all", "--quick", "--studies", "carey-tsai", "--out", "report"]
    _ok(eps["python -m"] + args, cwd)
    _ok(eps["cf-heat"] + args, cwd)  # every run cached by the first: imports and report only
    assert (cwd / "report" / "index.html").is_file()
