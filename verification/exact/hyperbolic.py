"""Cattaneo (F_T = 0) conduction after a step in wall temperature: Baumeister-Hamill form.

Baumeister & Hamill (1969, J. Heat Transfer 91:543), with beta = t/(2 tau),
eta = x/(2 sqrt(alpha tau)) and theta = (T - T_i)/(T_s - T_i) (docs/references.md#hyperbolic):

    theta = H(beta - eta) [e^-eta + eta int_eta^beta e^-u I1(r(u))/r(u) du],
    r(u) = sqrt(u^2 - eta^2),
    q sqrt(alpha tau)/(k (T_s - T_i)) = phi = H(beta - eta) e^-beta I0(sqrt(beta^2 - eta^2)).

Both follow from the Laplace transform e^{-x sqrt(s(s+1))}/s (x in sqrt(alpha tau), s in 1/tau)
and the pair e^{-a sqrt(p^2 - c^2)} <-> delta(t - a) + a c I1(c sqrt(t^2 - a^2))/sqrt(t^2 - a^2).
A slab [0, l] is a finite image sum (waves travel at finite speed, no Gibbs):

    insulated x = l: theta = sum_k (-1)^k [theta_BH(2kl + eta) + theta_BH(2(k+1)l - eta)],
                     phi   = sum_k (-1)^k [phi_BH(2kl + eta)   - phi_BH(2(k+1)l - eta)],
    cold x = l:      theta = sum_k [theta_BH(2kl + eta) - theta_BH(2(k+1)l - eta)],
                     phi   = sum_k [phi_BH(2kl + eta)   + phi_BH(2(k+1)l - eta)].

theta may exceed 1 at an insulated wall (the reflected front adds): physical, not noise.
"""

from __future__ import annotations

import numpy as np
from scipy.special import i0e, i1e

from verification.exact._common import Field, broadcast, panel_quadrature

FAR_ENDS = ("insulated", "cold")


def _exp_shift(u, eta, r):
    """r - u with r = sqrt(u^2 - eta^2), written as -eta^2/(r + u) (no cancellation)."""
    den = r + u
    return np.where(den > 0.0, -(eta**2) / np.where(den > 0.0, den, 1.0), 0.0)


def _i1_kernel(u, eta):
    """e^-u I1(r)/r, r = sqrt(u^2 - eta^2); I1(r)/r -> 1/2 + r^2/16 as r -> 0."""
    r = np.sqrt(np.maximum(u * u - eta * eta, 0.0))
    small = r < 1e-4
    ratio = np.where(small, 0.5 + r * r / 16.0, i1e(r) / np.where(small, 1.0, r))
    # i1e(r) = e^-r I1(r): the e^r factor joins e^-u as exp(r - u) <= 1
    return np.where(small, ratio * np.exp(-u), ratio * np.exp(_exp_shift(u, eta, r)))


def _i0_kernel(u, eta):
    """e^-u I0(sqrt(u^2 - eta^2)), computed as i0e(r) exp(r - u)."""
    r = np.sqrt(np.maximum(u * u - eta * eta, 0.0))
    return i0e(r) * np.exp(_exp_shift(u, eta, r))


def _panels(span, width=0.5):
    """Panels for intervals up to `span` long: each at most `width` (in u) wide."""
    return int(np.ceil(max(float(span), 0.0) / width)) or 1


def theta_bh(eta, beta, order=24):
    """Semi-infinite Cattaneo wall-temperature step: theta(eta, beta) (Baumeister-Hamill).

    theta = H(beta - eta)[e^-eta + eta int_eta^beta e^-u I1(sqrt(u^2-eta^2))/sqrt(u^2-eta^2) du]
    by composite Gauss-Legendre (the integrand is analytic in u^2 - eta^2, regular at u = eta,
    so eta -> beta only shrinks the interval). H(0) = 0: the front itself counts as ahead.
    """
    eta, beta = broadcast(eta, beta)
    live = beta > eta
    integral = _behind_front(_i1_kernel, eta, beta, order)
    return np.where(live, np.exp(-eta) + eta * integral, 0.0)


def phi_bh(eta, beta):
    """Semi-infinite Cattaneo step: flux phi = q sqrt(alpha tau)/(k dT) = H e^-beta I0(.)."""
    eta, beta = broadcast(eta, beta)
    r = np.sqrt(np.maximum(beta**2 - eta**2, 0.0))
    return np.where(beta > eta, i0e(r) * np.exp(_exp_shift(beta, eta, r)), 0.0)


