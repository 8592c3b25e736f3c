"""cfcore.cell_tables: a moving source's lattice cell averages from per-step erf tables against
the cell-by-cell quadrature of cfcore.cell_kernels (the reference, `source_batch.TABLES`
False) and the numpy quadrature of cfcore.cell_sampling, entry by entry.

2D and 3D lattices; centres inside, crossing an edge of and outside the body; radii larger
and smaller than a cell; the uniform disc and the truncated gaussian; renormalised (erratum
E6) and not; constant, ramped and pulsed power.
"""

from __future__ import annotations

import numpy as np
import pytest

from cfcore import source_batch
from cfcore import step_kernels as kern
from cfcore.cell_sampling import LatticeCells, cell_average, lattice_cells
from cfcore.scene import Domain, Leg, Source
from cfcore.sources import SourceEvaluator
from cfcore.timefunc import TimeFunction

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the tables are compiled")
RTOL = 1e-14  # per entry, relative: the same libm calls on the same arguments
L = 0.02
PATHS = {  # (start, velocity) over t in [0, 0.2]
    "inside": ((0.010, 0.009), (0.01, 0.005)),
    "crossing the edge x = 0": ((0.0015, 0.010), (-0.01, 0.0)),
    "outside (centre below y = 0)": ((0.006, None), (0.01, 0.0)),  # y = -0.3 r_s
}
POWERS = {
    "constant": 3.0,
    "ramped": TimeFunction.parse("3.0*(1 + 10*t)", "power"),
    "pulsed": TimeFunction.table((0.0, 0.05, 0.0501, 0.1, 0.1001, 0.2),
                                 (3.0, 3.0, 0.0, 0.0, 3.0, 3.0), "power"),
}
TIMES = np.linspace(0.0, 0.2, 23)


def _evaluator(dim: int, shape: str, path: str, cell_radii: float, normalise: bool,
               power: str):
    """A source of radius cell_radii x h on a lattice of h = L / 40 (2D), L / 14 (3D)."""
    m = 41 if dim == 2 else 15
    axes = [np.linspace(0.0, L, m)] * dim
    pts = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)
    h = L / (m - 1)
    lo, hi = lattice_cells(pts, (h,) * dim, np.zeros(dim), np.full(dim, L))
    w = np.prod(hi - lo, axis=1)
    start, vel = PATHS[path]
    start = (start[0], -0.3 * cell_radii * h if start[1] is None else start[1])
    mid = (0.5 * L + 0.3 * h,) if dim == 3 else ()
    src = Source(shape, POWERS[power], (*start, *mid), cell_radii * h,
                 (Leg(1.0, (*vel, *(0.0,) * (dim - 2))),))
    dom = Domain("rectangle", size=(L, L)) if dim == 2 else Domain("box", size=(L, L, L))
    return SourceEvaluator([src], pts, w, normalise=normalise, domain=dom,
                           cells=LatticeCells(lo, hi))


def _rows(ev: SourceEvaluator, tables: bool, monkeypatch) -> tuple:
    monkeypatch.setattr(source_batch, "TABLES", tables)
    return source_batch.sparse_rows(ev, TIMES)


def _worst(E: tuple, R: tuple) -> float:
    """max over the entries of |E - R| / |R| (0/0 = 0); the indices and counts must agree."""
    assert np.array_equal(E[2], R[2]), (E[2], R[2])
    used = np.arange(E[0].shape[1]) < E[2][:, None]
    assert np.array_equal(np.where(used, E[0], -1), np.where(used, R[0], -1))
    a, b = np.where(used, E[1], 0.0), np.where(used, R[1], 0.0)
    return float(np.max(np.abs(a - b) / np.where(b == 0.0, 1.0, np.abs(b))))


@pytest.mark.parametrize("power", sorted(POWERS))
@pytest.mark.parametrize("normalise", [False, True])
@pytest.mark.parametrize("cell_radii", [0.6, 3.3])
@pytest.mark.parametrize("path", sorted(PATHS))
@pytest.mark.parametrize("shape", ["truncated-gaussian", "uniform"])
@pytest.mark.parametrize("dim", [2, 3])
def test_tables_equal_the_cell_quadrature(dim, shape, path, cell_radii, normalise, power,
                                          monkeypatch):
    ev = _evaluator(dim, shape, path, cell_radii, normalise, power)
    E, R = _rows(ev, True, monkeypatch), _rows(ev, False, monkeypatch)
    assert np.count_nonzero(R[1]) > len(TIMES) // 2, "the source must heat most steps"
    err = _worst(E, R)
    assert err <= RTOL, f"{dim}D {shape} {path} r = {cell_radii} h: {err:.3g} per entry"


