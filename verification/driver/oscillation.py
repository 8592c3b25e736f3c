"""Oscillation metrics over the steps of a run: total-variation excess and new extrema.

Along ordered samples y_1..y_m (1D: every point sorted by x; 2D: the horizontal centreline,
y = L_y/2 on rectangles, y = 0 on discs), with TV(u) = sum_i |u(y_{i+1}) - u(y_i)|,

    tv_excess            = max_n [TV(T_n) - TV(T_exact(., t_n))],
    overshoot_all_steps  = max_n max(0, max_i T_n(y_i) - max_i T_exact(y_i, t_n)),
    undershoot_all_steps = max_n max(0, min_i T_exact(y_i, t_n) - min_i T_n(y_i)),

over the steps n >= 1, not only the output times (all in temperature units; `tv_exact_max`,
the largest TV of the exact samples, sets their scale). `overshoot` at output times compares
global extrema only and reads 0 for carey-tsai pairwise, whose 20 rising steps behind the
front (amplitude up to 0.056) the TV sees. A reference may carry `history(points, times)`
(many times at once) and `max_history` (an evaluation budget: then every ceil(steps /
max_history)-th step is taken, stated as `oscillation_stride`).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

ON_LINE = 1e-9  # relative to the domain extent: a point on the centreline


def centreline(scene) -> tuple[np.ndarray, np.ndarray] | None:
    """(start, end) of the horizontal centreline of a 2D rectangle or disc, else None."""
    dom = scene.domain
    if scene.dim != 2:
        return None
    if dom.shape == "disc":
        return np.array([-dom.radius, 0.0]), np.array([dom.radius, 0.0])
    if dom.shape == "rectangle":
        y = 0.5 * dom.size[1]
        return np.array([0.0, y]), np.array([dom.size[0], y])
    return None


def sample_map(scene, points: np.ndarray, cells=None, resolution: int = 100):
    """(S, samples): S maps point values to the ordered samples (a selection where the
    points lie on the line, else the interpolating transfer onto 2 resolution + 1 points)."""
    if scene.dim == 1:
        order = np.argsort(points[:, 0], kind="stable")
        S = sp.csr_matrix((np.ones(len(order)), (np.arange(len(order)), order)),
                          shape=(len(order), len(points)))
        return S, points[order]
    line = centreline(scene)
    if line is None:
        return None
    a, b = line
    tol = ON_LINE * scene.domain.extent
    on = np.flatnonzero(np.abs(points[:, 1] - a[1]) <= tol)
    if on.size >= 3:
        on = on[np.argsort(points[on, 0], kind="stable")]
        S = sp.csr_matrix((np.ones(on.size), (np.arange(on.size), on)),
                          shape=(on.size, len(points)))
        return S, points[on]
    from cfcore.transfer import transfer_matrix

    s = np.linspace(0.0, 1.0, 2 * resolution + 1)[:, None]
    samples = a + s * (b - a)
    return transfer_matrix(points, samples, cells), samples


def exact_history(ref, points: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(len(times), len(points)) of the reference, batched when it offers `history`."""
    history = getattr(ref, "history", None)
    if callable(history):
        return np.asarray(history(points, times))
    return np.array([ref(points, float(t)) for t in times])


class OscillationMonitor:
    """The `observe` hook of `cfcore.march.integrate`: keeps the sampled field each step."""

    def __init__(self, S: sp.spmatrix, samples: np.ndarray, steps: int, stride: int = 1):
        self.S, self.samples, self.stride = sp.csr_matrix(S), samples, max(1, int(stride))
        self.k = np.arange(0, steps + 1, self.stride)
        self.times = np.zeros(len(self.k))
        self.values = np.zeros((len(self.k), S.shape[0]))

    def __call__(self, k: int, t: float, u: np.ndarray) -> None:
        if k % self.stride == 0:
            j = k // self.stride
            self.times[j] = t
            self.values[j] = self.S @ u[: self.S.shape[1]]

    def metrics(self, ref) -> dict:
        """tv_excess, overshoot_all_steps, undershoot_all_steps (module docstring)."""
        keep = self.times > 0.0
        if not keep.any():
            return {}
        T, times = self.values[keep], self.times[keep]
        E = exact_history(ref, self.samples, times)
        tv_exact = np.abs(np.diff(E, axis=1)).sum(axis=1)
        tv = np.abs(np.diff(T, axis=1)).sum(axis=1) - tv_exact
        over = np.maximum(0.0, T.max(axis=1) - E.max(axis=1))
        under = np.maximum(0.0, E.min(axis=1) - T.min(axis=1))
        n = int(np.argmax(tv))
        return {"tv_excess": float(tv[n]), "tv_excess_time": float(times[n]),
                "tv_exact_max": float(tv_exact.max()),
                "overshoot_all_steps": float(over.max()),
                "undershoot_all_steps": float(under.max()),
                "oscillation_samples": int(T.shape[1]), "oscillation_stride": self.stride,
                "oscillation_where": "centreline" if self.samples.shape[1] == 2 else "points"}


def monitor_for(scene, disc, ref, steps: int) -> OscillationMonitor | None:
    """A monitor for a transient run with a reference (1D, or 2D with a centreline)."""
    if ref is None or scene.time.steady or steps < 1:
        return None
    cells = [c for _, c in disc.cells if np.ndim(c) == 2 and np.shape(c)[1] == scene.dim + 1]
    mapped = sample_map(scene, disc.points, cells[0] if cells else None,
                        scene.discretization.resolution)
    if mapped is None:
        return None
    S, samples = mapped
    budget = getattr(ref, "max_history", None)
    stride = 1 if budget is None else math.ceil(steps / budget)
    return OscillationMonitor(S @ disc.point_values, samples, steps, stride)
