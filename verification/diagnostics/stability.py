"""Stability study of the GS4 presets: spectral radius at Omega = 1e8 and observed order.

First-order presets (GS4-1, amplification of (u, dt v) for u' + lambda u = 0):
    rho(Omega) = max |eig A(Omega)|, Omega = lambda dt; order on u' + lambda u = f with
    u(t) = sin(3t) + exp(-t), lambda = 2, through `cfcore.march.integrate`.
Second-order presets (GS4-2, amplification of (u, dt v, dt^2 a) for u'' + omega^2 u = 0):
    Omega = omega dt; order on the undamped forced spring u'' + 4 u = f with
    u(t) = sin(t) + cos(2.5 t)/2, through `cfcore.march_second.integrate_second`.
GS4-2 sets built from the thesis's families (eqs. (38), (40)) also report their
(rho_max, rho_min, rho_s); e.g. u0v0-optimal(r) = (1, r, r) has radius 1 at infinity.
Observed order = slope of log(max_n |u_n - u(t_n)|) against log(dt) (np.polyfit) over
dt = T/40 ... T/320. Defective eigenvalues (rho_inf = rho_s) are perturbed by
~Omega^(-1/m) for an m-fold root, so the measured radius of an m-fold root r at Omega = 1e8
is r up to ~1e-4 (m = 2) or ~1e-5 (m = 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder
from cfcore.gs4_second import GS4SecondOrder
from cfcore.presets import get_preset

OMEGA_INF = 1e8
STEPS = (40, 80, 160, 320)
STUDY_PRESETS = (
    "crank-nicolson", "gear", "generalized-alpha(0)", "generalized-alpha(0.5)",
    "midpoint", "newmark", "chung-hulbert(0)", "chung-hulbert(0.5)", "hht-alpha(0.5)",
    "hht-alpha(0.8)", "wbz(0)", "wbz(0.5)", "u0v0-optimal(0)", "u0v0-optimal(0.5)",
    "u0v0-da(0.5)", "u0v0-ca(0.5)", "v0-da(0.5)", "v0-ca(0.5)", "velocity-based",
    "u0v1-optimal(0.5)", "u0v1-da(0.5)", "u0v1-ca(0.8)", "u0v0-derived(0.5)",
)


@dataclass(frozen=True)
class StabilityRow:
    """One preset: GS4-1 (rho_inf, rho_s) or (rho_inf, None), radius at Omega = 1e8, order."""

    preset: str
    system_order: int
    rho_inf: float
    rho_s: float | None
    spectral_radius_inf: float
    observed_order: float
    radii: tuple[float, float, float] | None = None  # GS4-2 (rho_max, rho_min, rho_s)


def slope(dts, errors) -> float:
    """Observed order: least-squares slope of log(error) against log(dt)."""
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


def first_order_errors(scheme: GS4FirstOrder, steps=STEPS, T: float = 1.0, lam: float = 2.0):
    """(dts, max errors) of u' + lam u = f, u = sin(3t) + exp(-t), via cfcore.march."""
    from cfcore.march import LinearSystem, integrate
    from cfcore.system import Constraint

    def exact(t):
        return np.sin(3.0 * t) + np.exp(-t)

    def load(t):
        return np.array([3.0 * np.cos(3.0 * t) - np.exp(-t) + lam * exact(t)])

    system = LinearSystem(sp.identity(1, format="csr"), sp.csr_matrix([[lam]]), load,
                          constraint=Constraint.none())
    dts, errs = [], []
    for n in steps:
        traj = integrate(system, scheme, T / n, n, np.array([exact(0.0)]))
        dts.append(T / n)
        errs.append(float(np.max(np.abs(traj.states[:, 0] - exact(traj.times)))))
    return np.array(dts), np.array(errs)


def second_order_errors(scheme: GS4SecondOrder, steps=STEPS, T: float = 2.0, omega: float = 2.0):
    """(dts, max errors) of u'' + omega^2 u = f, u = sin t + cos(2.5 t)/2, via march_second."""
    from cfcore.march_second import SecondOrderSystem, integrate_second

    def exact(t):
        return np.sin(t) + 0.5 * np.cos(2.5 * t)

    def load(t):
        return np.array([-np.sin(t) - 3.125 * np.cos(2.5 * t) + omega**2 * exact(t)])

    system = SecondOrderSystem(sp.identity(1, format="csr"), sp.csr_matrix([[omega**2]]), load)
    dts, errs = [], []
    for n in steps:
        traj = integrate_second(system, scheme, T / n, n, np.array([exact(0.0)]),
                                v0=np.array([1.0]))
        dts.append(T / n)
        errs.append(float(np.max(np.abs(traj.u[:, 0] - exact(traj.times)))))
    return np.array(dts), np.array(errs)


def stability_row(name: str) -> StabilityRow:
    """Measure one preset."""
    p = get_preset(name)
    radius = p.scheme.spectral_radius(OMEGA_INF)
    if p.system_order == 1:
        order = slope(*first_order_errors(p.scheme))
        return StabilityRow(p.name, 1, p.scheme.rho_inf, p.scheme.rho_s, radius, order)
    order = slope(*second_order_errors(p.scheme))
    s = p.scheme
    radii = None if s.rho_max is None else (s.rho_max, s.rho_min, s.rho_s)
    return StabilityRow(p.name, 2, p.rho_inf, None, radius, order, radii)


def stability_table(names=STUDY_PRESETS) -> list[StabilityRow]:
    """Spectral radius at Omega = 1e8 and observed order of every study preset."""
    return [stability_row(n) for n in names]
