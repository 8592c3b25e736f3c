"""A moving source's rows (cfcore.source_batch.sparse_rows) on the variants the erf tables and
index boxes must handle or refuse, against the cell-by-cell quadrature (`TABLES` False) and
the numpy path (`COMPILED` False, the dense `evaluate` rows): lattices with unequal spacing
and counts per axis, a cloud (no grid: the tables refuse), several legs with a change between
two steps, a centre leaving the body and coming back, `on` windows opening and closing
between the times, radii from below a cell to beyond the body."""

from __future__ import annotations

import numpy as np
import pytest

from cfcore import source_batch
from cfcore import step_kernels as kern
from cfcore.cell_sampling import LatticeCells, lattice_cells
from cfcore.scene import Domain, Leg, Source
from cfcore.sources import SourceEvaluator
from cfcore.timefunc import TimeFunction

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the tables are compiled")
RTOL = 1e-14  # per entry against the cell quadrature (the same libm calls)
RTOL_NUMPY = 1e-12  # dense rows against the numpy path (scipy's erf), of the row's largest
SIZE = (0.03, 0.017, 0.011)  # unequal sides
COUNTS = {2: (31, 12), 3: (13, 9, 6)}  # unequal counts: unequal spacing per axis
TIMES = np.linspace(0.0, 0.3, 31)
# legs: out through x = 0 and back in, a change of leg between two times (0.1 is not one)
LEGS = (Leg(0.105, (-0.12, 0.02, 0.0)), Leg(0.215, (0.15, -0.01, 0.01)),
        Leg(0.3, (0.0, 0.03, -0.02)))
START = (0.006, 0.007, 0.005)
POWER = TimeFunction.table((0.0, 0.12, 0.1201, 0.3), (2.0, 2.0, 5.0, 1.0), "power")


def _evaluator(dim, shape, radius, normalise, on=(0.0, 1e30), cloud=False, legs=LEGS):
    """The source on an unequal lattice of SIZE (or the same points shaken: a cloud)."""
    axes = [np.linspace(0.0, SIZE[a], COUNTS[dim][a]) for a in range(dim)]
    pts = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)
    h = tuple(SIZE[a] / (COUNTS[dim][a] - 1) for a in range(dim))
    if cloud:
        rng = np.random.default_rng(3)
        pts = np.clip(pts + 0.2 * np.array(h) * rng.uniform(-1, 1, pts.shape), 0.0,
                      np.array(SIZE[:dim]))
    lo, hi = lattice_cells(pts, h, np.zeros(dim), np.array(SIZE[:dim]))
    w = np.prod(hi - lo, axis=1)
    legs = tuple(Leg(g.until, g.velocity[:dim]) for g in legs)
    src = Source(shape, POWER, START[:dim], radius, legs, on=on)
    dom = Domain("rectangle", size=SIZE[:2]) if dim == 2 else Domain("box", size=SIZE)
    return SourceEvaluator([src], pts, w, normalise=normalise, domain=dom,
                           cells=LatticeCells(lo, hi))


def _rows(ev, monkeypatch, tables=True):
    with monkeypatch.context() as m:
        m.setattr(source_batch, "TABLES", tables)
        return source_batch.sparse_rows(ev, TIMES)


def _numpy(ev, monkeypatch):
    """The dense rows of `evaluate` without numba's kernels (numpy and scipy throughout)."""
    from cfcore import cell_sampling

    out = np.zeros((len(TIMES), len(ev.points)))
    with monkeypatch.context() as m:
        m.setattr(source_batch, "COMPILED", False)
        m.setattr(cell_sampling, "COMPILED", False)
        source_batch.evaluate(ev, TIMES, out)
    return out


def _dense(E, n):
    out = np.zeros((len(TIMES), n))
    for j in range(len(TIMES)):
        np.add.at(out[j], E[0][j, :E[2][j]], E[1][j, :E[2][j]])
    return out


CASES = {  # (shape, radius [m], on window)
    "uniform, radius below a cell": ("uniform", 0.0006, (0.0, 1e30)),
    "truncated gaussian, 2.5 cells": ("truncated-gaussian", 0.0025, (0.0, 1e30)),
    "uniform, radius beyond the body": ("uniform", 0.05, (0.0, 1e30)),
    "truncated gaussian, on 0.043 .. 0.257": ("truncated-gaussian", 0.003, (0.043, 0.257)),
    "gaussian (point-sampled)": ("gaussian", 0.001, (0.0, 1e30)),
}


