"""Property: any command line either succeeds or exits 1 with exactly one `error:` line.

Scene ids and paths, solvers, resolutions, dt, integrators, formulations, elements and
output paths (fresh, existing files, folders under a file, read-only folders, non-ASCII and
over-long names) are drawn by hypothesis and passed in-process to the CLI's main. Runs use
resolutions <= 12, so the default 60 examples per test take a few seconds;
CF_HEAT_PROPERTY_EXAMPLES=1000 draws more.
"""

import contextlib
import io
import itertools
import math
import os
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cfcore.catalogue import SceneCatalogue
from verification.driver.cli import main

EXAMPLES = int(os.environ.get("CF_HEAT_PROPERTY_EXAMPLES", "60"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow])

CAT = SceneCatalogue()
IDS = CAT.ids()
PRESETS = ("crank-nicolson", "gear", "bdf2", "generalized-alpha", "midpoint", "newmark",
           "chung-hulbert", "hht-alpha", "wbz", "u0v0-optimal")
FORMULATIONS = ("collocated", "pairwise", "pairwise-upwind", "primal", "dual")
SCENE_TOML = """id = "prop-bar"
[material]
k = 1.0
rho = 1.0
c = 1.0
tau = 0.01
F_T = 0.0
[domain]
shape = "interval"
size = [1.0]
[initial]
T = 0.0
bump_amplitude = 1.0
bump_center = [0.5]
bump_width = 0.1
[[boundary]]
side = "all"
kind = "insulated"
[time]
end = 0.01
dt = 0.001
[discretization]
resolution = 10
"""
# text that a real command line can carry (no NUL); non-ASCII letters and digits included
ARG_TEXT = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters="\x00"),
                   max_size=24)
NUMBER_TEXT = st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e-300", "1e300", "abc", "",
                               "٣", "0x10", "1_0", " 3 ", "1e", "-0"])


def furnish(root: Path) -> Path:
    """The files and folders the strategies refer to."""
    (root / "scene.toml").write_text(SCENE_TOML)
    (root / "broken.toml").write_text("id = \n[material\n")
    (root / "binary.toml").write_bytes(bytes(range(256)))
    (root / "scene-folder.toml").mkdir()
    (root / "file").write_text("x")
    locked = root / "read-only"
    locked.mkdir()
    locked.chmod(0o500)
    return locked


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    """A scratch folder for the paths; the working directory for the module (a `run`
    without --out writes build/runs/ there)."""
    root = tmp_path_factory.mktemp("props")
    locked = furnish(root)
    cwd = os.getcwd()
    os.chdir(root)
    yield root
    os.chdir(cwd)
    locked.chmod(0o700)


COUNTER = itertools.count()


def out_path(root: Path, kind: str) -> str:
    n = next(COUNTER)
    return str({
        "fresh": root / f"out-{n}",
        "nested": root / f"deep-{n}" / "a" / "b",
        "reused": root / "reused",
        "file": root / "file",
        "under-file": root / "file" / "sub",
        "read-only": root / "read-only" / f"o{n}",
        "non-ascii": root / f"résultats-温度-{n}",
        "too-long": root / ("x" * 300),
        "relative": f"rel-{n}",
    }[kind])


OUT_KINDS = ("fresh", "nested", "reused", "file", "under-file", "read-only", "non-ascii",
             "too-long", "relative")
SCENE_FILES = ("scene.toml", "broken.toml", "binary.toml", "scene-folder.toml", "missing.toml",
               "file")


def _mostly(valid, junk):
    """Valid values three times in four, so that a fair share of the runs succeed."""
    return st.one_of(valid, valid, valid, junk)


