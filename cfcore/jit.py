"""The optional numba decorator: `njit` compiles when numba is present, else returns the function.

Set CFHEAT_NUMBA=0 to force the plain-Python (numpy) paths. Compiled kernels are cached on
disk (cache=True) in a directory named by a hash of cfcore's sources (`source_cache_dir`):
numba checks a cached kernel against its own file only, so a kernel compiled with a callee
from another module kept the old callee after that module changed (a caller of f(x) = x + 1
still returned 2 f(1) = 4 after f became x + 100, numba 0.68, measured), e.g. the chunk loop
of `cfcore.step_loop` around an edited `cfcore.condensed_step` after a merge. An explicit
NUMBA_CACHE_DIR is left as it is.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def source_cache_dir(folder: Path) -> Path:
    """folder/__pycache__/numba-<hash of the names and bytes of folder/*.py>."""
    h = hashlib.blake2b(digest_size=8)
    for path in sorted(folder.glob("*.py")):  # ~2 ms for cfcore's modules
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return folder / "__pycache__" / f"numba-{h.hexdigest()}"


try:  # pragma: no cover - exercised when numba is installed
    if os.environ.get("CFHEAT_NUMBA", "1") == "0":
        raise ImportError("numba disabled by CFHEAT_NUMBA=0")
    from numba import njit
    from numba.core import config as _config

    if not os.environ.get("NUMBA_CACHE_DIR"):  # read when a kernel is decorated
        _config.CACHE_DIR = str(  # type: ignore[attr-defined]
            source_cache_dir(Path(__file__).resolve().parent))

    AVAILABLE = True
except ImportError:  # numba is optional: the numpy step is the reference
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        """Stand-in decorator without numba: the plain Python function."""
        def wrap(fn):
            return fn
        return wrap
