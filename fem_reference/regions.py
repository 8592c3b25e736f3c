"""Primal FEM with several materials: properties per element (`cfcore.regions`, docs/fem.md).

Each element takes the material of the region holding its centroid (a box region, or a gmsh
physical group of cells via the mesh's subdomains). With rho c and k constant on every
element the primal mixed forms of `fem_reference.primal` become

    mass_rc = d (rho c_K phi_i, phi_j),     -div diag(k_F) grad = d (k_K grad phi_i, grad phi_j)

(exact, since the flux space is element-local and grad of P1 lies in it), and the Cattaneo
row takes tau_K, (1 - F_T) k_K of its element. An interface along element faces is then
represented exactly; one that cuts elements is moved to the nearest faces by the centroid
rule, an O(h) perturbation of the geometry (measured in `verification.studies.layered_study`).
The dual mixed method (RT0 x P0, Fourier) weights the flux mass by 1/k_K instead
(`dual_region_operators`): (q / k_K, r) - (T, div r) = -<T_D, r.n>, so the normal flux is
continuous across faces by construction (RT0) and T is continuous weakly.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp
from skfem import BilinearForm, CellBasis
from skfem.helpers import dot

from cfcore.region_system import Coefficients
from cfcore.regions import RegionMap
from cfcore.scene import Scene, SceneError


@BilinearForm
def weighted_mass(u, v, w):
    """(rc u, v) with rc given per element at the quadrature points."""
    return w.rc * u * v


def element_index(scene: Scene, mesh) -> np.ndarray:
    """Material index of each element (centroid in a box; gmsh groups as mesh subdomains)."""
    rmap = RegionMap(scene.material, scene.regions)
    centroid = mesh.p[:, mesh.t].mean(axis=1).T
    subdomains = getattr(mesh, "subdomains", None) or {}

    def group_of(name: str) -> np.ndarray:
        if name not in subdomains:
            known = ", ".join(sorted(subdomains)) or "none"
            raise SceneError(f"regions: no physical group {name!r} of cells in the mesh "
                             f"(groups: {known})")
        mask = np.zeros(mesh.t.shape[1], dtype=bool)
        mask[subdomains[name]] = True
        return mask

    return rmap.index_of(centroid, group_of)


def primal_coefficients(scene: Scene, basis_T: CellBasis, basis_q: CellBasis, scale: float,
                        lumped: bool) -> tuple[Coefficients, dict]:
    """Per-dof coefficients of the primal method and facts for result.json."""
    mesh = basis_T.mesh
    rmap = RegionMap(scene.material, scene.regions)
    idx = element_index(scene, mesh)
    rc = rmap.values("rc")[idx]
    mass_rc = scale * weighted_mass.assemble(basis_T, rc=rc[:, None] * np.ones_like(basis_T.dx))
    if lumped:
        mass_rc = sp.diags(np.asarray(mass_rc.sum(axis=1)).ravel())
    # the element of each flux dof (vector P0 / DG P1 dofs are element-local)
    owner = np.zeros(basis_q.N, dtype=np.int64)
    owner[basis_q.element_dofs] = np.broadcast_to(np.arange(mesh.t.shape[1]),
                                                  basis_q.element_dofs.shape)
    co = Coefficients.from_materials(mass_rc, rmap.materials, idx[owner])
    counts = np.bincount(idx, minlength=len(rmap.materials))
    facts = {"regions": [r.name for r in scene.regions],
             "region_elements": [int(c) for c in counts[1:]]}
    return co, facts


@BilinearForm
def weighted_vector_mass(u, v, w):
    """(c u, v) for RT0 fields with c given per element at the quadrature points."""
    return w.coef * dot(u, v)


def dual_region_operators(scene: Scene, ops, basis_T: CellBasis, basis_q: CellBasis,
                          scale: float) -> tuple[object, dict]:
    """RT0 x P0 operators of several materials (Fourier): the flux row divided by k_K,

        (q / k_K, r) - (T, div r) = -<T_D, r.n>,    (rho c_K T', w) + (div q, w) = (S, w),

    kept in the homogeneous scaling of `fem_reference.dual` (times the base k), so
    `dual_system(ops, base)` assembles it: mass_q -> k_0 (q / k_K, r), mass_T ->
    (rho c_K / rho c_0) (T, w). The boundary rows (Robin R, data b) carry no k and stay."""
    rmap = RegionMap(scene.material, scene.regions)
    if any(m.has_cattaneo_flux for m in rmap.materials):
        raise SceneError("regions with the dual FEM formulation: Fourier materials only "
                         "(tau = 0 or F_T = 1 in every region; use the primal formulation)")
    idx = element_index(scene, basis_T.mesh)
    base = scene.material
    ones_T, ones_q = np.ones_like(basis_T.dx), np.ones_like(basis_q.dx)
    rc = (rmap.values("rc") / (base.rho * base.c))[idx]
    inv_k = (base.k / rmap.values("k"))[idx]
    mass_T = scale * weighted_mass.assemble(basis_T, rc=rc[:, None] * ones_T)
    mass_q = scale * weighted_vector_mass.assemble(basis_q, coef=inv_k[:, None] * ones_q)
    counts = np.bincount(idx, minlength=len(rmap.materials))
    facts = {"regions": [r.name for r in scene.regions],
             "region_elements": [int(c) for c in counts[1:]]}
    return replace(ops, mass_T=sp.csr_matrix(mass_T), mass_q=sp.csr_matrix(mass_q)), facts
