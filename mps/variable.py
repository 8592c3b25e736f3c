"""Pairwise MPS with T-dependent k, c, tau and radiating sides (`cfcore.nonlinear`).

On the edges e = (i, j) of `mps.pairwise` (grad = diag(1/l) B, div = -B^T diag(a)):

    K(T) = -div diag(F_T k_e) grad,   k_e = (k(T_i) + k(T_j)) / 2      (arithmetic mean)
    C(T) = diag(rho c(T_i) V_i),  r_i(T) = sum_s A_is eps_s sigma (T_i^4 - T_inf,s^4)

and, with the relaxing flux qC on the edges (Cattaneo, Jeffreys; `cfcore.nonlinear_cf`),
the Cattaneo row tau_e qC_e' + qC_e + (1 - F_T) k_e (T_j - T_i) / l_e = 0 times the edge
volume, tau_e = (tau(T_i) + tau(T_j)) / 2.

Why the arithmetic mean: k here varies smoothly with T inside one material, and the two
means differ by (k_i - k_j)^2 / (4 k_avg) = O(h^2) there, so both keep second order; the
arithmetic one is linear in the nodal k (a simple exact tangent) and is not the face value
the Kirchhoff transform would give exactly (the mean of k over [T_i, T_j], which would
make the steady 1D check exact and so unable to measure an order). The harmonic mean is
the right face value across a jump of k in space (several materials), not for k(T).
1^T K(T) = 0, so conduction keeps energy exactly; radiation is lumped to the particles'
wall faces (A_is as the face loads of `mps.boundary`).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from cfcore import csr
from cfcore.fixed_pattern import WeightedProduct
from cfcore.nonlinear import SIGMA, NonlinearSystem, Radiation
from cfcore.nonlinear_cf import Blocks, block_callbacks, block_load
from cfcore.properties import StepProperties
from cfcore.scene import Scene, SceneError
from cfcore.system import Constraint, Operators


def radiation_on_faces(scene: Scene, sides, index, area, fixed) -> Radiation | None:
    """Radiation of the faces (side name, particle index, measure) on kind 'radiation' sides."""
    conds = {s: scene.boundary_on(s) for s in set(sides)}
    rows = np.flatnonzero([conds[s].kind == "radiation" for s in sides])
    if not rows.size:
        return None
    eps = np.array([conds[sides[r]].emissivity for r in rows])
    T_inf = np.array([conds[sides[r]].T_inf for r in rows])
    return Radiation(np.asarray(index)[rows], eps * SIGMA * np.asarray(area)[rows],
                     T_inf).without(fixed)


def variable_system(scene: Scene, ops: Operators, radiation: Radiation | None,
                    formulation: str) -> NonlinearSystem:
    """The nonlinear system of a pairwise discretisation (`ops` from `mps.discretise`):
    Fourier in T alone, Cattaneo/Jeffreys in [T, qC] with qC on the edges."""
    if formulation != "pairwise":
        raise SceneError(f"T-dependent properties and radiation need discretization."
                         f"formulation = 'pairwise' (MPS), got {formulation!r}")
    if ops.advect_T is not None or ops.advect_q is not None:
        raise SceneError("T-dependent properties and radiation: the source frame is not "
                         "supported (give frame = 'lab')")
    mat = scene.material
    props = StepProperties.of(mat, scene.initial.T)
    k_p, c_p, T_ref = props.k, props.c, props.T_ref
    grad, div = sp.csr_matrix(ops.grad), sp.csr_matrix(ops.div)
    mean = abs(grad).sign() * 0.5  # (mean T)_e = (T_i + T_j) / 2
    volumes = ops.mass_T.diagonal()
    robin = ops.robin
    F_T = mat.F_T if mat.has_cattaneo_flux else 1.0

    def edge_k(T: np.ndarray) -> np.ndarray:
        return mean @ k_p(T[: len(volumes)])

    fixed_K = _conduction(div, grad, np.full(grad.shape[0], mat.k * F_T), robin) \
        if k_p.is_constant else None
    fixed_C = sp.diags(mat.rho * mat.c * volumes).tocsr() if c_p.is_constant else None
    # T-dependent matrices on their fixed patterns (cfcore.fixed_pattern): scipy's products
    # at every Newton iterate were 38 of 41 s CPU of cfvar-enthalpy at 20 (measured)
    K_of = WeightedProduct(-div, grad, robin) if fixed_K is None else None

    def conduction(T: np.ndarray) -> sp.csr_matrix:
        if K_of is None:
            return fixed_K
        return K_of(F_T * edge_k(T))

    def capacity(T: np.ndarray) -> sp.csr_matrix:
        if fixed_C is not None:
            return fixed_C
        return csr.diagonal(mat.rho * c_p(T[: len(volumes)]) * volumes)

    def enthalpy(T: np.ndarray) -> float:
        return float(np.sum(mat.rho * volumes * c_p.integral(T_ref, T)))

    def flux(T: np.ndarray) -> np.ndarray:
        return -(F_T * edge_k(T)) * (grad @ T)

    common = {"enthalpy": enthalpy, "material": mat, "radiation": radiation, "flux": flux,
              "operators": ops}
    if not mat.has_cattaneo_flux:
        return NonlinearSystem(
            n_T=len(volumes), capacity=capacity, conduction=conduction, load=ops.load_T,
            constraint=ops.constraint_T, **common,
            notes=("nonlinear GS4 step (cfcore.newton): k_e = arithmetic mean of k(T_i), "
                   "k(T_j)",))
    tau_p = props.tau
    mass_q = sp.csr_matrix(ops.mass_q)
    relax_of = WeightedProduct(sp.identity(mass_q.shape[0], format="csr"), mass_q)
    coupling_of = WeightedProduct(mass_q, grad)
    blocks = Blocks(
        n_T=len(volumes), capacity_T=capacity, conduction_F=conduction, div=div,
        mass_q=mass_q, fixed_C=c_p.is_constant and tau_p.is_constant, fixed_K=k_p.is_constant,
        relaxation=lambda T: relax_of(mean @ tau_p(T)),
        coupling=lambda T: coupling_of((1.0 - F_T) * edge_k(T)))
    C, K = block_callbacks(blocks)
    return NonlinearSystem(
        n_T=len(volumes), capacity=C, conduction=K, load=block_load(ops),
        constraint=Constraint.join(ops.constraint_T, ops.constraint_q.shifted(len(volumes))),
        n_q=ops.n_q, flux_dofs=np.arange(len(volumes), len(volumes) + ops.n_q), **common,
        notes=(f"nonlinear GS4 step (cfcore.newton), {mat.model}: k, tau on an edge = "
               "arithmetic means of their values at T_i, T_j",))


def _conduction(div, grad, k_e: np.ndarray, robin) -> sp.csr_matrix:
    K = -(div @ sp.diags(k_e) @ grad)
    return sp.csr_matrix(K if robin is None else K + robin)
