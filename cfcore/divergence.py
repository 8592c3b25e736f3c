"""Divergence guard: NaN/Inf and growth beyond a bound derived from the data and energy.

With energy weights e_i (rho c w_i on T rows, tau w_i / ((1-F_T) k) on qC rows) and an
energy-stable discretisation, E = 1/2 sum e_i u_i^2 obeys
d sqrt(E)/dt <= sum_i s_i |R_i| / sqrt(2 e_i) (s_i = 1 on T rows, 1/((1-F_T) k) on qC
rows), so |u_i| <= max|g| + sqrt(2 E(t) / e_i): a run is stopped when a value exceeds
SAFETY times that bound.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from cfcore.protocols import FirstOrderSystem

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper


class DivergenceError(RuntimeError):
    """The state became non-finite or grew beyond its bound."""

    def __init__(self, step: int, t: float, field_name: str, cause: str):
        """Prepare from the arguments (see the class docstring)."""
        self.step, self.t, self.field_name, self.cause = step, t, field_name, cause
        super().__init__(f"run diverged at step {step} (t = {t:.6g}): {field_name} {cause}")

    def __reduce__(self):
        """Pickle by the four arguments: a study worker's divergence crossed the process pool
        as `BrokenProcessPool` (unpickling called __init__ with the message alone)."""
        return (type(self), (self.step, self.t, self.field_name, self.cause))


class NewtonError(ValueError):
    """A nonlinear step did not converge, or its properties could not be evaluated (one
    line: step, time, why, what to do; raised by `cfcore.newton`, defined here so that the
    command line can catch it without importing the compiled stepping code)."""


class GrowthBound:
    """Per-dof bound from initial/boundary data and the injected energy (module docstring)."""

    SAFETY = 1e3

    def __init__(self, system: FirstOrderSystem, stepper: GS4Stepper, u0_full: np.ndarray,
                 at_rest: bool | None = None):
        """Prepare from the arguments (see the class docstring; at_rest: whether the free
        values of u0 are zero, when known); the weights, which depend
        on the system and the stepper's mass only, are kept on the stepper (their dozen
        passes were 2.8 of the 9 ms a 10-step march of 3e5 unknowns spends outside its
        steps, measured)."""
        f = stepper.f
        n_T = system.n_T
        kept = getattr(stepper, "_growth_weights", None)
        if kept is None or kept[0] is not system:
            kept = (system, *self._weights(system, stepper))
            stepper._growth_weights = kept  # type: ignore[attr-defined]
        _, self.s, self.e, self.w, self._sw, self._w_max = kept
        self.n_T, self.f = n_T, f
        u0 = u0_full if stepper.all_free else u0_full[f]
        at_rest = not np.any(u0) if at_rest is None else at_rest
        self.sqrt_E = 0.0 if at_rest else float(np.sqrt(0.5 * np.sum(self.e * u0**2)))
        self.rate: float | None = None
        c = stepper.c
        self.g = float(np.abs(u0_full[c]).max()) if len(c) else 0.0
        # natural temperature data (the dual FEM's walls) enter rows without a mass, which
        # the energy bound does not see: a hot wall from T = 0 read as growth at step 1
        self.g = max(self.g, float(getattr(system, "temperature_bound", 0.0)))

    @staticmethod
    def _weights(system: FirstOrderSystem, stepper: GS4Stepper) -> tuple:
        """(s, e, w, 0.5 s w, max w) of the module docstring on the free dofs."""
        f = stepper.f
        n_T, mat = system.n_T, system.material
        # |M| row sums: plain row sums vanish for P2 vertex functions on triangles
        lumped = (np.abs(stepper.M_diag) if stepper.M_diag is not None
                  else np.asarray(abs(stepper.M_ff).sum(axis=1)).ravel())
        scaled = mat is not None and n_T < stepper.n and mat.F_T < 1.0
        if mat is not None and scaled:
            s = np.ones(stepper.n)
            s[n_T:] = 1.0 / ((1.0 - mat.F_T) * mat.k)
            s = s[f]
            e = lumped * s
        else:  # s = 1 everywhere: e = |M| and 0.5 s w = 0.5 w, bitwise, without the products
            s = np.ones(len(f))
            e = lumped
        massive = e > 0.0
        w = np.sqrt(2.0 / e) if massive.all() else np.where(
            massive, np.sqrt(2.0 / np.where(massive, e, 1.0)), 0.0)
        sw = 0.5 * s * w if scaled else 0.5 * w
        return s, e, w, sw, float(w.max(initial=0.0))

    @property
    def is_T(self) -> np.ndarray:
        """True on the temperature rows (read by `limits` only, when a step is checked)."""
        return self.f < self.n_T

    def rate_weights(self) -> np.ndarray:
        """The weights of `energy_rate`: s_i / sqrt(2 e_i) (0 on rows without a mass)."""
        return self._sw

    def energy_rate(self, R: np.ndarray) -> float:
        """sum s_i |R_i| / sqrt(2 e_i) over rows with a mass (einsum: no threaded BLAS dot)."""
        return float(np.einsum("i,i->", self._sw, np.abs(R)))

    def global_limit(self) -> float:
        """A bound above every per-dof limit: one max|u| against it clears a step."""
        return self.SAFETY * (self.g + self._w_max * self.sqrt_E)

    def update(self, dt: float, R_old: np.ndarray, R_new: np.ndarray, g: np.ndarray) -> None:
        """`advance` with the rates of two loads (the first only on the first call)."""
        old = self.energy_rate(R_old) if self.rate is None else self.rate
        self.advance(dt, old, self.energy_rate(R_new), g)

    def advance(self, dt: float, old_rate: float, new_rate: float, g: np.ndarray) -> None:
        """sqrt(E) grows by dt max(rate_n, rate_{n+1}); g: the essential values at t_{n+1}."""
        self.rate = new_rate
        self.sqrt_E += dt * max(old_rate, new_rate)
        if len(g):
            self.g = max(self.g, float(np.abs(g).max()))

    def limits(self) -> np.ndarray:
        """Per-dof bound on |u| (inf on algebraic rows)."""
        lim = self.SAFETY * (self.g * self.is_T + self.w * self.sqrt_E)
        lim = np.maximum(lim, 1e-200)
        return np.where(self.e > 0.0, lim, np.inf)  # algebraic rows: NaN/Inf check only


class StepGuard:
    """The checks after every step: a non-finite load or state, growth beyond the bound.

    growth_limit: "auto" (`GrowthBound`), a number or per-dof array bounding |u|, or np.inf.
    """

    def __init__(self, system: FirstOrderSystem, stepper: GS4Stepper, u0_full: np.ndarray,
                 growth_limit: float | np.ndarray | str = "auto", at_rest: bool | None = None):
        """Prepare from the arguments (see the class docstring; at_rest: `GrowthBound`'s)."""
        auto = isinstance(growth_limit, str)
        if auto and growth_limit != "auto":
            raise ValueError(f"growth_limit must be 'auto', a number or an array, "
                             f"got {growth_limit!r}")
        self.f, self.n_T = stepper.f, system.n_T
        self.bound = GrowthBound(system, stepper, u0_full, at_rest) if auto else None
        self.fixed = None if auto else np.broadcast_to(
            np.asarray(growth_limit, dtype=float), (len(self.f),))
        self.rate_w = (self.bound.rate_weights() if self.bound is not None
                       else np.ones(len(self.f)))
        self.recent: list[float] = []  # max |u| of the last three steps, for the message

    def advance(self, dt: float, old_rate: float, rate: float, g: np.ndarray) -> None:
        """Grow the bound over one step (`GrowthBound.advance`)."""
        if self.bound is not None:
            self.bound.advance(dt, old_rate, rate, g)

    def check(self, k: int, t: float, u: np.ndarray, biggest: float, rate: float,
              R_new: np.ndarray) -> None:
        """Raise `DivergenceError` if step k left a non-finite load or state or grew too far."""
        if not np.isfinite(rate) and not np.isfinite(R_new).all():
            raise DivergenceError(k, t, "load", "became NaN/Inf (source or boundary data)")
        self.recent = (self.recent + [biggest])[-3:]
        if not np.isfinite(biggest):
            bad = self.f[np.flatnonzero(~np.isfinite(u))[0]]
            name = self._field(bad)
            raise DivergenceError(k, t, name,
                                  f"became NaN/Inf; {likely_cause(self.recent[:-1], name)}")
        if self.bound is not None and biggest <= self.bound.global_limit():
            return
        limit = self.bound.limits() if self.bound is not None else self.fixed
        assert limit is not None
        over = np.abs(u) > limit
        if over.any():
            self._over(k, t, u, over, limit)

    def _field(self, dof: int) -> str:
        return "T" if dof < self.n_T else "qC"

    def _over(self, k: int, t: float, u: np.ndarray, over: np.ndarray,
              limit: np.ndarray) -> None:
        i = int(np.flatnonzero(over)[np.argmax(np.abs(u)[over] / limit[over])])
        name = self._field(int(self.f[i]))
        raise DivergenceError(
            k, t, name, f"reached {abs(u[i]):.3g} at dof {self.f[i]}, beyond the growth bound "
            f"{limit[i]:.3g} (from the initial/boundary data and the injected energy); "
            f"{likely_cause(self.recent, name)}")

    def packed(self, dt: float) -> np.ndarray:
        """[sqrt E, max|g|, w_max, SAFETY, fixed trigger, auto, dt] for `cfcore.step_loop`:
        a step is handed back to `check` when max |u| exceeds SAFETY (g + w_max sqrt E)
        (auto) or the smallest fixed limit."""
        b = self.bound
        if b is None:
            assert self.fixed is not None
            trigger = float(self.fixed.min(initial=np.inf))
            return np.array([0.0, 0.0, 0.0, 0.0, trigger, 0.0, dt])
        return np.array([b.sqrt_E, b.g, b._w_max, b.SAFETY, np.inf, 1.0, dt])

    def unpack(self, state: np.ndarray, rate: float) -> None:
        """Take the bound back from the compiled loop's state."""
        if self.bound is not None:
            self.bound.sqrt_E, self.bound.g, self.bound.rate = float(state[0]), float(
                state[1]), rate


def likely_cause(u_hist: Sequence[np.ndarray | float], field_name: str) -> str:
    """A one-phrase guess from the growth per step of the last states."""
    if len(u_hist) >= 3:
        a, b = np.abs(u_hist[-2]).max(), np.abs(u_hist[-1]).max()
        ratio = b / a if a > 0 else np.inf
        if ratio > 1.0:
            return (f"{field_name} grows x{ratio:.3g} per step: an unstable mode of the "
                    "discretisation (eigenvalue of K with negative real part, e.g. collocated "
                    "D G on a truncated kernel; try formulation = 'pairwise') or dt above an "
                    "explicit scheme's critical step")
    return "likely a non-finite or huge load, or an unstable discretisation"
