"""Boundary conditions on particles: essential temperatures, face fluxes, convection, projection.

Per (particle i, side s) face of measure A_is and outward normal n_is (times the plate
thickness in 2D), with q.n the outward total normal flux:

    temperature  T_i = value(x_i)                   (essential, Constraint on T)
    flux         -q.n = g(x_i)  (g into the body)   face load g A_is
    insulated    q.n = 0
    convection   q.n = h (T_i - T_inf)              Robin h A_is on the diagonal, load h T_inf A_is

with value(x) = value + gradient . x (`cfcore.scene.Boundary.value_at`).

The face loads are what the pairwise formulation adds to the energy row. The collocated
formulation instead makes the TOTAL flux at a boundary particle essential in its normal
directions (docs/model.md#total-flux-walls, erratum E10): q_i = P_i q_model + b_i + r_i T_i, where
P_i projects out the span of the particle's flux-side normals (S_i = sum_s n_s n_s^T, its
eigenvectors with eigenvalue > 1/4 of the largest) and b_i, r_i solve n_s . q_i = -g_s
resp. h_s (T_i - T_inf) in the least-squares sense in that span.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp

from cfcore.scene import Scene, SceneError
from cfcore.system import Constraint
from mps.particles import ParticleSet


@dataclass(frozen=True)
class BoundaryData:
    """Per face row: kind, g (flux in), h, T_inf, area (x thickness); T constraint, fixed ids."""

    kind: np.ndarray
    g: np.ndarray
    h: np.ndarray
    T_inf: np.ndarray
    area: np.ndarray
    constraint: Constraint
    fixed: np.ndarray
    index: np.ndarray
    g_terms: tuple = ()  # (f, face-row mask) of flux sides with value f(t) + gradient . x

    def unit(self, rows: np.ndarray) -> BoundaryData:
        """The same faces carrying only g = 1 on `rows` (no convection): a unit load."""
        zero = np.zeros_like(self.g)
        return replace(self, g=rows.astype(float), h=zero, T_inf=zero, g_terms=())

    def face_load(self, n: int) -> np.ndarray:
        """Energy-row load of flux and convection faces: sum_s (g_s + h_s T_inf,s) A_is [W]."""
        idx = self._free_faces()
        return np.bincount(self.index[idx], (self.g * self.area + self.h * self.T_inf
                                              * self.area)[idx], minlength=n)

    def robin(self, n: int) -> sp.csr_matrix | None:
        """Diagonal h A_is of the convection faces (None without convection)."""
        conv = self.kind == "convection"
        if not conv.any():  # no convection: no fixed-face mask needed
            return None
        idx = self._free_faces() & conv
        return sp.diags(np.bincount(self.index[idx], (self.h * self.area)[idx], minlength=n))

    def _free_faces(self) -> np.ndarray:
        if not self.fixed.size:
            return np.ones(self.index.size, dtype=bool)
        fixed = np.zeros(max(int(self.index.max(initial=-1)), int(self.fixed.max())) + 1, bool)
        fixed[self.fixed] = True
        return ~fixed[self.index]


def boundary_data(particles: ParticleSet, scene: Scene, thickness: float) -> BoundaryData:
    """Read the scene's boundary conditions onto the particle faces."""
    faces = particles.faces
    known = faces.sides
    for b in scene.boundaries:
        if b.side != "all" and b.side not in known:
            raise SceneError(f"boundary.side: {b.side!r} is not a side of this domain "
                             f"(sides: {', '.join(sorted(known))})")
    sides = np.asarray(faces.side)
    # per side, not per face row (a Python loop over 4e3 rows at 1e6 particles); each
    # side's row mask and time function once (they were ~1/3 of a 1D set-up's 45 us)
    conds = {s: scene.boundary_on(s) for s in known}
    on = {s: sides == s for s in known}
    history = {s: c.history for s, c in conds.items()}
    width = max((len(c.kind) for c in conds.values()), default=1)
    kind = np.empty(len(sides), dtype=f"<U{width}")
    # value + gradient . x at each face's particle (Boundary.value_at: T(x, 0) = x etc.)
    value = np.zeros(len(sides))
    h, T_inf = np.zeros(len(sides)), np.zeros(len(sides))
    for s in known:
        rows, c = on[s], conds[s]
        kind[rows] = c.kind
        if history[s] is None and not c.gradient:  # value_at's constant, without its calls
            value[rows] = float(c.value)
        else:
            value[rows] = c.value_at(particles.points[faces.index[rows]])
        if c.kind == "convection":
            h[rows], T_inf[rows] = c.h, c.T_inf
    has_flux = any(c.kind == "flux" for c in conds.values())
    g = np.where(kind == "flux", value, 0.0) if has_flux else np.zeros(len(sides))
    g_terms = []
    for s in known:
        f = history[s]
        if conds[s].kind == "flux" and f is not None:
            g[on[s]] -= f.at(0.0)  # keep the gradient part; f(t) is added by the load
            g_terms.append((f, on[s]))
    # temperature faces: at a corner of two temperature sides the condition listed first in
    # the scene wins (a named side before 'all')
    listed = {id(b): k + (len(scene.boundaries) if b.side == "all" else 0)
              for k, b in enumerate(scene.boundaries)}
    temp = np.flatnonzero(kind == "temperature")
    if temp.size:
        rank = np.empty(len(sides), dtype=np.int64)
        for s in known:
            rank[on[s]] = listed.get(id(conds[s]), 2 * len(listed))
        temp = temp[np.lexsort((rank[temp], faces.index[temp]))]
    # the first row of each particle in that order (np.unique's first occurrences, as the
    # rows are sorted by particle: 7 of 30 us at two faces, CPU)
    ids = faces.index[temp]
    first = np.flatnonzero(np.concatenate(([True], ids[1:] != ids[:-1]))) if ids.size \
        else np.zeros(0, dtype=np.intp)
    fixed = ids[first]
    constraint = _constraint(fixed, temp[first], value, sides, conds, history) \
        if fixed.size else Constraint.none()
    area = faces.measure * thickness
    return BoundaryData(kind, g, h, T_inf, area, constraint, fixed, faces.index,
                        tuple(g_terms))


