"""Moving truncated Gaussian (thesis eq. (156)) on a Fourier plate: images and a time quadrature.

Plate of thickness d, source density q = P/(N pi r_s^2 d) g(x - p(t)) with the profile
g = exp(-r^2/r_s^2) for r < R = cut r_s and 0 beyond, N = 1 - exp(-cut^2) (cut = 1 is eq.
(156); P = q_max pi r_s^2 (1 - e^-1) d as the catalogue reads the power). The 2D heat kernel
of variance sigma^2/2 per axis, sigma^2 = 4 alpha (t - t'), times the Gaussian part of g is
one Gaussian (w = r_s^2 + sigma^2):

    exp(-|y|^2/r_s^2) exp(-|x - y|^2/sigma^2) = exp(-|x|^2/w) exp(-|y - x r_s^2/w|^2/s^2),
    s^2 = r_s^2 sigma^2/w,

so the integral over the disc |y| < R is pi s^2 Phi, Phi = P(|Y| < R) for Y ~ N(x r_s^2/w,
s^2/2): a non-central chi-square distribution with 2 degrees of freedom (1 - Marcum Q_1),

    Phi = F_chi2(2 R^2 w/(r_s^2 sigma^2); 2, 2 |x|^2 r_s^2/(w sigma^2)),

and, with dt' = sigma dsigma/(2 alpha),

    T - T0 = int_0^{sigma_max} P sigma/(2 pi k d N w) exp(-|x - p|^2/w) Phi dsigma,

the untruncated moving Gaussian (`verification.exact.moving`) times Phi/N. Near sigma = 0 the
kernel is narrower than the disc and Phi tends to the step 1{|x - p| < R}: the panels of
`moving._panels` (in ln w, split at path corners and switches) are integrated in sigma by
Gauss-Legendre, and every panel is cut geometrically (halving sigma) down to its lower end,
so the edge's erf-like transition, of width s ~ the point's distance to the edge, always
falls in a panel of its own size. An insulated rectangle [0, a] x [0, b] adds the mirror
images of the disc, sides held at T0 the odd images (sign (-1)^reflections).

A source centred in a disc of radius R_d with T = T0 on its rim (disc-source-*) has the
Fourier-Bessel series (Carslaw & Jaeger 7.9) on top of the closed-form steady state,

    T_s = Q r_s^2/(2k) [N ln(R_d/max(r, R)) + 1{r < R} (Ein(cut^2) - Ein(r^2/r_s^2))/2],
    T - T0 = T_s - sum_n b_n exp(-alpha j_n^2 tau/R_d^2) J0(j_n r/R_d),
    b_n = 2/(k j_n^2 J1(j_n)^2) int_0^R Q g(r) J0(j_n r/R_d) r dr,

(Q the peak density, Ein(z) = E1(z) + ln z + gamma, tau the time since switch-on; a
switch-off subtracts the same response delayed; modes to exp(-40), the projection by
64 x 16 Gauss-Legendre nodes on [0, R]).

Power: the images give the body the whole P, the part of a disc outside an insulated side
folded back in; a reading that gives the body only the part inside agrees while the disc is
inside (`verification.exact.references` wires only those times). Accuracy (tests): the defaults
change by ~1e-10 under a doubled order, quartered panels and a 10x lower floor; the two
derivations agree to 3e-12; cut = 4 equals the Gaussian up to its mass beyond 4 r_s (e^-16).
"""

from __future__ import annotations

import numpy as np
from scipy.special import chndtr, erfc, exp1, j0, j1, jn_zeros

from verification.exact.moving import _panels

EULER = 0.5772156649015329


