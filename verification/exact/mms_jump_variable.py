"""Manufactured solution with a material jump at x = a and T-dependent k_m(T), c_m(T).

Side m (0: x < a, 1: x > a) has k_m(T), c_m(T) (sympy text in T) and rho_m. With
G(y, t) = (1 + t) g(y), g = 1 + y^2 (1D: g = 1), and T_a = T_0 + G the interface value,

    T_m = T_0 + G cos(2 pi (x - a)) + (x - a) G / k_m(T_a),

T is continuous at x = a (T_m = T_a on both sides) and so is the normal flux:
k_m(T_a) dT_m/dx = G on both sides, since d/dx cos vanishes there (the tangential flux
jumps, as it must). The forcing of each side,

    S_m = rho_m c_m(T_m) dT_m/dt - div (k_m(T_m) grad T_m),

is derived symbolically and lambdified (Roache 2002): independent of `cfcore.properties`'
parser and of the discretisations under test. T depends on t through G and k_m(T_a), so a
run measures space and time error together (GS4 at a small dt keeps the time part below).
"""

from __future__ import annotations

import numpy as np
import sympy as sp

X = sp.symbols("x y")
t, T = sp.symbols("t T")


class JumpVariableMMS:
    """T_m(x, t), dT_m/dt and S_m(x, t) of the two sides (module docstring)."""

    def __init__(self, a: float, dim: int, sides, T0: float = 3.0):
        """sides: ((k_text, c_text, rho) for x < a, the same for x > a)."""
        self.a, self.dim = a, dim
        x, y = X
        G = (1 + t) * ((1 + y**2) if dim == 2 else 1)
        T_a = T0 + G
        xs = X[:dim]
        self._T, self._rate, self._S = [], [], []
        for k_text, c_text, rho in sides:
            k_of = sp.sympify(k_text, locals={"T": T})
            Tm = T0 + G * sp.cos(2 * sp.pi * (x - a)) + (x - a) * G / k_of.subs(T, T_a)
            k, c = k_of.subs(T, Tm), sp.sympify(c_text, locals={"T": T}).subs(T, Tm)
            S = rho * c * sp.diff(Tm, t) - sum(sp.diff(k * sp.diff(Tm, xi), xi) for xi in xs)
            self._T.append(sp.lambdify((*xs, t), Tm, "numpy"))
            self._rate.append(sp.lambdify((*xs, t), sp.diff(Tm, t), "numpy"))
            self._S.append(sp.lambdify((*xs, t), S, "numpy"))

    def side(self, points) -> np.ndarray:
        """0 for x <= a, 1 beyond (T and the flux agree at x = a)."""
        return (np.atleast_2d(points)[:, 0] > self.a).astype(int)

    def _call(self, fs, points, time: float, m=None) -> np.ndarray:
        pts = np.atleast_2d(np.asarray(points, dtype=float))
        args = [pts[:, i] for i in range(self.dim)]
        vals = [np.broadcast_to(f(*args, float(time)), pts.shape[:1]).astype(float)
                for f in fs]
        if m is not None:
            return vals[m]
        return np.where(self.side(pts) == 1, vals[1], vals[0])

    def T(self, points, time: float) -> np.ndarray:
        """Exact temperature at points (N, d), each on its own side."""
        return self._call(self._T, points, time)

    def rate(self, points, time: float) -> np.ndarray:
        """dT/dt at points, each on its own side."""
        return self._call(self._rate, points, time)

    def source(self, points, time: float, m: int) -> np.ndarray:
        """S_m at points (side m's formula wherever the points are)."""
        return self._call(self._S, points, time, m)