def _constraint(fixed, rows, value, sides, conds, history) -> Constraint:
    """T = value(t) + gradient . x on the fixed particles (the face rows chosen for them);
    a side whose value is a function of t contributes f(t) on its particles."""
    base = value[rows].copy()
    terms = []
    side_of = sides[rows]
    for s, f in history.items():
        if f is None:
            continue
        on = side_of == s
        if on.any():
            base[on] -= f.at(0.0)  # value holds f(0) + gradient . x: keep the x part
            terms.append((f, on.astype(float)))
    return Constraint.timed(fixed, base, terms)


def flux_projection(particles: ParticleSet, data: BoundaryData
                    ) -> tuple[sp.csr_matrix, np.ndarray, sp.csr_matrix]:
    """(P, b, R) on the component-major flux space (N d): q = P q_model + b + R T (module doc)."""
    n, d = particles.n, particles.dim
    faces = particles.faces
    rows = np.flatnonzero(np.isin(data.kind, ("flux", "insulated", "convection"))
                          & ~np.isin(faces.index, data.fixed))
    idx, inv = np.unique(faces.index[rows], return_inverse=True)
    nrm = faces.normal[rows]
    S = np.zeros((idx.size, d, d))
    np.add.at(S, inv, nrm[:, :, None] * nrm[:, None, :])
    # sum_s n_s (-g_s) and sum_s n_s h_s: right-hand sides of n_s . q = -g_s (+ h_s T)
    rhs_b = np.zeros((idx.size, d))
    rhs_r = np.zeros((idx.size, d))
    np.add.at(rhs_b, inv, nrm * (-data.g[rows] - data.h[rows] * data.T_inf[rows])[:, None])
    np.add.at(rhs_r, inv, nrm * data.h[rows][:, None])
    lam, Q = np.linalg.eigh(S)
    keep = lam > 0.25 * lam.max(axis=1, keepdims=True)
    inv_lam = np.where(keep, 1.0 / np.where(keep, lam, 1.0), 0.0)
    pinv = np.einsum("mak,mk,mbk->mab", Q, inv_lam, Q)
    proj = np.eye(d)[None] - np.einsum("mak,mk,mbk->mab", Q, keep.astype(float), Q)
    b_loc = np.einsum("mab,mb->ma", pinv, rhs_b)
    r_loc = np.einsum("mab,mb->ma", pinv, rhs_r)

    Pfull = np.repeat(np.eye(d)[None], n, axis=0)
    Pfull[idx] = proj
    ii = np.arange(n)
    r_i, c_i, v_i = [], [], []
    for a in range(d):
        for c in range(d):
            r_i.append(a * n + ii)
            c_i.append(c * n + ii)
            v_i.append(Pfull[:, a, c])
    P = sp.csr_matrix((np.concatenate(v_i), (np.concatenate(r_i), np.concatenate(c_i))),
                      shape=(n * d, n * d))
    b = np.zeros(n * d)
    for a in range(d):
        b[a * n + idx] = b_loc[:, a]
    R = sp.csr_matrix((r_loc.T.ravel(), (np.concatenate([a * n + idx for a in range(d)]),
                                         np.tile(idx, d))), shape=(n * d, n))
    P.eliminate_zeros()
    R.eliminate_zeros()
    return P, b, R
