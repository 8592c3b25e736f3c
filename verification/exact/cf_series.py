"""C/F (Fourier-Cattaneo-Jeffreys) slab after a wall-temperature step, any F_T: sine series.

Slab [0, L], T(0, t) = T_s, far end insulated (mu_n = (n - 1/2) pi/L) or cold (T = T_i,
mu_n = n pi/L), T = T_i and qC = 0 at t = 0. With u = (T - T_i)/(T_s - T_i) = u_s(x) + w,
u_s = 1 (insulated) or 1 - x/L (cold), w = sum_n a_n(t) sin(mu_n x) and
(docs/references.md#cf-series)

    tau a'' + (1 + alpha tau F_T mu^2) a' + alpha mu^2 a = 0,
    a(0) = b_n = -2/(mu_n L),   a'(0) = -alpha F_T mu^2 a(0)   (qC = 0 at t = 0),

the single-field C/F equation tau T_tt + T_t = alpha T_xx + alpha tau F_T T_xxt per mode.
The total flux follows from the energy row rho c u_t = -q_x:

    q/(T_s - T_i) = q_s(t) + rho c sum_n a_n'(t) cos(mu_n x)/mu_n,
    q_s = 0 (insulated),  q_s = k/L [F_T + (1 - F_T)(1 - e^{-t/tau})] (cold).

F_T = 0 leaves a travelling jump (series converge like 1/n: Gibbs, ~9% overshoot of the
jump; compare off a band around the front); F_T = 1 is Fourier for any tau.
"""

from __future__ import annotations

import numpy as np

from verification.exact._common import Field, broadcast

FAR_ENDS = ("insulated", "cold")


def mode_response(mu2, t, alpha, tau, F_T, a0):
    """a(t), a'(t) of tau a'' + (1 + alpha tau F_T mu2) a' + alpha mu2 a = 0.

    a(0) = a0, a'(0) = -alpha F_T mu2 a0. Roots r1 (slow), r2 (fast) of the characteristic
    polynomial are formed without cancellation (r1 = 2 alpha mu2/(-b - sqrt D)); near critical
    damping (|delta t| < 1e-3, delta = sqrt(D)/(2 tau)) the cosh/sinh series is used.
    """
    mu2 = np.asarray(mu2, dtype=float)
    a0 = np.asarray(a0, dtype=float)
    if tau == 0.0:
        a = a0 * np.exp(-alpha * mu2 * t)
        return a, -alpha * mu2 * a
    p = alpha * tau * F_T * mu2  # b = 1 + p
    b = 1.0 + p
    D = (b * b - 4.0 * tau * alpha * mu2).astype(complex)
    sD = np.sqrt(D)
    r2 = (-b - sD) / (2.0 * tau)
    r1 = 2.0 * alpha * mu2 / (-b - sD)
    delta = sD / (2.0 * tau)
    # X = a'(0)/a0 - r2 = (1 - p + sqrt D)/(2 tau); rationalised when p > 1
    big = p > 1.0
    den = np.where(big, sD + p - 1.0, 1.0)
    X = np.where(
        big,
        (4.0 * tau * alpha * mu2 * (F_T - 1.0) / den) / (2.0 * tau),
        (1.0 - p + sD) / (2.0 * tau),
    )
    near = np.abs(delta * t) < 1e-3
    A = a0 * X / np.where(near, 1.0, 2.0 * delta)
    e1, e2 = np.exp(r1 * t), np.exp(r2 * t)
    a = A * e1 + (a0 - A) * e2
    da = A * r1 * e1 + (a0 - A) * r2 * e2
    if np.any(near):
        # e^{mt}[a0 cosh(dt) + (a0' - m a0) sinh(dt)/d], a0' - m a0 = a0 (1 - p)/(2 tau)
        m = -b / (2.0 * tau)
        dt2 = (delta * t) ** 2
        C = 1.0 + dt2 / 2.0
        S = t * (1.0 + dt2 / 6.0)
        em = np.exp(m * t)
        g = a0 * (1.0 - p) / (2.0 * tau)
        a_near = em * (a0 * C + g * S)
        da_near = m * a_near + em * (a0 * delta**2 * S + g * C)
        a = np.where(near, a_near, a)
        da = np.where(near, da_near, da)
    return a.real, da.real


def wavenumbers(L, n_modes, far_end):
    """mu_n = (n - 1/2) pi/L (insulated far end) or n pi/L (cold), n = 1..n_modes."""
    n = np.arange(1, n_modes + 1, dtype=float)
    if far_end == "insulated":
        return (n - 0.5) * np.pi / L
    if far_end == "cold":
        return n * np.pi / L
    raise ValueError(f"far_end must be one of {FAR_ENDS}, got {far_end!r}")


def cf_slab_step(
    x, t, k, rho, c, tau, F_T, L, T_i, T_s, far_end="insulated", n_modes=20000, chunk=512
):
    """C/F slab [0, L] after T(0, t) = T_s at t = 0, any F_T in [0, 1]: Field(T, q) by series.

    `n_modes` sine modes (truncation error ~ 1/n_modes near a jump, i.e. the F_T = 0 front).
    """
    x, t = broadcast(x, t)
    shape = x.shape
    x, t = x.ravel(), t.ravel()
    alpha = k / (rho * c)
    mu = wavenumbers(L, n_modes, far_end)
    b = -2.0 / (mu * L)
    u = np.empty_like(x)
    dq = np.empty_like(x)
    for tv in np.unique(t):
        sel = np.flatnonzero(t == tv)
        a, da = mode_response(mu**2, tv, alpha, tau, F_T, b)
        for start in range(0, sel.size, chunk):
            idx = sel[start : start + chunk]
            arg = np.outer(x[idx], mu)
            u[idx] = np.sin(arg) @ a
            dq[idx] = np.cos(arg) @ (da / mu)
    if far_end == "insulated":
        u_s = np.ones_like(x)
        q_s = np.zeros_like(x)
    else:
        u_s = 1.0 - x / L
        relax = 1.0 if tau == 0.0 else 1.0 - np.exp(-t / tau)
        q_s = k / L * (F_T + (1.0 - F_T) * relax)
    dT = T_s - T_i
    T = T_i + dT * (u_s + u)
    q = dT * (q_s + rho * c * dq)
    return Field(T.reshape(shape), q.reshape(shape))


def cf_slab_history(x, times, k, rho, c, tau, F_T, L, T_i, T_s, far_end="insulated",
                    n_modes=20000, chunk=256):
    """T (len(times), len(x)) of `cf_slab_step` at many times: the mode shapes sin(mu x) are
    formed once per chunk of points and applied to every time's amplitudes (a matrix
    product instead of one trigonometric table per time)."""
    x = np.asarray(x, dtype=float).ravel()
    times = np.asarray(times, dtype=float).ravel()
    alpha = k / (rho * c)
    mu = wavenumbers(L, n_modes, far_end)
    b = -2.0 / (mu * L)
    u = np.empty((len(times), len(x)))
    for t0 in range(0, len(times), chunk):
        a, _ = mode_response(mu**2, times[t0 : t0 + chunk, None], alpha, tau, F_T, b)
        for x0 in range(0, len(x), chunk):
            u[t0 : t0 + chunk, x0 : x0 + chunk] = a @ np.sin(np.outer(mu, x[x0 : x0 + chunk]))
    u_s = np.ones_like(x) if far_end == "insulated" else 1.0 - x / L
    return T_i + (T_s - T_i) * (u_s[None, :] + u)
