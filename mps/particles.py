"""Particle sets: positions, volumes and tagged boundary faces (lattices; gmsh clouds in
`mps.cloud`, the choice between them in `mps.geometry`).

A particle i carries a volume V_i with sum_i V_i = |Omega| (the domain measure). A
boundary particle carries, per side it lies on, an outward unit normal n_is and a face
measure A_is with sum_i A_is = |side|. On a lattice of spacings h_k the volumes are the
tensor-product trapezoid weights  V_i = prod_k h_k (1/2 on the ends)  (the Voronoi cells
clipped to the box), and the faces are the clipped cells' boundary faces.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce

import numpy as np

from cfcore.scene import Domain

_AXIS_SIDES = (("left", "right"), ("bottom", "top"), ("front", "back"))


@dataclass(frozen=True)
class BoundaryFaces:
    """One row per (particle, side): index, side name, outward normal (M, d), face measure."""

    index: np.ndarray
    side: np.ndarray
    normal: np.ndarray
    measure: np.ndarray

    def on(self, side: str) -> np.ndarray:
        """Row mask of the faces on `side`."""
        return self.side == side

    @property
    def sides(self) -> tuple[str, ...]:
        """The side names present, in order of first appearance."""
        return tuple(dict.fromkeys(self.side.tolist()))


@dataclass(frozen=True)
class ParticleSet:
    """Particles of one domain.

    points (N, d); volumes (N,) without the plate thickness; h nominal spacing;
    faces: tagged boundary faces; shape: lattice counts per axis (None for clouds);
    spacing: per-axis lattice spacings; simplices: (K, d+1) cells of a cloud (None on lattices).
    """

    points: np.ndarray
    volumes: np.ndarray
    h: float
    faces: BoundaryFaces
    shape: tuple[int, ...] | None = None
    spacing: tuple[float, ...] | None = None
    simplices: np.ndarray | None = None
    notes: tuple[str, ...] = ()
    cell_groups: dict | None = None  # {gmsh physical group: rows of simplices} (regions)

    @property
    def n(self) -> int:
        """Number of particles."""
        return self.points.shape[0]

    @property
    def dim(self) -> int:
        """Spatial dimension."""
        return self.points.shape[1]

    @property
    def is_lattice(self) -> bool:
        """True for a regular lattice (shape known)."""
        return self.shape is not None

    def side_particles(self, side: str) -> np.ndarray:
        """Sorted indices of the particles with a face on `side`."""
        return np.unique(self.faces.index[self.faces.on(side)])

    def boundary_mask(self) -> np.ndarray:
        """True for particles with at least one boundary face."""
        mask = np.zeros(self.n, dtype=bool)
        mask[self.faces.index] = True
        return mask


def _trapezoid(n: int, h: float) -> np.ndarray:
    """1D trapezoid weights of n + 1 points of spacing h (h/2 at the ends)."""
    w = np.full(n + 1, h)
    w[[0, -1]] = 0.5 * h
    return w


def _axis(L: float, n: int) -> np.ndarray:
    """np.linspace(0, L, n + 1), the same operations (arange times L / n, the last set to L)
    without its argument handling: 8 of 42 us of a 51-particle lattice (CPU, measured)."""
    step = float(L) / n
    if step == 0.0:  # linspace's path for denormal steps
        return np.linspace(0.0, L, n + 1)
    y = np.arange(n + 1, dtype=float)
    y *= step
    y[-1] = L
    return y


def lattice(domain: Domain, resolution: int) -> ParticleSet:
    """Regular lattice on an interval, rectangle or box: h = extent / resolution.

    An axis of length L gets round(L / h) spacings of L / round(L / h), so the lattice
    ends on every side; a 1 m bar at resolution 400 has 401 particles, h = 0.0025.
    """
    if domain.shape not in ("interval", "rectangle", "box"):
        raise ValueError(f"a lattice needs an interval, rectangle or box, got {domain.shape!r}")
    size = np.asarray(domain.size, dtype=float)
    dim = domain.dim
    if size.shape != (dim,) or (size <= 0.0).any():
        raise ValueError(f"domain.size must hold {dim} positive lengths, got {domain.size}")
    if int(resolution) < 1:
        raise ValueError(f"resolution must be >= 1, got {resolution}")
    h = float(size.max()) / int(resolution)
    counts = tuple(max(1, int(round(L / h))) for L in size.tolist())
    spacing = tuple(float(L / n) for L, n in zip(size, counts))
    axes = [_axis(L, n) for L, n in zip(size, counts)]
    if dim == 1:  # the one axis as a column (the meshgrid's copy of it)
        points = axes[0].reshape(-1, 1)
    else:
        points = np.stack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")], axis=1)
    weights = [_trapezoid(n, s) for n, s in zip(counts, spacing)]
    # tensor products by outer products (the same products in the same order as the
    # meshgrids they replace, without full-size grids per axis)
    volumes = reduce(np.multiply.outer, weights).ravel().copy()
    faces, notes = _lattice_faces(points.shape[0], counts, weights), ()
    if len(set(spacing)) > 1:
        notes = (f"lattice spacings per axis {spacing} (sizes not multiples of h = {h:g})",)
    return ParticleSet(points, volumes, h, faces, counts, spacing, None, notes)


def _lattice_faces(n_points: int, counts: tuple[int, ...], weights: list[np.ndarray]
                   ) -> BoundaryFaces:
    """The faces of a lattice's clipped cells: per axis k its two sides, measure = product
    of the other axes' trapezoid weights (side names and normals filled per side block)."""
    dim = len(counts)
    if dim == 1:  # the two ends (the rows of the loop below, in 2 instead of 9 us)
        return BoundaryFaces(np.array([0, counts[0]], dtype=np.int64),
                             np.array(_AXIS_SIDES[0]), np.array([[-1.0], [1.0]]), np.ones(2))
    index = np.arange(n_points).reshape(tuple(n + 1 for n in counts))
    rows_i, names, axis_of, rows_a = [], [], [], []
    for k in range(dim):
        others = [weights[m] for m in range(dim) if m != k]
        face = reduce(np.multiply.outer, others).ravel() if others else np.ones(1)
        for end, name in zip((0, counts[k]), _AXIS_SIDES[k]):
            sl = [slice(None)] * dim
            sl[k] = end
            rows_i.append(index[tuple(sl)].ravel())
            names.append(name)
            axis_of.append((k, -1.0 if end == 0 else 1.0))
            rows_a.append(face)
    sizes = [r.size for r in rows_i]
    normal = np.zeros((sum(sizes), dim))
    start = 0
    for (k, sign), m in zip(axis_of, sizes):
        normal[start:start + m, k] = sign
        start += m
    return BoundaryFaces(np.concatenate(rows_i), np.repeat(np.array(names), sizes), normal,
                         np.concatenate(rows_a))
