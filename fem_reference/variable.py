"""FEM P1 with T-dependent k, c and radiating sides (`cfcore.nonlinear.NonlinearSystem`).

With T_h = sum_j T_j phi_j and the properties evaluated at the quadrature points of T_h:

    K(T)_ij = d int k(T_h) grad phi_i . grad phi_j,   C(T)_ij = d int rho c(T_h) phi_i phi_j
    r_i(T) = a_i eps sigma (T_i^4 - T_inf^4),   a_i = d int_side phi_i ds (lumped facets)

(d the plate thickness in 2D). Stored energy: d int rho H(T_h) (enthalpy form, the same
quadrature). 1^T K(T) = 0 since the phi_i sum to one, so conduction keeps energy exactly.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, FacetBasis, Functional
from skfem.helpers import dot, grad

from cfcore.nonlinear import SIGMA, NonlinearSystem, Radiation
from cfcore.properties import Property, VariableMaterial
from cfcore.scene import Scene, SceneError
from cfcore.system import Operators
from fem_reference.boundaries import of_kind, side_conditions


@BilinearForm
def _weighted_stiffness(u, v, w):
    return w.coef * dot(grad(u), grad(v))


@BilinearForm
def _weighted_mass(u, v, w):
    return w.coef * u * v


@Functional
def _integral(w):
    return w.value


def radiation_on_facets(scene: Scene, mesh, basis, scale: float, fixed) -> Radiation | None:
    """Lumped radiation weights on the facets of every kind 'radiation' side."""
    nodes, weights, T_inf = [], [], []
    for s in of_kind(side_conditions(scene, mesh), "radiation"):
        fb = FacetBasis(mesh, basis.elem, facets=s.facets)
        a = scale * np.asarray(_weighted_mass.assemble(fb, coef=1.0).sum(axis=1)).ravel()
        on = np.flatnonzero(a > 0.0)
        nodes.append(on)
        weights.append(a[on] * s.condition.emissivity * SIGMA)
        T_inf.append(np.full(on.size, float(s.condition.T_inf)))
    if not nodes:
        return None
    return Radiation(np.concatenate(nodes), np.concatenate(weights),
                     np.concatenate(T_inf)).without(fixed)


def variable_system(scene: Scene, ops: Operators, basis, scale: float, element: str,
                    radiation: Radiation | None) -> NonlinearSystem:
    """The nonlinear system of the primal P1 discretisation (`ops` from `primal_operators`)."""
    if element != "P1":
        raise SceneError(f"T-dependent properties and radiation: FEM element P1 only, got "
                         f"{element!r}")
    mat = scene.material
    var = isinstance(mat, VariableMaterial)
    k_p = mat.conductivity() if var else Property(constant=mat.k)
    c_p = mat.capacity() if var else Property(constant=mat.c)
    T_ref = mat.T_ref if var else scene.initial.T
    robin = ops.robin

    def at_points(T: np.ndarray) -> np.ndarray:
        return np.asarray(basis.interpolate(T))

    def stiffness(T: np.ndarray) -> sp.csr_matrix:
        K = scale * _weighted_stiffness.assemble(basis, coef=k_p(at_points(T)))
        return sp.csr_matrix(K if robin is None else K + robin)

    def mass(T: np.ndarray) -> sp.csr_matrix:
        return sp.csr_matrix(scale * mat.rho * _weighted_mass.assemble(
            basis, coef=c_p(at_points(T))))

    zero = np.zeros(basis.N)
    fixed_K = stiffness(zero) if k_p.is_constant else None
    fixed_C = mass(zero) if c_p.is_constant else None
    mean = abs(sp.csr_matrix(ops.grad)).sign()
    mean = sp.diags(1.0 / np.maximum(np.asarray(mean.sum(axis=1)).ravel(), 1.0)) @ mean

    def enthalpy(T: np.ndarray) -> float:
        H = c_p.integral(T_ref, at_points(T))
        return float(scale * mat.rho * _integral.assemble(basis, value=H))

    def flux(T: np.ndarray) -> np.ndarray:  # output only: k at the element's mean nodal k
        return -(mean @ k_p(T)) * (ops.grad @ T)

    return NonlinearSystem(
        n_T=basis.N, capacity=lambda T: fixed_C if fixed_C is not None else mass(T),
        conduction=lambda T: fixed_K if fixed_K is not None else stiffness(T),
        load=ops.load_T, constraint=ops.constraint_T, enthalpy=enthalpy, material=mat,
        radiation=radiation, flux=flux, operators=ops,
        notes=("nonlinear GS4 step (cfcore.newton): k(T), c(T) at the quadrature points",))
