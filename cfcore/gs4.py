"""GS4-1 coefficients (generalized single step single solve, first-order systems).

For M u' + K u = F, v = u', dv = v_{n+1} - v_n (docs/gs4.md#gs4-1; thesis eqs. (18)-(26)):

    M (v_n + L6W1 dv) + K (u_n + L4W1 dt v_n + L5W2 dt dv) = (1 - W1) F_n + W1 F_{n+1}
    u_{n+1} = u_n + lam4 dt v_n + lam5 dt dv,   v_{n+1} = v_n + dv

    W1 = L4W1 = 1/(1+rho_inf),  lam4 = 1,  lam5 = 1/(1+rho_s),
    L5W2 = 1/((1+rho_inf)(1+rho_s)),
    L6W1 = (3 + rho_inf + rho_s - rho_inf rho_s) / (2 (1+rho_inf)(1+rho_s)),

with 0 <= rho_s <= rho_inf <= 1. The coefficients are data; `cfcore.march` is the one
stepping routine that reads them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


class IntegratorError(ValueError):
    """Integrator parameters are out of range or unknown."""


def check_spectral_radii(rho_inf: float, rho_s: float) -> tuple[float, float]:
    """Validate 0 <= rho_s <= rho_inf <= 1 and return them as floats."""
    try:
        r, s = float(rho_inf), float(rho_s)
    except (TypeError, ValueError):
        raise IntegratorError(
            f"rho_inf and rho_s must be numbers, got {rho_inf!r}, {rho_s!r}") from None
    if not (math.isfinite(r) and math.isfinite(s)):
        raise IntegratorError("rho_inf and rho_s must be finite")
    if not 0.0 <= r <= 1.0:
        raise IntegratorError(f"rho_inf must lie in [0, 1], got {r}")
    if not 0.0 <= s <= 1.0:
        raise IntegratorError(f"rho_s must lie in [0, 1], got {s}")
    if s > r:
        raise IntegratorError(f"need rho_s <= rho_inf, got rho_s = {s} > rho_inf = {r}")
    return r, s


@dataclass(frozen=True)
class GS4FirstOrder:
    """GS4-1 coefficients (thesis eq. (35)); build with `from_spectral_radii`."""

    rho_inf: float
    rho_s: float
    W1: float
    L4W1: float
    L5W2: float
    L6W1: float
    lam4: float
    lam5: float
    name: str = ""

    @classmethod
    def from_spectral_radii(cls, rho_inf: float, rho_s: float, name: str = "") -> GS4FirstOrder:
        """Second-order accurate, unconditionally stable set for (rho_inf, rho_s)."""
        r, s = check_spectral_radii(rho_inf, rho_s)
        W1 = 1.0 / (1.0 + r)
        lam5 = 1.0 / (1.0 + s)
        L6W1 = (3.0 + r + s - r * s) / (2.0 * (1.0 + r) * (1.0 + s))
        return cls(r, s, W1, W1, W1 * lam5, L6W1, 1.0, lam5, name or f"gs4-1({r:g},{s:g})")

    def amplification(self, omega: complex) -> np.ndarray:
        """2x2 amplification matrix of (u, dt v) for u' + lambda u = 0, Omega = lambda dt."""
        # dv from (1 + L5W2 W) dv' ... written for the scalar problem with M = 1, K = lambda.
        a = self.L6W1 + self.L5W2 * omega
        # dt dv = -(omega u_n + (1 + L4W1 omega) dt v_n) / a
        du = np.array([-omega / a, -(1.0 + self.L4W1 * omega) / a])
        row_u = np.array([1.0, self.lam4]) + self.lam5 * du
        row_v = np.array([0.0, 1.0]) + du
        return np.array([row_u, row_v])

    def spectral_radius(self, omega: complex) -> float:
        """Largest |eigenvalue| of the amplification matrix at Omega = lambda dt."""
        return float(np.max(np.abs(np.linalg.eigvals(self.amplification(omega)))))
