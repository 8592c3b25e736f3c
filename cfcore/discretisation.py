"""What a solver package hands to the shared pipeline: operators plus where the fields live.

Both `mps.discretise` and `fem_reference.discretise` return a `Discretisation`; the
verification runner builds the C/F system from `operators`, integrates it with GS4 and
writes fields at `points` with `weights` (docs/output-contract.md#fields-npz). In 2D every
integrated quantity (masses, divergence, loads, weights) includes the plate thickness d, so
sum(rho c weights T) is an energy in J and the loads are in W.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore.system import Operators


@dataclass(frozen=True)
class Discretisation:
    """Operators and output maps of one discretisation of a scene.

    points:        (N, d) locations of the output values (particles, P1 vertices)
    weights:       (N,) particle volumes or lumped P1 masses, times the thickness in 2D
    initial_T:     (n_T,) initial temperature dofs (includes a plane pulse released at t = 0)
    probe_matrix:  (n_probes, n_T) interpolation of T dofs to the scene's probe points
    point_values:  (N, n_T) map from T dofs to values at `points` (identity for P1/particles)
    flux_at_points: maps the total flux on the flux space (n_q,) to (N, d) values, or None
    cells:         meshio-style cell blocks for XDMF output ([] for a particle cloud)
    info:          solver facts for result.json (h, formulation, kernel, counts, notes)
    system:        a ready first-order system (M, K, load, constraint, n_T, n_q, flux_dofs,
                   total_flux, stored_energy, power) when the discretisation keeps fields the
                   shared builder does not (the dual mixed FEM keeps qF); else None and the
                   pipeline calls cfcore.system.build_cf_system(operators, material)
    """

    operators: Operators
    points: np.ndarray
    weights: np.ndarray
    initial_T: np.ndarray
    probe_matrix: sp.csr_matrix
    point_values: sp.csr_matrix
    flux_at_points: Callable[[np.ndarray], np.ndarray] | None = None
    cells: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    system: object | None = None
