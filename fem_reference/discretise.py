"""`discretise(scene)`: the scikit-fem reference discretisation of a scene (docs/fem.md,
docs/output-contract.md#fields-npz).

Primal mixed (default): T in P1/P2 with q in discontinuous vector P0/P1 (`primal`); dual
mixed: q in RT0 with T in P0 (`dual`, its own block system with qF kept as a field). Fields
leave as P1 vertex values with lumped P1 weights times the thickness, so
sum(rho c weights T) is the energy in J; a plane pulse is deposited so its energy is exact.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from skfem import CellBasis

from cfcore.discretisation import Discretisation
from cfcore.material import Material
from cfcore.nonlinear import nonlinear_scene
from cfcore.protocols import FirstOrderSystem
from cfcore.scene import Scene, SceneError
from cfcore.system import build_cf_system
from cfcore.variant import Variant, rate_load
from fem_reference import outputs
from fem_reference.dual import DualOperators, dual_operators, dual_system
from fem_reference.loads import pulse_energy_at_vertices
from fem_reference.meshes import build_mesh, cell_type, mesh_size
from fem_reference.primal import LAGRANGE, primal_operators, thickness_factor


@dataclass(frozen=True)
class FEMDiscretisation(Discretisation):
    """A `Discretisation` that also keeps its scikit-fem bases and the thickness factor d,
    so studies can build further loads with `fem_reference.loads.density_load`."""

    basis_T: CellBasis | None = None
    basis_q: CellBasis | None = None
    scale: float = 1.0


def _pulse_increment(scene, mesh, weights, locations, element) -> np.ndarray:
    """Temperature dofs of the plane pulses with 1^T mass_T dT = sum of deposited energies."""
    e = pulse_energy_at_vertices(scene.sources, mesh.p.T, weights)
    if not np.any(e):
        return np.zeros(locations.shape[1])
    if element == "P1":
        return e / weights  # consistent and lumped P1 mass share the row sums `weights`
    if element == "P0":
        # vertex i gives its energy to its elements in proportion to their share of m_i
        vol = outputs.element_volumes(mesh) * thickness_factor(scene)
        nv = mesh.t.shape[0]
        share = (vol / nv)[None, :] * (e / weights)[mesh.t]
        return share.sum(axis=0) / vol
    # P2: the P1 deposit itself (a P1 function is a P2 function with the same integral),
    # not an L2 projection, which would oscillate around the point
    p1 = CellBasis(mesh, LAGRANGE[mesh.dim()]["P1"]())
    return outputs.probe_matrix(p1, locations.T) @ (e / weights)


def discretise(
    scene: Scene,
    resolution: int | None = None,
    element: str = "P1",
    formulation: str | None = None,
    lumped: bool = False,
) -> FEMDiscretisation:
    """Mesh the scene and build operators, output maps and the initial state (formulation
    'primal', the default, or 'dual'; the scene's MPS formulation does not apply here)."""
    formulation = formulation or "primal"
    res = int(resolution or scene.discretization.resolution)
    variant = Variant.parse(scene.discretization.variant).for_scene(scene)
    _check(scene, variant, formulation)
    mesh = build_mesh(scene.domain, res)
    scale = thickness_factor(scene)
    weights = outputs.lumped_vertex_weights(mesh, scale)
    notes = []
    if formulation == "primal":
        ops, spaces = primal_operators(scene, mesh, element, lumped)
        basis_T, basis_q = spaces.basis_T, spaces.basis_q
        point_values = outputs.vertex_selection(basis_T)
        T_locations = basis_T.doflocs
        kind = element
        if lumped:
            notes.append("lumped P1 temperature mass")
    elif formulation == "dual":
        if element != "P1":
            notes.append(f"element {element!r} ignored: the dual mixed method is RT0 x P0")
        ops, basis_T, basis_q = dual_operators(scene, mesh)
        point_values = outputs.element_to_vertex(mesh)
        T_locations = mesh.p[:, mesh.t].mean(axis=1)
        kind = "RT0xP0"
        notes.append("dual mixed: temperature BCs natural, flux BCs essential, qF kept as a field")
    else:
        raise SceneError(f"formulation: {formulation!r} is not 'primal' or 'dual'")

    if variant.E1 and scene.material.has_cattaneo_flux:
        ops = replace(ops, load_T=rate_load(ops.load_T, scene))
    T0 = scene.initial.evaluate(T_locations.T)
    T0 = T0 + _pulse_increment(
        scene, mesh, weights, T_locations, "P0" if formulation == "dual" else element
    )
    if scene.domain.shape in ("disc", "annulus") and element == "P2":
        notes.append("straight-sided P2 on a curved boundary: geometry error O(h^2)")
    system = dual_system(ops, scene.material) if isinstance(ops, DualOperators) else None
    if scene.regions:  # several materials: per-element coefficients (fem_reference.regions)
        system, facts = _region_system(scene, ops, basis_T, basis_q, scale, lumped)
        notes.append(f"regions {facts['regions']}: elements {facts['region_elements']}")
    if nonlinear_scene(scene):  # issue 16: k(T), c(T) or radiation -> fem_reference.variable
        system = _nonlinear_system(scene, ops, mesh, (basis_T, basis_q), scale, element,
                                   formulation != "primal" or lumped)
    info = {
        "h": scene.domain.extent / res if scene.domain.extent else mesh_size(mesh),
        "h_max": mesh_size(mesh),
        "n_elements": int(mesh.t.shape[1]),
        "n_vertices": int(mesh.p.shape[1]),
        "element": kind,
        "formulation": formulation,
        "n_dofs": int(ops.n_T + ops.n_q),
        "n_T": int(ops.n_T),
        "n_q": int(ops.n_q),
        "notes": notes,
    }
    return FEMDiscretisation(
        operators=ops,
        points=np.ascontiguousarray(mesh.p.T),
        weights=weights,
        initial_T=T0,
        probe_matrix=outputs.probe_matrix(basis_T, scene.time.probes),
        point_values=point_values,
        flux_at_points=outputs.flux_to_vertices(basis_q),
        cells=outputs.meshio_cells(mesh, cell_type(mesh)),
        info=info,
        system=system,
        basis_T=basis_T,
        basis_q=basis_q,
        scale=scale,
    )


def _check(scene: Scene, variant: Variant, formulation: str) -> None:
    """Refuse the variants and region set-ups the FEM formulations do not have."""
    if set(variant.flags) - {"E1", "E4", "explicit"}:  # raw, E3: MPS code; E6: MPS sources
        raise SceneError(f"variant {variant.name!r}: FEM takes only E1, E4, explicit; the "
                         f"thesis's own runs are MPS (--solver mps)")
    if variant.E1 and formulation == "dual":
        raise SceneError("variant E1 is not available for the dual FEM formulation")
    if scene.regions and variant.flags:
        raise SceneError("regions (several materials) need variant 'ours' (the thesis's "
                         "variants assume one material)")


def _nonlinear_system(scene, ops, mesh, bases, scale, element, unsupported: bool):
    """The k(T), c(T), tau(T) or radiation system (`fem_reference.variable`; several
    materials, Fourier: `fem_reference.variable_regions`), primal P1 only (bases: the T
    and flux bases)."""
    if unsupported:
        raise SceneError("T-dependent properties and radiation: FEM primal P1 only")
    from fem_reference.variable import radiation_on_facets, variable_system

    basis_T, basis_q = bases
    rad = radiation_on_facets(scene, mesh, basis_T, scale, ops.constraint_T.dofs)
    if scene.regions:
        if element != "P1":
            raise SceneError(f"T-dependent properties and radiation: FEM element P1 only, "
                             f"got {element!r}")
        from fem_reference.variable_regions import region_variable_system

        return region_variable_system(scene, ops, basis_T, basis_q, scale, rad)
    return variable_system(scene, ops, basis_T, scale, element, rad, basis_q=basis_q)


def _region_system(scene, ops, basis_T, basis_q, scale, lumped):
    """The per-element system of several materials and its facts (fem_reference.regions)."""
    from cfcore.region_system import build_region_system
    from fem_reference.regions import dual_region_operators, primal_coefficients

    if isinstance(ops, DualOperators):  # the 1/k_K-weighted RT0 mass (Fourier only)
        weighted, facts = dual_region_operators(scene, ops, basis_T, basis_q, scale)
        return dual_system(weighted, scene.material), facts

    co, facts = primal_coefficients(scene, basis_T, basis_q, scale, lumped)
    return build_region_system(ops, scene.material, co), facts


def build_system(disc: Discretisation, material: Material) -> FirstOrderSystem:
    """The block system for `material`: the dual's own builder (disc.system is the one for the
    scene's material), else cfcore.system.build_cf_system."""
    if isinstance(disc.operators, DualOperators):
        return dual_system(disc.operators, material)
    return build_cf_system(disc.operators, material)