@st.composite
def run_argv(draw, root: Path) -> list[str]:
    kind = draw(st.sampled_from(("id", "id", "id", "file", "text")))
    if kind == "id":
        scene = draw(st.sampled_from(IDS))
    elif kind == "file":
        scene = str(root / draw(st.sampled_from(SCENE_FILES)))
    else:
        scene = draw(ARG_TEXT)
    argv = ["run", scene]
    if draw(st.booleans()):
        argv += ["--solver", draw(_mostly(st.sampled_from(("mps", "fem", "exact")), ARG_TEXT))]
    # a run always gets a resolution flag that keeps it tiny, unless it is malformed
    argv += ["--resolution", draw(_mostly(st.integers(2, 12).map(str),
                                          st.integers(-2, 1).map(str) | NUMBER_TEXT))]
    if draw(st.booleans()):
        base = CAT.get(scene).time.dt if kind == "id" and not CAT.get(scene).time.steady else 1e-3
        multiple = st.sampled_from((1.0, 0.5, 0.25, 2.0, 3.0)).map(lambda f: repr(base * f))
        junk = st.floats(allow_nan=True, allow_infinity=True).map(repr) | NUMBER_TEXT
        dt = draw(_mostly(multiple, junk))
        argv += ["--dt", dt]
    if draw(st.booleans()):
        preset = draw(_mostly(st.sampled_from(PRESETS), ARG_TEXT))
        if draw(st.booleans()):
            r = draw(st.floats(-0.5, 1.5) | st.just(math.nan))
            preset += f"({r:g})"
        argv += ["--integrator", preset]
    if draw(st.booleans()):
        argv += ["--formulation", draw(_mostly(st.sampled_from(FORMULATIONS), ARG_TEXT))]
    if draw(st.booleans()):
        argv += ["--element", draw(_mostly(st.sampled_from(("P1", "P2")), ARG_TEXT))]
    if draw(st.integers(0, 5)):
        argv += ["--out", out_path(root, draw(st.sampled_from(OUT_KINDS)))]
    return argv


@st.composite
def other_argv(draw, root: Path) -> list[str]:
    """show/list and the commands that must fail before any long work starts."""
    command = draw(st.sampled_from(("show", "list", "all", "bench", "junk")))
    if command == "show":
        return ["show", draw(st.sampled_from(IDS) | ARG_TEXT
                             | st.sampled_from(SCENE_FILES).map(lambda n: str(root / n)))]
    if command == "list":
        return ["list"] + draw(st.sampled_from(([], ["--json"], ["--jason"])))
    if command == "all":  # a bad out path, jobs or study filter: stops before running
        bad = draw(st.sampled_from(("out", "jobs", "studies", "executor")))
        argv = ["all", "--quick"]
        if bad == "out":
            return argv + ["--out", out_path(root, draw(st.sampled_from(("file", "under-file",
                                                                         "too-long"))))]
        if bad == "jobs":
            return argv + ["--jobs", draw(st.integers(-3, 0).map(str)
                                          | st.sampled_from(("", "abc", "1.5", "nan", "٠")))]
        if bad == "executor":
            return argv + ["--executor", draw(ARG_TEXT.filter(lambda s: s not in
                                                              ("local", "dask")))]
        text = draw(ARG_TEXT.filter(lambda s: s and "-" not in s[:1]))
        return argv + ["--studies", "no study has this name " + text]
    if command == "bench":
        return ["bench", "--out", out_path(root, draw(st.sampled_from(("file", "under-file"))))]
    return [draw(ARG_TEXT)] + draw(st.lists(ARG_TEXT, max_size=3))


def _call(argv: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse's --help: exit 0 after printing
            rc = exc.code
    return rc, err.getvalue()


def _check(argv: list[str]) -> None:
    rc, err = _call(argv)
    assert "Traceback" not in err, (argv, err)
    if rc == 0:
        return
    lines = err.strip().splitlines()
    assert rc == 1, (argv, rc, err)
    assert len(lines) == 1 and lines[0].startswith("error: "), (argv, err)


def test_run_arguments(place):
    @SETTINGS
    @given(run_argv(place))
    def prop(argv):
        _check(argv)

    prop()


def test_other_commands(place):
    @SETTINGS
    @given(other_argv(place))
    def prop(argv):
        _check(argv)

    prop()


@pytest.mark.parametrize("kind", ["fresh", "non-ascii", "nested", "reused"])
def test_successful_run_writes_the_set(place, kind):
    """The property's success branch is a real success: the four files are there."""
    out = Path(out_path(place, kind))
    assert _call(["run", "erf-bar", "--resolution", "8", "--out", str(out)]) == (0, "")
    assert sorted(p.name for p in out.iterdir()) == ["fields.h5", "fields.npz", "fields.xdmf",
                                                     "result.json"]
