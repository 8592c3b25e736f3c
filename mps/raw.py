"""The thesis's collocated operators: uncorrected MPS gradient and divergence (variant `raw`).

    grad phi_i = (d/n0) sum_j (phi_j - phi_i) r_ij w_ij / |r_ij|^2           (eq. (6))
    div u_i    = (d/n0) sum_j (u_j - u_i) . r_ij w_ij / |r_ij|^2            (eq. (13))

with n0 = max_i n_i, n_i = sum_j w_ij (eq. (4); the appendix codes' n0 = max(n)). On a full
lattice neighbourhood this equals the corrected gradient (the moment matrix is n0/d I); at
walls and on clouds it is not exact for linear fields. Arranged as `mps.collocated`
(mass_T = V, grad = P G, div = V D, the total normal flux essential at flux-type walls).
"""

from __future__ import annotations

import numpy as np

from mps.boundary import BoundaryData
from mps.collocated import CollocatedOperators, gradient_operators
from mps.neighbours import Neighbours
from mps.operators import raw_gradient
from mps.particles import ParticleSet


def raw_collocated_operators(particles: ParticleSet, nb: Neighbours, bc: BoundaryData,
                             thickness: float) -> CollocatedOperators:
    """`mps.collocated.collocated_operators` with the raw gradient of eq. (6)."""
    d = particles.dim
    n0 = float(np.max(nb.density()))
    return gradient_operators(particles, bc, thickness, raw_gradient(nb, n0, d))
