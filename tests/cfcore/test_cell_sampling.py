"""cfcore.cell_sampling: cell averages of hard-edged profiles against brute-force midpoint
sums, and the evaluator's energy rule with cells."""

import numpy as np
import pytest

from cfcore.cell_sampling import (
    DualCells,
    LatticeCells,
    _pieces_2d,
    _tensor_3d,
    cell_average,
    lattice_cells,
)
from cfcore.scene import Domain, Source
from cfcore.sources import SourceEvaluator


def _brute(shape, lo, hi, m):
    """Midpoint rule with m^d sub-cells of the profile of radius 1 centred at 0."""
    d = lo.size
    axes = [lo[k] + (np.arange(m) + 0.5) * (hi[k] - lo[k]) / m for k in range(d)]
    X = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)
    r2 = np.sum(X**2, axis=1)
    g = np.ones_like(r2) if shape == "uniform" else np.exp(-r2)
    return float(np.where(r2 < 1.0, g, 0.0).mean())


@pytest.mark.parametrize("dim,m,tol", [(1, 4000, 3e-4), (2, 800, 2e-3), (3, 120, 1e-2)])
@pytest.mark.parametrize("shape", ["uniform", "truncated-gaussian"])
def test_cell_average_matches_brute_force(shape, dim, m, tol):
    rng = np.random.default_rng(dim)
    lo = rng.uniform(-1.2, 1.0, (12, dim))
    hi = lo + rng.uniform(0.1, 0.4, (12, dim))
    got = cell_average(shape, 1.0, np.zeros(dim), lo, hi)
    want = np.array([_brute(shape, lo[i], hi[i], m) for i in range(12)])
    assert np.max(np.abs(got - want)) < tol, (got, want)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("shape", ["uniform", "truncated-gaussian"])
def test_closed_form_cells_match_the_quadrature(shape, dim):
    """Cells wholly inside (closed form) or outside (0) the edge r = r_s take the values the
    edge quadrature gives them: the split changes the cost, not the average."""
    h = 0.05
    axis = np.arange(-1.3, 1.3, h)
    pts = np.stack(np.meshgrid(*[axis] * dim, indexing="ij"), -1).reshape(-1, dim)
    lo, hi = pts - h / 2, pts + h / 2
    centre = np.array([0.013, -0.021, 0.007][:dim])
    got = cell_average(shape, 1.0, centre, lo, hi)
    quadrature = (_pieces_2d if dim == 2 else _tensor_3d)(shape, 1.0, centre, lo, hi)
    want = quadrature / np.prod(hi - lo, axis=1)
    far = np.sum(np.maximum((lo - centre) ** 2, (hi - centre) ** 2), axis=1)
    assert np.count_nonzero(far <= 1.0) > 0.4 * np.count_nonzero(want), "few inner cells"
    worst = float(np.max(np.abs(got - want)))
    assert worst < 1e-13, f"{shape} {dim}D: closed form vs quadrature {worst:.2e}"


def test_cells_tile_the_box_and_keep_the_power():
    """The clipped cells' volumes are the trapezoid weights; the body receives `power`."""
    n, L = 21, 0.2
    x = np.linspace(0.0, L, n)
    pts = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    lo, hi = lattice_cells(pts, (L / (n - 1),) * 2, pts.min(axis=0), pts.max(axis=0))
    w = np.prod(hi - lo, axis=1)
    assert abs(w.sum() - L * L) < 1e-15, w.sum()
    src = Source("truncated-gaussian", 3.0, (0.05, 0.05), 0.02)
    ev = SourceEvaluator([src], pts, w, domain=Domain("rectangle", size=(L, L)),
                         cells=LatticeCells(lo, hi))
    q = ev(0.0)
    point = SourceEvaluator([src], pts, w, domain=Domain("rectangle", size=(L, L)))(0.0)
    assert abs(q.sum() - 3.0) < 1e-12, q.sum()
    # the edge r = r_s cuts cells the point samples miss: more particles carry the source
    assert np.count_nonzero(q) > np.count_nonzero(point), (np.count_nonzero(q),
                                                           np.count_nonzero(point))


def test_dual_cells_of_a_cloud():
    """Median-dual cells of a triangulated square: areas |K|/3 summed, and a uniform disc
    inside integrates to pi r_s^2 to the leaves' size."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(3)
    x = np.linspace(0.0, 1.0, 17)
    pts = np.stack(np.meshgrid(x, x, indexing="ij"), -1).reshape(-1, 2)
    pts[(pts > 0) .all(1) & (pts < 1).all(1)] += rng.uniform(-0.01, 0.01, (15 * 15, 2))
    tri = Delaunay(pts).simplices
    cells = DualCells(pts, tri)
    assert abs(cells.area.sum() - 1.0) < 1e-12, cells.area.sum()
    idx = np.arange(pts.shape[0])
    for shape, want in (("uniform", np.pi * 0.3**2),
                        ("truncated-gaussian", np.pi * 0.3**2 * (1.0 - np.exp(-1.0)))):
        got = float(np.sum(cells.mean(shape, 0.3, np.array([0.5, 0.5]), idx) * cells.area))
        assert abs(got - want) < 1e-4 * want, (shape, got, want)


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("shape", ["uniform", "truncated-gaussian"])
def test_compiled_cell_average_equals_numpy(shape, dim, monkeypatch):
    """cfcore.cell_kernels against the numpy quadrature, one centre per cell (a batch of
    steps) and one for all: equal to round-off; a shifted centre is told apart."""
    from cfcore import cell_sampling
    from cfcore.step_kernels import AVAILABLE

    if not AVAILABLE:
        pytest.skip("numba absent: only the numpy quadrature runs")
    rng = np.random.default_rng(10 + dim)
    lo = rng.uniform(-1.2, 1.0, (300, dim))
    hi = lo + rng.uniform(0.05, 0.4, (300, dim))
    centres = rng.uniform(-0.3, 0.3, (300, dim))
    got = [cell_average(shape, 1.0, c, lo, hi) for c in (centres, centres[0])]
    monkeypatch.setattr(cell_sampling, "COMPILED", False)
    want = [cell_average(shape, 1.0, c, lo, hi) for c in (centres, centres[0])]
    for g, w in zip(got, want, strict=True):
        assert np.abs(w).max() > 0.1
        err = float(np.abs(g - w).max() / np.abs(w).max())
        assert err < 1e-13, f"compiled vs numpy: {err:.3g}"
    shifted = cell_average(shape, 1.0, centres + 1e-6, lo, hi)
    assert float(np.abs(shifted - want[0]).max()) > 1e-10
