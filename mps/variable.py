"""Pairwise MPS with T-dependent k, c and radiating sides (`cfcore.nonlinear.NonlinearSystem`).

On the edges e = (i, j) of `mps.pairwise` (grad = diag(1/l) B, div = -B^T diag(a)):

    K(T) = -div diag(k_e) grad,   k_e = (k(T_i) + k(T_j)) / 2      (arithmetic mean)
    C(T) = diag(rho c(T_i) V_i),  r_i(T) = sum_s A_is eps_s sigma (T_i^4 - T_inf,s^4)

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

from cfcore.nonlinear import SIGMA, NonlinearSystem, Radiation
from cfcore.properties import VariableMaterial
from cfcore.scene import Scene, SceneError
from cfcore.system import Operators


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
    """The nonlinear system of a pairwise discretisation (`ops` from `mps.discretise`)."""
    if formulation != "pairwise":
        raise SceneError(f"T-dependent properties and radiation need discretization."
                         f"formulation = 'pairwise' (MPS), got {formulation!r}")
    mat = scene.material
    k_p = mat.conductivity() if isinstance(mat, VariableMaterial) else None
    c_p = mat.capacity() if isinstance(mat, VariableMaterial) else None
    T_ref = mat.T_ref if isinstance(mat, VariableMaterial) else scene.initial.T
    grad, div = sp.csr_matrix(ops.grad), sp.csr_matrix(ops.div)
    mean = abs(grad).sign() * 0.5  # (mean T)_e = (T_i + T_j) / 2
    volumes = ops.mass_T.diagonal()
    robin = ops.robin
    fixed_K = None if k_p is not None and not k_p.is_constant else _conduction(
        div, grad, np.full(grad.shape[0], mat.k), robin)
    fixed_C = None if c_p is not None and not c_p.is_constant else sp.diags(
        mat.rho * mat.c * volumes).tocsr()

    def conduction(T: np.ndarray) -> sp.csr_matrix:
        if fixed_K is not None:
            return fixed_K
        return _conduction(div, grad, mean @ k_p(T[: len(volumes)]), robin)

    def capacity(T: np.ndarray) -> sp.csr_matrix:
        if fixed_C is not None:
            return fixed_C
        return sp.diags(mat.rho * c_p(T) * volumes).tocsr()

    def enthalpy(T: np.ndarray) -> float:
        H = c_p.integral(T_ref, T) if c_p is not None else mat.c * (T - T_ref)
        return float(np.sum(mat.rho * volumes * H))

    def flux(T: np.ndarray) -> np.ndarray:
        k_e = mean @ k_p(T) if k_p is not None else mat.k
        return -k_e * (grad @ T)

    return NonlinearSystem(
        n_T=len(volumes), capacity=capacity, conduction=conduction, load=ops.load_T,
        constraint=ops.constraint_T, enthalpy=enthalpy, material=mat, radiation=radiation,
        flux=flux, operators=ops,
        notes=("nonlinear GS4 step (cfcore.newton): k_e = arithmetic mean of k(T_i), k(T_j)",))


def _conduction(div, grad, k_e: np.ndarray, robin) -> sp.csr_matrix:
    K = -(div @ sp.diags(k_e) @ grad)
    return sp.csr_matrix(K if robin is None else K + robin)
