"""Collocated formulation: T and qC on the particles, summation-by-parts (SBP) pairs.

With Q_k = S_k + E_k / 2 the meshless SBP pairs of `mps.sbp` (S_k skew, E_k the boundary
faces, V^-1 Q_k exact on linear fields), the energy and qC rows (thesis eqs. (80)-(84),
errata E1, E2 fixed; qF = -F_T k V^-1 Q T eliminated) are

    rho c V T' = sum_k Q_k^T qC_k + F_T k L T - A g + V S
    tau V qC_k' + V qC_k = -(1 - F_T) k Q_k T

so grad = V^-1 Q, div = -Q^T. Since Q^T = -Q + E, the T row is the strong divergence
-V div_h q plus the boundary penalty A (n.q - g) (SAT): flux, insulated and convection
walls load the energy row exactly as the pairwise formulation (A = face measures,
g = flux in, Robin h A). Fourier part L: 'compact' = the two-point Voronoi/P1 Laplacian
of `mps.pairwise` (negative semi-definite), 'wide' = div grad = -Q^T V^-1 Q. With
P = diag(rho c V, tau V / ((1 - F_T) k)) the coupling is skew and sym(P M^-1 K) >= 0,
so the energy 1/2 (T, q)^T P (T, q) cannot grow without sources, on any cloud, r_e, F_T.
'damped' adds k_C D to K_TT, D the PSD compact-minus-wide P1 term of `mps.damping`: once
qC has relaxed, the wide C-part -Q^T V^-1 Q then acts as the compact Laplacian. The
default is damped on clouds, compact on lattices (CONSTRUCTIONS, measured in docs).

`corrected_dg_operators` keeps the previous corrected-MPS construction (D G with the
total normal flux made essential, erratum E10): stable on lattices only.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from mps.boundary import BoundaryData, flux_projection
from mps.damping import compact_minus_wide
from mps.deferred import DeferredCSR
from mps.neighbours import Neighbours
from mps.operators import corrected_gradient, divergence
from mps.particles import ParticleSet
from mps.sbp import compatible_measures, sbp_pairs

# name -> (SBP prior on clouds, Fourier part); the Galerkin prior needs simplices
CONSTRUCTIONS = {
    "sbp-compact": ("galerkin", "compact"),  # MK: Galerkin skew prior, P1/Voronoi Laplacian
    "sbp-wide": ("meshless", "wide"),        # S1W: purely meshless
    "sbp-meshless-compact": ("meshless", "compact"),
    "sbp-damped": ("galerkin", "damped"),    # MK plus k_C (K - C^T W^-1 C), mps.damping
    "p1-damped": ("p1", "damped"),           # Galerkin C itself, lumped mass, K + k_C D
    "corrected-dg": (None, None),            # B0: the previous corrected D G
}
# measured (docs/collocated-on-clouds.md): the damping fixes the wide C-part on clouds
# (disc-source-jeffreys vs FEM 1.37e-2 -> 4.3e-3) but smears the carey-tsai front on a
# lattice (L1 1.44e-2 -> 1.54e-2) and lowers the rectangle MMS order at F_T = 0 (1.91)
DEFAULT = "default"  # sbp-damped on clouds, sbp-compact on lattices


@dataclass(frozen=True)
class CollocatedOperators:
    """The collocated formulation's operators, wall terms and notes (thickness included)."""

    mass_T: sp.csr_matrix
    mass_q: sp.csr_matrix
    grad: sp.csr_matrix
    div: sp.csr_matrix
    robin: sp.csr_matrix | None
    boundary_load: np.ndarray
    gradient: sp.csr_matrix  # gradient (N d x N) for frame advection
    laplacian: sp.csr_matrix | None = None  # compact Fourier part (None: div @ grad)
    notes: tuple[str, ...] = ()
    damping: sp.csr_matrix | None = None  # per unit (1 - F_T) k: K_TT += k_C damping


def collocated_operators(particles: ParticleSet, nb: Neighbours, bc: BoundaryData,
                         thickness: float, construction: str = DEFAULT) -> CollocatedOperators:
    """The collocated operators of `construction` (a key of CONSTRUCTIONS, or 'default')."""
    if construction == "default":
        construction = "sbp-compact" if particles.is_lattice else "sbp-damped"
    if construction not in CONSTRUCTIONS:
        raise ValueError(f"collocated construction must be one of {tuple(CONSTRUCTIONS)}, "
                         f"got {construction!r}")
    prior, fourier = CONSTRUCTIONS[construction]
    if prior is None:
        return corrected_dg_operators(particles, nb, bc, thickness)
    if prior == "p1":
        return p1_operators(particles, bc, thickness)
    if particles.simplices is None:
        prior = "meshless"
    return sbp_operators(particles, nb, bc, thickness, prior, fourier)


