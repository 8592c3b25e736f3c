"""FEM P1 with several materials whose k and c depend on T (Fourier; `fem_reference.regions`,
`fem_reference.variable`, `cfcore.nonlinear.NonlinearSystem`).

Each element K takes the material m(K) of `fem_reference.regions.element_index`; its
properties are evaluated at the quadrature points of T_h:

    K(T)_ij = d sum_K int_K k_m(K)(T_h) grad phi_i . grad phi_j
    C(T)_ij = d sum_K int_K rho_m(K) c_m(K)(T_h) phi_i phi_j
    E(T)    = d sum_K int_K rho_m(K) H_m(K)(T_h),   H_m = int_{T_ref}^T c_m

so T and the normal flux are continuous across interfaces along element faces as in the
constant case. 1^T K(T) = 0, so conduction keeps energy exactly; radiation as in
`fem_reference.variable`.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore.nonlinear import NonlinearSystem, Radiation
from cfcore.properties import VariableMaterial
from cfcore.regions import RegionMap
from cfcore.scene import Scene, SceneError
from cfcore.system import Operators
from fem_reference.regions import element_index
from fem_reference.variable import _integral, _weighted_mass, _weighted_stiffness


def region_variable_system(scene: Scene, ops: Operators, basis, basis_q, scale: float,
                           radiation: Radiation | None) -> NonlinearSystem:
    """The nonlinear system of the primal P1 discretisation with per-element materials."""
    rmap = RegionMap(scene.material, scene.regions)
    if any(m.has_cattaneo_flux for m in rmap.materials):
        raise SceneError("regions with T-dependent properties or radiation: Fourier materials "
                         "only (tau = 0 or F_T = 1 in every region)")
    idx = element_index(scene, basis.mesh)
    k, c = rmap.property_of("k"), rmap.property_of("c")
    rho = np.array([m.rho for m in rmap.materials])
    groups = [(m, np.flatnonzero(idx == m)) for m in range(len(k)) if np.any(idx == m)]
    base = scene.material
    T_ref = base.T_ref if isinstance(base, VariableMaterial) else scene.initial.T
    robin = ops.robin

    def per_element(props, T: np.ndarray, weight=None) -> np.ndarray:
        """p_m(K)(T_h) (times weight_m) at the quadrature points (n_elements, n_qp)."""
        T_qp = np.asarray(basis.interpolate(T))
        out = np.zeros_like(T_qp)
        for m, on in groups:
            out[on] = props[m](T_qp[on]) * (1.0 if weight is None else weight[m])
        return out

    def conduction(T: np.ndarray) -> sp.csr_matrix:
        K = scale * _weighted_stiffness.assemble(basis, coef=per_element(k, T))
        return sp.csr_matrix(K if robin is None else K + robin)

    def capacity(T: np.ndarray) -> sp.csr_matrix:
        return sp.csr_matrix(scale * _weighted_mass.assemble(basis,
                                                             coef=per_element(c, T, rho)))

    def enthalpy(T: np.ndarray) -> float:
        T_qp = np.asarray(basis.interpolate(T))
        H = np.zeros_like(T_qp)
        for m, on in groups:
            H[on] = rho[m] * c[m].integral(T_ref, T_qp[on])
        return float(scale * _integral.assemble(basis, value=H))

    mean = abs(sp.csr_matrix(ops.grad)).sign()
    mean = sp.diags(1.0 / np.maximum(np.asarray(mean.sum(axis=1)).ravel(), 1.0)) @ mean
    owner = np.zeros(basis_q.N, dtype=np.int64)  # the element of each flux dof
    owner[basis_q.element_dofs] = np.broadcast_to(np.arange(len(idx)),
                                                  basis_q.element_dofs.shape)
    flux_owner = idx[owner]

    def flux(T: np.ndarray) -> np.ndarray:  # output only: the element's mean nodal k
        k_dof = np.zeros(len(flux_owner))
        for m, _ in groups:
            on = flux_owner == m
            k_dof[on] = (mean @ k[m](T))[on]
        return -k_dof * (ops.grad @ T)

    return NonlinearSystem(
        n_T=basis.N, capacity=capacity, conduction=conduction, load=ops.load_T,
        constraint=ops.constraint_T, enthalpy=enthalpy, material=base, radiation=radiation,
        flux=flux, operators=ops,
        notes=("nonlinear GS4 step (cfcore.newton), several materials: k_m(T), c_m(T) at the "
               "quadrature points of each element",))