@pytest.mark.parametrize("cell_radii", [0.6, 3.3])
@pytest.mark.parametrize("shape", ["truncated-gaussian", "uniform"])
@pytest.mark.parametrize("dim", [2, 3])
def test_means_equal_cell_average(dim, shape, cell_radii, monkeypatch):
    """The entries without weights and power (q_max = 1, w = 1) are the cell means: against
    `cell_average` compiled (cell_kernels, per entry) and in numpy (scipy's erf: round-off
    of the largest)."""
    from cfcore import cell_sampling, sources

    ev = _evaluator(dim, shape, "crossing the edge x = 0", cell_radii, False, "constant")
    ev.weights = np.ones_like(ev.weights)
    monkeypatch.setattr(sources, "power_to_peak", lambda *a, **k: 1.0)
    E = _rows(ev, True, monkeypatch)
    s = ev.sources[0]
    zeros = heated = 0
    for j in range(0, len(TIMES), 2):
        idx, got = E[0][j, :E[2][j]], E[1][j, :E[2][j]]
        c = s.position_at(float(TIMES[j]))[:dim]
        lo, hi = ev.cells.lo[idx], ev.cells.hi[idx]  # type: ignore[union-attr]
        want = cell_average(s.shape, s.radius, c, lo, hi)
        zeros += np.count_nonzero(want == 0.0)
        heated += np.count_nonzero(want)
        rel = np.abs(got - want) / np.where(want == 0.0, 1.0, want)
        assert rel.max() <= RTOL, f"step {j}: {rel.max():.3g} per entry"
        monkeypatch.setattr(cell_sampling, "COMPILED", False)
        numpy = cell_average(s.shape, s.radius, c, lo, hi)
        monkeypatch.setattr(cell_sampling, "COMPILED", True)
        assert np.abs(got - numpy).max() <= 1e-13 * max(numpy.max(), 1e-300), (got, numpy)
    assert heated > len(TIMES), heated
    assert zeros > 0, "cells within reach beyond the edge (mean 0) must be among them"


def test_lines_index_the_sides_bitwise():
    ev = _evaluator(3, "uniform", "inside", 3.3, False, "constant")
    cells = ev.cells
    assert isinstance(cells, LatticeCells)
    lines, ilo, ihi = cells.lines()
    for a in range(3):
        assert np.array_equal(lines[a, ilo[:, a]], cells.lo[:, a])
        assert np.array_equal(lines[a, ihi[:, a]], cells.hi[:, a])
    assert lines.shape[1] < 3 * 15, lines.shape  # a few lines per axis, not one per cell


@pytest.mark.parametrize("dim", [2, 3])
def test_a_table_shifted_by_one_line_is_seen(dim, monkeypatch):
    """The y table read one line off (every cell's y sides the next line's erf): the
    comparison must fail."""
    ev = _evaluator(dim, "truncated-gaussian", "inside", 3.3, True, "constant")
    R = _rows(ev, False, monkeypatch)
    cells = ev.cells
    assert isinstance(cells, LatticeCells)
    lines, ilo, ihi = cells.lines()
    shifted = lines.copy()
    shifted[1, :-1] = lines[1, 1:]
    monkeypatch.setattr(cells, "lines", lambda: (shifted, ilo, ihi))
    err = _worst(_rows(ev, True, monkeypatch), R)
    assert err > 1e-3, f"{dim}D: a shifted table gave {err:.3g} per entry"


def _sorts_every_01_input(sort) -> bool:
    import itertools

    return all(list(sort(*x)) == sorted(x) for x in itertools.product((0.0, 1.0), repeat=8))


def _without_last_exchange(*x):
    """`_sorted8`'s network without its last compare-exchange (5, 6): not a sort."""
    b = list(x)
    for a, c in [(0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7), (0, 1),
                 (2, 3), (4, 5), (6, 7), (2, 4), (3, 5), (1, 4), (3, 6), (1, 2), (3, 4)]:
        b[a], b[c] = min(b[a], b[c]), max(b[a], b[c])
    return b


def test_the_network_sorts_every_input():
    """`_sorted8` on every 0-1 input (a network sorting those sorts every input) and on
    values with ties and signed zeros; the check fails on a network one exchange short."""
    from cfcore import cell_tables

    assert _sorts_every_01_input(cell_tables._sorted8)
    assert not _sorts_every_01_input(_without_last_exchange)
    rng = np.random.default_rng(4)
    for _ in range(200):
        v = rng.choice([-0.0, 0.0, 0.25, 0.5, 1.0, -1.0], 8)
        assert list(cell_tables._sorted8(*v)) == sorted(v), v
