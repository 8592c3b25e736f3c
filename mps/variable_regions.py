"""Pairwise MPS with several materials whose k and c depend on T (Fourier; `mps.regions`,
`mps.variable`, `cfcore.nonlinear.NonlinearSystem`).

Inside one material m an edge e = (i, j) takes the arithmetic mean of k_m(T) at its ends
(as `mps.variable`); across an interface the series (harmonic) mean of those means over the
fractions f_em of the edge in each material, averaged over its Voronoi face as the constant
conductance of `mps.regions`:

    kbar_em(T) = (k_m(T_i) + k_m(T_j)) / 2,     k_e(T) = < 1 / sum_m f_em / kbar_em(T) >_face

(an edge in one material: kbar_em; the interface at the edge's midpoint: the harmonic mean
2 k_1(T_i) k_2(T_j) / (k_1(T_i) + k_2(T_j)) to O(h^2)). On a cloud each cell K of material m
takes k_m at the mean of its vertices' k_m(T_v) and k_e is the P1-stiffness ratio of
`mps.regions.cloud_parts`. A particle's capacity and enthalpy sum its cell's shares:

    C_ii(T) = sum_m W_im rho_m c_m(T_i),    E(T) = sum_i sum_m W_im rho_m H_m(T_i)

(W_im the part of particle i's cell in material m, times the plate thickness). 1^T K(T) = 0,
so conduction keeps energy exactly; radiation as in `mps.variable`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.sparse as sp

from cfcore.nonlinear import NonlinearSystem, Radiation
from cfcore.properties import Property, VariableMaterial
from cfcore.regions import RegionMap
from cfcore.scene import Scene, SceneError
from cfcore.system import Operators
from mps.pairwise import Edges
from mps.particles import ParticleSet
from mps.regions import cloud_parts, lattice_shares, series_mean, strip_fractions


def _lattice_conductance(rmap: RegionMap, particles: ParticleSet, edges: Edges, size,
                         k: tuple[Property, ...]) -> Callable[[np.ndarray], np.ndarray]:
    """T -> k_e(T) on a lattice (module docstring)."""
    strips = strip_fractions(rmap, particles, edges, size)

    def k_e(T: np.ndarray) -> np.ndarray:
        kbar = np.stack([0.5 * (p(T[edges.i]) + p(T[edges.j])) for p in k], axis=1)
        return series_mean(strips, 1.0 / kbar)

    return k_e


def _cloud_conductance(Q: sp.csr_matrix, idx: np.ndarray, cells: np.ndarray,
                       k: tuple[Property, ...]) -> Callable[[np.ndarray], np.ndarray]:
    """T -> k_e(T) on a cloud: cells at the mean of their vertices' k_m(T_v)."""
    den = Q @ np.ones(len(idx))

    def k_e(T: np.ndarray) -> np.ndarray:
        k_cell = np.zeros(len(idx))
        for m, p in enumerate(k):
            on = idx == m
            if np.any(on):
                k_cell[on] = p(T[cells[on]]).mean(axis=1)
        return (Q @ k_cell) / den

    return k_e


def region_variable_system(scene: Scene, ops: Operators, particles: ParticleSet,
                           edges: Edges, thickness: float,
                           radiation: Radiation | None) -> NonlinearSystem:
    """The nonlinear system of several materials with k(T), c(T) or radiation (pairwise)."""
    rmap = RegionMap(scene.material, scene.regions)
    if any(m.has_cattaneo_flux for m in rmap.materials):
        raise SceneError("regions with T-dependent properties or radiation: Fourier materials "
                         "only (tau = 0 or F_T = 1 in every region)")
    k, c = rmap.property_of("k"), rmap.property_of("c")
    rho = np.array([m.rho for m in rmap.materials])
    if particles.is_lattice:
        W = lattice_shares(rmap, particles, scene.domain.size) * particles.volumes[:, None]
        k_e = _lattice_conductance(rmap, particles, edges, scene.domain.size, k)
    else:
        Q, idx, W = cloud_parts(rmap, particles, edges)
        k_e = _cloud_conductance(Q, idx, particles.simplices, k)
    W = W * thickness
    base = scene.material
    T_ref = base.T_ref if isinstance(base, VariableMaterial) else scene.initial.T
    grad, div = sp.csr_matrix(ops.grad), sp.csr_matrix(ops.div)
    robin = ops.robin
    n = particles.n

    def conduction(T: np.ndarray) -> sp.csr_matrix:
        K = -(div @ sp.diags(k_e(T[:n])) @ grad)
        return sp.csr_matrix(K if robin is None else K + robin)

    def capacity(T: np.ndarray) -> sp.csr_matrix:
        return sp.diags(sum(W[:, m] * rho[m] * c[m](T[:n]) for m in range(len(c)))).tocsr()

    def enthalpy(T: np.ndarray) -> float:
        return float(sum(np.sum(W[:, m] * rho[m] * c[m].integral(T_ref, T[:n]))
                         for m in range(len(c))))

    def flux(T: np.ndarray) -> np.ndarray:
        return -k_e(T) * (grad @ T)

    return NonlinearSystem(
        n_T=n, capacity=capacity, conduction=conduction, load=ops.load_T,
        constraint=ops.constraint_T, enthalpy=enthalpy, material=base, radiation=radiation,
        flux=flux, operators=ops,
        notes=("nonlinear GS4 step (cfcore.newton), several materials: k_e = series mean of "
               "the per-material arithmetic means of k(T_i), k(T_j)",))
