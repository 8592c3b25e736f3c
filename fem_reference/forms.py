"""Bilinear and linear forms of the mixed C/F heat problem (weak forms, docs/fem.md).

Primal mixed (T in P1/P2, q in discontinuous vector P0/P1):
    (rho c T', phi) - (q, grad phi) = (S, phi) + <g, phi>_Gamma_N - <h (T - T_inf), phi>_Gamma_R
    (q_C, p) + tau (q_C', p) = -(1 - F_T) k (grad T, p)
Dual mixed (q in RT0, T in P0):
    (q, r) - k (T, div r) = -k <T_D, r.n>_Gamma_D,   (rho c T', w) + (div q, w) = (S, w).
"""

from __future__ import annotations

from skfem import BilinearForm, LinearForm
from skfem.helpers import dot, grad


@BilinearForm
def mass(u, v, w):
    """(u, v): scalar L2 mass (also the Robin facet mass <u, v>)."""
    return u * v


@BilinearForm
def vector_mass(u, v, w):
    """(u, v) for vector fields."""
    return dot(u, v)


@BilinearForm
def laplace(u, v, w):
    """(grad u, grad v): the stiffness matrix."""
    return dot(grad(u), grad(v))


@BilinearForm
def gradient(u, p, w):
    """(grad u, p): scalar trial u (T space), vector test p (flux space)."""
    return dot(grad(u), p)


@BilinearForm
def divergence(q, v, w):
    """(div q, v): vector trial q (RT0), scalar test v (P0)."""
    return q.div * v


@BilinearForm
def normal_mass(u, v, w):
    """<u.n, v.n> on facets (dual Robin term)."""
    return dot(u, w.n) * dot(v, w.n)


@LinearForm
def weighted_load(v, w):
    """<g, v> with g given at the quadrature points (boundary flux, h T_inf)."""
    return w.g * v


@LinearForm
def normal_load(v, w):
    """<g, v.n>: g times a vector test function's normal component over facets."""
    return w.g * dot(v, w.n)
