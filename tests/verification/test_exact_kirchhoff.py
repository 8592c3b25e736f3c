"""The Kirchhoff and k(T), c(T) manufactured references, checked by finite differences."""

from __future__ import annotations

import numpy as np

from verification.exact.kirchhoff import kirchhoff_exp, kirchhoff_exp_flux
from verification.exact.mms_variable import VariableMMS

P = {"k0": 1.5, "b": 0.3, "S": 4.0, "L": 2.0, "T0": 0.5, "TL": 1.0}


def test_kirchhoff_solves_the_equation_and_boundary_values():
    x = np.linspace(0.1, 1.9, 19)
    h = 1e-4

    def flux(s):  # -k(T) T' by central differences of T
        T = kirchhoff_exp(s, **P)
        dT = (kirchhoff_exp(s + h, **P) - kirchhoff_exp(s - h, **P)) / (2 * h)
        return -P["k0"] * np.exp(P["b"] * T) * dT

    residual = (flux(x + h) - flux(x - h)) / (2 * h) - P["S"]  # d q / dx = S
    assert np.abs(residual).max() < 1e-5, np.abs(residual).max()
    assert np.allclose(flux(x), kirchhoff_exp_flux(x, **P), rtol=1e-7)
    ends = kirchhoff_exp(np.array([0.0, P["L"]]), **P)
    assert np.allclose(ends, [P["T0"], P["TL"]], atol=1e-14), ends


def test_manufactured_forcing_by_finite_differences():
    m = VariableMMS("1 + (1 + t)*(cos(pi*x)*sin(pi*y) + x**2*y)/2", "1 + 0.5*T**2",
                    "1 + 0.2*T", 2.0, 2)
    pts = np.array([[0.3, 0.4], [0.7, 0.2], [0.5, 0.9]])
    t, h = 0.05, 1e-3

    def k(T):
        return 1.0 + 0.5 * T**2

    def div_flux(p):
        out = 0.0
        for a in range(2):
            e = np.zeros(2)
            e[a] = h
            for sgn in (1.0, -1.0):  # k at the half points times the difference quotient
                mid = p + 0.5 * sgn * e
                kT = k(m.T(mid, t))
                out = out + kT * (m.T(p + sgn * e, t) - m.T(p, t)) / h**2
        return out

    T = m.T(pts, t)
    S_fd = 2.0 * (1.0 + 0.2 * T) * m.rate(pts, t) - div_flux(pts)
    assert np.allclose(m.source(pts, t), S_fd, rtol=1e-5, atol=1e-6), (m.source(pts, t), S_fd)
