"""The time-to-error problems shared by ours and the peers: scenes, grids, sources, errors.

Four problems with exact solutions (docs/performance.md#time-to-error):

- erf-bar: Fourier bar, T = T_s at x = 0 from t = 0, far end insulated (erf images).
- gaussian-plate: square-path-fourier's first 0.25 s with an untruncated Gaussian (six radii
  from every side: the images are below round-off), exact by `verification.exact.moving`.
- carey-tsai: Cattaneo bar (F_T = 0) after a wall step: a travelling jump, L1 error.
- goldak-block: goldak-check's symmetric Goldak on the top face of the steel block, its
  first 0.25 s, exact by the per-axis images of `verification.exact.box3d`.

A peer's source is its own closed form: the temperature rate

    g(x, t) = P / (rho c pi^(d/2) d_z prod_k r_k) prod_k sum_images exp(-(x_k - p_k(t))^2 / r_k^2),

(d_z the plate thickness in 2D, 1 otherwise; the images fold the part outside the body back
in, as the exact solutions do). Every error is the weighted norm of (T - T_exact) at the
run's own nodes with its own quadrature weights (trapezoid for grids, lumped mass for FEM),
relative to the exact field's norm: `field_error`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from verification.bench.common import scene_variant
from verification.exact.moving import PiecewiseLinearPath
from verification.exact.references import _box_radii, reference_for


@dataclass(frozen=True)
class Problem:
    """One time-to-error problem: the scene ours runs, its norm, targets and ladder."""

    name: str
    scene: object
    norm: str
    targets: tuple[float, ...]
    ladder: tuple[tuple[int, int], ...]  # (resolution, steps) shared by ours and the peers
    quick: tuple[tuple[int, int], ...]


def _plate_scene():
    sc = scene_variant("square-path-fourier", end=0.25)
    return replace(sc, sources=(replace(sc.sources[0], shape="gaussian"),),
                   time=replace(sc.time, probes=()))


def _block_scene():
    sc = scene_variant("goldak-check", end=0.25)
    return replace(sc, time=replace(sc.time, outputs=(), probes=()))


def _no_probes(sc):
    """The scene without probes: no peer reads any, so ours does not build their transfer
    matrix (0.33 ms of a 2 ms erf-bar run at 51 particles, measured)."""
    return replace(sc, time=replace(sc.time, probes=()))


def problems() -> dict[str, Problem]:
    """The four problems of the bench, by name."""
    erf = _no_probes(scene_variant("erf-bar"))
    carey = _no_probes(scene_variant("carey-tsai"))
    return {
        "erf-bar": Problem("erf-bar", erf, "l2", (1e-3, 1e-4),
                           tuple((n, s) for n in (50, 100, 200, 400) for s in (10, 20, 40, 80)),
                           ((100, 20), (200, 40), (400, 80))),
        "gaussian-plate": Problem("gaussian-plate", _plate_scene(), "l2", (3e-3, 1e-3),
                                  tuple((n, s) for n in (50, 100, 150, 200)
                                        for s in (25, 50, 100)),
                                  ((50, 25), (100, 25), (100, 50))),
        "carey-tsai": Problem("carey-tsai", carey, "l1", (2e-2, 1e-2),
                              tuple((n, s) for n in (200, 400, 800, 1600)
                                    for s in (250, 500, 1000, 2000)),
                              ((400, 500), (800, 1000))),
        # steps 25 left out: at n = 40, 50 they were as accurate as 12 (3.01e-2, 1.86e-2)
        "goldak-block": Problem("goldak-block", _block_scene(), "l2", (5e-2, 2e-2),
                                tuple((n, s) for n in (20, 30, 40, 50) for s in (6, 12)),
                                ((20, 6), (40, 12))),
    }


def with_resolution(problem: Problem, res: int):
    """The problem's scene at another resolution."""
    sc = problem.scene
    return replace(sc, discretization=replace(sc.discretization, resolution=int(res)))


def axes(scene, res: int) -> list[np.ndarray]:
    """Node coordinates per axis of the lattice of spacing L_0 / res (ours' lattice)."""
    size = scene.domain.size
    h = size[0] / res
    return [np.linspace(0.0, L, int(round(L / h)) + 1) for L in size]


def trapezoid(ax: list[np.ndarray]) -> np.ndarray:
    """Tensor trapezoid weights on the lattice (C order, axis 0 slowest)."""
    w = np.ones(1)
    for x in ax:
        wk = np.full(x.size, x[1] - x[0])
        wk[[0, -1]] *= 0.5
        w = np.multiply.outer(w, wk).ravel()
    return w


def lattice(ax: list[np.ndarray]) -> np.ndarray:
    """(N, dim) node coordinates in the C order of `trapezoid`."""
    return np.stack([g.ravel() for g in np.meshgrid(*ax, indexing="ij")], axis=1)


@dataclass(frozen=True)
class GaussianSource:
    """A peer's source: coefficient, radii, path breakpoints and the box for the images."""

    coef: float
    radii: tuple[float, ...]
    path_t: np.ndarray
    path_p: np.ndarray
    size: tuple[float, ...]

    def rate(self, points: np.ndarray, t: float) -> np.ndarray:
        """g(x, t) at points (N, dim): the temperature rate of the module docstring."""
        out = np.full(len(points), self.coef)
        for k, (L, r) in enumerate(zip(self.size, self.radii)):
            p = np.interp(t, self.path_t, self.path_p[:, k])
            x = points[:, k]
            f = np.zeros(len(points))
            for m in (-1, 0, 1):
                f += np.exp(-((x - p - 2 * m * L) / r) ** 2)
                f += np.exp(-((x + p - 2 * m * L) / r) ** 2)
            out *= f
        return out


def peer_source(scene) -> GaussianSource | None:
    """The closed-form source of the scene's one Gaussian or symmetric Goldak, or None."""
    if not scene.sources:
        return None
    s, m, dim = scene.sources[0], scene.material, scene.dim
    radii = (s.radius,) * dim if s.shape == "gaussian" else _box_radii(s, scene.domain.size[2])
    thick = scene.domain.thickness if dim == 2 else 1.0
    coef = s.power / (m.rho * m.c * np.pi ** (dim / 2) * thick * np.prod(radii))
    path = PiecewiseLinearPath.from_legs(s.position, s.path)
    return GaussianSource(float(coef), tuple(radii), path.times, path.points,
                          tuple(scene.domain.size))


def field_error(T, exact, w, norm: str) -> float:
    """Relative weighted L2 or L1 error of T against the exact field."""
    d = np.asarray(T, float) - np.asarray(exact, float)
    if norm == "l1":
        return float(np.sum(w * np.abs(d)) / max(np.sum(w * np.abs(exact)), 1e-300))
    return float(np.sqrt(np.sum(w * d * d) / max(np.sum(w * exact * exact), 1e-300)))


def exact_at(problem: Problem, points: np.ndarray, t: float) -> np.ndarray:
    """The exact temperature at points (N, dim) at time t."""
    return reference_for(problem.scene)(points, t)
