"""Fourier slab of several layers, ends held at T_0 and T_L, by eigenfunction expansion.

Layers j on [x_j, x_{j+1}] with k_j, rho c_j (docs/references.md#layered-slab; Carslaw &
Jaeger 1959 sec. 3.8; Mikhailov & Ozisik 1984 ch. 8). With T continuous and k dT/dx
continuous at each interface, T(0) = T_0, T(L) = T_L and T = T_i at t = 0:

    T(x, t) = T_s(x) + sum_n c_n exp(-lambda_n t) X_n(x),
    c_n = int rho c (T_i - T_s) X_n dx / int rho c X_n^2 dx,

T_s the steady piecewise-linear profile (equal flux through the layers in series). X_n
solves (k X')' + lambda rho c X = 0, X(0) = X(L) = 0, built by propagating (X, k X') across
the layers from (0, 1) at x = 0, beta_j = sqrt(lambda rho c_j / k_j):

    X = X_j cos(beta_j s) + F_j sin(beta_j s) / (k_j beta_j),   F = k X' (s = x - x_j),

so the transcendental equation is X(L; lambda) = 0, an entire function of lambda (no poles):
its sign changes on a scan in omega = sqrt(lambda) are bracketed and refined by brentq. The
scan is checked by Sturm's oscillation theorem: the number of eigenvalues below lambda equals
the number of zeros of X(x; lambda) in (0, L); a mismatch refines the scan.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def _propagate(x, omega, edges, k, rc):
    """(X, k X') at points x of the solution started with (0, 1) at x = 0, lambda = omega^2."""
    x = np.asarray(x, dtype=float)
    X, F = np.zeros_like(x), np.zeros_like(x)
    Xj, Fj = 0.0, 1.0
    for j in range(len(k)):
        beta = omega * np.sqrt(rc[j] / k[j])
        a, b = edges[j], edges[j + 1]
        inside = (x >= a) & (x <= b) if j == 0 else (x > a) & (x <= b)
        for pts, out in ((x[inside] - a, inside), (np.array([b - a]), None)):
            c, s = np.cos(beta * pts), np.sin(beta * pts)
            sinc = pts * np.sinc(beta * pts / np.pi)  # sin(beta s) / beta, finite at 0
            Xs = Xj * c + Fj * sinc / k[j]
            Fs = -Xj * k[j] * beta * s + Fj * c
            if out is not None:
                X[out], F[out] = Xs, Fs
            else:
                Xj, Fj = float(Xs[0]), float(Fs[0])
    return X, F


class LayeredSlab:
    """The series of the module docstring: eigenvalues up to lambda_max, coefficients, T."""

    def __init__(self, edges, k, rc, T_i, T_0, T_L, lambda_max):
        """Layers between `edges` with k, rho c; modes with lambda <= lambda_max."""
        self.edges = np.asarray(edges, dtype=float)
        self.k, self.rc = np.asarray(k, dtype=float), np.asarray(rc, dtype=float)
        if len(self.edges) != len(self.k) + 1 or np.any(np.diff(self.edges) <= 0.0):
            raise ValueError("edges must be increasing, one more than the layers")
        self.T_i, self.T_0, self.T_L = float(T_i), float(T_0), float(T_L)
        self.lambda_max = float(lambda_max)
        self.omegas = self._eigen(np.sqrt(lambda_max))
        self.lambdas = self.omegas**2
        self.coefficients = self._coefficients()

    @property
    def flux(self) -> float:
        """Steady flux (T_0 - T_L) / sum l_j / k_j through the layers."""
        return (self.T_0 - self.T_L) / float(np.sum(np.diff(self.edges) / self.k))

    def steady(self, x) -> np.ndarray:
        """T_s(x): linear in each layer, slope -flux / k_j."""
        x = np.asarray(x, dtype=float)
        T_edges = self.T_0 - self.flux * np.r_[0.0, np.cumsum(np.diff(self.edges) / self.k)]
        return np.interp(x, self.edges, T_edges)

    def _f(self, omega: float) -> float:
        return float(_propagate(np.array([self.edges[-1]]), omega, self.edges, self.k,
                                self.rc)[0][0])

    def zeros_below(self, omega: float) -> int:
        """Zeros of X(x; omega^2) in (0, L): the count of eigenvalues below omega^2 (Sturm)."""
        optical = float(np.sum(np.diff(self.edges) * np.sqrt(self.rc / self.k)))
        n = int(64 * (omega * optical / np.pi + 2))
        x = np.linspace(self.edges[0], self.edges[-1], n)[1:-1]
        X = _propagate(x, omega, self.edges, self.k, self.rc)[0]
        return int(np.sum(np.signbit(X[1:]) != np.signbit(X[:-1])))

    def _eigen(self, omega_max: float, per_mode: int = 16) -> np.ndarray:
        optical = float(np.sum(np.diff(self.edges) * np.sqrt(self.rc / self.k)))
        for _ in range(6):
            grid = np.linspace(1e-9, omega_max, int(per_mode * (omega_max * optical / np.pi
                                                                 + 2)))
            f = np.array([self._f(w) for w in grid])
            brackets = np.flatnonzero(np.signbit(f[1:]) != np.signbit(f[:-1]))
            roots = np.array([brentq(self._f, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)
                              for i in brackets])
            if roots.size == self.zeros_below(omega_max):
                return roots
            per_mode *= 4
        raise RuntimeError("layered slab: the eigenvalue scan misses roots after refinement")

    def modes(self, x) -> np.ndarray:
        """(n_modes, len(x)) eigenfunctions X_n at x."""
        return np.array([_propagate(np.asarray(x, float), w, self.edges, self.k, self.rc)[0]
                         for w in self.omegas])

    def _coefficients(self, order: int = 64) -> np.ndarray:
        xi, wi = np.polynomial.legendre.leggauss(order)
        num = np.zeros(self.omegas.size)
        den = np.zeros(self.omegas.size)
        panels = max(4, int(self.omegas.size // 4))
        for j in range(len(self.k)):
            cuts = np.linspace(self.edges[j], self.edges[j + 1], panels + 1)
            half = 0.5 * np.diff(cuts)
            x = ((cuts[:-1] + half)[:, None] + half[:, None] * xi).ravel()
            w = (half[:, None] * wi).ravel() * self.rc[j]
            X = self.modes(x)
            num += X @ (w * (self.T_i - self.steady(x)))
            den += (X**2) @ w
        return num / den

    def __call__(self, x, t: float) -> np.ndarray:
        """T(x, t) for t > 0 (modes with lambda_n t > 40 are below 4e-18 and dropped)."""
        x = np.asarray(x, dtype=float)
        return self.history(x.ravel(), [t])[0].reshape(x.shape)

    def history(self, x, times) -> np.ndarray:
        """(len(times), len(x)) of T: the modes evaluated once at x for every time."""
        times = np.asarray(times, dtype=float)
        if times.size and times.min() * self.lambda_max < 40.0 * (1.0 - 1e-12):
            raise ValueError(f"t = {times.min():g} needs modes beyond lambda_max = "
                             f"{self.lambda_max:g}")
        x = np.asarray(x, dtype=float).ravel()
        amp = self.coefficients[None, :] * np.exp(-np.outer(times, self.lambdas))
        return self.steady(x)[None, :] + amp @ self.modes(x)


def two_layer_slab(x, t, a, L, k, rc, T_i, T_0, T_L, t_min=None) -> np.ndarray:
    """T(x, t) of two layers [0, a], [a, L] (k = (k1, k2), rc = (rho c1, rho c2))."""
    slab = LayeredSlab((0.0, a, L), k, rc, T_i, T_0, T_L, 40.0 / (t_min or t))
    return slab(x, t)
