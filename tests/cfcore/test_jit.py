"""The compiled kernels' disk cache follows every kernel module (cfcore.jit)."""

from __future__ import annotations

import os

import pytest

from cfcore import jit


def _tree(tmp_path, kernel_body: str, other_body: str = "x = 1\n"):
    (tmp_path / "kern_a.py").write_text("@njit\ndef f():\n    return 1\n")
    (tmp_path / "kern_b.py").write_text(kernel_body)
    (tmp_path / "plain.py").write_text(other_body)
    return jit._cache_dir(tmp_path)


def test_an_edit_to_any_kernel_module_starts_a_fresh_cache(tmp_path):
    """numba keys a cache on the compiled function's own file: a caller kept the stale code of
    a changed callee in another module. The folder name hashes every kernel module."""
    first = _tree(tmp_path, "@njit\ndef g():\n    return 2\n")
    assert first.parent == tmp_path / "__pycache__" and first.name.startswith("numba-")
    assert _tree(tmp_path, "@njit\ndef g():\n    return 2\n") == first  # same sources
    assert _tree(tmp_path, "@njit\ndef g():\n    return 3\n") != first  # a callee changed
    # a module that compiles nothing does not invalidate the cache
    assert _tree(tmp_path, "@njit\ndef g():\n    return 2\n", "x = 2\n") == first


def test_the_process_uses_the_hashed_folder_unless_told_otherwise():
    if not jit.AVAILABLE:
        pytest.skip("numba not installed (CFHEAT_NUMBA=0): nothing is cached")
    import numba

    assert numba.config.CACHE_DIR == os.environ["NUMBA_CACHE_DIR"]
