"""numba's disk cache keyed by the sources (`cfcore.jit.source_cache_dir`): a cached kernel
whose callee lives in another module follows an edit of that module."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from cfcore import jit

CALLEE = "from numba import njit\n\n@njit(cache=True)\ndef f(x):\n    return x + {}\n"
CALLER = ("from numba import njit\nimport callee\n\n@njit(cache=True)\n"
          "def g(x):\n    return callee.f(x) * 2.0\n")
RUN = ("import sys\nfrom pathlib import Path\nsys.path.insert(0, sys.argv[1])\n"
       "if sys.argv[2] == 'keyed':\n"
       "    from numba.core import config\n"
       "    from cfcore.jit import source_cache_dir\n"
       "    config.CACHE_DIR = str(source_cache_dir(Path(sys.argv[1])))\n"
       "import caller\nprint(caller.g(1.0))\n")


def test_cache_dir_follows_every_source(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    (tmp_path / "b.py").write_text("y = 2\n")
    first = jit.source_cache_dir(tmp_path)
    assert jit.source_cache_dir(tmp_path) == first
    (tmp_path / "b.py").write_text("y = 3\n")
    assert jit.source_cache_dir(tmp_path) != first, "an edit of b.py kept the directory"
    assert first.parent == tmp_path / "__pycache__"


def test_a_new_cache_directory_removes_its_stale_siblings(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    cache = tmp_path / "__pycache__"
    for name in ("numba-0123456789abcdef", "numba-fedcba9876543210"):
        (cache / name).mkdir(parents=True)
        (cache / name / "k.nbi").write_text("stale")
    (cache / "a.cpython-311.pyc").write_text("kept")
    current = jit.source_cache_dir(tmp_path)
    removed = jit.prune_stale(current)
    assert sorted(p.name for p in removed) == ["numba-0123456789abcdef",
                                               "numba-fedcba9876543210"], removed
    assert sorted(p.name for p in cache.iterdir()) == ["a.cpython-311.pyc"]
    current.mkdir()
    (cache / "numba-0123456789abcdef").mkdir()  # e.g. an older process saving a kernel
    assert jit.prune_stale(current) == [], "an existing directory removed its siblings"
    assert (cache / "numba-0123456789abcdef").is_dir()


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba not installed")
def test_cfcore_kernels_cache_in_the_keyed_directory():
    from numba.core import config

    if os.environ.get("NUMBA_CACHE_DIR"):
        pytest.skip("NUMBA_CACHE_DIR set by the user")
    want = jit.source_cache_dir(Path(jit.__file__).resolve().parent)
    have = getattr(config, "CACHE_DIR")  # noqa: B009 (untyped module attribute)
    assert have == str(want), (have, want)


def _twice(folder: Path, mode: str) -> tuple[float, float]:
    """g(1) = 2 f(1) before and after f changes from x + 1 to x + 100, in fresh processes."""
    (folder / "caller.py").write_text(CALLER)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["PYTHONPATH"] = str(Path(jit.__file__).resolve().parents[1])
    out = []
    for step in ("1.0", "100.0"):
        (folder / "callee.py").write_text(CALLEE.format(step))
        run = subprocess.run([sys.executable, "-c", RUN, str(folder), mode], env=env,
                             capture_output=True, text=True, timeout=120, check=True)
        out.append(float(run.stdout.split()[-1]))
    return out[0], out[1]


@pytest.mark.skipif(not jit.AVAILABLE, reason="numba not installed")
def test_a_cached_caller_follows_its_edited_callee(tmp_path):
    """Keyed by the sources the edit gives 2 (1 + 100) = 202. With numba's own in-tree
    cache (mode "plain") the same check fails: (4.0, 4.0), the stale callee (numba 0.68)."""
    assert _twice(tmp_path, "keyed") == (4.0, 202.0)
