"""Scene -> MPS particle discretisation (operators for `cfcore.system.build_cf_system`).

Particles (`mps.particles`, `mps.cloud`) with volumes V_i, then one formulation looked up by
name in the registry of `mps.formulations` (docs/mps.md#formulations): `collocated`,
`pairwise` or `pairwise-upwind`. Sources: `cfcore.sources.SourceEvaluator` on the particles;
plane pulses via `pulse_deposit` in initial_T. In 2D every integrated quantity carries the
plate thickness.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.spatial import Delaunay, cKDTree

from cfcore import csr
from cfcore.cell_sampling import DualCells, LatticeCells, lattice_cells
from cfcore.discretisation import Discretisation
from cfcore.load_batch import TimedLoad
from cfcore.nonlinear import nonlinear_scene
from cfcore.scene import Scene, SceneError
from cfcore.sources import PULSE, SourceEvaluator, pulse_deposit
from cfcore.system import Operators
from cfcore.transfer import COINCIDE, transfer_matrix
from cfcore.variant import Variant, rate_load
from mps.boundary import boundary_data
from mps.checks import check_particles
from mps.collocated import DEFAULT
from mps.formulations import REGISTRY, Built, SetUp, formulation_for, refuse_variant
from mps.frame import frame_sources, frame_velocity
from mps.geometry import particles_for
from mps.neighbours import find_neighbours
from mps.particles import ParticleSet

__all__ = ["COLLOCATED_CONSTRUCTION", "REGISTRY", "discretise"]

# the collocated construction (a key of mps.collocated.CONSTRUCTIONS); the comparison
# runs of docs/collocated-on-clouds.md switch it
COLLOCATED_CONSTRUCTION = DEFAULT
# above this many particles the probes are located on a Delaunay triangulation of their
# nearest particles only: scipy's Delaunay of all 1e6 particles of a 2D lattice took 22.5 s
# of a 34 s set-up for three probes, 2.2 s CPU at 1e5 (measured); below it the full
# triangulation is kept, so every catalogue scene with probes (10201 particles at most at
# its default resolution) reads them as before
LOCAL_PROBE_TRIANGULATION = 50_000
PROBE_NEIGHBOURS = {1: 8, 2: 64, 3: 216}


def _particles(scene: Scene, res: int) -> ParticleSet:
    try:
        return particles_for(scene.domain, res)
    except (ValueError, KeyError) as exc:  # the generators' complaints about a geometry file
        if isinstance(exc, SceneError):
            raise
        raise SceneError(f"domain: cannot build particles: {exc}") from None


def _set_up(scene: Scene, res: int, form: str, r_e: float, variant: Variant) -> SetUp:
    """Particles, boundary data, the neighbour pairs (when needed) and the frame velocity."""
    choice = scene.discretization
    particles = _particles(scene, res)
    check_particles(particles.points, particles.h, r_e, choice.weight,
                    spacing=particles.spacing)
    thick = scene.domain.plate_thickness(particles.dim)
    bc = boundary_data(particles, scene, thick)
    # the kernel pairs serve collocated and the source frame only: a lab-frame pairwise run
    # skips them (in 3D at r_e = 2.1 h they are ~38 pairs a particle, 2 GB at 1e6 particles)
    needs_pairs = REGISTRY[form].needs_pairs or choice.frame == "source"
    nb = (find_neighbours(particles.points, r_e * particles.h, choice.weight)
          if needs_pairs else None)
    source_frame = choice.frame == "source" and not variant.E3
    v = frame_velocity(scene) if source_frame else None
    return SetUp(scene, variant, particles, bc, thick, r_e, nb, v, COLLOCATED_CONSTRUCTION)


def _load(s: SetUp, built: Built, evaluator: SourceEvaluator | None):
    """load_T(t): sources + boundary load + flux sides with value f(t) (linear in g)."""
    has_volumetric = evaluator is not None and bool(evaluator.sources)
    bload = built.boundary_load
    # flux sides with value f(t): the load is linear in g, so f(t) times a unit side's load
    # (under `raw` too: its wall load -D b is linear in the face values as well)
    timed = [(f, built.unit_load(s.bc.unit(rows))) for f, rows in s.bc.g_terms]
    source = evaluator
    if s.variant.E1 and s.material.has_cattaneo_flux:  # eq. (85)'s rate term: of S only
        source = rate_load(evaluator, s.scene)

    return TimedLoad(source if has_volumetric else None, bload, timed)


def probe_matrix(points: np.ndarray, probes: np.ndarray) -> sp.csr_matrix:
    """`cfcore.transfer.transfer_matrix` onto the probes; on large sets the simplices are a
    Delaunay triangulation of each probe's nearest particles (the Delaunay simplex holding
    a probe depends only on the points near it, up to the choice among co-circular ones),
    and the transfer runs on those particles and the probes' coincident ones alone: on the
    whole set it built two more KD-trees of every particle (0.5 of 0.74 s CPU at 1e6)."""
    n, d = points.shape
    if not len(probes):  # transfer_matrix's empty matrix, without its argument handling
        return csr.empty((0, n))
    if n <= LOCAL_PROBE_TRIANGULATION or d == 1 or not len(probes):
        return transfer_matrix(points, probes)
    tree = cKDTree(points)
    tol = COINCIDE * max(float(np.ptp(points, axis=0).max()), 1e-300)
    dist, nearest = tree.query(probes[:, :d], k=1)
    off = np.flatnonzero(dist > tol)
    near = (tree.query(probes[off, :d], k=PROBE_NEIGHBOURS[d])[1].ravel() if off.size
            else np.zeros(0, np.int64))
    triangulated = np.unique(near)
    local = np.unique(np.concatenate([triangulated, nearest[dist <= tol]]))
    simplices = (np.searchsorted(local, triangulated)[Delaunay(points[triangulated]).simplices]
                 if off.size else None)
    sub = transfer_matrix(points[local], probes, simplices=simplices, tol=tol).tocsr()
    return sp.csr_matrix((sub.data, local[sub.indices], sub.indptr), shape=(len(probes), n))


def _operators(s: SetUp, built: Built, evaluator: SourceEvaluator | None) -> Operators:
    prescribed, applied = built.wall if built.wall is not None else (None, None)
    return Operators(
        mass_T=built.mass_T, mass_q=built.mass_q, grad=built.grad, div=built.div,
        load_T=_load(s, built, evaluator), laplacian=built.laplacian, robin=built.robin,
        advect_T=built.advect_T, advect_q=built.advect_q, constraint_T=s.bc.constraint,
        flux_dim=s.particles.dim,
        power_offset=0.0 if prescribed is None else prescribed - applied,
    )


def _info(s: SetUp, form: str, built: Built, weights: np.ndarray) -> dict:
    choice, p = s.scene.discretization, s.particles
    info = {
        "h": p.h, "n_particles": p.n, "formulation": form, "kernel_radius": s.r_e,
        "weight": choice.weight, "n_edges": built.n_edges,
        "n_pairs": int(s.nb.i.size // 2) if s.nb is not None else 0,
        "frame": choice.frame, "volume": float(weights.sum()),
        "notes": list(p.notes) + built.notes,
        "variant": s.variant.name, "variant_flags": list(s.variant.flags),
    }
    if built.wall is not None and built.wall[0]:
        info["wall_power"] = {"prescribed": built.wall[0], "applied": built.wall[1]}
    return info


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
    if form in REGISTRY:
        REGISTRY[form].check(variant)
    else:
        refuse_variant(variant, form)  # the variant's complaint comes before the name's
    scheme = formulation_for(form)
    r_e = float(kernel_radius if kernel_radius is not None else choice.kernel_radius)
    if not r_e > 0.0:
        raise SceneError(f"discretization.kernel_radius must be > 0, got {r_e}")
    if scene.regions:  # several materials: pairwise only (mps.regions)
        _check_regions(scene, form)
    s = _set_up(scene, res, form, r_e, variant)
    p = s.particles
    weights = p.volumes * s.thick
    built = scheme.build(s)
    sources = frame_sources(scene) if s.v is not None else scene.sources
    # cells only for volumetric sources (the lattice cells of a source-free run unused);
    # no evaluator without them (its checks and set-up: 12 us of a 1D run, CPU, measured)
    volumetric = any(src.shape != PULSE for src in sources)
    evaluator = SourceEvaluator(sources, p.points, weights, thickness=s.thick,
                                domain=scene.domain, normalise=not variant.E6,
                                cells=source_cells(p) if not variant.pointwise else None
                                ) if volumetric else None
    initial = scene.initial.evaluate(p.points) + pulse_deposit(scene.sources, p.points,
                                                               weights)
    if s.bc.fixed.size:
        initial[s.bc.fixed] = s.bc.constraint.values(0.0)
    # interpolating: a probe at a particle reads that particle's value (cfcore.transfer)
    probes = probe_matrix(p.points, np.asarray(scene.time.probes, dtype=float))
    ops = _operators(s, built, evaluator)
    info = _info(s, form, built, weights)
    return Discretisation(
        operators=ops, points=p.points, weights=weights, initial_T=initial,
        probe_matrix=probes, point_values=csr.diagonal(np.ones(p.n)),
        flux_at_points=built.flux_at_points, cells=[], info=info,
        system=_system(s, ops, form, built, info),
    )


def _nonlinear_system(scene: Scene, ops: Operators, particles, bc, form: str):
    """The nonlinear system of k(T), c(T) or radiation (`mps.variable`), else None."""
    if not nonlinear_scene(scene):
        return None
    from mps.variable import radiation_on_faces, variable_system

    rad = radiation_on_faces(scene, particles.faces.side, bc.index, bc.area, bc.fixed)
    return variable_system(scene, ops, rad, form)


def _system(s: SetUp, ops: Operators, form: str, built: Built, info: dict):
    """A ready system where the shared builder does not do: k(T), c(T), radiation (issue 16,
    `mps.variable`) or several materials (`mps.regions`, which adds its facts to `info`;
    with k(T), c(T) or radiation too: `mps.variable_regions`)."""
    if not s.scene.regions:
        return _nonlinear_system(s.scene, ops, s.particles, s.bc, form)
    from cfcore.region_system import build_region_system
    from mps.regions import pairwise_coefficients

    co, facts = pairwise_coefficients(s.scene, s.particles, built.edges, s.thick)
    info |= facts
    if nonlinear_scene(s.scene):
        from mps.variable import radiation_on_faces
        from mps.variable_regions import region_variable_system

        bc = s.bc
        rad = radiation_on_faces(s.scene, s.particles.faces.side, bc.index, bc.area, bc.fixed)
        return region_variable_system(s.scene, ops, s.particles, built.edges, s.thick, rad)
    return build_region_system(ops, s.material, co)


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
