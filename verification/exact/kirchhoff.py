"""Steady 1D conduction with k(T) by the Kirchhoff transform (docs/references.md#kirchhoff-bar).

-(k(T) T')' = S on [0, L], T(0) = T0, T(L) = TL. With Phi(T) = int_0^T k(s) ds the
equation is linear, -Phi'' = S, so

    Phi(x) = Phi(T0) + (Phi(TL) - Phi(T0)) x / L + S x (L - x) / 2,   T = Phi^-1(Phi(x)).

For k(T) = k0 exp(b T): Phi = k0 (exp(b T) - 1) / b, Phi^-1(y) = ln(1 + b y / k0) / b.
(A k linear in T is avoided on purpose: the arithmetic edge mean of k is then exactly the
mean of k over [T_i, T_j], and the pairwise scheme is exact at the nodes, measuring nothing.)
"""

from __future__ import annotations

import numpy as np


def kirchhoff_exp(x, k0: float, b: float, S: float, L: float, T0: float, TL: float):
    """T(x) for k = k0 exp(b T), uniform generation S, T(0) = T0, T(L) = TL."""
    x = np.asarray(x, dtype=float)

    def phi(T):
        return k0 * np.expm1(b * T) / b

    y = phi(T0) + (phi(TL) - phi(T0)) * x / L + 0.5 * S * x * (L - x)
    return np.log1p(b * y / k0) / b


def kirchhoff_exp_flux(x, k0: float, b: float, S: float, L: float, T0: float, TL: float):
    """q = -k T' = -Phi'(x) = -(Phi(TL) - Phi(T0)) / L - S (L - 2 x) / 2."""
    x = np.asarray(x, dtype=float)

    def phi(T):
        return k0 * np.expm1(b * T) / b

    return -(phi(TL) - phi(T0)) / L - 0.5 * S * (L - 2.0 * x)
