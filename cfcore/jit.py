"""The optional numba decorator: `njit` compiles when numba is present, else returns the function.

Set CFHEAT_NUMBA=0 to force the plain-Python (numpy) paths. Compiled kernels are cached on
disk (cache=True) in a directory named by a hash of cfcore's sources (`source_cache_dir`):
numba checks a cached kernel against its own file only, so a kernel compiled with a callee
from another module kept the old callee after that module changed (a caller of f(x) = x + 1
still returned 2 f(1) = 4 after f became x + 100, numba 0.68, measured), e.g. the chunk loop
of `cfcore.step_loop` around an edited `cfcore.condensed_step` after a merge. An explicit
NUMBA_CACHE_DIR is left as it is. A new directory replaces its siblings (`prune_stale`): one
was left behind per edit of cfcore (six in a worktree after a day of merges); a process
still running an older version makes its directory again when it next saves a kernel.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path


def source_cache_dir(folder: Path) -> Path:
    """folder/__pycache__/numba-<hash of the names and bytes of folder/*.py>."""
    h = hashlib.blake2b(digest_size=8)
    for path in sorted(folder.glob("*.py")):  # ~2 ms for cfcore's modules
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return folder / "__pycache__" / f"numba-{h.hexdigest()}"


def prune_stale(current: Path) -> list[Path]:
    """Remove the other numba-* directories beside `current` when `current` is not on disk
    yet (a new source state); the removed ones, none when `current` exists."""
    if current.exists():
        return []
    stale = [p for p in sorted(current.parent.glob("numba-*")) if p.is_dir() and p != current]
    for path in stale:
        shutil.rmtree(path, ignore_errors=True)  # another process may be removing it too
    return stale


try:  # pragma: no cover - exercised when numba is installed
    if os.environ.get("CFHEAT_NUMBA", "1") == "0":
        raise ImportError("numba disabled by CFHEAT_NUMBA=0")
    from numba import njit
    from numba.core import config as _config

    if not os.environ.get("NUMBA_CACHE_DIR"):  # read when a kernel is decorated
        _dir = source_cache_dir(Path(__file__).resolve().parent)
        prune_stale(_dir)
        _config.CACHE_DIR = str(_dir)  # type: ignore[attr-defined]

    AVAILABLE = True
except ImportError:  # numba is optional: the numpy step is the reference
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        """Stand-in decorator without numba: the plain Python function."""
        def wrap(fn):
            return fn
        return wrap