def sbp_operators(particles: ParticleSet, nb: Neighbours, bc: BoundaryData, thickness: float,
                  prior: str = "galerkin", fourier: str = "compact") -> CollocatedOperators:
    """mass = V, grad = V^-1 Q, div = -Q^T, SAT face loads; L compact or wide (module doc).

    The volumes and face measures come first (`compatible_measures`); Q is built on first
    use of grad or div (`mps.deferred`): a Fourier run with the compact Laplacian in the lab
    frame never uses them (its SBP solve was 100 of 117 s CPU of the 24^3 cube MMS)."""
    n, d = particles.n, particles.dim
    volumes, face_measure, _ = compatible_measures(particles)
    vol = volumes * thickness
    built: list[sp.csr_matrix] = []

    def Q() -> sp.csr_matrix:
        if not built:
            pairs = sbp_pairs(particles, nb, prior, (volumes, face_measure))
            built.append(sp.vstack([q * thickness for q in pairs.Q]).tocsr())
        return built[0]

    grad = DeferredCSR(build=lambda: (sp.diags(np.tile(1.0 / vol, d)) @ Q()).tocsr())
    div = DeferredCSR(build=lambda: (-Q().T).tocsr())
    if not np.allclose(face_measure, particles.faces.measure, rtol=1e-14, atol=0.0):
        bc = dataclasses.replace(bc, area=face_measure * thickness)
    lap = damping = None
    if fourier in ("compact", "damped"):
        from mps.pairwise import edges_for, pairwise_operators

        lap = pairwise_operators(particles, edges_for(particles), thickness).laplacian
    if fourier == "damped":
        damping = thickness * compact_minus_wide(particles, volumes)
    notes = (f"collocated SBP ({prior} prior, {fourier} Fourier part), pairs built on first "
             "use",)
    return CollocatedOperators(
        sp.diags(vol).tocsr(), sp.diags(np.tile(vol, d)).tocsr(), grad, div, bc.robin(n),
        bc.face_load(n), grad, lap, notes, damping)


def p1_operators(particles: ParticleSet, bc: BoundaryData, thickness: float
                 ) -> CollocatedOperators:
    """Q = C (P1 Galerkin), V = M_L, L = -K, damping D = K - C^T M_L^-1 C (mps.damping)."""
    from mps.damping import lattice_simplices, p1_matrices

    n, d = particles.n, particles.dim
    cells = particles.simplices if particles.simplices is not None else \
        lattice_simplices(particles)
    K, C, lumped = p1_matrices(particles.points, cells)
    vol = lumped * thickness
    Q = sp.vstack([c * thickness for c in C]).tocsr()
    grad = (sp.diags(np.tile(1.0 / vol, d)) @ Q).tocsr()
    damping = thickness * (K - sum(c.T @ sp.diags(1.0 / lumped) @ c for c in C))
    return CollocatedOperators(
        sp.diags(vol).tocsr(), sp.diags(np.tile(vol, d)).tocsr(), grad, (-Q.T).tocsr(),
        bc.robin(n), bc.face_load(n), grad, (-thickness * K).tocsr(),
        ("collocated P1 Galerkin pairs, lumped mass, compact-minus-wide damping",),
        ((damping + damping.T) * 0.5).tocsr())


def corrected_dg_operators(particles: ParticleSet, nb: Neighbours, bc: BoundaryData,
                           thickness: float) -> CollocatedOperators:
    """Previous construction: mass V, grad = P G, div = V D, robin = V D R, load -V D b.

    G the corrected MPS gradient, D = [G_x, G_y, ...]; P, b, R make the total normal flux
    essential at flux-type walls (`mps.boundary.flux_projection`, erratum E10). On gmsh
    clouds D G has eigenvalues with positive real part (measured in docs).
    """
    return gradient_operators(particles, bc, thickness, corrected_gradient(nb, particles.dim))


def gradient_operators(particles: ParticleSet, bc: BoundaryData, thickness: float,
                       G: sp.spmatrix) -> CollocatedOperators:
    """The D G arrangement around a given gradient G (corrected, or the thesis's raw one)."""
    n, d = particles.n, particles.dim
    vol = particles.volumes * thickness
    div = (sp.diags(vol) @ divergence(G, n)).tocsr()
    P, b, R = flux_projection(particles, bc)
    robin = (div @ R).tocsr() if R.nnz else None
    return CollocatedOperators(
        sp.diags(vol).tocsr(), sp.diags(np.tile(vol, d)).tocsr(), (P @ G).tocsr(), div,
        robin, -(div @ b), G,
    )
