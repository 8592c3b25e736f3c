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
        self.step, self.t, self.field_name, self.cause = step, t, field_name, cause
        super().__init__(f"run diverged at step {step} (t = {t:.6g}): {field_name} {cause}")


class GrowthBound:
    """Per-dof bound from initial/boundary data and the injected energy (module docstring)."""

    SAFETY = 1e3

    def __init__(self, system: FirstOrderSystem, stepper: GS4Stepper, u0_full: np.ndarray):
        f = stepper.f
        n_T, mat = system.n_T, system.material
        s = np.ones(stepper.n)
        if mat is not None and n_T < stepper.n and mat.F_T < 1.0:
            s[n_T:] = 1.0 / ((1.0 - mat.F_T) * mat.k)
        # |M| row sums: plain row sums vanish for P2 vertex functions on triangles
        lumped = np.asarray(abs(stepper.M_ff).sum(axis=1)).ravel()
        self.s = s[f]
        self.e = lumped * self.s
        self.w = np.where(self.e > 0.0, np.sqrt(2.0 / np.where(self.e > 0, self.e, 1.0)), 0.0)
        self.is_T = f < n_T
        self.sqrt_E = float(np.sqrt(0.5 * np.sum(self.e * u0_full[f] ** 2)))
        self.rate: float | None = None
        self.g = float(np.abs(u0_full[stepper.c]).max(initial=0.0))
        # natural temperature data (the dual FEM's walls) enter rows without a mass, which
        # the energy bound does not see: a hot wall from T = 0 read as growth at step 1
        self.g = max(self.g, float(getattr(system, "temperature_bound", 0.0)))
        self._sw = 0.5 * self.s * self.w
        self._w_max = float(self.w.max(initial=0.0))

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
        old = self.energy_rate(R_old) if self.rate is None else self.rate
        self.advance(dt, old, self.energy_rate(R_new), g)

    def advance(self, dt: float, old_rate: float, new_rate: float, g: np.ndarray) -> None:
        """sqrt(E) grows by dt max(rate_n, rate_{n+1}); g: the essential values at t_{n+1}."""
        self.rate = new_rate
        self.sqrt_E += dt * max(old_rate, new_rate)
        if len(g):
            self.g = max(self.g, float(np.abs(g).max()))

    def limits(self) -> np.ndarray:
        lim = self.SAFETY * (self.g * self.is_T + self.w * self.sqrt_E)
        lim = np.maximum(lim, 1e-200)
        return np.where(self.e > 0.0, lim, np.inf)  # algebraic rows: NaN/Inf check only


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