def i0_integral(eta, beta, order=24):
    """int_eta^beta e^-u I0(sqrt(u^2 - eta^2)) du for beta > eta, else 0 (Glass-Tamma T)."""
    eta, beta = broadcast(eta, beta)
    return _behind_front(_i0_kernel, eta, beta, order)


def _behind_front(kernel, eta, beta, order):
    """int_eta^beta kernel(u, eta) du where the front has passed (beta > eta), else 0."""
    shape = eta.shape
    eta, beta = eta.ravel(), beta.ravel()
    out = np.zeros_like(eta)
    live = beta > eta
    if np.any(live):
        e, b = eta[live], beta[live]
        out[live] = panel_quadrature(kernel, e, b, e, panels=_panels(np.max(b - e)),
                                     order=order)
    return out.reshape(shape)


def image_sum(f, eta, beta, ell, even_sign, mirror_sign):
    """sum_k s_k [f(2k ell + eta, beta) + m f(2(k+1) ell - eta, beta)], s_k = even_sign^k.

    Finite: f vanishes once its first argument exceeds beta (beyond the wave front).
    """
    eta, beta = broadcast(eta, beta)
    if ell <= 0.0:
        raise ValueError(f"slab length must be > 0, got {ell}")
    n = int(np.floor(np.max(beta, initial=0.0) / (2.0 * ell))) + 1
    out = np.zeros_like(eta)
    for k in range(n):
        out += even_sign**k * (
            f(2 * k * ell + eta, beta) + mirror_sign * f(2 * (k + 1) * ell - eta, beta)
        )
    return out


# (alternation of the k-th pair, sign of the mirrored term) for theta; phi flips the mirror
_SIGNS = {"insulated": (-1.0, 1.0), "cold": (1.0, -1.0)}


def _signs(far_end):
    if far_end not in _SIGNS:
        raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")
    return _SIGNS[far_end]


def theta_slab(eta, beta, ell, far_end="insulated"):
    """Cattaneo slab [0, ell] (ell in units of 2 sqrt(alpha tau)), wall step: theta by images."""
    even, mirror = _signs(far_end)
    return image_sum(theta_bh, eta, beta, ell, even, mirror)


def phi_slab(eta, beta, ell, far_end="insulated"):
    """Cattaneo slab [0, ell], wall step: dimensionless flux phi by images (mirror flips q)."""
    even, mirror = _signs(far_end)
    return image_sum(phi_bh, eta, beta, ell, even, -mirror)


def dimensionless(x, t, k, rho, c, tau):
    """eta = x/(2 sqrt(alpha tau)), beta = t/(2 tau), alpha and the length scale 2 sqrt(alpha tau)
    of a Cattaneo bar (Baumeister & Hamill 1969)."""
    if tau <= 0.0:
        raise ValueError("tau must be > 0 for the Cattaneo solution")
    x, t = broadcast(x, t)
    alpha = k / (rho * c)
    scale = 2.0 * np.sqrt(alpha * tau)
    return x / scale, t / (2.0 * tau), alpha, scale


def cattaneo_step_bar(x, t, k, rho, c, tau, L, T_i, T_s, far_end="insulated", flux=True):
    """Dimensional Cattaneo bar [0, L] (L = inf: semi-infinite) after T(0, t) = T_s at t = 0.

    T = T_i + (T_s - T_i) theta(eta, beta), q = k (T_s - T_i)/sqrt(alpha tau) phi(eta, beta),
    beta = t/(2 tau), eta = x/(2 sqrt(alpha tau)), alpha = k/(rho c); wave speed
    c_T = sqrt(alpha/tau). Returns Field(T, q); q is NaN with flux=False (half the work).
    """
    eta, beta, alpha, scale = dimensionless(x, t, k, rho, c, tau)
    infinite = L is None or not np.isfinite(L)
    if infinite:
        theta = theta_bh(eta, beta)
    else:
        theta = theta_slab(eta, beta, L / scale, far_end)
    if not flux:
        phi = np.full_like(theta, np.nan)
    else:
        phi = phi_bh(eta, beta) if infinite else phi_slab(eta, beta, L / scale, far_end)
    dT = T_s - T_i
    return Field(T_i + dT * theta, k * dT / np.sqrt(alpha * tau) * phi)
