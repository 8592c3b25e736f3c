"""cfcore.lattice_reach: a moving source's candidates on a lattice against the KD-tree's, and
the compiled centres of cfcore.source_batch.positions against Source.position_at."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial import cKDTree

from cfcore import lattice_reach, source_batch
from cfcore import step_kernels as kern
from cfcore.scene import Domain, Leg, Source
from cfcore.sources import SourceEvaluator

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the boxes are compiled")


def _lattice(dim: int, m: int) -> np.ndarray:
    axes = [np.linspace(0.0, 0.02, m + a) for a in range(dim)]  # unequal counts per axis
    return np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)


def _candidates(pts: np.ndarray, anchor: np.ndarray, r: float) -> np.ndarray:
    grid = lattice_reach.grid(pts)
    assert grid is not None
    bounds, cand, starts = lattice_reach.groups(anchor[None, :], r, 0.0, pts, *grid)
    assert list(bounds) == [0, 1] and list(starts) == [0, len(cand)], (bounds, starts)
    return cand


@pytest.mark.parametrize("dim", [2, 3])
def test_boxes_equal_the_tree(dim):
    """One centre: the candidates are the tree's ball, sorted, wherever the centre lies
    (inside, on an edge, outside the lattice); a ball 0.1 % smaller is told apart."""
    pts = _lattice(dim, 31 if dim == 2 else 11)
    tree = cKDTree(pts)
    rng = np.random.default_rng(dim)
    smaller = 0
    for anchor in rng.uniform(-0.003, 0.023, (40, dim)):
        r = float(rng.uniform(0.001, 0.006))
        want = np.sort(np.asarray(tree.query_ball_point(anchor, r), dtype=np.int64))
        got = _candidates(pts, anchor, r)
        assert np.array_equal(got, want), (anchor, r, len(got), len(want))
        smaller += len(_candidates(pts, anchor, 0.999 * r)) != len(want)
    assert smaller > 0, "a smaller ball must drop a point somewhere"


def test_groups_hold_every_centres_points():
    """Each group's candidates hold the points within reach of each of its centres, and the
    groups stay within the span of their first centre."""
    pts = _lattice(2, 41)
    t = np.linspace(0.0, 1.0, 60)[:, None]
    c = np.ascontiguousarray(np.hstack([0.001 + 0.018 * t, 0.01 + 0.004 * np.sin(9 * t)]))
    reach, span = 0.0021, 0.0042
    bounds, cand, starts = lattice_reach.groups(c, reach, span, pts, *lattice_reach.grid(pts))
    assert len(bounds) > 3, bounds
    for k in range(len(bounds) - 1):
        own = set(cand[starts[k]:starts[k + 1]].tolist())
        first = c[bounds[k]]
        for j in range(bounds[k], bounds[k + 1]):
            assert np.linalg.norm(c[j] - first) <= span
            near = np.flatnonzero(np.sum((pts - c[j]) ** 2, axis=1) <= reach**2)
            assert set(near.tolist()) <= own, (k, j)


def test_grid_only_for_sorted_full_lattices():
    pts = _lattice(2, 9)
    assert lattice_reach.grid(pts) is not None
    assert lattice_reach.grid(pts[::-1].copy()) is None, "indices falling along the grid"
    assert lattice_reach.grid(pts[1:].copy()) is None, "a node missing"
    jitter = pts + np.random.default_rng(0).uniform(-1e-6, 1e-6, pts.shape)
    assert lattice_reach.grid(jitter) is None, "not a tensor grid"


@pytest.mark.parametrize("dim", [2, 3])
def test_sparse_rows_equal_with_tree_groups(dim, monkeypatch):
    """The entries with the lattice's candidates are the tree's, bitwise (the same sorted
    candidates in the same order)."""
    pts = _lattice(dim, 41 if dim == 2 else 13)
    w = np.full(len(pts), 1e-7)
    src = Source("gaussian", 3.0, (0.001, 0.012, 0.01)[:dim], 0.0015,
                 (Leg(1.0, (0.05, -0.02, 0.01)[:dim]),))
    dom = Domain("rectangle", size=(0.02, 0.02)) if dim == 2 else \
        Domain("box", size=(0.02, 0.021, 0.022))
    ev = SourceEvaluator([src], pts, w, domain=dom)
    assert ev.grid is not None
    times = np.linspace(0.0, 0.3, 40)
    got = source_batch.sparse_rows(ev, times)
    monkeypatch.setattr(source_batch, "_lattice_groups", lambda *a: None)
    want = source_batch.sparse_rows(ev, times)
    assert np.array_equal(got[2], want[2]) and got[2].min() > 0, (got[2], want[2])
    for a, b in zip(got[:2], want[:2], strict=True):
        used = np.arange(a.shape[1]) < got[2][:, None]
        assert np.array_equal(a[used], b[:, :a.shape[1]][used])


@pytest.mark.parametrize("compiled", [True, False])
def test_positions_equal_position_at(compiled, monkeypatch):
    """Compiled and numpy centres equal `Source.position_at` bitwise, before, on and after
    the legs (a velocity longer than the position is cut, as there)."""
    monkeypatch.setattr(source_batch, "COMPILED", compiled)
    src = Source("gaussian", 1.0, (0.1, 0.2), 0.01,
                 (Leg(0.3, (0.7, -0.1, 5.0)), Leg(0.35, (0.0, 0.4)), Leg(1.1, (-0.3, 0.3))))
    times = np.concatenate([np.linspace(-0.5, 1.5, 401), [0.3, 0.35, 1.1]])
    want = np.array([src.position_at(float(t)) for t in times])
    got = source_batch.positions(src, times)
    assert np.array_equal(got, want), f"max diff {np.abs(got - want).max():.3g}"
    assert not np.array_equal(source_batch.positions(src, times + 1e-9), want)
