"""The two contracts of the pipeline: a first-order system for GS4-1, and a discretiser.

Scene -> discretiser -> `Discretisation` (operators, output maps) -> first-order system
M u' + K u = F(t) (thesis eqs. (80)-(84); docs/model.md#two-field-system) -> `cfcore.march`.
The stepper reads a system only through `FirstOrderSystem`; `cfcore.system.CFSystem`,
`cfcore.march.LinearSystem` and `fem_reference.dual.DualSystem` implement it. Both solver
packages expose a `discretise` with the `Discretiser` signature (extra keyword arguments,
such as the FEM element or the MPS kernel radius, come after it and have defaults).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Protocol, runtime_checkable

import numpy as np
import scipy.sparse as sp

if TYPE_CHECKING:
    from cfcore.discretisation import Discretisation
    from cfcore.material import Material
    from cfcore.scene import Scene
    from cfcore.system import Constraint, Load


@runtime_checkable
class FirstOrderSystem(Protocol):
    """M u' + K u = load(t), u[constraint.dofs] = constraint.values(t).

    The first n_T unknowns are temperatures; `flux_dofs` are the flux unknowns the linear
    solver may condense (empty: none); `material` (None for a plain ODE) scales the flux rows
    of the divergence guard; `notes` go to result.json. Energies and powers are in J and W
    (through the thickness in 2D).
    """

    @property
    def M(self) -> sp.spmatrix:
        """The mass matrix M."""
        ...

    @property
    def K(self) -> sp.spmatrix:
        """The stiffness matrix K."""
        ...

    @property
    def load(self) -> Load:
        """The load F(t) of the energy and flux rows."""
        ...

    @property
    def constraint(self) -> Constraint:
        """The essential values u[dofs] = values(t)."""
        ...

    @property
    def n_T(self) -> int:
        """Number of temperature unknowns (the first n_T of u)."""
        ...

    @property
    def flux_dofs(self) -> np.ndarray:
        """Indices of the flux unknowns the linear solver may condense."""
        ...

    @property
    def material(self) -> Material | None:
        """The material (None for a plain ODE)."""
        ...

    @property
    def notes(self) -> tuple[str, ...]:
        """Notes for result.json."""
        ...

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """The temperature unknowns of a state (or of a stack of states)."""
        ...

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """q = qF + qC on the flux space of the formulation."""
        ...

    def stored_energy(self, u: np.ndarray) -> float:
        """The discrete thermal energy of a state."""
        ...

    def power(self, t: float) -> float:
        """Heat entering the body per unit time at t (evaluates the load)."""
        ...

    def power_of_load(self, F: np.ndarray, t: float) -> float:
        """The same power from a load vector F = load(t) already evaluated."""
        ...


class Discretiser(Protocol):
    """scene (+ resolution, formulation overriding scene.discretization) -> Discretisation."""

    def __call__(self, scene: Scene, resolution: int | None = None, *,
                 formulation: str | None = None) -> Discretisation:
        """Discretise `scene` at `resolution` with `formulation` (None: the scene's own)."""
        ...
