"""Source frame: advection matrices for a source moving on one straight leg (subsonic).

In the frame of a source with velocity v the material moves with -v, and the builder
adds -rho c advect_T and -tau advect_q (d/dt|frame - v . grad, docs/model.md#moving-frame):

    advect_T = V (v . G)        advect_q = mass_q (v . G_q)

with G the corrected MPS gradient (central where the neighbourhood is full, one-sided at
walls, exact for linear fields): a CENTRAL advection, no upwinding. For edge fluxes
(pairwise) v . grad q_e is taken among parallel edges (one lattice axis each), so the
pairwise Cattaneo frame needs a lattice. The source is held at its start position.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import scipy.sparse as sp

from cfcore.scene import Scene, SceneError
from mps.neighbours import find_neighbours
from mps.operators import corrected_gradient


def frame_velocity(scene: Scene) -> np.ndarray:
    """The one straight leg's velocity; refuse several legs, unequal velocities, M >= 1."""
    moving = [s for s in scene.sources if s.moving]
    if not moving:
        raise SceneError("discretization.frame = 'source' needs a moving source")
    vel = {tuple(leg.velocity) for s in moving for leg in s.path}
    if any(len(s.path) != 1 for s in moving) or len(vel) != 1:
        raise SceneError("discretization.frame = 'source' needs one straight leg "
                         "(one velocity) for every moving source")
    if any(s.path[0].until < scene.time.end for s in moving):
        raise SceneError("discretization.frame = 'source': the leg must last until time.end")
    v = np.asarray(next(iter(vel)), dtype=float)[: scene.dim]
    mach = scene.material.mach(float(np.linalg.norm(v)))
    if mach >= 1.0:
        raise SceneError(f"discretization.frame = 'source' needs a subsonic source, thermal Mach "
                         f"number {mach:.3g} >= 1 (run it in the lab frame)")
    return v


def frame_sources(scene: Scene) -> tuple:
    """The sources held at their start positions (no path) for the source frame."""
    return tuple(dataclasses.replace(s, path=()) for s in scene.sources)


def directional(grad: sp.spmatrix, n: int, v: np.ndarray) -> sp.csr_matrix:
    """v . G (n x n) from a stacked gradient (n d x n)."""
    out = sp.csr_matrix((n, n))
    for c, vc in enumerate(v):
        if vc != 0.0:
            out = out + vc * grad[c * n : (c + 1) * n]
    return out.tocsr()


def edge_advection(midpoints: np.ndarray, groups: list[np.ndarray], h: float, r_e: float,
                   v: np.ndarray) -> sp.csr_matrix:
    """v . grad among parallel edges: corrected gradient on each group's midpoints."""
    n = midpoints.shape[0]
    perm, mats = [], []
    for g in groups:
        nb = find_neighbours(midpoints[g], r_e * h)
        mats.append(directional(corrected_gradient(nb, midpoints.shape[1]), g.size, v))
        perm.append(g)
    order = np.concatenate(perm)
    blocks = sp.block_diag(mats, format="csr")
    # rows/cols of the block matrix are in group order; map back to edge order
    P = sp.csr_matrix((np.ones(n), (order, np.arange(n))), shape=(n, n))
    return (P @ blocks @ P.T).tocsr()
