"""Loads integrated at quadrature points: F_i(t) = sum_q phi_i(x_q) P_q(t), and densities.

P_q = S(x_q, t) w_q |J_q| d is the heat (W) the source puts into quadrature point q, from
`cfcore.sources.SourceEvaluator`, renormalised there so sum_q P_q equals the share of the
active sources' power inside the body exactly (docs/fem.md#loads,
docs/references.md#energy-balance). The Lagrange (and P0) basis is a partition of unity, sum_i
phi_i(x_q) = 1, so sum_i F_i = sum_q P_q: the nodal load keeps the power to round-off. Moving
sources touch only the quadrature points within their reach.

`density_load(target, f)` is the general load of a density f: F_i = d sum_q f(x_q) . phi_i(x_q)
w_q |J_q| = d (f, phi_i), scalar f on the temperature rows, vector f on the flux rows (the qC
row forcing (S_q, p) of a manufactured solution), or f phi_i.n on facets (dual boundary data).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
import scipy.sparse as sp
from skfem import CellBasis, FacetBasis

from cfcore.scene import Source

PULSE = "plane-pulse"


def quadrature_points(basis: CellBasis, scale: float) -> tuple[np.ndarray, np.ndarray]:
    """Global quadrature points (Nq, d) and weights (Nq,) = w_q |J_q| times `scale`."""
    x = basis.mapping.F(basis.X)  # (d, n_elements, n_qp)
    points = x.reshape(x.shape[0], -1).T.copy()
    weights = (basis.dx * scale).ravel()
    return points, weights


def basis_at_quadrature(basis: CellBasis) -> sp.csr_matrix:
    """Sparse (n_dofs, Nq) matrix of phi_i(x_q): the map from point heats to nodal loads."""
    n_el, n_qp = basis.dx.shape
    cols = np.arange(n_el * n_qp).reshape(n_el, n_qp)
    rows, vals, cidx = [], [], []
    for j in range(basis.Nbfun):
        phi = np.asarray(basis.basis[j][0])  # (n_elements, n_qp)
        rows.append(np.broadcast_to(basis.element_dofs[j][:, None], (n_el, n_qp)).ravel())
        vals.append(np.broadcast_to(phi, (n_el, n_qp)).ravel())
        cidx.append(cols.ravel())
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cidx))),
        shape=(basis.N, n_el * n_qp),
    )


class QuadratureLoad:
    """load(t) -> (n_dofs,) nodal source loads in W for the volumetric sources of a scene."""

    def __init__(self, basis: CellBasis, sources: Sequence[Source], scale: float,
                 domain=None) -> None:
        """Project `sources` (pulses excluded) onto `basis`, scaled by `scale`."""
        self.sources = tuple(s for s in sources if s.shape != PULSE)
        self.n = basis.N
        self.evaluator = None
        if self.sources:
            from cfcore.sources import SourceEvaluator

            points, weights = quadrature_points(basis, scale)
            self.phi = basis_at_quadrature(basis)
            self.evaluator = SourceEvaluator(self.sources, points, weights, thickness=scale,
                                             domain=domain)

    def __call__(self, t: float) -> np.ndarray:
        """The load vector at time t."""
        if self.evaluator is None:
            return np.zeros(self.n)
        return self.phi @ self.evaluator(t)


def pulse_energy_at_vertices(
    sources: Sequence[Source], points: np.ndarray, weights: np.ndarray
) -> np.ndarray:
    """Energy / (rho c) a plane pulse deposits at each P1 vertex: weights * Delta T."""
    pulses = tuple(s for s in sources if s.shape == PULSE)
    if not pulses:
        return np.zeros(len(weights))
    from cfcore.sources import pulse_deposit

    return weights * pulse_deposit(pulses, points, weights)


class DensityLoad:
    """F = d (f, phi_i) for densities f on a scalar or vector basis (cells or facets).

    The quadrature-point-to-dof matrix A[i, (q, c)] = d w_q |J_q| phi_i^c(x_q) is built once;
    each call evaluates f at `points` (Nq, d) and returns A @ f. With `normal=True` (vector
    basis on facets) the test function is phi_i . n: F_i = d <f, phi_i . n>.
    """

    def __init__(self, basis, scale: float = 1.0, normal: bool = False,
                 intorder: int | None = None) -> None:
        """Prepare the projection onto `basis` (quadrature order `intorder`)."""
        if intorder is not None:
            if isinstance(basis, FacetBasis):
                raise ValueError("intorder: rebuild the FacetBasis with its own intorder")
            basis = CellBasis(basis.mesh, basis.elem, intorder=intorder)
        x = np.asarray(basis.global_coordinates())  # (d, n_el, n_qp)
        self.points = x.reshape(x.shape[0], -1).T.copy()
        w = np.asarray(basis.dx) * scale  # (n_el, n_qp)
        n_el, n_qp = w.shape
        rows, vals = [], []
        for j in range(basis.Nbfun):
            phi = np.asarray(basis.basis[j][0])  # (n_el, n_qp) or (d, n_el, n_qp)
            if normal:
                phi = np.sum(phi * np.asarray(basis.normals), axis=0)
            phi = phi[None] if phi.ndim == 2 else phi
            # column index (q, c): quadrature point q = e n_qp + k, component c
            vals.append((np.moveaxis(phi, 0, -1) * w[..., None]).ravel())
            dofs = np.broadcast_to(basis.element_dofs[j][:, None, None], (n_el, n_qp, len(phi)))
            rows.append(dofs.ravel())
        self.components = len(phi)
        cols = np.tile(np.arange(n_el * n_qp * self.components), basis.Nbfun)
        self.matrix = sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), cols)),
            shape=(basis.N, n_el * n_qp * self.components),
        )

    def __call__(self, f: Callable[[np.ndarray], np.ndarray] | np.ndarray) -> np.ndarray:
        """Load of f: a callable of points (Nq, d) or its values, (Nq,) or (Nq, components)."""
        values = f(self.points) if callable(f) else f
        values = np.asarray(values, dtype=float).reshape(len(self.points), self.components)
        return self.matrix @ values.ravel()


def density_load(target, f, rows: str = "T", intorder: int | None = None) -> np.ndarray:
    """d (f, phi_i) on the temperature (rows='T', scalar f) or flux (rows='q', vector f) space.

    `target` is a `fem_reference.discretise.FEMDiscretisation` (its bases and thickness d) or
    a scikit-fem basis (d = 1); f maps points (N, d) to (N,) or (N, d) values.
    """
    if rows not in ("T", "q"):
        raise ValueError(f"rows must be 'T' or 'q', got {rows!r}")
    basis = getattr(target, "basis_T" if rows == "T" else "basis_q", target)
    scale = float(getattr(target, "scale", 1.0))
    return DensityLoad(basis, scale, intorder=intorder)(f)