@pytest.mark.parametrize("normalise", [True, False])
@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("dim", [2, 3])
def test_rows_on_unequal_lattices_equal_the_references(dim, case, normalise, monkeypatch):
    shape, radius, on = CASES[case]
    ev = _evaluator(dim, shape, radius, normalise, on)
    assert ev.grid is not None, "an unequal lattice is still a lattice"
    E = _rows(ev, monkeypatch)
    R = _rows(ev, monkeypatch, tables=False)
    assert np.array_equal(E[2], R[2]), (E[2], R[2])
    n = len(ev.points)
    a, b = _dense(E, n), _dense(R, n)
    err = float(np.max(np.abs(a - b) / np.where(b == 0.0, 1.0, np.abs(b))))
    assert err <= RTOL, f"{dim}D {case}: tables against cell quadrature {err:.3g} per entry"
    numpy = _numpy(ev, monkeypatch)
    scale = np.abs(numpy).max(axis=1, keepdims=True)
    err_np = float(np.max(np.abs(a - numpy) / np.where(scale == 0.0, 1.0, scale)))
    assert err_np <= RTOL_NUMPY, f"{dim}D {case}: against numpy {err_np:.3g} of a row"
    heated = np.abs(a).max(axis=1) > 0
    inside = (TIMES >= on[0]) & (TIMES <= on[1])
    assert not np.any(heated & ~inside), f"heat outside the on window: {TIMES[heated]}"
    assert heated[inside][-1], "heated again after leaving the body and coming back"
    assert heated[inside].sum() > inside.sum() // 2, heated


@pytest.mark.parametrize("dim", [2, 3])
def test_a_cloud_is_refused_and_still_right(dim, monkeypatch):
    """Shaken points: no grid, so no tables and no index boxes (the tree serves)."""
    ev = _evaluator(dim, "truncated-gaussian", 0.0025, True, cloud=True)
    assert ev.grid is None
    assert not source_batch._tables(ev)
    calls = []
    import cfcore.cell_tables as ct

    monkeypatch.setattr(ct, "lattice_rows", lambda *a: calls.append(1))
    E = _rows(ev, monkeypatch)
    assert not calls, "the tables ran on a cloud"
    n = len(ev.points)
    numpy = _numpy(ev, monkeypatch)
    a = _dense(E, n)
    scale = np.abs(numpy).max(axis=1, keepdims=True)
    err = float(np.max(np.abs(a - numpy) / np.where(scale == 0.0, 1.0, scale)))
    assert err <= RTOL_NUMPY, f"{dim}D cloud: {err:.3g} of a row"


def test_the_comparison_sees_a_wrong_leg(monkeypatch):
    """The references must tell a path whose second leg is a little faster."""
    ev = _evaluator(2, "truncated-gaussian", 0.0025, True)
    a = _dense(_rows(ev, monkeypatch), len(ev.points))
    faster = (LEGS[0], Leg(LEGS[1].until, (0.151, -0.01, 0.01)), LEGS[2])
    ev = _evaluator(2, "truncated-gaussian", 0.0025, True, legs=faster)
    b = _dense(_rows(ev, monkeypatch, tables=False), len(ev.points))
    assert np.abs(a - b).max() > 1e-3 * np.abs(b).max()


@pytest.mark.parametrize("dim", [2, 3])
def test_a_lattice_in_another_order_is_refused_and_still_right(dim, monkeypatch):
    """The same lattice numbered in Fortran order: no grid (the index boxes assume C order)."""
    ev = _evaluator(dim, "truncated-gaussian", 0.0025, True)
    order = np.lexsort(ev.points.T[:dim])  # the first axis fastest
    cells = ev.cells
    assert isinstance(cells, LatticeCells)
    s = ev.sources[0]  # its power 1 and the history kept apart: POWER again
    ev2 = SourceEvaluator([Source(s.shape, POWER, s.position, s.radius, s.path, on=s.on)],
                          ev.points[order], ev.weights[order], normalise=True,
                          domain=ev.domain, cells=LatticeCells(cells.lo[order],
                                                               cells.hi[order]))
    assert ev2.grid is None and not source_batch._tables(ev2)
    a = _dense(_rows(ev2, monkeypatch), len(ev.points))
    b = _dense(_rows(ev, monkeypatch), len(ev.points))[:, order]
    assert np.abs(a - b).max() <= 1e-13 * np.abs(b).max(), np.abs(a - b).max()


def test_other_sources_are_refused():
    """Two sources, a Goldak source, a source held still (the source frame: no path) and a
    whole-body generation take the dense rows (`sparse_applies` False); one moving disc
    does not."""
    ev = _evaluator(3, "uniform", 0.002, True)
    s = ev.sources[0]
    assert source_batch.sparse_applies(ev)
    pts, w, cells, dom = ev.points, ev.weights, ev.cells, ev.domain
    goldak = Source("goldak", 2.0, s.position, 0.0, s.path, width=0.002, depth=0.002,
                    front=0.002, rear=0.004)
    variants = {"two sources": [s, Source(s.shape, 1.0, (0.02, 0.01, 0.005), 0.002, s.path)],
                "goldak": [goldak],
                "held still (source frame)": [Source(s.shape, 2.0, s.position, 0.002, ())],
                "whole-body generation": [Source("uniform", 2.0, s.position, 0.0, s.path)]}
    for name, srcs in variants.items():
        other = SourceEvaluator(srcs, pts, w, normalise=True, domain=dom, cells=cells)
        assert not source_batch.sparse_applies(other), name
