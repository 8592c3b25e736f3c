"""Scene boundary conditions on mesh facets, grouped by kind (docs/model.md#total-flux-walls,
docs/output-contract.md#scene-file).

Each named side (left/right/..., outer/inner, gmsh physical names) gets
`scene.boundary_on(side)`; boundary facets no side names fall under the 'all' entry.
Temperature and flux values are affine in x, `Boundary.value_at`: value + gradient . x
(steady square: T(x, 0) = x). A callable value of points (N, d) -> (N,) is also accepted
(manufactured boundary data in tests); the gradient is then added to it.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from skfem import Mesh

from cfcore.scene import Boundary, Scene, SceneError


@dataclass(frozen=True)
class SideCondition:
    """A boundary condition and the mesh facets it applies to."""

    side: str
    condition: Boundary
    facets: np.ndarray


def evaluate(condition: Boundary, x: np.ndarray) -> np.ndarray:
    """The prescribed temperature / flux value of a condition at points x of shape (d, ...)."""
    shape = x.shape[1:]
    pts = x.reshape(x.shape[0], -1).T
    if callable(condition.value):
        ramp = replace(condition, value=0.0).value_at(pts)  # the gradient part alone
        return (np.asarray(condition.value(pts), dtype=float).ravel() + ramp).reshape(shape)
    return condition.value_at(pts).reshape(shape)


def ambient(condition: Boundary, x: np.ndarray) -> np.ndarray:
    """The convection ambient temperature T_inf at points x of shape (d, ...)."""
    return np.full(x.shape[1:], float(condition.T_inf))


def side_conditions(scene: Scene, mesh: Mesh) -> list[SideCondition]:
    """The condition on every boundary facet group, in side order."""
    named = dict(mesh.boundaries or {})
    sides = scene.domain.sides or tuple(named)
    known = set(sides) | {"all"}
    for b in scene.boundaries:
        if b.side not in known:
            raise SceneError(
                f"boundary.side: {b.side!r} is not a side of this domain (sides: {sides})"
            )
    out = []
    covered = [np.zeros(0, dtype=np.int64)]
    for side in sides:
        facets = np.asarray(named.get(side, np.zeros(0, dtype=np.int64)), dtype=np.int64)
        covered.append(facets)
        out.append(SideCondition(side, scene.boundary_on(side), facets))
    rest = np.setdiff1d(mesh.boundary_facets(), np.concatenate(covered))
    if len(rest):
        out.append(SideCondition("", scene.boundary_on(""), rest))
    return [s for s in out if len(s.facets)]


def of_kind(conditions: list[SideCondition], kind: str) -> list[SideCondition]:
    """The side conditions of one kind (temperature, flux, insulated, convection)."""
    return [s for s in conditions if s.condition.kind == kind]
