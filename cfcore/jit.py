"""The optional numba decorator: `njit` compiles when numba is present, else returns the function.

Set CFHEAT_NUMBA=0 to force the plain-Python (numpy) paths. Compiled kernels are cached on
disk (cache=True); numba's cache does not follow a change in a callee defined in another
module, so clear `cfcore/__pycache__/*.nb?` after editing a kernel another one calls.
"""

from __future__ import annotations

import os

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
