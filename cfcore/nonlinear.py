"""The nonlinear system C(u) u' + K(u) u + r(T) = F(t) of T-dependent properties.

u = T (Fourier) or u = [T, qC] (Cattaneo, Jeffreys: the block form of `cfcore.nonlinear_cf`,
C = diag(rho c(T) M_T, tau(T) M_q), K with k_F(T), k_C(T)). For Fourier a discretisation
(`mps.variable`, `fem_reference.variable`) supplies the assembly callbacks

    C(T)  capacity: rho c(T) mass (lumped particle volumes, or the P1 mass with c at the
          quadrature points)
    K(T)  conduction with k(T) (plus the constant Robin part of convection sides)
    r(T)  radiation on the radiating nodes: a_i eps sigma (T_i^4 - T_inf^4), a_i the face
          measure (lumped), with its diagonal tangent 4 a_i eps sigma T_i^3

and `cfcore.newton` integrates it. The stored energy is the enthalpy form
sum_i int rho H(T) (H = int_{T_ref}^T c), so with c(T) energy is checked against the
scene's own definition rather than a linearised rho c T.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore.material import Material
from cfcore.system import Constraint, Load

SIGMA = 5.670374419e-8  # Stefan-Boltzmann constant [W m^-2 K^-4] (CODATA 2018, exact)


@dataclass(frozen=True)
class Radiation:
    """Radiating nodes with weights a_i eps_i sigma [W/K^4] and ambient T_inf,i."""

    nodes: np.ndarray
    weights: np.ndarray
    T_inf: np.ndarray

    def loss(self, T: np.ndarray) -> np.ndarray:
        """r(T) on the nodes [W] (outward)."""
        x = T[self.nodes]
        return self.weights * (x**4 - self.T_inf**4)

    def tangent(self, T: np.ndarray) -> np.ndarray:
        """dr/dT on the nodes."""
        return 4.0 * self.weights * T[self.nodes] ** 3

    def power(self, T: np.ndarray) -> float:
        """Radiated power sum r_i(T) [W]."""
        return float(np.sum(self.loss(T)))

    def without(self, dofs: np.ndarray) -> Radiation:
        """The same radiation minus the nodes held at a prescribed temperature."""
        keep = ~np.isin(self.nodes, dofs)
        return Radiation(self.nodes[keep], self.weights[keep], self.T_inf[keep])


@dataclass(frozen=True)
class NonlinearSystem:
    """C(u) u' + K(u) u + r(T) = load(t): u = T (Fourier, `n_q` = 0) or [T, qC] (C/F, the
    callbacks take and return the whole block, `cfcore.nonlinear_cf`)."""

    n_T: int
    capacity: Callable[[np.ndarray], sp.csr_matrix]
    conduction: Callable[[np.ndarray], sp.csr_matrix]
    load: Load
    constraint: Constraint
    enthalpy: Callable[[np.ndarray], float]
    material: Material
    radiation: Radiation | None = None
    flux: Callable[[np.ndarray], np.ndarray] | None = None
    operators: object | None = None
    notes: tuple[str, ...] = ()
    n_q: int = 0
    flux_dofs: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    nonlinear: bool = True

    @property
    def n(self) -> int:
        """Number of unknowns n_T + n_q."""
        return self.n_T + self.n_q

    def temperature(self, u: np.ndarray) -> np.ndarray:
        """The temperature block of u."""
        return u[..., : self.n_T]

    def cattaneo_flux(self, u: np.ndarray) -> np.ndarray:
        """The qC block of u (empty for Fourier)."""
        return u[..., self.n_T :]

    def total_flux(self, u: np.ndarray) -> np.ndarray:
        """q = -k_F(T) grad T (the discretisation's `flux`) + qC; zeros without a `flux`."""
        if self.flux is None:
            return np.zeros(0)
        q = self.flux(self.temperature(u))
        return q + self.cattaneo_flux(u) if self.n_q else q

    def residual_terms(self, u: np.ndarray) -> np.ndarray:
        """N(u) = K(u) u + r(T), the state part of the residual."""
        out = self.conduction(u) @ u
        if self.radiation is not None:
            np.add.at(out, self.radiation.nodes, self.radiation.loss(u))
        return out

    def stored_energy(self, u: np.ndarray) -> float:
        """int rho H(T) dV [J] (enthalpy form)."""
        return float(self.enthalpy(self.temperature(u)))

    def radiated_power(self, u: np.ndarray) -> float:
        """sum r_i(T) [W], 0 without radiation."""
        return 0.0 if self.radiation is None else self.radiation.power(u)

    def power(self, t: float) -> float:
        """The prescribed heat input sum F(t) [W] (without the radiated loss)."""
        return float(np.sum(self.load(t)))

    def power_of_load(self, F: np.ndarray, t: float = 0.0) -> float:
        """sum F [W] of an evaluated load."""
        return float(np.sum(F[: self.n_T]))


def is_nonlinear(system) -> bool:
    """True for a system `cfcore.newton` must integrate."""
    return bool(getattr(system, "nonlinear", False))


def nonlinear_scene(scene) -> bool:
    """True when a scene needs the nonlinear step: k(T) or c(T) (of the base material or a
    region), or a radiating side."""
    from cfcore.properties import variable

    return variable(scene.material) or any(b.kind == "radiation" for b in scene.boundaries) \
        or any(variable(r.material(scene.material)) for r in scene.regions)
