"""Shared pieces of the benchmarks: scene variants, timing, fits and plain-text tables.

Every benchmark reports error or cost ratios measured in the same run (docs/performance.md):
a bare wall time is never a result on its own.
"""

from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

from cfcore.catalogue import SceneCatalogue
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import LinearSystem, integrate
from cfcore.norms import observed_order, relative_l2
from cfcore.scene import Boundary, Domain, IntegratorChoice, Leg, Scene, Source


def scene_variant(sid: str, resolution: int | None = None, formulation: str | None = None,
                  dt: float | None = None, end: float | None = None, preset: str | None = None,
                  kernel_radius: float | None = None) -> Scene:
    """A catalogue scene with its discretisation, time step, end time or preset changed."""
    sc = SceneCatalogue().get(sid)
    disc = sc.discretization
    if resolution is not None:
        disc = replace(disc, resolution=int(resolution))
    if formulation is not None:
        disc = replace(disc, formulation=formulation)
    if kernel_radius is not None:
        disc = replace(disc, kernel_radius=float(kernel_radius))
    tset = sc.time
    if dt is not None or end is not None:
        new_end = tset.end if end is None else float(end)
        new_dt = tset.dt if dt is None else float(dt)
        outs = tuple(t for t in tset.outputs if t <= new_end + 1e-12
                     and abs(round(t / new_dt) * new_dt - t) <= 1e-9 * t)
        tset = replace(tset, dt=new_dt, end=new_end, outputs=outs)
    choice = sc.integrator if preset is None else IntegratorChoice(preset)
    return replace(sc, discretization=disc, time=tset, integrator=choice)


@contextmanager
def single_threaded():
    """BLAS and OpenMP limited to one thread, as every peer is timed: on two shared cores a
    threaded OpenBLAS spun its threads, the thesis's dense 410-unknown strip took 42 s wall
    against 2.1 s single-threaded (measured in one session)."""
    with threadpool_limits(limits=1):
        yield


def best_time(fn, repeat: int = 3, min_time: float = 0.0) -> float:
    """Minimum wall time of fn() over `repeat` calls (at least one; more until min_time)."""
    best, total, k = math.inf, 0.0, 0
    while k < repeat or total < min_time:
        t0 = time.perf_counter()
        fn()
        dt = time.perf_counter() - t0
        best, total, k = min(best, dt), total + dt, k + 1
        if k >= 50:
            break
    return best


def fit_exponent(n: np.ndarray, t: np.ndarray) -> float:
    """Slope of log t against log n (least squares): t ~ n^p."""
    return observed_order(n, t)


rel_l2 = relative_l2  # weighted relative L2 with the one zero guard of cfcore.norms


def time_at_error(errors, times, target: float) -> float:
    """Wall time to reach `target` error on a work-precision curve (log-log interpolation
    on the lower envelope); nan outside the curve's range."""
    e, t = np.asarray(errors, float), np.asarray(times, float)
    ok = np.isfinite(e) & np.isfinite(t) & (e > 0)
    e, t = e[ok], t[ok]
    if e.size == 0 or target < e.min():
        return math.nan
    order = np.argsort(e)
    e, t = e[order], t[order]
    t = np.minimum.accumulate(t)  # t[i]: the cheapest run whose error is at most e[i]
    if target >= e.max():
        return float(t[-1])
    return float(np.exp(np.interp(np.log(target), np.log(e), np.log(t))))


def fmt(x) -> str:
    """A number or value as the tables print it."""
    if isinstance(x, str):
        return x
    if x is None:
        return "-"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    if not np.isfinite(x):
        return "nan"
    return f"{x:.3g}"


def table(title: str, columns: list[str], rows: list[list]) -> str:
    """A plain-text table with a title line."""
    cells = [columns] + [[fmt(c) for c in r] for r in rows]
    width = [max(len(r[i]) for r in cells) for i in range(len(columns))]
    lines = [title, "  ".join(c.ljust(w) for c, w in zip(columns, width)),
             "  ".join("-" * w for w in width)]
    lines += ["  ".join(c.rjust(w) for c, w in zip(r, width)) for r in cells[1:]]
    return "\n".join(lines)


def finite(x: float, default: float = math.nan) -> float:
    """x as a float if finite, else `default` (for JSON keys)."""
    x = float(x)
    return x if math.isfinite(x) else default


def box_variant(sid: str, resolution: int) -> Scene:
    """A square-path scene lifted to a 50 mm box lattice (resolution^3 cells), adiabatic, its
    gaussian at mid-depth with the same plane path: the 3D benchmark until 3D scenes exist."""
    sc = scene_variant(sid, resolution=resolution, formulation="pairwise")
    L = sc.domain.size[0]
    srcs = tuple(Source(s.shape, s.power, (*s.position[:2], 0.5 * L), s.radius,
                        tuple(Leg(leg.until, (*leg.velocity[:2], 0.0)) for leg in s.path),
                        s.on) for s in sc.sources)
    return replace(sc, domain=Domain("box", size=(L, L, L)),
                   boundaries=(Boundary("all", "insulated"),), sources=srcs,
                   time=replace(sc.time, probes=()))


def cpu_best(fn, repeat: int = 5) -> float:
    """Minimum CPU time of fn() (process time: other processes on shared cores stay out)."""
    best = math.inf
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        best = min(best, time.process_time() - t0)
    return best


def warm_up() -> None:
    """One tiny march, so a process's one-time costs (numba's cached kernels load in ~1 s)
    are not charged to the first timed run."""
    K = sp.diags([2.0 * np.ones(8), -np.ones(7), -np.ones(7)], [0, 1, -1], format="csr")
    system = LinearSystem(sp.identity(8, format="csr"), K, lambda t: np.ones(8))
    integrate(system, GS4FirstOrder.from_spectral_radii(0.0, 0.0), 0.1, 3, np.zeros(8),
              probe_matrix=sp.identity(8, format="csr"))
