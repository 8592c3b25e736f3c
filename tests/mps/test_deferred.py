"""The collocated SBP pairs are built on first use only, and the results do not change."""

import pickle

import numpy as np
import pytest
import scipy.sparse as sp

import mps.collocated as collocated
from mps.deferred import DeferredCSR
from verification.studies.executor import RunSpec
from verification.studies.mms_study import execute_mms, mms_id


def _counted(matrix):
    calls = []

    def build():
        calls.append(1)
        return matrix
    return calls, build


@pytest.mark.parametrize("use", [
    lambda D: D @ np.ones(D.shape[1]), lambda D: sp.csr_matrix(D), lambda D: D.T,
    lambda D: -D, lambda D: sp.bmat([[D]]), lambda D: pickle.loads(pickle.dumps(D))])
def test_deferred_matrix_is_the_built_one_on_first_use(use):
    A = sp.random(30, 20, density=0.2, format="csr", random_state=1)
    calls, build = _counted(A)
    D = DeferredCSR(build=build)
    assert not calls and not D.built and sp.issparse(D)
    got = use(D)
    assert calls == [1] and D.built, calls
    want = use(A)
    if sp.issparse(got):
        assert (abs(sp.csr_matrix(got) - sp.csr_matrix(want))).max() == 0.0
    else:
        assert np.array_equal(got, want)
    D @ np.ones(20)
    assert calls == [1], "built twice"


class _Eager(DeferredCSR):
    """The construction before the deferral: built at once."""

    def __init__(self, *args, build=None, **kw):
        super().__init__(*args, build=build, **kw)
        if build is not None:
            self.shape  # noqa: B018


def _run(monkeypatch, F_T: float, eager: bool, resolution: int = 8):
    calls = []
    real = collocated.sbp_pairs
    monkeypatch.setattr(collocated, "sbp_pairs", lambda *a: calls.append(1) or real(*a))
    if eager:
        monkeypatch.setattr(collocated, "DeferredCSR", _Eager)
    spec = RunSpec(scene=mms_id("box", F_T), solver="mps", resolution=resolution, dt=0.005,
                   integrator="gear", formulation="collocated", runner="mms")
    numbers, fields = execute_mms(spec)
    monkeypatch.undo()
    return len(calls), numbers, fields


@pytest.mark.parametrize("F_T,built", [(1.0, 0), (0.0, 1)])
def test_collocated_cube_builds_the_pairs_only_when_used(monkeypatch, F_T, built):
    """F_T = 1 on the lattice cube (compact Laplacian, lab frame) never builds the SBP pairs;
    F_T = 0 (the C-part uses grad and div) builds them once. Either way the final field is
    bitwise the one of the eager construction."""
    count, numbers, fields = _run(monkeypatch, F_T, eager=False)
    eager_count, eager_numbers, eager_fields = _run(monkeypatch, F_T, eager=True)
    assert (count, eager_count) == (built, 1), (count, eager_count)
    assert np.array_equal(fields["T"], eager_fields["T"]), np.abs(
        fields["T"] - eager_fields["T"]).max()
    assert numbers["errors"] == eager_numbers["errors"], (numbers["errors"],
                                                          eager_numbers["errors"])
