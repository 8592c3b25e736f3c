"""C/F material parameters: conductivity, heat capacity, relaxation time, Fourier fraction.

The C- and F-processes model (Zhou, Tamma & Anderson 2001; thesis eqs. (50)-(52), (78)-(80)):

    q = qF + qC,   qF = -F_T k grad T,   qC + tau dqC/dt = -(1 - F_T) k grad T.

With tau_q = tau and tau_T = F_T tau it is the dual-phase-lag model restricted to
tau_T <= tau_q (Jeffreys type); tau_T > tau_q lies beyond the C/F model.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


class MaterialError(ValueError):
    """A material parameter is out of range."""


def _finite(name: str, value: float) -> float:
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise MaterialError(f"material.{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise MaterialError(f"material.{name} must be finite, got {value!r}")
    return x


@dataclass(frozen=True)
class Material:
    """Homogeneous C/F material: k [W/m/K], rho [kg/m^3], c [J/kg/K], tau [s], F_T [-]."""

    k: float
    rho: float
    c: float
    tau: float = 0.0
    F_T: float = 1.0

    def __post_init__(self) -> None:
        for name in ("k", "rho", "c"):
            if _finite(name, getattr(self, name)) <= 0.0:
                raise MaterialError(f"material.{name} must be > 0, got {getattr(self, name)}")
        if _finite("tau", self.tau) < 0.0:
            raise MaterialError(f"material.tau must be >= 0, got {self.tau}")
        if not 0.0 <= _finite("F_T", self.F_T) <= 1.0:
            raise MaterialError(f"material.F_T must lie in [0, 1], got {self.F_T}")

    @classmethod
    def from_lags(cls, k: float, rho: float, c: float, tau_q: float, tau_T: float) -> Material:
        """Material from dual-phase lags: tau = tau_q, F_T = tau_T / tau_q (tau_T <= tau_q)."""
        tau_q = _finite("tau_q", tau_q)
        tau_T = _finite("tau_T", tau_T)
        if tau_q < 0.0 or tau_T < 0.0:
            raise MaterialError("material.tau_q and material.tau_T must be >= 0")
        if tau_T > tau_q:
            raise MaterialError(
                f"material.tau_T = {tau_T} > tau_q = {tau_q}: that is the dual-phase-lag regime "
                "beyond the C/F model (F_T = tau_T/tau_q would exceed 1)"
            )
        if tau_q == 0.0:
            return cls(k, rho, c, 0.0, 1.0)
        return cls(k, rho, c, tau_q, tau_T / tau_q)

    @property
    def alpha(self) -> float:
        """Thermal diffusivity k / (rho c)."""
        return self.k / (self.rho * self.c)

    @property
    def has_cattaneo_flux(self) -> bool:
        """True when the relaxing flux qC is a field: tau > 0 and F_T < 1."""
        return self.tau > 0.0 and self.F_T < 1.0

    @property
    def model(self) -> str:
        """'fourier' (F_T = 1 or tau = 0), 'cattaneo' (F_T = 0) or 'jeffreys' (0 < F_T < 1)."""
        if not self.has_cattaneo_flux:
            return "fourier"
        return "cattaneo" if self.F_T == 0.0 else "jeffreys"

    @property
    def wave_speed(self) -> float:
        """Thermal wave speed c_T = sqrt(k / (rho c tau)); inf without relaxation."""
        if self.tau == 0.0:
            return math.inf
        return math.sqrt(self.k / (self.rho * self.c * self.tau))

    @property
    def tau_T(self) -> float:
        """Temperature-gradient lag of the equivalent DPL model, F_T tau."""
        return self.F_T * self.tau

    def mach(self, speed: float) -> float:
        """Thermal Mach number v / c_T of a source moving at `speed` (0 without relaxation)."""
        c_T = self.wave_speed
        return 0.0 if math.isinf(c_T) else abs(speed) / c_T

    def note(self) -> str:
        """One line a run prints about how the model reduces."""
        if self.tau == 0.0 and self.F_T < 1.0:
            return "tau = 0: the C-part is Fourier, so the model is plain Fourier with k"
        return f"{self.model} (tau = {self.tau:g} s, F_T = {self.F_T:g})"
