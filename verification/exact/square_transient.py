"""C/F rectangle heated on its sides from T_i (square-case-a / square-case-b): double series.

Rectangle [0, a] x [0, b], T = T_b on every side (case A) or on three sides with the fourth
insulated (case B, thesis eq. (114)), T = T_i and qC = 0 at t = 0. With
u = (T - T_i)/(T_b - T_i) = 1 + sum_mn a_mn(t) sin(mu_m x) sin(nu_n y),

    mu_m = m pi/a (Dirichlet at both ends, odd m), or (m - 1/2) pi/a (one end insulated),
    a_mn(0) = -c_m c_n,  c = 4/(m pi) (odd m) or 2/((m - 1/2) pi),

and every mode obeys the 1D C/F modal equation with mu^2 -> lambda = mu_m^2 + nu_n^2
(verification.exact.cf_series.mode_response). The energy row gives the total flux

    q/(T_b - T_i) = rho c sum_mn a_mn'(t)/lambda grad(sin(mu_m x) sin(nu_n y)).

For Fourier (F_T = 1 or tau = 0) u = 1 - (1 - u_x)(1 - u_y) with 1D bar solutions.
"""

from __future__ import annotations

import numpy as np

from verification.exact._common import Field
from verification.exact.cf_series import mode_response

SIDES = (None, "left", "right", "bottom", "top")


def _axis_modes(length, n_modes, insulated_end):
    """Wavenumbers and coefficients of 1 = sum c_m sin(mu_m s) on [0, length]."""
    m = np.arange(1, n_modes + 1, dtype=float)
    if insulated_end:
        mu = (m - 0.5) * np.pi / length
        return mu, 2.0 / ((m - 0.5) * np.pi)
    m = m[::2]  # odd m only
    return m * np.pi / length, 4.0 / (m * np.pi)


def square_step(
    points,
    t,
    k,
    rho,
    c,
    tau,
    F_T,
    size=(1.0, 1.0),
    T_i=0.0,
    T_b=1.0,
    insulated=None,
    n_modes=200,
):
    """Field(T, q) at points (N, 2) of the C/F rectangle heated on its sides at t = 0.

    insulated: None (case A) or the insulated side 'left', 'right', 'bottom', 'top' (case B).
    n_modes per axis (odd ones only along Dirichlet-Dirichlet axes).
    """
    if insulated not in SIDES:
        raise ValueError(f"insulated must be one of {SIDES}, got {insulated!r}")
    p = np.atleast_2d(np.asarray(points, dtype=float))
    a, b = (float(s) for s in size)
    x, y = p[:, 0].copy(), p[:, 1].copy()
    sx = sy = 1.0
    # put the insulated side at x = a or y = b (mirror the coordinate, flip the flux)
    if insulated == "left":
        x, sx = a - x, -1.0
    if insulated == "bottom":
        y, sy = b - y, -1.0
    mu, cx = _axis_modes(a, n_modes, insulated in ("left", "right"))
    nu, cy = _axis_modes(b, n_modes, insulated in ("bottom", "top"))
    lam = (mu[:, None] ** 2 + nu[None, :] ** 2).ravel()
    amp, damp = mode_response(lam, float(t), k / (rho * c), tau, F_T, -np.outer(cx, cy).ravel())
    amp, damp = amp.reshape(mu.size, nu.size), damp.reshape(mu.size, nu.size)
    sin_x, cos_x = np.sin(np.outer(x, mu)), np.cos(np.outer(x, mu))
    sin_y, cos_y = np.sin(np.outer(y, nu)), np.cos(np.outer(y, nu))
    # sum_mn A_pm B_mn C_pn as a BLAS product and a row sum (einsum: ~40 ms per call)
    u = 1.0 + np.sum((sin_x @ amp) * sin_y, axis=1)
    g = damp / lam.reshape(amp.shape)
    qx = rho * c * np.sum(((cos_x * mu) @ g) * sin_y, axis=1)
    qy = rho * c * np.sum((sin_x @ g) * (cos_y * nu), axis=1)
    dT = T_b - T_i
    return Field(T_i + dT * u, dT * np.stack([sx * qx, sy * qy], axis=-1))
