"""Refuse particle sets the MPS operators cannot use: coincident or isolated particles."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from cfcore.scene import SceneError
from mps.kernels import weight


def check_particles(points, h: float, r_e: float, weight_name: str,
                    spacing: tuple[float, ...] | None = None) -> None:
    """Nearest-neighbour distances by KD-tree: zero distance is a duplicate node; a nearest
    neighbour outside the kernel radius r_e (in spacings) leaves the particle isolated.

    On a lattice (`spacing` given) every particle's nearest neighbour is at the smallest
    spacing: no tree (1.6 s of a 1e6-particle set-up, measured)."""
    n = len(points)
    if n < 2:
        raise SceneError(f"domain: {n} particle(s); need at least 2")
    if spacing is not None:  # one distance for all: its verdicts count n times
        dist = np.full(1, min(spacing))
    else:
        dist = cKDTree(points).query(points, k=2)[0][:, 1]
    times = n if spacing is not None else 1
    dup = int((dist <= 1e-12 * h).sum()) * times
    if dup:
        raise SceneError(f"domain: {dup} of {n} particles coincide with another (zero "
                         "distance: duplicate nodes in the mesh?)")
    isolated = int((weight(dist, r_e * h, weight_name) <= 0.0).sum()) * times
    if isolated:
        raise SceneError(
            f"discretization.kernel_radius = {r_e:g} h leaves {isolated} of {n} particles "
            f"without a neighbour (nearest spacing up to {dist.max() / h:.3g} h)")
