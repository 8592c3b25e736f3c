"""Scene (case) dataclasses: geometry, material, boundaries, initial state, sources, time.

A scene is data only (docs/output-contract.md#scene-file). Discretisations (MPS particles, FEM
meshes) read it; `cfcore.scene_file` loads it from TOML and `cfcore.catalogue` holds the thesis
scenes.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from cfcore.material import Material

if TYPE_CHECKING:
    from cfcore.regions import Region
    from cfcore.timefunc import TimeFunction


class SceneError(ValueError):
    """A scene is inconsistent; the message names the offending key."""


SHAPES = ("interval", "rectangle", "box", "disc", "annulus", "gmsh")
SIDES = {
    "interval": ("left", "right"),
    "rectangle": ("left", "right", "bottom", "top"),
    "box": ("left", "right", "bottom", "top", "front", "back"),
    "disc": ("outer",),
    "annulus": ("outer", "inner"),
}
BOUNDARY_KINDS = ("temperature", "flux", "insulated", "convection", "radiation")
SOURCE_SHAPES = ("gaussian", "truncated-gaussian", "uniform", "plane-pulse", "goldak",
                 "gaussian-column", "laser", "expression")
FORMULATIONS = ("collocated", "pairwise", "pairwise-upwind")
FRAMES = ("lab", "source")
WEIGHTS = ("thesis", "quadratic")  # MPS kernel: eq. (3) r_e / r - 1, or (1 - r / r_e)^2


def _history(x) -> TimeFunction | None:
    """x when it is a `cfcore.timefunc.TimeFunction` (scene data varying in t), else None."""
    from cfcore.timefunc import TimeFunction

    return x if isinstance(x, TimeFunction) else None


@dataclass(frozen=True)
class Domain:
    """Geometry: interval [0, L], rectangle [0, Lx] x [0, Ly], box, disc/annulus centred at 0."""

    shape: str
    size: tuple[float, ...] = ()
    radius: float = 0.0
    inner_radius: float = 0.0
    file: str = ""
    thickness: float = 1.0

    @property
    def dim(self) -> int:
        """Spatial dimension: 1 for an interval, 3 for a box, else 2."""
        if self.shape == "interval":
            return 1
        if self.shape == "box":
            return 3
        return 2

    @property
    def extent(self) -> float:
        """Longest extent: h = extent / resolution (a disc's diameter)."""
        if self.shape in ("disc", "annulus"):
            return 2.0 * self.radius
        return max(self.size) if self.size else 0.0

    @property
    def sides(self) -> tuple[str, ...]:
        """Names of the domain's sides (empty for a gmsh file)."""
        return SIDES.get(self.shape, ())

    def plate_thickness(self, dim: int) -> float:
        """Factor d of every integrated quantity of a `dim`-dimensional discretisation:
        the plate thickness in 2D (masses, loads, weights are through it), 1 in 1D and 3D.
        `dim` is the discretisation's (a gmsh file's dimension is known only once meshed)."""
        return float(self.thickness) if dim == 2 else 1.0

    @property
    def measure(self) -> float:
        """Length, area or volume of the domain (gmsh: 0, unknown before meshing)."""
        if self.shape in ("interval", "rectangle", "box"):
            return float(np.prod(self.size))
        if self.shape == "disc":
            return float(np.pi * self.radius**2)
        if self.shape == "annulus":
            return float(np.pi * (self.radius**2 - self.inner_radius**2))
        return 0.0

    def contains(self, x: np.ndarray | Sequence[float], tol: float = 1e-12) -> bool:
        """True when point x lies in the closed domain (gmsh: always True)."""
        x = np.asarray(x, dtype=float)
        if self.shape in ("interval", "rectangle", "box"):
            size = np.asarray(self.size)
            return bool(np.all(x >= -tol * size) and np.all(x <= size * (1 + tol)))
        r = float(np.hypot(*x[:2]))
        if self.shape == "disc":
            return r <= self.radius * (1 + tol)
        if self.shape == "annulus":
            return self.inner_radius * (1 - tol) <= r <= self.radius * (1 + tol)
        return True


@dataclass(frozen=True)
class Boundary:
    """One boundary condition on a side ('all' = every side not named elsewhere).

    temperature: T = value [K]; flux: value [W/m^2] INTO the body; insulated: zero total
    normal flux; convection: outward flux h (T - T_inf); radiation: outward flux
    emissivity sigma (T^4 - T_inf^4) (nonlinear: `cfcore.newton`). `gradient` (optional) makes the
    temperature or flux value linear in x: value + gradient . x (steady square: T(x, 0) = x).
    `value` may be a `cfcore.timefunc.TimeFunction` of t: value(t) + gradient . x.
    """

    side: str
    kind: str
    value: float | TimeFunction = 0.0
    h: float = 0.0
    T_inf: float = 0.0
    gradient: tuple[float, ...] = ()
    emissivity: float = 0.0  # kind 'radiation' only (issue 16)

    @property
    def history(self) -> TimeFunction | None:
        """The value's time function, None for a constant value (or a callable of points,
        which tests use for manufactured boundary data)."""
        return _history(self.value)

    def value_at(self, points: np.ndarray, t: float = 0.0) -> np.ndarray:
        """Prescribed value at points (N x d): value(t) + gradient . x (e.g. T = x on a side)."""
        points = np.atleast_2d(points)
        f = self.history
        out = np.full(points.shape[0], float(self.value) if f is None else f.at(t))
        if self.gradient:
            g = np.asarray(self.gradient, dtype=float)
            out += points[:, : len(g)] @ g
        return out


@dataclass(frozen=True)
class Leg:
    """Constant velocity (vx, vy[, vz]) until time `until`."""

    until: float
    velocity: tuple[float, ...]


@dataclass(frozen=True)
class Source:
    """Volumetric heat source.

    gaussian: S ~ exp(-r^2/radius^2), normalised so it injects `power` [W through the whole
    thickness]; truncated-gaussian: the same weight cut at r = radius (thesis); uniform: with
    radius 0 a uniform generation `power` [W/m^3] in the whole body, else a disc of that
    radius carrying `power` [W]; plane-pulse: energy `power` [J/m^2 in 1D] released at
    `position` at time on[0]; goldak: the double ellipsoid of `cfcore.goldak` with semi-axes
    width a, depth b, front c_f, rear c_r and optional fractions (f_front, f_rear);
    gaussian-column, laser, expression: the profiles of `cfcore.profiles` (a Gaussian in x, y
    uniform through a box's thickness; a surface Gaussian of 1/e^2 radius `radius` times
    absorption exp(-alpha depth); a user's `profile` expression of (x, y, z, t), `radius` its
    support). Moving sources follow piecewise-constant velocity legs (a polyline path is
    stored as its legs); after the last leg they rest.
    """

    shape: str
    power: float | TimeFunction
    position: tuple[float, ...]
    radius: float = 0.0
    path: tuple[Leg, ...] = ()
    on: tuple[float, float] = (0.0, 1e30)
    width: float = 0.0
    depth: float = 0.0
    front: float = 0.0
    rear: float = 0.0
    fractions: tuple[float, ...] = ()
    absorption: float = 0.0
    profile: str = ""

    @property
    def history(self) -> TimeFunction | None:
        """The power's time function, None for a constant power."""
        return _history(self.power)

    def power_at(self, t: float) -> float:
        """The stated power at time t (a `TimeFunction` power is evaluated)."""
        f = _history(self.power)
        return float(self.power) if f is None else f.at(t)

    @property
    def moving(self) -> bool:
        """True when a leg has a nonzero velocity."""
        return any(any(v != 0.0 for v in leg.velocity) for leg in self.path)

    @property
    def reach(self) -> float:
        """Support radius evaluated: 4 radii for a gaussian, the radius when truncated."""
        if self.shape == "gaussian":
            return 4.0 * self.radius
        if self.shape == "goldak":
            from cfcore.goldak import reach

            return reach(self)
        if self.shape in ("gaussian-column", "laser", "expression"):
            from cfcore.profiles import reach

            return reach(self)
        return self.radius

    def active(self, t: float) -> bool:
        """True inside the on-window on[0] <= t <= on[1]."""
        return self.on[0] <= t <= self.on[1]

    def position_at(self, t: float) -> np.ndarray:
        """Centre at time t: integrate the velocity legs from t = 0."""
        x = np.array(self.position, dtype=float)
        t_prev = 0.0
        for leg in self.path:
            if t <= t_prev:
                break
            span = min(t, leg.until) - t_prev
            x = x + span * np.asarray(leg.velocity[: len(x)], dtype=float)
            t_prev = leg.until
        return x

    def velocity_at(self, t: float) -> np.ndarray:
        """Velocity of the centre at time t (zero after the last leg)."""
        t_prev = 0.0
        for leg in self.path:
            if t_prev <= t < leg.until:
                return np.asarray(leg.velocity[: len(self.position)], dtype=float)
            t_prev = leg.until
        return np.zeros(len(self.position))

    @property
    def max_speed(self) -> float:
        """The fastest leg's speed [m/s] (0 at rest)."""
        return max((float(np.linalg.norm(leg.velocity)) for leg in self.path), default=0.0)


@dataclass(frozen=True)
class Initial:
    """Initial temperature T, optionally plus a Gaussian bump of given amplitude and width."""

    T: float = 0.0
    bump_amplitude: float = 0.0
    bump_center: tuple[float, ...] = ()
    bump_width: float = 0.0

    def evaluate(self, points: np.ndarray) -> np.ndarray:
        """Initial temperature at points (N x d)."""
        points = np.atleast_2d(points)
        T = np.full(points.shape[0], float(self.T))
        if self.bump_amplitude and self.bump_width > 0.0:
            c = np.asarray(self.bump_center, dtype=float)
            r2 = np.sum((points[:, : len(c)] - c) ** 2, axis=1)
            T += self.bump_amplitude * np.exp(-r2 / (2.0 * self.bump_width**2))
        return T


@dataclass(frozen=True)
class TimeSettings:
    """end, dt, output times (fields kept only there; end always) and probe points."""

    end: float
    dt: float
    outputs: tuple[float, ...] = ()
    probes: tuple[tuple[float, ...], ...] = ()
    steady: bool = False

    @property
    def steps(self) -> int:
        """Number of time steps: end / dt, rounded."""
        return int(round(self.end / self.dt))

    @property
    def output_times(self) -> tuple[float, ...]:
        """Sorted output times with the end time included."""
        return tuple(sorted(set(self.outputs) | {self.end}))

    def output_steps(self) -> tuple[int, ...]:
        """Step index of each output time (each must be a multiple of dt, 1e-9 relative)."""
        steps = []
        for t in self.output_times:
            n = round(t / self.dt)
            if abs(n * self.dt - t) > 1e-9 * max(abs(t), self.dt):
                raise SceneError(f"time.outputs: {t:g} is not a multiple of dt = {self.dt:g}")
            steps.append(int(n))
        return tuple(steps)


@dataclass(frozen=True)
class IntegratorChoice:
    """A named preset, or GS4-1 spectral radii by hand."""

    preset: str = "gear"
    rho_inf: float | None = None
    rho_s: float | None = None


@dataclass(frozen=True)
class DiscretizationChoice:
    """How to discretise: resolution, kernel radius, formulation, frame, weight, variant."""
    resolution: int = 100
    kernel_radius: float = 2.1
    formulation: str = "collocated"
    frame: str = "lab"
    weight: str = "thesis"
    variant: str = "ours"  # `cfcore.variant.Variant.parse`: ours, thesis or a flag list

    def __post_init__(self):
        """Refuse a kernel weight that is not one of `WEIGHTS` (the MPS solver has no other)."""
        if self.weight not in WEIGHTS:
            raise SceneError(f"discretization.weight must be one of {', '.join(WEIGHTS)}, "
                             f"got {self.weight!r}")


@dataclass(frozen=True)
class Scene:
    """Everything a run needs, plus provenance: thesis chapter, table/figure, notes, references."""

    id: str
    title: str
    material: Material
    domain: Domain
    initial: Initial = field(default_factory=Initial)
    boundaries: tuple[Boundary, ...] = ()
    sources: tuple[Source, ...] = ()
    time: TimeSettings = field(default_factory=lambda: TimeSettings(1.0, 0.1))
    integrator: IntegratorChoice = field(default_factory=IntegratorChoice)
    discretization: DiscretizationChoice = field(default_factory=DiscretizationChoice)
    chapter: int = 0
    thesis_ref: str = ""
    notes: tuple[str, ...] = ()
    references: tuple[str, ...] = ()
    regions: tuple[Region, ...] = ()  # several materials (cfcore.regions); () = homogeneous

    @property
    def dim(self) -> int:
        """Spatial dimension of the domain."""
        return self.domain.dim

    @property
    def model(self) -> str:
        """The material model name."""
        return self.material.model

    def boundary_on(self, side: str) -> Boundary:
        """The condition on a named side: explicit, else the 'all' entry, else insulated."""
        for b in self.boundaries:
            if b.side == side:
                return b
        for b in self.boundaries:
            if b.side == "all":
                return b
        return Boundary(side, "insulated")

    @property
    def time_dependent(self) -> bool:
        """True when a boundary value or a source power is a function of t."""
        return any(b.history is not None for b in self.boundaries) or any(
            _history(s.power) is not None for s in self.sources)

    @property
    def adiabatic(self) -> bool:
        """True when every side is insulated or has zero prescribed flux."""
        sides = self.domain.sides or tuple(b.side for b in self.boundaries)
        return all(
            self.boundary_on(s).kind == "insulated"
            or (self.boundary_on(s).kind == "flux" and self.boundary_on(s).value == 0.0)
            for s in sides
        )

    def mach_numbers(self) -> tuple[float, ...]:
        """Thermal Mach number of each moving source at its top speed (docs/model.md)."""
        return tuple(self.material.mach(s.max_speed) for s in self.sources if s.moving)
