"""The optional numba decorator: `njit` compiles when numba is present, else returns the function.

Set CFHEAT_NUMBA=0 to force the plain-Python (numpy) paths. Compiled kernels are cached on
disk (cache=True). numba's cache key is the source file of the compiled function alone: a
kernel that calls a changed kernel of another module kept its stale machine code (seen when
cfcore/condensed_step.py changed and step_loop's chunk loop did not). So the cache lives in a
folder named by a hash of every cfcore module that compiles anything (`_cache_dir`): any
edit to one of them starts a fresh cache. NUMBA_CACHE_DIR, when set, wins.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

_HERE = Path(__file__).resolve().parent


def _cache_dir(here: Path = _HERE) -> Path:
    """here/__pycache__/numba-<hash of the kernel modules' sources>, or the same name under
    the user's temporary folder when `here` (cfcore's folder) is not writable."""
    digest = hashlib.sha1()
    for path in sorted(here.glob("*.py")):
        text = path.read_bytes()
        if b"@njit" in text:
            digest.update(path.name.encode() + b"\0" + text)
    name = f"numba-{digest.hexdigest()[:16]}"
    base = here / "__pycache__"
    try:
        base.mkdir(exist_ok=True)
        if os.access(base, os.W_OK):
            return base / name
    except OSError:
        pass
    return Path(tempfile.gettempdir()) / "cf-heat-numba" / name


if "NUMBA_CACHE_DIR" not in os.environ:  # numba reads it once, when first imported
    os.environ["NUMBA_CACHE_DIR"] = str(_cache_dir())

try:  # pragma: no cover - exercised when numba is installed
    if os.environ.get("CFHEAT_NUMBA", "1") == "0":
        raise ImportError("numba disabled by CFHEAT_NUMBA=0")
    from numba import njit

    AVAILABLE = True
except ImportError:  # numba is optional: the numpy step is the reference
    AVAILABLE = False

    def njit(*args, **kwargs):  # type: ignore[no-redef]
        """Stand-in decorator without numba: the plain Python function."""
        def wrap(fn):
            return fn
        return wrap
