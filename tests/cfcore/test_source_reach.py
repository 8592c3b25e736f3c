"""A source evaluated only within its reach equals its evaluation at every point.

The reference evaluates the profile on every point of the lattice (every cell's average for
the hard-edged profiles, which vanish beyond r_s by themselves; the gaussian cut at its
documented 4 r_s, `cfcore.scene.Source.reach`), with the thesis's q_max (normalise=False,
so no body share enters) and renormalised to `body_power`. Paths inside the body, crossing
an edge and running partly outside it; 2D and 3D lattices.
"""

from __future__ import annotations

import numpy as np
import pytest

from cfcore import source_batch
from cfcore.cell_sampling import LatticeCells, cell_average, lattice_cells
from cfcore.scene import Domain, Leg, Source
from cfcore.sources import SourceEvaluator, power_to_peak

L = 0.02
TOL = 1e-12  # x max |q|: round-off (libm's erf and exp against scipy's and numpy's)
PATHS = {  # (start, velocity) over t in [0, 0.2]: 2 mm at 10 mm/s
    "inside": ((0.010, 0.009), (0.01, 0.005)),
    "crossing the edge x = 0": ((0.0015, 0.010), (-0.01, 0.0)),
    "partly outside (centre below y = 0)": ((0.006, -0.0006), (0.01, 0.0)),
}
SHAPES = {"truncated-gaussian cell averaged": ("truncated-gaussian", True),
          "uniform disc cell averaged": ("uniform", True),
          "gaussian at points": ("gaussian", False),
          "truncated-gaussian at points": ("truncated-gaussian", False)}
TIMES = np.linspace(0.0, 0.2, 23)


def _lattice(dim: int, m: int):
    axes = [np.linspace(0.0, L, m)] * dim
    pts = np.stack([a.ravel() for a in np.meshgrid(*axes, indexing="ij")], axis=1)
    h = L / (m - 1)
    w = np.ones(len(pts))
    for k in range(dim):  # trapezoid volumes
        w *= np.where((pts[:, k] == 0.0) | (pts[:, k] == L), 0.5 * h, h)
    lo, hi = lattice_cells(pts, (h,) * dim, np.zeros(dim), np.full(dim, L))
    return pts, w, LatticeCells(lo, hi)


def _evaluator(dim: int, shape: str, cells: bool, path: str, normalise: bool):
    pts, w, lc = _lattice(dim, 41 if dim == 2 else 15)
    start, vel = PATHS[path]
    radius = 0.002 if shape != "gaussian" else 0.0008
    mid = (0.5 * L,) if dim == 3 else ()
    src = Source(shape, 3.0, (*start, *mid), radius, (Leg(1.0, (*vel, *(0.0,) * (dim - 2))),))
    dom = Domain("rectangle", size=(L, L)) if dim == 2 else Domain("box", size=(L, L, L))
    return SourceEvaluator([src], pts, w, normalise=normalise, domain=dom,
                           cells=lc if cells else None), src


def _everywhere(ev: SourceEvaluator, s: Source, t: float) -> np.ndarray:
    """The profile on every point, no neighbour search (module doc)."""
    c = s.position_at(t)[: ev.dim]
    r2 = np.sum((ev.points - c) ** 2, axis=1)
    if ev.cells is not None:
        g = cell_average(s.shape, s.radius, c, ev.cells.lo, ev.cells.hi)
    elif s.shape == "uniform":
        g = np.where(r2 <= s.radius**2, 1.0, 0.0)
    else:
        cut = 4.0 * s.radius if s.shape == "gaussian" else s.radius
        g = np.where(r2 <= cut**2, np.exp(-r2 / s.radius**2), 0.0)
    gw = g * ev.weights
    if not ev.normalise:
        return power_to_peak(float(s.power), s.shape, s.radius, ev.dim) * gw
    return ev.body_power(s, c) * gw / gw.sum()


def _worst(ev: SourceEvaluator, s: Source) -> tuple[float, float]:
    """max |batch - reference| and max |per step - reference|, each / max |reference|."""
    ref = np.array([_everywhere(ev, s, float(t)) for t in TIMES])
    batch = np.zeros_like(ref)
    source_batch.evaluate(ev, TIMES, batch)
    step = np.array([ev(float(t)) for t in TIMES])
    scale = np.abs(ref).max()
    return float(np.abs(batch - ref).max() / scale), float(np.abs(step - ref).max() / scale)


@pytest.mark.parametrize("normalise", [False, True])
@pytest.mark.parametrize("path", sorted(PATHS))
@pytest.mark.parametrize("shape", sorted(SHAPES))
@pytest.mark.parametrize("dim", [2, 3])
def test_within_reach_equals_everywhere(dim, shape, path, normalise):
    ev, s = _evaluator(dim, *SHAPES[shape], path, normalise)
    batch, step = _worst(ev, s)
    assert batch <= TOL and step <= TOL, (
        f"{dim}D {shape}, {path}: batch {batch:.3g}, per step {step:.3g} (x max |q|)")


def test_too_small_a_cell_pad_is_caught():
    """Without the cell pad the cells cut by the edge r = r_s whose points lie beyond it are
    missed: the comparison must see it."""
    ev, s = _evaluator(2, "truncated-gaussian", True, "inside", False)
    ev.cells.pad = 0.0  # type: ignore[union-attr]
    batch, step = _worst(ev, s)
    assert batch > 1e3 * TOL and step > 1e3 * TOL, (batch, step)


def test_too_small_a_gaussian_reach_is_caught(monkeypatch):
    """A gaussian searched within 3.9 r_s instead of 4 r_s loses exp(-15.2) ~ 2.5e-7."""
    ev, s = _evaluator(2, "gaussian", False, "inside", False)
    monkeypatch.setattr(Source, "reach", property(lambda src: 3.9 * src.radius))
    batch, step = _worst(ev, s)
    assert batch > 1e3 * TOL and step > 1e3 * TOL, (batch, step)
