"""The direct CSR builders against scipy's constructions of the same matrices."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import csr


def _random(n_r, n_c, density, seed):
    return sp.random(n_r, n_c, density=density, random_state=seed, format="csr")


def _same(A, B, tol=0.0):
    A, B = sp.csr_matrix(A), sp.csr_matrix(B)
    assert A.shape == B.shape
    diff = abs(A - B).max() if A.nnz or B.nnz else 0.0
    scale = max(abs(B).max() if B.nnz else 0.0, 1e-300)
    assert diff <= tol * scale, f"max |A - B| = {diff:.3g} (scale {scale:.3g})"


def _canonical(A):
    A2 = A.copy()
    A2.has_canonical_format = False
    A2.sum_duplicates()
    assert np.array_equal(A.indices, A2.indices) and np.array_equal(A.indptr, A2.indptr), \
        "indices not sorted / duplicated"


@pytest.mark.parametrize("summed", [False, True])
@pytest.mark.parametrize("shape", [(1, 1), (7, 5), (40, 60), (90, 120)])
def test_from_entries_equals_coo(shape, summed):
    rng = np.random.default_rng(3)
    m = 3 * shape[0] * shape[1] // 2 + 1
    if summed:
        r, c = rng.integers(0, shape[0], m), rng.integers(0, shape[1], m)
    else:
        flat = rng.permutation(shape[0] * shape[1])[: max(1, shape[0] * shape[1] // 3)]
        r, c = flat // shape[1], flat % shape[1]
    v = rng.standard_normal(r.size)
    A = csr.from_entries(r, c, v, shape, summed=summed)
    _same(A, sp.coo_matrix((v, (r, c)), shape=shape), tol=1e-14)
    _canonical(A)


def test_from_entries_catches_a_wrong_entry():
    """The comparison above fails on a matrix that differs in one entry."""
    r, c, v = np.array([0, 1]), np.array([1, 0]), np.array([1.0, 2.0])
    A = csr.from_entries(r, c, v, (2, 2))
    with pytest.raises(AssertionError):
        _same(A, sp.coo_matrix((v + [0.0, 1e-6], (r, c)), shape=(2, 2)))


@pytest.mark.parametrize("rows", ["slice", "array", "unsorted"])
@pytest.mark.parametrize("cols", ["slice", "array", "empty", "unsorted"])
def test_select_equals_fancy_indexing(rows, cols):
    A = _random(30, 25, 0.2, 1)
    r = {"slice": slice(3, 20), "array": np.array([0, 4, 5, 17, 29]),
         "unsorted": np.array([9, 2, 2, 28])}[rows]
    c = {"slice": slice(1, 24), "array": np.array([0, 3, 8, 24]),
         "empty": np.zeros(0, int), "unsorted": np.array([7, 1, 20, 3])}[cols]
    S = csr.select(A, r, c)
    _same(S, A[r][:, c])
    _canonical(S)


@pytest.mark.parametrize("kind", ["diagonal", "same-pattern", "other"])
def test_combine_equals_scipy(kind):
    K = _random(20, 20, 0.2, 2) + sp.identity(20, format="csr")
    K.sort_indices()
    if kind == "diagonal":
        d = np.linspace(1.0, 2.0, 20)
        M, Md = csr.diagonal(d), d
    elif kind == "same-pattern":
        M, Md = K.copy(), None
        M.data = np.cos(M.data)
    else:
        M, Md = _random(20, 20, 0.1, 5), None
    A = csr.combine(1.5, M, 0.25, K, Md)
    _same(A, 1.5 * M + 0.25 * K, tol=1e-15)
    _canonical(A)


def test_two_point_rows_and_diagonal():
    i, j = np.array([0, 1, 0]), np.array([1, 3, 2])
    G = csr.two_point_rows(i, j, -np.ones(3), 2 * np.ones(3), 4)
    B = sp.coo_matrix((np.r_[-np.ones(3), 2 * np.ones(3)], (np.r_[0:3, 0:3], np.r_[i, j])),
                      shape=(3, 4))
    _same(G, B)
    _same(csr.diagonal(np.array([1.0, 0.0, 3.0])), sp.diags([1.0, 0.0, 3.0]))
    assert csr.diagonal_positions(csr.diagonal(np.ones(3))) is not None
    assert csr.diagonal_positions(G) is None


def test_wrap_makes_what_the_constructor_makes():
    """The unchecked constructor (`csr._direct`, when the probe picked it) gives a matrix
    scipy's full format check accepts and that computes as the checked one."""
    A = _random(12, 9, 0.3, 4)
    W = csr.wrap(A.data, A.indices.astype(np.int64), A.indptr.astype(np.int64), A.shape)
    W.check_format(full_check=True)
    assert W.indices.dtype == A.indices.dtype and W.shape == A.shape
    x = np.arange(9.0)
    assert np.array_equal(W @ x, A @ x)
    _same(W.T @ W, A.T @ A)
    with pytest.raises(ValueError):  # a broken input is caught by the check, not hidden
        csr.wrap(A.data, A.indices, A.indptr[:-1], A.shape).check_format(full_check=True)