def _sigma_nodes(t, alpha, r_s, breaks, speed, on, order, dl, travel, floor):
    """(sigma, weight) nodes of the time integral over the on-window, graded toward t' = t."""
    t_end, t_start = min(float(t), on[1]), max(0.0, on[0])
    if t_end <= t_start:
        return np.zeros(0), np.zeros(0)
    edges = _panels(float(t), alpha, r_s, [*breaks, t_start, t_end], speed, dl, travel)
    edges = np.unique(np.r_[t_start, edges[(edges > t_start) & (edges < t_end)], t_end])
    sig = np.sqrt(np.maximum(4.0 * alpha * (t - edges), 0.0))[::-1]  # increasing
    cuts = [sig[0]]
    for lo, hi in zip(sig[:-1], sig[1:], strict=True):
        inner, s = [], 0.5 * hi
        while s > max(lo, floor * r_s):
            inner.append(s)
            s *= 0.5
        cuts += inner[::-1] + [hi]
    cuts = np.array(cuts)
    xi, wi = np.polynomial.legendre.leggauss(order)
    half = 0.5 * np.diff(cuts)
    nodes = (0.5 * (cuts[1:] + cuts[:-1]))[:, None] + half[:, None] * xi
    return nodes.ravel(), (half[:, None] * wi).ravel()


def _disc_probability(x, nc):
    """P(chi'^2_2(nc) < x); beyond x = 1e9 (chndtr fails past ~1e11) the normal limit with
    the non-central chi-square's mean 2 + nc and variance 4 + 4 nc (error ~ nc^-1/2 < 3e-5
    there, in nodes of weight < 1e-8)."""
    big = x > 1e9
    exact = chndtr(np.minimum(x, 1e9), 2.0, np.where(big, 0.0, nc))
    return np.where(big, 0.5 * erfc((2.0 + nc - x) / np.sqrt(2.0 * (4.0 + 4.0 * nc))), exact)


def _image_types(centres, plate, cold, reach):
    """Per image of the rectangle: its centre at every node (NaN where out of reach) and its
    sign; the centres (M, 2) of the source at the M nodes, reach (M,)."""
    if plate is None:
        yield (centres[:, 0], centres[:, 1]), 1.0
        return
    per_axis = []
    for axis, length in enumerate(plate):
        m_max = int(np.ceil(np.max(reach) / (2.0 * length))) + 1
        kinds = []
        for m in range(-m_max, m_max + 1):
            for mirror in (1.0, -1.0):
                pos = mirror * centres[:, axis] + 2 * m * length
                gap = np.maximum(np.maximum(-pos, pos - length), 0.0)
                if np.any(gap < reach):
                    kinds.append((np.where(gap < reach, pos, np.nan),
                                  mirror if cold else 1.0))
        per_axis.append(kinds)
    for px, sx in per_axis[0]:
        for py, sy in per_axis[1]:
            yield (px, py), sx * sy


