"""FEM P1 with T-dependent k, c, tau and radiating sides (`cfcore.nonlinear`).

With T_h = sum_j T_j phi_j and the properties evaluated at the quadrature points of T_h:

    K(T)_ij = d int F_T k(T_h) grad phi_i . grad phi_j,   C(T)_ij = d int rho c(T_h) phi_i phi_j
    r_i(T) = a_i eps sigma (T_i^4 - T_inf^4),   a_i = d int_side phi_i ds (lumped facets)

(d the plate thickness in 2D). Stored energy: d int rho H(T_h) (enthalpy form, the same
quadrature). 1^T K(T) = 0 since the phi_i sum to one, so conduction keeps energy exactly.
With the relaxing flux (Cattaneo, Jeffreys; `cfcore.nonlinear_cf`) qC lies in vector P0
(the primal mixed space of `fem_reference.primal`) and its row is, for every p_j,

    d int tau(T_h) qC' . p_j + d int qC . p_j + d int (1 - F_T) k(T_h) grad T_h . p_j = 0.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, FacetBasis, Functional
from skfem.helpers import dot, grad

from cfcore.nonlinear import SIGMA, NonlinearSystem, Radiation
from cfcore.nonlinear_cf import Blocks, block_callbacks, block_load
from cfcore.properties import StepProperties
from cfcore.scene import Scene, SceneError
from cfcore.system import Constraint, Operators
from fem_reference.boundaries import of_kind, side_conditions


@BilinearForm
def _weighted_stiffness(u, v, w):
    return w.coef * dot(grad(u), grad(v))


@BilinearForm
def _weighted_mass(u, v, w):
    return w.coef * u * v


@BilinearForm
def _weighted_vector_mass(u, v, w):
    return w.coef * dot(u, v)


@BilinearForm
def _weighted_gradient(u, p, w):
    return w.coef * dot(grad(u), p)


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
                    radiation: Radiation | None, basis_q=None) -> NonlinearSystem:
    """The nonlinear system of the primal P1 discretisation (`ops` from `primal_operators`):
    T alone for Fourier, [T, qC] with qC in vector P0 (`basis_q`) for Cattaneo/Jeffreys."""
    if element != "P1":
        raise SceneError(f"T-dependent properties and radiation: FEM element P1 only, got "
                         f"{element!r}")
    if ops.advect_T is not None or ops.advect_q is not None:
        raise SceneError("T-dependent properties and radiation: the source frame is not "
                         "supported (give frame = 'lab')")
    mat = scene.material
    props = StepProperties.of(mat, scene.initial.T)
    k_p, c_p, T_ref = props.k, props.c, props.T_ref
    robin = ops.robin
    F_T = mat.F_T if mat.has_cattaneo_flux else 1.0

    def at_points(T: np.ndarray) -> np.ndarray:
        return np.asarray(basis.interpolate(T[: basis.N]))

    def stiffness(T: np.ndarray) -> sp.csr_matrix:
        K = scale * _weighted_stiffness.assemble(basis, coef=F_T * k_p(at_points(T)))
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
        return -(F_T * (mean @ k_p(T))) * (ops.grad @ T)

    def capacity(T):
        return fixed_C if fixed_C is not None else mass(T)

    def conduction(T):
        return fixed_K if fixed_K is not None else stiffness(T)

    common = {"enthalpy": enthalpy, "material": mat, "radiation": radiation, "flux": flux,
              "operators": ops}
    if not mat.has_cattaneo_flux:
        return NonlinearSystem(
            n_T=basis.N, capacity=capacity, conduction=conduction, load=ops.load_T,
            constraint=ops.constraint_T, **common,
            notes=("nonlinear GS4 step (cfcore.newton): k(T), c(T) at the quadrature points",))
    tau_p = props.tau
    relaxation, coupling = _cattaneo_rows(basis, basis_q, scale, (k_p, tau_p), F_T, at_points)
    C, K = block_callbacks(Blocks(
        n_T=basis.N, capacity_T=capacity, relaxation=relaxation, conduction_F=conduction,
        coupling=coupling, div=ops.div, mass_q=ops.mass_q,
        fixed_C=c_p.is_constant and tau_p.is_constant, fixed_K=k_p.is_constant))
    return NonlinearSystem(
        n_T=basis.N, capacity=C, conduction=K, load=block_load(ops),
        constraint=Constraint.join(ops.constraint_T, ops.constraint_q.shifted(basis.N)),
        n_q=ops.n_q, flux_dofs=np.arange(basis.N, basis.N + ops.n_q), **common,
        notes=(f"nonlinear GS4 step (cfcore.newton), {mat.model}: k(T), c(T), tau(T) at "
               "the quadrature points, qC in vector P0",))


def _cattaneo_rows(basis, basis_q, scale: float, props, F_T: float, at_points):
    """The T-dependent blocks of the qC rows as functions of T: d (tau(T_h) p_i, p_j) and
    d ((1 - F_T) k(T_h) grad phi_i, p_j)."""
    k_p, tau_p = props

    def relaxation(T):
        return sp.csr_matrix(scale * _weighted_vector_mass.assemble(
            basis_q, coef=tau_p(at_points(T))))

    def coupling(T):
        return sp.csr_matrix(scale * _weighted_gradient.assemble(
            basis, basis_q, coef=(1.0 - F_T) * k_p(at_points(T))))

    return relaxation, coupling
