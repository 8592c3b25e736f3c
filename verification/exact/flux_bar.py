"""Cattaneo bar with a surface flux q0 switched on at t = 0 (Glass-Tamma type).

Flux and temperature swap roles with the wall-temperature problem (docs/references.md#flux-bar;
Glass, Ozisik & Vick 1985): q/q0 = theta_BH(eta, beta) and

    T - T_i = q0/(rho c sqrt(alpha tau)) [tau phi + int_0^t phi dt'],
            = q0 sqrt(tau/alpha)/(rho c) [phi + 2 int_eta^beta e^-u I0(sqrt(u^2 - eta^2)) du],
    phi = H(beta - eta) e^-beta I0(sqrt(beta^2 - eta^2)),

beta = t/(2 tau), eta = x/(2 sqrt(alpha tau)). In Laplace space (x in sqrt(alpha tau), s in 1/tau)
T ~ (1 + 1/s) e^{-x sqrt(s(s+1))}/sqrt(s(s+1)); the surface jumps to q0/(rho c c_T),
c_T = sqrt(alpha/tau). A bar [0, L] is an image sum (a pair (T, q)(x) maps to (T, -q)(2L - x)):

    insulated x = L:  q/q0 = sum_k [th(2kl + eta) - th(2(k+1)l - eta)],  T: same with +,
    cold x = L:       q/q0 = sum_k (-1)^k [th(2kl + eta) + th(2(k+1)l - eta)],  T: with -.
"""

from __future__ import annotations

import numpy as np

from verification.exact._common import Field
from verification.exact.hyperbolic import (
    dimensionless,
    i0_integral,
    image_sum,
    phi_bh,
    theta_bh,
)

# (alternation, mirror sign) for q; T takes the opposite mirror sign
_SIGNS = {"insulated": (1.0, -1.0), "cold": (-1.0, 1.0)}


def flux_step_temperature(eta, beta):
    """Dimensionless semi-infinite temperature (T - T_i) rho c sqrt(alpha/tau)/q0.

    = phi(eta, beta) + 2 int_eta^beta e^-u I0(sqrt(u^2 - eta^2)) du, 1 at the surface at t = 0+.
    """
    return phi_bh(eta, beta) + 2.0 * i0_integral(eta, beta)


def cattaneo_flux_bar(x, t, k, rho, c, tau, q0, T_i=0.0, L=None, far_end="insulated"):
    """Dimensional Cattaneo bar heated by a surface flux q0 (into the body) from t = 0.

    T = T_i + q0 sqrt(tau/alpha)/(rho c) Theta_q(eta, beta), q = q0 theta_BH(eta, beta), with
    images for a finite bar [0, L] (L = None or inf: semi-infinite). Returns Field(T, q).
    """
    eta, beta, alpha, scale = dimensionless(x, t, k, rho, c, tau)
    if L is None or not np.isfinite(L):
        theta, temp = theta_bh(eta, beta), flux_step_temperature(eta, beta)
    else:
        if far_end not in _SIGNS:
            raise ValueError(f"far_end must be one of {tuple(_SIGNS)}, got {far_end!r}")
        even, mirror = _SIGNS[far_end]
        ell = L / scale
        theta = image_sum(theta_bh, eta, beta, ell, even, mirror)
        temp = image_sum(flux_step_temperature, eta, beta, ell, even, -mirror)
    return Field(T_i + q0 * np.sqrt(tau / alpha) / (rho * c) * temp, q0 * theta)


def surface_jump(k, rho, c, tau, q0):
    """Surface temperature jump at t = 0+: q0/(rho c c_T), c_T = sqrt(k/(rho c tau))."""
    return q0 / (rho * c * np.sqrt(k / (rho * c * tau)))