def truncated_gaussian(points, t, k, rho, c, d, power, r_s, path, on=(0.0, np.inf), T0=0.0,
                       plate=None, cold=False, cut=1.0, order=8, dl=1.0, travel=1.0,
                       floor=1e-4, tol=1e-13, chunk=2_000_000):
    """T(points, t) of a moving truncated Gaussian source on a Fourier plate.

    points (N, 2); path a `moving.PiecewiseLinearPath`; power P [W] (the whole source: the
    images fold the part outside an insulated plate back in) while on[0] <= t' <= on[1];
    plate None (infinite) or (a, b): rectangle [0, a] x [0, b], insulated sides, or held at
    T0 if `cold`; cut = truncation radius / r_s. Terms whose Gaussian bound is below `tol`
    are dropped; the grading stops at floor r_s (one last panel [0, floor r_s], weight
    ~floor^2 of the first, where Phi is nearly a step).
    """
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    alpha = k / (rho * c)
    R = cut * r_s
    norm = -np.expm1(-cut**2)
    T = np.full(pts.shape[0], float(T0))
    sig, wts = _sigma_nodes(t, alpha, r_s, path.times, path.max_speed, on, order, dl,
                            travel, floor)
    if sig.size == 0:
        return T
    w = r_s**2 + sig**2
    centres = path.position(t - sig**2 / (4.0 * alpha))
    coef = power / (2.0 * np.pi * k * d * norm) * sig / w * wts
    cut_ln = -np.log(tol)
    reach = np.sqrt(cut_ln * w) + R  # per node
    s2 = r_s**2 * sig**2 / w
    x_disc = 2.0 * R**2 / s2
    for (px, py), sign in _image_types(centres, plate, cold, reach):
        nodes = np.flatnonzero(np.isfinite(px) & np.isfinite(py))
        if nodes.size == 0:
            continue
        ci = np.c_[px[nodes], py[nodes]]
        wj, s2j, xj = w[nodes], s2[nodes], x_disc[nodes]
        step = max(1, chunk // nodes.size)
        for start in range(0, pts.shape[0], step):
            p = pts[start : start + step]
            rho2 = (p[:, :1] - ci[:, 0]) ** 2 + (p[:, 1:] - ci[:, 1]) ** 2  # (n, nodes)
            # bound: exp(-|x-p|^2/w) P(|Y - x_c| > |x_c| - R) = exp(-...) exp(-gap^2/s^2)
            gap = np.maximum(np.sqrt(rho2) * r_s**2 / wj - R, 0.0)
            live = np.nonzero(rho2 / wj + gap**2 / s2j < cut_ln)
            if live[0].size == 0:
                continue
            col = live[1]
            nc = 2.0 * rho2[live] * r_s**4 / (wj[col] ** 2 * s2j[col])
            vals = np.zeros_like(rho2)
            vals[live] = np.exp(-rho2[live] / wj[col]) * _disc_probability(xj[col], nc)
            T[start : start + step] += sign * (vals @ coef[nodes])
    return T


def _ein(z):
    """Ein(z) = int_0^z (1 - e^-u)/u du = E1(z) + ln z + gamma (series below z = 1e-3)."""
    z = np.asarray(z, dtype=float)
    small = z < 1e-3
    safe = np.where(small, 1.0, z)
    return np.where(small, z - z**2 / 4.0 + z**3 / 18.0, exp1(safe) + np.log(safe) + EULER)


def _step_response(r, tau, k, alpha, Q, r_s, R, R_d, norm, panels=64, order=16):
    """T - T0 of the source switched on at tau = 0 in the disc with T = T0 on its rim."""
    if tau <= 0.0:
        return np.zeros_like(r)
    u = (r / r_s) ** 2
    steady = Q * r_s**2 / (2.0 * k) * (norm * np.log(R_d / np.maximum(r, R))
                                      + np.where(r < R, 0.5 * (_ein(R**2 / r_s**2) - _ein(u)),
                                                 0.0))
    # modes until exp(-alpha j^2 tau/R_d^2) < 1e-17
    j_max = np.sqrt(40.0 * R_d**2 / (alpha * tau))
    n = int(j_max / np.pi) + 2
    jn = jn_zeros(0, n)
    xi, wi = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(0.0, R, panels + 1)
    half = 0.5 * np.diff(edges)
    rr = ((0.5 * (edges[1:] + edges[:-1]))[:, None] + half[:, None] * xi).ravel()
    ww = (half[:, None] * wi).ravel()
    proj = (ww * Q * np.exp(-(rr / r_s) ** 2) * rr) @ j0(np.outer(rr, jn) / R_d)
    b = 2.0 / (k * jn**2 * j1(jn) ** 2) * proj
    decay = b * np.exp(-alpha * jn**2 * tau / R_d**2)
    return steady - j0(np.outer(r, jn) / R_d) @ decay


def disc_centred(points, t, k, rho, c, d, power, r_s, R_d, on=(0.0, np.inf), T0=0.0,
                 centre=(0.0, 0.0), cut=1.0):
    """T(points, t) of a truncated Gaussian at the centre of a disc of radius R_d, T = T0 on
    the rim (Fourier-Bessel series on the closed-form steady state; see the module text)."""
    pts = np.atleast_2d(np.asarray(points, dtype=float))
    r = np.linalg.norm(pts - np.asarray(centre, dtype=float), axis=1)
    alpha = k / (rho * c)
    norm = -np.expm1(-cut**2)
    Q = power / (np.pi * r_s**2 * norm * d)
    args = (k, alpha, Q, r_s, cut * r_s, R_d, norm)
    T = _step_response(r, t - on[0], *args)
    if np.isfinite(on[1]) and t > on[1]:
        T = T - _step_response(r, t - on[1], *args)
    return T0 + T
