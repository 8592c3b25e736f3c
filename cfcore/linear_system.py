"""A plain first-order system M u' + K u = F(t) for `cfcore.march` (every unknown a
temperature: energy 1^T M u, power 1^T F)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore.material import Material
from cfcore.system import Constraint, Load


@dataclass(frozen=True)
class LinearSystem:
    """A plain first-order system M u' + K u = load(t) for the stepper (a `FirstOrderSystem`
    whose every unknown counts as a temperature; energy 1^T M u, power 1^T F)."""

    M: sp.spmatrix
    K: sp.spmatrix
    load: Load
    constraint: Constraint = field(default_factory=Constraint.none)
    flux_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    material: Material | None = None
    notes: tuple[str, ...] = ()

    @property
    def n_T(self) -> int:
        """Every unknown counts as a temperature."""
        return int(self.M.shape[0])

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """The state itself."""
        return u

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """The entries at `flux_dofs`."""
        return u[..., self.flux_dofs]

    def stored_energy(self, u: np.ndarray) -> float:
        """1^T M u."""
        return float(np.sum(self.M @ u))

    def power(self, t: float) -> float:
        """1^T F(t)."""
        return float(np.sum(self.load(t)))

    def power_of_load(self, F: np.ndarray, t: float) -> float:
        """1^T F of an evaluated load."""
        return float(np.sum(F))

    def power_of_loads(self, F: np.ndarray) -> np.ndarray:
        """1^T F of each row of F."""
        return np.sum(F, axis=1)
