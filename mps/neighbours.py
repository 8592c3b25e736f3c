"""Neighbour pairs within the kernel radius r_e by KD-tree search (never all pairs).

Both directions of every pair are returned, so sums over neighbours j != i of the MPS
operators (docs/mps.md#operators) are vectorised scatter-adds over (i, j) rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from mps.kernels import weight


@dataclass(frozen=True)
class Neighbours:
    """Directed pairs i -> j with r_ij = x_j - x_i, |r_ij| and w_ij."""

    i: np.ndarray
    j: np.ndarray
    r: np.ndarray
    dist: np.ndarray
    w: np.ndarray
    r_e: float
    n_points: int

    def density(self) -> np.ndarray:
        """n_i = sum_j w_ij (thesis eq. 4)."""
        return np.bincount(self.i, weights=self.w, minlength=self.n_points)

    def count(self) -> np.ndarray:
        """Number of neighbours of every particle."""
        return np.bincount(self.i, minlength=self.n_points)


def find_neighbours(points: np.ndarray, r_e: float, kind: str = "thesis") -> Neighbours:
    """All directed pairs with 0 < |x_j - x_i| < r_e (strictly inside the kernel)."""
    points = np.asarray(points, dtype=float)
    tree = cKDTree(points)
    pairs = tree.query_pairs(r_e, output_type="ndarray")
    i = np.concatenate([pairs[:, 0], pairs[:, 1]]).astype(np.int64)
    j = np.concatenate([pairs[:, 1], pairs[:, 0]]).astype(np.int64)
    r = points[j] - points[i]
    dist = np.linalg.norm(r, axis=1)
    w = weight(dist, r_e, kind)
    keep = w > 0.0
    return Neighbours(i[keep], j[keep], r[keep], dist[keep], w[keep], r_e, len(points))