@pytest.mark.parametrize("c", [[], [0], [3, 7, 24], list(range(25))])
@pytest.mark.parametrize("rows", ["slice", "array"])
@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_split_equals_fancy_indexing(c, rows, compiled, monkeypatch):
    """Both blocks equal scipy's selections, from the compiled pass (slices) or numpy's."""
    monkeypatch.setattr(csr, "AVAILABLE", compiled and csr.AVAILABLE)
    A = _random(25, 25, 0.3, 6)
    in_c = np.zeros(25, bool)
    in_c[c] = True
    f = np.flatnonzero(~in_c)
    r = (slice(0, 25) if not c else slice(2, 25)) if rows == "slice" else f
    A_f, A_c = csr.split(A, r, in_c)
    _same(A_f, A[r][:, f])
    _same(A_c, A[r][:, np.asarray(c, int)])
    _canonical(A_f)
    _canonical(A_c)


def test_diagonal_block():
    d = np.array([1.0, 0.0, 3.0, 4.0])
    D = csr.wrap(d, np.arange(4), np.arange(5), (4, 4))  # an explicit zero kept
    keep = np.array([0, 1, 3])
    B = csr.diagonal_block(D, keep)
    _same(B, D[keep][:, keep])
    assert B.nnz == 3, B.nnz  # the stored zero stays stored (an algebraic row needs none)
    assert csr.diagonal_block(_random(4, 4, 0.5, 1), keep) is None


def test_diagonal_block_refuses_an_off_diagonal_entry_in_diagonal_columns():
    """Entry k in column k for every k is not enough: row 1 holds (1, 1) and (1, 2) and
    row 2 none, so nnz = n and indices = 0 .. n-1, yet M[1, 2] is off the diagonal (a mass
    coupling a temperature to an unknown without mass). Taken as diagonal, the free block
    had M[1, 2] moved onto (2, 2): a mass on the massless row."""
    D = csr.wrap(np.array([1.0, 2.0, 0.5, 4.0]), np.arange(4), np.array([0, 1, 3, 3, 4]),
                 (4, 4))
    keep = np.array([0, 1, 2, 3])
    B = csr.diagonal_block(D, keep)
    assert B is None or np.array_equal(B.toarray(), D.toarray()), (
        f"not the block D[keep][:, keep]:\n{B.toarray()}\nvs\n{D.toarray()}")


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_diagonal_positions(compiled, seed, monkeypatch):
    """Each row's diagonal entry found where one is stored in every row, else None."""
    monkeypatch.setattr(csr, "AVAILABLE", compiled and csr.AVAILABLE)
    A = sp.csr_matrix(_random(20, 20, 0.3, seed) + sp.identity(20))
    A.sort_indices()
    pos = csr.diagonal_positions(A)
    assert pos is not None and np.array_equal(A.data[pos], A.diagonal()), pos
    assert np.array_equal(A.indices[pos], np.arange(20)), A.indices[pos]
    B = A.tolil()
    B[seed + 3, seed + 3] = 0.0  # row seed + 3 without a stored diagonal
    B = sp.csr_matrix(B)
    B.eliminate_zeros()
    assert csr.diagonal_positions(B) is None, csr.diagonal_positions(B)
    assert csr.diagonal_positions(sp.csr_matrix(np.ones((3, 4)))) is None
