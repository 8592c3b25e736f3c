"""Manufactured solutions with T-dependent k, c (Fourier) and tau (C/F), forcing by sympy.

For a chosen T(x, t) and k(T), c(T) given as sympy text (x, y, z, t; T for the properties),

    S = rho c(T) dT/dt - div (k(T) grad T)

is derived symbolically here and lambdified: independent of `cfcore.properties`' parser
and of the discretisations under test (Roache 2002). The stored energy of the exact field
is int rho H(T) with H = int_{T_ref}^T c, also symbolic.
"""

from __future__ import annotations

import numpy as np
import sympy as sp

X = sp.symbols("x y z")
t, T = sp.symbols("t T")


class VariableMMS:
    """T(x, t), its rate and the forcing S(x, t) for k(T), c(T) (module docstring)."""

    def __init__(self, T_text: str, k_text: str, c_text: str, rho: float, dim: int):
        self.dim = dim
        xs = X[:dim]
        Te = sp.sympify(T_text, locals={"x": X[0], "y": X[1], "z": X[2], "t": t})
        k = sp.sympify(k_text, locals={"T": T}).subs(T, Te)
        c = sp.sympify(c_text, locals={"T": T}).subs(T, Te)
        S = rho * c * sp.diff(Te, t) - sum(sp.diff(k * sp.diff(Te, xi), xi) for xi in xs)
        self._T = sp.lambdify((*xs, t), Te, "numpy")
        self._rate = sp.lambdify((*xs, t), sp.diff(Te, t), "numpy")
        self._S = sp.lambdify((*xs, t), S, "numpy")

    def _call(self, f, points, time: float) -> np.ndarray:
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        args = [pts[:, i] for i in range(self.dim)]
        return np.broadcast_to(f(*args, float(time)), pts.shape[:1]).astype(float)

    def T(self, points, time: float) -> np.ndarray:
        """Exact temperature at points (N, d)."""
        return self._call(self._T, points, time)

    def rate(self, points, time: float) -> np.ndarray:
        """dT/dt at points."""
        return self._call(self._rate, points, time)

    def source(self, points, time: float) -> np.ndarray:
        """Volumetric forcing S at points [W/m^3]."""
        return self._call(self._S, points, time)


class VariableCFMMS(VariableMMS):
    """The C/F two-field version: T(x, t) with the quasi-static qC = -(1 - F_T) k(T) grad T,
    so with q = qF + qC = -k(T) grad T the energy-row forcing is `VariableMMS`'s S, and the
    Cattaneo row tau(T) qC_t + qC + (1 - F_T) k(T) grad T = S_q is forced by
    S_q = tau(T) d/dt qC (all symbolic; tau given as sympy text in T)."""

    def __init__(self, T_text: str, k_text: str, c_text: str, tau_text: str, F_T: float,
                 rho: float, dim: int):
        super().__init__(T_text, k_text, c_text, rho, dim)
        xs = X[:dim]
        Te = sp.sympify(T_text, locals={"x": X[0], "y": X[1], "z": X[2], "t": t})
        k = sp.sympify(k_text, locals={"T": T}).subs(T, Te)
        tau = sp.sympify(tau_text, locals={"T": T}).subs(T, Te)
        qC = [-(1 - sp.Rational(F_T)) * k * sp.diff(Te, xi) for xi in xs]
        self._qC = [sp.lambdify((*xs, t), q, "numpy") for q in qC]
        self._Sq = [sp.lambdify((*xs, t), tau * sp.diff(q, t), "numpy") for q in qC]

    def qC(self, points, time: float) -> np.ndarray:
        """The exact qC at points (N, d) -> (N, d)."""
        return np.stack([self._call(f, points, time) for f in self._qC], axis=-1)

    def source_q(self, points, time: float) -> np.ndarray:
        """The Cattaneo-row forcing S_q at points (N, d) -> (N, d)."""
        return np.stack([self._call(f, points, time) for f in self._Sq], axis=-1)
