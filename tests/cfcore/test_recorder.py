"""The probe split P u = P_f u_f + P_c g against the dense product."""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.recorder import probe_split, split_columns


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


class _Stepper:
    """What `probe_split` reads of a stepper: its free and constrained dofs."""

    def __init__(self, f, c):
        self.f, self.c, self._probe_split = f, c, None


def test_probe_split_is_kept_while_the_probe_matrix_is_unchanged():
    """One split per stepper and P; a P with the same pattern and another value (or another
    pattern) is split afresh and probes its own values."""
    c = np.array([3, 7], dtype=np.int64)
    st = _Stepper(np.setdiff1d(np.arange(10), c), c)
    P = sp.csr_matrix(np.eye(10)[[1, 3, 8]])
    first = probe_split(st, P)
    assert probe_split(st, P.copy()) is first  # equal entries: the kept split
    Q = P.copy()
    Q.data[0] = 2.0  # same pattern, another value
    u = np.arange(10.0)
    P_f, P_c = probe_split(st, Q)
    got = P_f(u[st.f][:P_f.shape[1]]) + P_c(u[c])
    assert np.array_equal(got, Q @ u), (got, Q @ u)
    assert probe_split(st, sp.csr_matrix(np.eye(10)[[2]]))[0].shape[0] == 1
