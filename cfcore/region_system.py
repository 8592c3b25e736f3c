"""The C/F block system with piecewise-constant properties (several materials, `cfcore.regions`).

`cfcore.system.build_cf_system` with its scalar rho c, k, tau, F_T replaced by coefficients
per degree of freedom (thesis eqs. (80)-(87) with the coefficients inside the operators):

    mass_rc T' - div diag(k_F) grad T + div qC = S
    diag(tau) mass_q qC' + mass_q qC + diag(k_C) mass_q grad T = 0

where mass_rc is the rho c-weighted temperature mass ((rho c phi_i, phi_j) or rho c_i V_i),
and k_F = F_T k, k_C = (1 - F_T) k, tau are taken on the flux dofs (an MPS edge carries its
series conductance, an FEM element its own k). A flux dof in a region without a C-flux gets
k_F = k, k_C = 0 and the largest tau of the scene, so its qC stays zero. The returned
system's `operators.mass_T` is mass_rc / (rho c of the base material): `stored_energy`,
and every caller that multiplies mass_T by the base rho c, then see the per-region energy.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from cfcore.material import Material
from cfcore.scene import SceneError
from cfcore.system import CFSystem, Constraint, Operators


@dataclass(frozen=True)
class Coefficients:
    """Per-dof material data: mass_rc (n_T x n_T); k_F, k_C, tau on the n_q flux dofs."""

    mass_rc: sp.spmatrix
    k_F: np.ndarray
    k_C: np.ndarray
    tau: np.ndarray
    cattaneo: bool

    @classmethod
    def from_materials(cls, mass_rc: sp.spmatrix, materials, index_q: np.ndarray,
                       conductance: np.ndarray | None = None) -> Coefficients:
        """Coefficients from materials (by index) and the material index of each flux dof;
        conductance (n_q,), when given, replaces k on the flux dofs (MPS series means; the
        relaxation data then come from index_q's material)."""
        cattaneo = any(m.has_cattaneo_flux for m in materials)
        k = np.array([m.k for m in materials])[index_q]
        if conductance is not None:
            k = np.asarray(conductance, dtype=float)
        has_c = np.array([m.has_cattaneo_flux for m in materials])[index_q]
        F_T = np.where(has_c, np.array([m.F_T for m in materials])[index_q], 1.0)
        tau_max = max(m.tau for m in materials)
        tau = np.where(has_c, np.array([m.tau for m in materials])[index_q], tau_max)
        return cls(sp.csr_matrix(mass_rc), F_T * k, (1.0 - F_T) * k, tau, cattaneo)


@dataclass(frozen=True)
class RegionCFSystem(CFSystem):
    """`CFSystem` whose total flux uses the per-dof Fourier conductivity k_F."""

    k_F: np.ndarray = None  # type: ignore[assignment]

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """q = -k_F grad T + qC on the flux space (k_F per flux dof)."""
        q = -self.k_F * (self.operators.grad @ self.temperature(u))
        if self.n_q:
            q = q + self.cattaneo_flux(u)
        return q


def build_region_system(ops: Operators, base: Material, co: Coefficients) -> RegionCFSystem:
    """Assemble M, K, load with per-dof coefficients (module docstring); no source frame."""
    if ops.advect_T is not None or ops.advect_q is not None:
        raise SceneError("regions (several materials): the source frame is not supported")
    rc0 = base.rho * base.c
    kF = sp.diags(co.k_F)
    K_TT = -(ops.div @ kF @ ops.grad)
    if ops.robin is not None:
        K_TT = K_TT + ops.robin
    scaled = replace(ops, mass_T=sp.csr_matrix(co.mass_rc / rc0), laplacian=None)
    M_TT = sp.csr_matrix(co.mass_rc)
    if not co.cattaneo:
        return RegionCFSystem(M_TT, sp.csr_matrix(K_TT), ops.load_T, ops.constraint_T,
                              ops.n_T, 0, base, scaled, (), k_F=co.k_F)
    M_qq = sp.diags(co.tau) @ ops.mass_q
    K_qT = sp.diags(co.k_C) @ ops.mass_q @ ops.grad
    M = sp.block_diag([M_TT, M_qq], format="csr")
    K = sp.bmat([[K_TT, ops.div], [K_qT, ops.mass_q]], format="csr")
    zeros_q = np.zeros(ops.n_q)

    def load(t: float) -> np.ndarray:
        f_q = ops.load_q(t) if ops.load_q is not None else zeros_q
        return np.concatenate([ops.load_T(t), f_q])

    constraint = Constraint.join(ops.constraint_T, ops.constraint_q.shifted(ops.n_T))
    return RegionCFSystem(M, K, load, constraint, ops.n_T, ops.n_q, base, scaled, (),
                          k_F=co.k_F)
