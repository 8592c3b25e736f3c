"""verification.studies.mms_study: the manufactured solution is built once per (dim, material)."""

import numpy as np
import pytest

from verification.exact.mms import ManufacturedSolution
from verification.studies.mms_study import manufactured, mms_scene


@pytest.mark.parametrize("shape, F_T", [("rectangle", 0.5), ("box", 1.0)])
def test_manufactured_is_shared_and_equals_a_fresh_build(shape, F_T):
    """Runs of one study share the sympy build; another F_T gets its own; the shared one
    evaluates exactly as a fresh build does."""
    mat = mms_scene(shape, F_T, 8, None).material
    dim = 3 if shape == "box" else 2
    first = manufactured(dim, mat)
    assert manufactured(dim, mms_scene(shape, F_T, 16, "pairwise").material) is first
    assert manufactured(dim, mms_scene(shape, 0.0, 8, None).material) is not first
    T = {2: "(1 + t)*(cos(pi*x)*sin(pi*y) + x**2*y)",
         3: "(1 + t)*(cos(pi*x)*sin(pi*y)*sin(pi*z) + x**2*y*z)"}[dim]
    fresh = ManufacturedSolution.from_material(T, mat, dim=dim)
    x = np.random.default_rng(0).random((7, dim))
    for t in (0.0, 0.05):
        np.testing.assert_array_equal(first.T(x, t), fresh.T(x, t))
        np.testing.assert_array_equal(first.source_T(x, t), fresh.source_T(x, t))
