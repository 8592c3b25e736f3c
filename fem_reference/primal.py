"""Primal mixed operators: T in P1 (or P2), q in discontinuous vector P0 (or P1).

With B_ji = d (grad phi_i, p_j) (d the plate thickness in 2D, 1 otherwise):

    mass_q grad = B           (grad: L2 projection of grad T onto the flux space)
    div         = -B^T        (-(grad phi_i, q): integration by parts, boundary flux natural)
    -div grad   = B^T mass_q^-1 B = d (grad phi_i, grad phi_j)

the last identity exact because grad of P1 (P2) lies in vector P0 (P1). The energy row
rho c mass_T T' + div q = S then is the weak form (rho c T', phi) - (q, grad phi) =
(S, phi) + <g, phi> with g = -q.n the flux INTO the body (docs/fem.md#primal). Temperature
BCs are essential, flux BCs the natural load <g, phi>, convection the Robin pair
robin = <h phi_i, phi_j>, load <h T_inf, phi>. mass_q is element-local (diagonal for P0), so
the Cattaneo row condenses element by element.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.sparse as sp
from skfem import (
    CellBasis,
    ElementDG,
    ElementLineP0,
    ElementLineP1,
    ElementLineP2,
    ElementTetP0,
    ElementTetP1,
    ElementTetP2,
    ElementTriP0,
    ElementTriP1,
    ElementTriP2,
    ElementVector,
    FacetBasis,
    Mesh,
)

from cfcore.scene import Scene, SceneError
from cfcore.system import Constraint, Operators
from fem_reference import forms
from fem_reference.boundaries import SideCondition, ambient, evaluate, of_kind, side_conditions
from fem_reference.loads import QuadratureLoad

LAGRANGE = {
    1: {"P1": ElementLineP1, "P2": ElementLineP2},
    2: {"P1": ElementTriP1, "P2": ElementTriP2},
    3: {"P1": ElementTetP1, "P2": ElementTetP2},
}
P0 = {1: ElementLineP0, 2: ElementTriP0, 3: ElementTetP0}


def thickness_factor(scene: Scene) -> float:
    """d for 2D plates (integrals are through the thickness), 1 in 1D and 3D."""
    return scene.domain.plate_thickness(scene.dim)


@dataclass(frozen=True)
class PrimalSpaces:
    """The bases of the primal mixed method and the facts the output maps need."""

    mesh: Mesh
    basis_T: CellBasis
    basis_q: CellBasis
    scale: float
    element: str


def spaces(mesh: Mesh, element: str, scale: float) -> PrimalSpaces:
    """P1 x vector P0 or P2 x vector discontinuous P1 on a mesh."""
    dim = mesh.dim()
    if element not in ("P1", "P2"):
        raise SceneError(f"element: {element!r} is not P1 or P2")
    e_T = LAGRANGE[dim][element]()
    e_q = ElementVector(P0[dim]() if element == "P1" else ElementDG(LAGRANGE[dim]["P1"]()))
    basis_T = CellBasis(mesh, e_T)
    return PrimalSpaces(mesh, basis_T, basis_T.with_element(e_q), scale, element)


def temperature_constraint(conds: list[SideCondition], basis: CellBasis) -> Constraint:
    """T = value on temperature sides; a dof on several sides gets the mean of their values."""
    temp = of_kind(conds, "temperature")
    if not temp:
        return Constraint.none()
    total = np.zeros(basis.N)
    count = np.zeros(basis.N)
    timed = []  # (f, dofs) of sides whose value is f(t) + gradient . x
    for s in temp:
        dofs = basis.get_dofs(s.facets).all()
        f = s.condition.history
        cond = s.condition if f is None else replace(s.condition, value=0.0)
        total[dofs] += evaluate(cond, basis.doflocs[:, dofs])
        count[dofs] += 1.0
        if f is not None:
            timed.append((f, dofs))
    dofs = np.flatnonzero(count)
    terms = []
    for f, on in timed:
        w = np.zeros(basis.N)
        w[on] = 1.0
        terms.append((f, (w / np.maximum(count, 1.0))[dofs]))
    return Constraint.timed(dofs, total[dofs] / count[dofs], terms)


def boundary_terms(
    conds: list[SideCondition], basis: CellBasis, scale: float
) -> tuple[np.ndarray, sp.csr_matrix | None]:
    """Natural boundary load <g, phi> + <h T_inf, phi> and Robin matrix <h phi_i, phi_j>."""
    load = np.zeros(basis.N)
    robin = None
    for s in of_kind(conds, "flux") + of_kind(conds, "convection"):
        fb = FacetBasis(basis.mesh, basis.elem, facets=s.facets)
        x = np.asarray(fb.global_coordinates())
        b = s.condition
        if b.kind == "flux":
            g = evaluate(b, x)
        else:
            g = b.h * ambient(b, x)
            r = scale * b.h * forms.mass.assemble(fb)
            robin = r if robin is None else robin + r
        load += scale * forms.weighted_load.assemble(fb, g=g)
    return load, (None if robin is None else sp.csr_matrix(robin))


def primal_operators(
    scene: Scene, mesh: Mesh, element: str = "P1", lumped: bool = False
) -> tuple[Operators, PrimalSpaces]:
    """cfcore Operators (mass_T, mass_q, grad, div, loads, BCs) of the primal mixed method."""
    scale = thickness_factor(scene)
    sp_ = spaces(mesh, element, scale)
    bT, bq = sp_.basis_T, sp_.basis_q
    mass_T = scale * forms.mass.assemble(bT)
    if lumped:
        if element != "P1":
            raise SceneError("lumped mass: only for P1 (lumped P2 mass is singular on triangles)")
        mass_T = sp.diags(np.asarray(mass_T.sum(axis=1)).ravel())
    B = scale * forms.gradient.assemble(bT, bq)  # (n_q, n_T): d (grad phi_i, p_j)
    local = forms.vector_mass.elemental(bq)  # element-local blocks of the DG mass
    mass_q = scale * local.tocsr()
    grad = sp.csr_matrix(local.inverse().tocsr() @ B) / scale
    div = sp.csr_matrix(-B.T)

    conds = side_conditions(scene, mesh)
    # a flux side with value f(t) + gradient . x: its gradient part in the fixed load, and
    # the load of a unit value scaled by f(t) at each call (the load is linear in the value)
    timed = [(s.condition.history, boundary_terms(
        [replace(s, condition=replace(s.condition, value=1.0, gradient=()))], bT, scale)[0])
        for s in of_kind(conds, "flux") if s.condition.history is not None]
    fixed = [replace(s, condition=replace(s.condition, value=0.0))
             if s.condition.kind == "flux" and s.condition.history is not None else s
             for s in conds]
    bc_load, robin = boundary_terms(fixed, bT, scale)
    source = QuadratureLoad(bT, scene.sources, scale, scene.domain)

    def load_T(t: float) -> np.ndarray:
        return source(t) + bc_load + sum(f.at(t) * unit for f, unit in timed)

    ops = Operators(
        mass_T=sp.csr_matrix(mass_T),
        mass_q=sp.csr_matrix(mass_q),
        grad=grad,
        div=div,
        load_T=load_T,
        robin=robin,
        constraint_T=temperature_constraint(conds, bT),
        flux_dim=mesh.dim(),
    )
    return ops, sp_
