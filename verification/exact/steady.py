"""Steady 1D conduction with uniform generation between two fixed temperatures.

k T'' + qdot = 0 on [0, L], T(0) = T0, T(L) = TL (thesis ch. 6,
docs/references.md#steady-generation):

    T = -qdot x^2/(2k) + A x + T0,   A = (qdot L^2/(2k) - T0 + TL)/L,   q = -k T' = qdot x - k A.
"""

from __future__ import annotations

import numpy as np


def steady_generation(x, k, qdot, L, T0, TL):
    """T(x) = -qdot x^2/(2k) + A x + T0 with A = (qdot L^2/(2k) - T0 + TL)/L."""
    x = np.asarray(x, dtype=float)
    A = (qdot * L**2 / (2.0 * k) - T0 + TL) / L
    return -qdot * x**2 / (2.0 * k) + A * x + T0


def steady_generation_flux(x, k, qdot, L, T0, TL):
    """q(x) = -k T'(x) = qdot x - k A."""
    x = np.asarray(x, dtype=float)
    A = (qdot * L**2 / (2.0 * k) - T0 + TL) / L
    return qdot * x - k * A
