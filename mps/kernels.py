"""MPS weight functions and the interior-lattice reference densities n0 and lambda.

Thesis eq. (3):  w(r) = r_e / r - 1  for 0 < r < r_e  ('thesis'), else 0;
alternative      w(r) = (1 - r / r_e)^2              ('quadratic', finite at r = 0).

Number density n_i = sum_j w(|r_ij|); n0 and the Laplacian's
lambda = sum |r_j|^2 w_j / sum w_j are taken from the infinite interior lattice of
spacing h in d dimensions (docs/mps.md#kernel), never from a boundary-truncated set.
"""

from __future__ import annotations

import itertools

import numpy as np

from cfcore.scene import WEIGHTS  # the scene file checks against the same list


def weight(r: np.ndarray, r_e: float, kind: str = "thesis") -> np.ndarray:
    """w(r) for distances r > 0 (zero at and beyond r_e)."""
    r = np.asarray(r, dtype=float)
    inside = (r > 0.0) & (r < r_e)
    out = np.zeros_like(r)
    if kind == "thesis":
        # w = r_e / r - 1 (thesis eq. 3), singular at r -> 0
        out[inside] = r_e / r[inside] - 1.0
    elif kind == "quadratic":
        out[inside] = (1.0 - r[inside] / r_e) ** 2
    else:
        raise ValueError(f"discretization.weight must be one of {WEIGHTS}, got {kind!r}")
    return out


def lattice_offsets(h: float, r_e: float, dim: int) -> np.ndarray:
    """Offsets (m, d) of the interior lattice points within 0 < |r| < r_e."""
    n = int(np.ceil(r_e / h))
    axes = [np.arange(-n, n + 1)] * dim
    grid = np.array(list(itertools.product(*axes)), dtype=float) * h
    dist = np.linalg.norm(grid, axis=1)
    return grid[(dist > 0.0) & (dist < r_e)]


def reference_density(h: float, r_e: float, dim: int, kind: str = "thesis") -> tuple[float, float]:
    """(n0, lambda) of the interior lattice: n0 = sum w_j, lambda = sum |r_j|^2 w_j / n0."""
    off = lattice_offsets(h, r_e, dim)
    r = np.linalg.norm(off, axis=1)
    w = weight(r, r_e, kind)
    n0 = float(np.sum(w))
    if n0 <= 0.0:
        raise ValueError(f"kernel radius {r_e / h:g} h holds no lattice neighbour")
    return n0, float(np.sum(r**2 * w) / n0)
