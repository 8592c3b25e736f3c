"""The band search and fill of `cfcore.banded`: compiled passes equal to the numpy ones."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import banded, csr, step_kernels

needs_numba = pytest.mark.skipif(not step_kernels.AVAILABLE, reason="numba not installed")


def _band(n: int, kl: int, ku: int, seed: int, dtype=np.int32) -> sp.csr_matrix:
    rng = np.random.default_rng(seed)
    offsets = list(range(-kl, ku + 1))
    A = sp.diags([rng.standard_normal(n - abs(k)) for k in offsets], offsets, format="csr")
    A.indices, A.indptr = A.indices.astype(dtype), A.indptr.astype(dtype)
    return A


def _numpy_bandwidths(A) -> tuple[int, int]:
    d = A.indices.astype(np.int64) - csr.row_ids(A)
    return int(max(-d.min(), 0)), int(max(d.max(), 0))


@needs_numba
@pytest.mark.parametrize("kl,ku", [(0, 0), (1, 1), (0, 3), (4, 0), (2, 5)])
@pytest.mark.parametrize("dtype", [np.int32, np.int64])
def test_bandwidths_equal_the_entry_differences(kl, ku, dtype):
    A = _band(40, kl, ku, seed=kl + 7 * ku, dtype=dtype)
    got, ref = banded.bandwidths(A), _numpy_bandwidths(A)
    assert got == ref == (kl, ku), f"compiled {got}, numpy {ref}, built ({kl}, {ku})"
    B = sp.csr_matrix(A[::-1])  # rows reversed: a wide band both ways
    assert banded.bandwidths(B) == _numpy_bandwidths(B), banded.bandwidths(B)


@needs_numba
@pytest.mark.parametrize("kl,ku", [(1, 1), (2, 3), (3, 0)])
def test_band_fill_places_every_entry(kl, ku):
    """ab[i, j - i + kl] = A_ij and the scale max |A_ij|, as the fancy assignment did."""
    A = _band(30, kl, ku, seed=3 + kl)
    ab = np.zeros((30, 2 * kl + ku + 1))
    scale = banded._fill_band(A.indptr, A.indices, A.data, kl, ab)
    row = csr.row_ids(A)
    ref = np.zeros_like(ab)
    ref[row, A.indices - row + kl] = A.data
    assert np.array_equal(ab, ref), f"{np.count_nonzero(ab != ref)} band entries differ"
    assert scale == np.abs(A.data).max(), (scale, np.abs(A.data).max())
