"""Volumetric heat sources sampled at points: P_i(t) = P g(x_i - c(t)) w_i / sum_j g w_j.

Shapes g (docs/scenes.md#gaps, docs/output-contract.md#scene-file): gaussian exp(-r^2/r_s^2)
evaluated within 4 r_s, truncated-gaussian the same cut at r_s, uniform 1 inside a disc of radius
r_s, uniform with r_s = 0 a generation density [W/m^3] over the whole body (P_i = q w_i), and
goldak the double ellipsoid of `cfcore.goldak` (3D; its formula integrates to P in the body when
its centre is on the top face); gaussian-column, laser and expression are the profiles of
`cfcore.profiles` (their shares there). `power` is the source's power in free space; the body
receives the part of the profile inside it, P_body = P int_D g / int g
(`cfcore.source_support.inside_share`: P/2 for a gaussian centred on a straight edge). Each
active source is renormalised at every call so that sum_i P_i equals P_body exactly at every
resolution (thesis erratum E6: the discrete sum of the unnormalised profile depends on the
resolution). Without a domain (or on a gmsh geometry file, which has no analytic outline)
the target is P over the points the profile reaches.

`normalise=False` reproduces the thesis instead: P_i = q_max g(x_i - c) w_i with q_max from
the stated power by P = q_max pi r_s^2 d (gaussian, 2D) or q_max pi r_s^2 d (1 - e^-1)
(truncated), generalised to any dimension by `shape_integral`; its injected power then
depends on the resolution and on how much of the profile the domain cuts off.

Points and weights may be particles and their volumes, or FEM quadrature points and
quadrature weights (times |J| and the thickness); a KD-tree built once finds the points
within a source's reach, so a moving source touches only those.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree
from scipy.special import erf

from cfcore import goldak, profiles
from cfcore.cell_sampling import HARD_EDGED, DualCells, LatticeCells
from cfcore.scene import Domain, SceneError, Source
from cfcore.source_support import inside_share

PULSE = "plane-pulse"


def shape_integral(shape: str, radius: float, dim: int) -> float:
    """Integral of the unnormalised profile g over R^dim (2D: per unit thickness).

    gaussian (sqrt(pi) r)^d; truncated: 1D sqrt(pi) r erf(1), 2D pi r^2 (1 - e^-1),
    3D pi^1.5 r^3 erf(1) - 2 pi r^3 e^-1; uniform disc: the ball's measure.
    """
    r = float(radius)
    if shape == "gaussian":
        return (math.sqrt(math.pi) * r) ** dim
    if shape == "truncated-gaussian":
        return {1: math.sqrt(math.pi) * r * erf(1.0),
                2: math.pi * r**2 * (1.0 - math.exp(-1.0)),
                3: math.pi**1.5 * r**3 * erf(1.0) - 2.0 * math.pi * r**3 * math.exp(-1.0)}[dim]
    if shape == "uniform":
        return {1: 2.0 * r, 2: math.pi * r**2, 3: 4.0 / 3.0 * math.pi * r**3}[dim]
    raise SceneError(f"source.shape {shape!r} has no profile integral")


def peak_to_power(q_max: float, shape: str, radius: float, dim: int = 2,
                  thickness: float = 1.0) -> float:
    """Power [W] of a source given by its peak density q_max [W/m^3]: P = q_max int g * d."""
    d = thickness if dim == 2 else 1.0
    return float(q_max) * shape_integral(shape, radius, dim) * d


def power_to_peak(power: float, shape: str, radius: float, dim: int = 2,
                  thickness: float = 1.0) -> float:
    """Inverse of `peak_to_power`: q_max = P / (int g * d)."""
    return float(power) / peak_to_power(1.0, shape, radius, dim, thickness)


class SourceEvaluator:
    """evaluator(t) -> (N,) heat input per point in W from the active volumetric sources.

    Plane pulses are not volumetric (see `pulse_deposit`) and are skipped here. A source whose
    reach holds no point (narrower than the spacing) puts its power on the nearest point.
    `touched` counts the points evaluated by the last call.
    """

    def __init__(self, sources: Sequence[Source], points: np.ndarray, weights: np.ndarray,
                 normalise: bool = True, thickness: float = 1.0,
                 domain: Domain | None = None,
                 cells: LatticeCells | DualCells | None = None) -> None:
        """Check the sources against the points and build the KD-trees of their reach.

        `cells`: the points' cells (`cfcore.cell_sampling`); hard-edged profiles are then
        averaged over them instead of sampled at the points.
        """
        pts = np.asarray(points, dtype=float)
        self.points = pts.reshape(-1, 1) if pts.ndim == 1 else pts
        self.weights = np.asarray(weights, dtype=float).ravel()
        if self.weights.shape[0] != self.points.shape[0]:
            raise ValueError(f"{self.points.shape[0]} points but {self.weights.shape[0]} weights")
        self.dim = self.points.shape[1]
        kept = tuple(s for s in sources if s.shape != PULSE)
        # a power given as a function of t: the profile carries 1 W, scaled at each call
        self.histories = tuple(s.history for s in kept)
        self.sources = tuple(s if f is None else replace(s, power=1.0)
                             for s, f in zip(kept, self.histories, strict=True))
        extent = float(np.ptp(self.points, axis=0).max(initial=0.0)) if len(self.points) else 0.0
        for k, s in enumerate(self.sources):  # scenes built in code skip the TOML checks
            if s.shape in ("gaussian", "truncated-gaussian") and not s.radius > 0.0:
                raise SceneError(f"source[{k}].radius must be > 0 for a {s.shape} source, "
                                 f"got {s.radius:g}")
            # a radius this small makes the profile's integral underflow (r^2 -> 0 at
            # r = 1e-308 was a ZeroDivisionError in the in-body share)
            if 0.0 < s.radius < 1e-12 * extent:
                raise SceneError(f"source[{k}].radius = {s.radius:g} m is below 1e-12 of the "
                                 f"body's extent ({extent:g} m): use a larger radius")
            if s.shape == goldak.GOLDAK:
                goldak.check(s, f"source[{k}]")
            if s.shape in (*profiles.CYLINDRICAL, profiles.EXPRESSION):
                profiles.check(s, f"source[{k}]")
        self.normalise = bool(normalise)
        self.thickness = float(thickness)
        self.domain = domain
        # the column and the laser reach every depth: candidates by their plan distance
        self.plan_tree = (cKDTree(self.points[:, :2]) if self.dim == 3 and any(
            s.shape in profiles.CYLINDRICAL for s in self.sources) else None)
        self.depth = float(np.ptp(self.points[:, -1])) if self.dim == 3 else 1.0
        if domain is not None and domain.shape == "box":
            self.depth = float(domain.size[2])
        self.volume = float(self.weights.sum())
        self.cells = cells
        self.touched = 0
        self._static: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._near: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    @cached_property
    def tree(self) -> cKDTree:
        """KD-tree of the points, built on first use (a scene without volumetric sources
        never queries it: 1 s of a 1e6-particle set-up)."""
        return cKDTree(self.points)

    @cached_property
    def grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """The points as a 2D or 3D lattice (`cfcore.lattice_reach.grid`), else None; built
        on first use, as the tree."""
        if self.dim not in (2, 3):
            return None
        from cfcore import lattice_reach

        return lattice_reach.grid(self.points)

    def __call__(self, t: float) -> np.ndarray:
        """Heat input per point [W] at time t (the active sources summed)."""
        out = np.zeros(self.points.shape[0])
        self.touched = 0
        for i, s in enumerate(self.sources):
            if not s.active(t):
                continue
            idx, q = self._distribution(i, s, t)
            f = self.histories[i]
            out[idx] += q if f is None else q * f.at(t)
            self.touched += idx.size
        return out

    def batch_add(self, times: np.ndarray, out: np.ndarray) -> None:
        """out[j] += the heat input at times[j] (`cfcore.source_batch`)."""
        from cfcore.source_batch import evaluate

        evaluate(self, times, out)

    def power(self, t: float) -> float:
        """Power the body receives from the active sources at t [W] (uniform generation: q
        times the volume; a profile: the share inside the body, `body_power`)."""
        return float(sum(self._stated(s, t) * (1.0 if f is None else f.at(t))
                         for s, f in zip(self.sources, self.histories, strict=True)
                         if s.active(t)))

    def _stated(self, s: Source, t: float) -> float:
        if s.shape == "uniform" and s.radius == 0.0:
            return float(s.power) * self.volume
        return self.body_power(s, s.position_at(t)[: self.dim])

    def body_power(self, s: Source, centre: np.ndarray) -> float:
        """P int_D g / int g with the profile centred at `centre`; P without a domain."""
        if s.shape == profiles.EXPRESSION:  # the body receives `power` (cfcore.profiles)
            return float(s.power)
        if s.shape in profiles.CYLINDRICAL:
            share = profiles.box_share(s, centre, self.domain)
            return float(s.power) if share is None else float(s.power) * share
        share = inside_share(s.shape, s.radius, centre, self.domain)
        return float(s.power) if share is None else float(s.power) * share

    def _distribution(self, i: int, s: Source, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(indices, W per point) of one source; cached when the source does not move (and
        its profile does not vary in t)."""
        still = not s.moving and not profiles.varies_in_time(s)
        if still and i in self._static:
            return self._static[i]
        if s.shape == "uniform" and s.radius == 0.0:
            # uniform generation density [W/m^3]: exact by construction, no renormalisation
            result = (np.arange(self.points.shape[0]), s.power * self.weights)
        else:
            result = self._profile(s, s.position_at(t)[: self.dim], t)
        if still:
            self._static[i] = result
        return result

    def _within(self, s: Source, centre: np.ndarray,
                pad: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        """(indices, squared distances) of the points within the source's reach plus pad (the
        plan distance for the column and the laser; every point for an unbounded expression)."""
        reach = s.reach + pad
        if not math.isfinite(reach):
            return (np.arange(self.points.shape[0]),
                    np.sum((self.points - centre) ** 2, axis=1))
        plan = s.shape in profiles.CYLINDRICAL
        tree = self.plan_tree if plan else self.tree
        assert tree is not None, "plan_tree is built whenever a cylindrical source exists"
        pts = self.points[:, :2] if plan else self.points
        c = centre[:2] if plan else centre
        # candidates within 1.5 reach of an anchor serve while the centre stays within 0.5
        # reach of it (the same point set; the tree query per step cost 0.6 ms at 1e4 points)
        anchor, cand = self._near.get(id(s), (None, None))
        if anchor is None or cand is None or np.sum((c - anchor) ** 2) > (0.5 * reach) ** 2:
            anchor = np.array(c, dtype=float)
            cand = np.asarray(tree.query_ball_point(anchor, 1.5 * reach), dtype=np.intp)
            cand.sort()
            self._near[id(s)] = (anchor, cand)
        r2 = np.sum((pts[cand] - c) ** 2, axis=1)
        inside = r2 <= reach**2
        return cand[inside], r2[inside]

    def _profile(self, s: Source, centre: np.ndarray,
                 t: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
        # only the points within the reach (4 r_s for a gaussian, r_s otherwise) are touched
        if self.cells is not None and s.shape in HARD_EDGED and s.radius > 0.0:
            return self._cell_averaged(s, centre)
        idx, r2 = self._within(s, centre)
        if s.shape in (*profiles.CYLINDRICAL, profiles.EXPRESSION):
            gw = profiles.profile(s, self.points[idx] - centre, t, self.depth) * self.weights[idx]
            if not self.normalise:
                return idx, s.power * gw
            return self._renormalised(s, idx, gw, centre)
        if s.shape == goldak.GOLDAK:  # q / P of the double ellipsoid, its own normalisation
            gw = goldak.profile(s, self.points[idx], centre, t) * self.weights[idx]
            if not self.normalise:
                return idx, s.power * gw
            return self._renormalised(s, idx, gw, centre)
        g = np.ones(idx.size) if s.shape == "uniform" else np.exp(-r2 / s.radius**2)
        gw = g * self.weights[idx]
        if not self.normalise:
            # thesis: q_max g(x_i) w_i, q_max from P = q_max int g d (erratum E6 left in)
            q_max = power_to_peak(float(s.power), s.shape, s.radius, self.dim, self.thickness)
            return idx, q_max * gw
        return self._renormalised(s, idx, gw, centre)

    def _cell_averaged(self, s: Source, centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The profile's mean over each cell the edge r = r_s may reach, times its weight."""
        assert self.cells is not None
        idx, _ = self._within(s, centre, self.cells.pad)
        gw = self.cells.mean(s.shape, s.radius, centre, idx) * self.weights[idx]
        if not self.normalise:
            q_max = power_to_peak(float(s.power), s.shape, s.radius, self.dim, self.thickness)
            return idx, q_max * gw
        return self._renormalised(s, idx, gw, centre)

    def _renormalised(self, s: Source, idx: np.ndarray, gw: np.ndarray,
                      centre: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        target = self.body_power(s, centre)
        total = gw.sum()
        if total <= 0.0:
            _, j = self.tree.query(centre)
            return np.array([j], dtype=np.intp), np.array([target])
        # renormalise so the discrete integral is the body's share exactly (erratum E6)
        return idx, target * gw / total


def power_profile(evaluator: SourceEvaluator, times: Sequence[float]) -> np.ndarray:
    """Discrete injected power sum_i P_i(t) at each time [W] (P_n of docs/references.md)."""
    return np.array([evaluator(t).sum() for t in times])


def pulse_deposit(sources: Sequence[Source], points: np.ndarray,
                  weights: np.ndarray) -> np.ndarray:
    """Temperature increments dT (N,) of plane pulses released at t = 0.

    Each pulse puts its strength Q (`power`; energy / (rho c), K m in 1D) at the point nearest
    its position: dT_j = Q / w_j, so sum(weights * dT) = Q exactly. The analytic pulse at an
    insulated surface is then T = Q / sqrt(pi alpha t) exp(-x^2 / (4 alpha t)) (thesis eq.
    130 misses the image factor 2: erratum E5).
    """
    pts = np.asarray(points, dtype=float)
    pts = pts.reshape(-1, 1) if pts.ndim == 1 else pts
    w = np.asarray(weights, dtype=float).ravel()
    dT = np.zeros(pts.shape[0])
    pulses = [s for s in sources if s.shape == PULSE]
    if not pulses:
        return dT
    tree = cKDTree(pts)
    for s in pulses:
        if s.on[0] != 0.0:
            raise SceneError(f"source.on: a plane-pulse is released at t = 0, got {s.on[0]:g}")
        _, j = tree.query(np.asarray(s.position, dtype=float)[: pts.shape[1]])
        dT[j] += s.power / w[j]
    return dT
