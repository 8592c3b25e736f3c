"""The probe split P u = P_f u_f + P_c g against the dense product."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.recorder import split_columns


@pytest.mark.parametrize("width", [30, 22])  # every dof, or the temperatures only
@pytest.mark.parametrize("c", [[], [0, 29], [21, 3, 25], [5]])
def test_split_columns_matches_dense_product(width, c):
    rng = np.random.default_rng(len(c) + width)
    n = 30
    c = np.array(c, dtype=np.int64)
    f = np.setdiff1d(np.arange(n), c)
    A = sp.random(4, width, 0.3, random_state=7, format="coo")
    # duplicate entries on a constrained and on a free column, rows' columns unsorted
    rows = np.concatenate([A.row, [1, 1, 2, 2]])
    cols = np.concatenate([A.col, [c[0] if len(c) else 1] * 2, [2, 2]])
    data = np.concatenate([A.data, [0.25, 0.5, 1.0, -3.0]])
    order = np.argsort(rows, kind="stable")
    ptr = np.searchsorted(rows[order], np.arange(5))
    P = sp.csr_matrix((data[order], cols[order], ptr), shape=(4, width))
    u = rng.standard_normal(n)
    P_f, P_c = split_columns(P, f, c)
    n_fp = P_f.shape[1]
    got = P_f(u[f][:n_fp]) + P_c(u[c])
    want = sp.coo_matrix((data, (rows, cols)), shape=(4, width)).toarray() @ u[:width]
    assert np.allclose(got, want, rtol=1e-14, atol=1e-14), (got, want)
    assert P_c.shape == (4, len(c)) and n_fp == np.count_nonzero(f < width)
