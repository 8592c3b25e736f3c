"""Scene -> MPS particle discretisation (operators for `cfcore.system.build_cf_system`).

Particles (`mps.particles`, `mps.cloud`) with volumes V_i, then one formulation
(docs/mps.md#formulations): `collocated` (summation-by-parts pairs with SAT walls,
`mps.collocated`), `pairwise` (Voronoi two-point edge fluxes, `mps.pairwise`) or
`pairwise-upwind` (plus characteristic dissipation nu = c_T h / 2 on both rows, c_T the
C-part wave speed sqrt((1 - F_T) k / (rho c tau))). Sources: `cfcore.sources.SourceEvaluator`
on the particles; plane pulses via `pulse_deposit` in initial_T. In 2D every integrated
quantity carries the plate thickness.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from cfcore.cell_sampling import DualCells, LatticeCells, lattice_cells
from cfcore.discretisation import Discretisation
from cfcore.nonlinear import nonlinear_scene
from cfcore.scene import FORMULATIONS, Scene, SceneError
from cfcore.sources import SourceEvaluator, pulse_deposit
from cfcore.system import Operators
from cfcore.transfer import transfer_matrix
from cfcore.variant import Variant, moving_source_velocity, rate_load
from mps.boundary import boundary_data
from mps.checks import check_particles
from mps.collocated import DEFAULT, collocated_operators
from mps.frame import directional, edge_advection, frame_sources, frame_velocity
from mps.geometry import particles_for
from mps.neighbours import find_neighbours
from mps.operators import corrected_gradient
from mps.pairwise import (
    edges_for,
    flux_reconstruction,
    pairwise_operators,
    upwind_dissipation,
)
from mps.raw import raw_collocated_operators

# the collocated construction (a key of mps.collocated.CONSTRUCTIONS); the comparison
# runs of docs/collocated-on-clouds.md switch it
COLLOCATED_CONSTRUCTION = DEFAULT


def _sum(a: sp.spmatrix | None, b: sp.spmatrix | None) -> sp.spmatrix | None:
    if a is None:
        return b
    return a if b is None else (a + b).tocsr()


def _nonlinear_system(scene: Scene, ops: Operators, particles, bc, form: str):
    """The nonlinear system of k(T), c(T) or radiation (`mps.variable`), else None."""
    if not nonlinear_scene(scene):
        return None
    from mps.variable import radiation_on_faces, variable_system

    rad = radiation_on_faces(scene, particles.faces.side, bc.index, bc.area, bc.fixed)
    return variable_system(scene, ops, rad, form)


def source_cells(particles) -> LatticeCells | DualCells | None:
    """The particles' cells over which hard-edged sources are averaged (`cfcore.cell_sampling`;
    point samples limit the space order to 1.41 on square-pulsed-fourier, 0.72 on
    disc-source-fourier): a lattice's clipped cells, a 2D cloud's median-dual cells; None
    (point samples) on 3D clouds. The thesis samples the particles (variant pointwise)."""
    pts = particles.points
    if particles.is_lattice and particles.spacing is not None:
        return LatticeCells(*lattice_cells(pts, particles.spacing, pts.min(axis=0),
                                           pts.max(axis=0)))
    if particles.simplices is not None and particles.dim == 2:
        return DualCells(pts, particles.simplices)
    return None


def discretise(scene: Scene, resolution: int | None = None, formulation: str | None = None,
               kernel_radius: float | None = None) -> Discretisation:
    """MPS discretisation of `scene` (arguments override scene.discretization)."""
    choice = scene.discretization
    res = int(resolution if resolution is not None else choice.resolution)
    variant = Variant.parse(choice.variant).for_scene(scene)  # the thesis's way: cfcore.variant
    # the thesis's arrangements (raw operators, the chapter-7 frame terms) are collocated
    form = formulation or ("collocated" if variant.raw or variant.E3 else choice.formulation)
    if variant.raw and form != "collocated":
        raise SceneError(f"variant {variant.name!r} is the thesis's collocated arrangement, "
                         f"got formulation {form!r}")
    if variant.E3 and form != "collocated":
        raise SceneError("variant E3 (the chapter-7 code's frame terms) needs the collocated "
                         "formulation")
    r_e = float(kernel_radius if kernel_radius is not None else choice.kernel_radius)
    if form not in FORMULATIONS:
        raise SceneError(f"discretization.formulation must be one of {FORMULATIONS}, "
                         f"got {form!r}")
    if not r_e > 0.0:
        raise SceneError(f"discretization.kernel_radius must be > 0, got {r_e}")
    mat = scene.material
    if scene.regions:  # several materials: pairwise only (mps.regions)
        _check_regions(scene, form)
    try:
        particles = particles_for(scene.domain, res)
    except (ValueError, KeyError) as exc:  # the generators' complaints about a geometry file
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"domain: cannot build particles: {exc}") from None
    check_particles(particles.points, particles.h, r_e, choice.weight)
    n, d, h = particles.n, particles.dim, particles.h
    thick = scene.domain.plate_thickness(d)
    weights = particles.volumes * thick
    bc = boundary_data(particles, scene, thick)
    # the kernel pairs serve collocated and the source frame only: a lab-frame pairwise run
    # skips them (in 3D at r_e = 2.1 h they are ~38 pairs a particle, 2 GB at 1e6 particles)
    needs_pairs = form == "collocated" or choice.frame == "source"
    nb = find_neighbours(particles.points, r_e * h, choice.weight) if needs_pairs else None
    notes = list(particles.notes)

    source_frame = choice.frame == "source" and not variant.E3
    v = frame_velocity(scene) if source_frame else None
    sources = frame_sources(scene) if source_frame else scene.sources

    advect_T = advect_q = None
    n_edges = 0
    wall_prescribed = wall_applied = None
    if form == "collocated":
        if variant.raw:
            co = raw_collocated_operators(particles, nb, bc, thick)
        else:
            co = collocated_operators(particles, nb, bc, thick, COLLOCATED_CONSTRUCTION)
        mass_T, mass_q, grad, div, lap = co.mass_T, co.mass_q, co.grad, co.div, co.laplacian
        robin, bload = co.robin, co.boundary_load
        notes.extend(co.notes)
        if co.damping is not None and mat.has_cattaneo_flux:
            robin = _sum(robin, (1.0 - mat.F_T) * mat.k * co.damping)
        # P_n carries the prescribed wall load sum g A (as pairwise); `info` keeps the load
        # the scheme applies beside it (the SBP closure applies exactly that load)
        wall_prescribed = float(bc.face_load(n).sum())
        wall_applied = float(bload.sum())

        def unit_load(data):  # the collocated boundary load of a unit flux on some faces
            if variant.raw:  # the same (raw) gradient as the run's operators
                return raw_collocated_operators(particles, nb, data, thick).boundary_load
            return collocated_operators(particles, nb, data, thick,
                                        COLLOCATED_CONSTRUCTION).boundary_load
        if v is not None:
            advect_T = (mass_T @ directional(co.gradient, n, v)).tocsr()
            advect_q = sp.kron(sp.identity(d), advect_T, format="csr")
        if variant.E3:  # K rows of the ch.-7 code: +V v.G T (no rho c), tau V v.G qC (no I)
            vG = (mass_T @ directional(co.gradient, n, moving_source_velocity(scene))).tocsr()
            advect_T = (-vG / (mat.rho * mat.c)).tocsr()
            if mat.has_cattaneo_flux:
                advect_q = (mass_q / mat.tau - sp.kron(sp.identity(d), vG)).tocsr()

        def flux_at_points(q: np.ndarray) -> np.ndarray:
            return np.asarray(q).reshape(d, n).T
    else:
        edges = edges_for(particles)
        n_edges = edges.n
        if edges.n_dropped:
            notes.append(f"{edges.n_dropped} mesh edges with non-positive Voronoi face dropped")
        po = pairwise_operators(particles, edges, thick)
        mass_T, mass_q, grad, div, lap = po.mass_T, po.mass_q, po.grad, po.div, po.laplacian
        robin, bload = bc.robin(n), bc.face_load(n)

        def unit_load(data):
            return data.face_load(n)
        if v is not None:
            advect_T = (mass_T @ directional(corrected_gradient(nb, d), n, v)).tocsr()
            if mat.has_cattaneo_flux:
                if not particles.is_lattice:
                    raise SceneError("discretization.frame = 'source' with a pairwise C-flux "
                                     "needs a lattice domain (use collocated on clouds)")
                t = particles.points[edges.j] - particles.points[edges.i]
                axis = np.argmax(np.abs(t), axis=1)
                groups = [np.flatnonzero(axis == k) for k in range(d) if np.any(axis == k)]
                mid = 0.5 * (particles.points[edges.i] + particles.points[edges.j])
                advect_q = (mass_q @ edge_advection(mid, groups, h, r_e, v)).tocsr()
        if form == "pairwise-upwind" and mat.has_cattaneo_flux:
            c_C = math.sqrt((1.0 - mat.F_T) * mat.k / (mat.rho * mat.c * mat.tau))
            nu = 0.5 * c_C * h
            k_T, adv_q = upwind_dissipation(po, edges, mat.rho * mat.c, nu, bc.fixed)
            robin = _sum(robin, k_T)
            advect_q = _sum(advect_q, adv_q)
            notes.append(f"pairwise-upwind: dissipation nu = c_T h / 2 = {nu:.4g} m^2/s")
        recon = flux_reconstruction(particles, edges)

        def flux_at_points(q: np.ndarray) -> np.ndarray:
            return np.asarray(recon @ q).reshape(d, n).T

    evaluator = SourceEvaluator(sources, particles.points, weights, thickness=thick,
                                domain=scene.domain, normalise=not variant.E6,
                                cells=None if variant.pointwise else source_cells(particles))
    has_volumetric = bool(evaluator.sources)
    # flux sides with value f(t): the load is linear in g, so f(t) times a unit side's load
    # (under `raw` too: its wall load -D b is linear in the face values as well)
    timed = [(f, unit_load(bc.unit(rows))) for f, rows in bc.g_terms]
    source = evaluator
    if variant.E1 and mat.has_cattaneo_flux:  # eq. (85)'s rate term: of the source S only
        source = rate_load(evaluator, scene)

    def load_T(t: float) -> np.ndarray:
        out = source(t) + bload if has_volumetric else bload.copy()
        for f, unit in timed:
            out += f.at(t) * unit
        return out

    ops = Operators(
        mass_T=mass_T, mass_q=mass_q, grad=grad, div=div, load_T=load_T, laplacian=lap,
        robin=robin, advect_T=advect_T, advect_q=advect_q, constraint_T=bc.constraint,
        flux_dim=d, power_offset=0.0 if wall_prescribed is None
        else wall_prescribed - wall_applied,
    )
    initial = scene.initial.evaluate(particles.points) + pulse_deposit(
        scene.sources, particles.points, weights)
    if bc.fixed.size:
        initial[bc.fixed] = bc.constraint.values(0.0)
    # interpolating: a probe at a particle reads that particle's value (cfcore.transfer)
    probes = transfer_matrix(particles.points, np.asarray(scene.time.probes, dtype=float))
    info = {
        "h": h, "n_particles": n, "formulation": form, "kernel_radius": r_e,
        "weight": choice.weight, "n_edges": n_edges,
        "n_pairs": int(nb.i.size // 2) if nb is not None else 0,
        "frame": choice.frame, "volume": float(weights.sum()), "notes": notes,
        "variant": variant.name, "variant_flags": list(variant.flags),
    }
    if wall_prescribed:
        info["wall_power"] = {"prescribed": wall_prescribed, "applied": wall_applied}
    system = _nonlinear_system(scene, ops, particles, bc, form)  # issue 16: mps.variable
    if scene.regions:  # several materials: per-dof coefficients (mps.regions)
        if system is not None:
            raise SceneError("regions with temperature-dependent properties are not "
                             "supported yet: give each region constant properties")
        from cfcore.region_system import build_region_system
        from mps.regions import pairwise_coefficients

        co, facts = pairwise_coefficients(scene, particles, edges, thick)
        system = build_region_system(ops, mat, co)
        info |= facts
    return Discretisation(
        operators=ops, points=particles.points, weights=weights, initial_T=initial,
        probe_matrix=probes, point_values=sp.identity(n, format="csr"),
        flux_at_points=flux_at_points, cells=[], info=info, system=system,
    )


def _check_regions(scene: Scene, form: str) -> None:
    """Several materials run with the pairwise formulation in the lab frame (mps.regions)."""
    if form != "pairwise":
        raise SceneError(f"regions (several materials) need discretization.formulation = "
                         f"'pairwise' for MPS, got {form!r} (collocated pairs have no "
                         "interface flux; use pairwise or --solver fem)")
    if scene.discretization.frame != "lab":
        raise SceneError("regions (several materials) need discretization.frame = 'lab'")
    if scene.discretization.variant != "ours":
        raise SceneError("regions (several materials) need variant 'ours' (the thesis's "
                         "variants assume one material)")
