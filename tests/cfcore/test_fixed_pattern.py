"""Fixed-pattern assembly: the values of scipy's products and bmat, to round-off."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.fixed_pattern import BlockAssembly, WeightedProduct


def _random(m, n, density, seed):
    return sp.random(m, n, density=density, format="csr", random_state=seed)


def _diff(a, b) -> float:
    return float(abs(sp.csr_matrix(a) - sp.csr_matrix(b)).max())


@pytest.mark.parametrize("with_R", [False, True])
@pytest.mark.parametrize("m,E,n", [(7, 12, 7), (30, 50, 20), (1, 3, 4)])
def test_weighted_product_is_scipys(m, E, n, with_R):
    A, B = _random(m, E, 0.3, 1), _random(E, n, 0.3, 2)
    R = _random(m, n, 0.2, 3) if with_R else None
    M = WeightedProduct(A, B, R)
    rng = np.random.default_rng(0)
    for _ in range(3):
        w = rng.uniform(0.5, 2.0, E)
        want = A @ sp.diags(w) @ B + (R if with_R else 0)
        got = M(w)
        scale = max(abs(sp.csr_matrix(want)).max(), 1.0)
        assert _diff(got, want) <= 1e-14 * scale, _diff(got, want)
        assert got.has_canonical_format and got.shape == (m, n)


def test_weighted_product_sums_duplicates_and_keeps_results_apart():
    A = sp.coo_matrix(([1.0, 2.0, -1.0], ([0, 0, 1], [0, 0, 1])), shape=(2, 2))  # (0,0) twice
    B = sp.csr_matrix(np.array([[1.0, 1.0], [0.0, 1.0]]))
    M = WeightedProduct(A, B)
    first = M(np.array([1.0, 2.0]))
    kept = first.toarray().copy()
    second = M(np.array([5.0, 7.0]))
    assert np.array_equal(first.toarray(), kept), "a later call changed an earlier result"
    for got, w in ((first, [1.0, 2.0]), (second, [5.0, 7.0])):
        assert np.array_equal(got.toarray(), (sp.csr_matrix(A) @ sp.diags(w) @ B).toarray())


def test_weighted_product_refuses_mismatched_sizes():
    with pytest.raises(ValueError, match="inner sizes differ"):
        WeightedProduct(_random(3, 4, 0.5, 0), _random(5, 3, 0.5, 0))


def test_block_assembly_is_bmat_and_records_a_new_pattern():
    a, b, c = _random(6, 6, 0.4, 4), _random(6, 4, 0.4, 5), _random(4, 4, 0.5, 6)
    assemble = BlockAssembly()
    for scale in (1.0, 3.0):
        blocks = [[a * scale, b], [None, c * scale]]
        assert _diff(assemble(blocks), sp.bmat(blocks)) == 0.0
    other = _random(6, 6, 0.7, 7)  # another pattern in the first block: recorded again
    blocks = [[other, b], [None, c]]
    assert _diff(assemble(blocks), sp.bmat(blocks)) == 0.0


def test_block_assembly_sums_a_blocks_duplicates():
    """A block with (0, 0) stored twice (1 + 2) and unsorted rows: bmat's values, and the
    caller's block is left as it was (before the fix: 5, the tag sum pointing elsewhere)."""
    a = sp.csr_matrix((np.array([1.0, 2.0, 5.0, 4.0]), np.array([0, 0, 1, 0]),
                       np.array([0, 2, 4])), shape=(2, 2))
    assert not a.has_canonical_format
    kept = (a.data.copy(), a.indices.copy(), a.indptr.copy())
    c = sp.csr_matrix(np.array([[7.0, 0.0], [0.0, 11.0]]))
    assemble = BlockAssembly()
    for scale in (1.0, 3.0):
        blocks = [[a * scale if scale != 1.0 else a, None], [None, c]]
        got = assemble(blocks).toarray()
        want = sp.bmat(blocks).toarray()
        assert np.array_equal(got, want), (got, want)
    assert got[0, 0] == 9.0 and got[1, 0] == 12.0, got
    for x, y in zip((a.data, a.indices, a.indptr), kept):
        assert np.array_equal(x, y), "the caller's block was changed"
