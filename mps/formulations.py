"""The MPS formulations, registered by name (a scheme registry in PySPH's manner).

Each formulation is a small object with a `name`, a `check` of the variant it accepts and a
`build` from the shared set-up (particles, boundary data, neighbour pairs, frame velocity) to
the operators of docs/mps.md#formulations:

- `collocated`: summation-by-parts pairs with SAT walls (`mps.collocated`; the thesis's raw
  arrangement `mps.raw` under its variants);
- `pairwise`: Voronoi two-point edge fluxes (`mps.pairwise`);
- `pairwise-upwind`: pairwise plus characteristic dissipation nu = c_T h / 2 on both rows,
  c_T = sqrt((1 - F_T) k / (rho c tau)) the C-part wave speed.

`mps.discretise.discretise` looks the scene's name up in `REGISTRY` (`formulation_for`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from cfcore.material import Material
from cfcore.scene import Scene, SceneError
from cfcore.variant import Variant, moving_source_velocity
from mps.boundary import BoundaryData
from mps.collocated import DEFAULT, collocated_operators
from mps.frame import directional, edge_advection
from mps.neighbours import Neighbours
from mps.operators import corrected_gradient
from mps.pairwise import (
    Edges,
    edges_for,
    flux_reconstruction,
    pairwise_operators,
    upwind_dissipation,
)
from mps.particles import ParticleSet
from mps.raw import raw_collocated_operators


def sparse_sum(a: sp.spmatrix | None, b: sp.spmatrix | None) -> sp.spmatrix | None:
    """a + b as CSR, where None is zero."""
    if a is None:
        return b
    return a if b is None else (a + b).tocsr()


@dataclass(frozen=True)
class SetUp:
    """What every formulation builds from: the scene's particles and their boundary data."""

    scene: Scene
    variant: Variant
    particles: ParticleSet
    bc: BoundaryData
    thick: float
    r_e: float
    nb: Neighbours | None
    v: np.ndarray | None  # source-frame velocity, None in the lab frame
    construction: str = DEFAULT  # collocated: a key of mps.collocated.CONSTRUCTIONS

    @property
    def material(self) -> Material:
        """The scene's material."""
        return self.scene.material


@dataclass
class Built:
    """A formulation's operators and the pieces the loads and outputs need."""

    mass_T: sp.spmatrix
    mass_q: sp.spmatrix
    grad: sp.spmatrix
    div: sp.spmatrix
    laplacian: sp.spmatrix | None
    robin: sp.spmatrix | None
    boundary_load: np.ndarray
    unit_load: Callable  # boundary data -> load of a unit flux on its faces
    flux_at_points: Callable[[np.ndarray], np.ndarray]
    advect_T: sp.spmatrix | None = None
    advect_q: sp.spmatrix | None = None
    n_edges: int = 0
    edges: Edges | None = None  # the pairwise edges (mps.regions reads them)
    wall: tuple[float, float] | None = None  # (prescribed, applied) wall load [W]
    notes: list[str] = field(default_factory=list)


class Formulation:
    """One way of building the operators; subclasses register themselves by `name`."""

    name = ""
    needs_pairs = False  # kernel neighbour pairs needed in the lab frame

    def check(self, variant: Variant) -> None:
        """Refuse variants this formulation cannot run (SceneError)."""
        refuse_variant(variant, self.name)

    def build(self, s: SetUp) -> Built:  # pragma: no cover - abstract
        """The operators of this formulation."""
        raise NotImplementedError


REGISTRY: dict[str, Formulation] = {}


def refuse_variant(variant: Variant, name: str) -> None:
    """SceneError for the thesis's variants on a formulation `name` other than collocated."""
    if variant.raw:
        raise SceneError(f"variant {variant.name!r} is the thesis's collocated arrangement, "
                         f"got formulation {name!r}")
    if variant.E3:
        raise SceneError("variant E3 (the chapter-7 code's frame terms) needs the collocated "
                         "formulation")


def register(cls: type[Formulation]) -> type[Formulation]:
    """Class decorator: add one instance of `cls` to REGISTRY under its name."""
    REGISTRY[cls.name] = cls()
    return cls


def formulation_for(name: str) -> Formulation:
    """The registered formulation `name`; a one-line SceneError naming the known ones."""
    try:
        return REGISTRY[name]
    except KeyError:
        raise SceneError(f"discretization.formulation must be one of {tuple(REGISTRY)}, "
                         f"got {name!r}") from None


@register
class Collocated(Formulation):
    """Summation-by-parts pairs with SAT walls (docs/mps.md#collocated)."""

    name = "collocated"
    needs_pairs = True

    def check(self, variant: Variant) -> None:
        """Every variant runs on the collocated arrangement."""

    @staticmethod
    def _operators(s: SetUp, bc: BoundaryData):
        if s.variant.raw:
            return raw_collocated_operators(s.particles, s.nb, bc, s.thick)
        return collocated_operators(s.particles, s.nb, bc, s.thick, s.construction)

    def build(self, s: SetUp) -> Built:
        """Collocated operators, wall loads and (source frame, E3) advection."""
        mat, n, d = s.material, s.particles.n, s.particles.dim
        co = self._operators(s, s.bc)
        robin = co.robin
        if co.damping is not None and mat.has_cattaneo_flux:
            robin = sparse_sum(robin, (1.0 - mat.F_T) * mat.k * co.damping)

        def unit_load(data):  # the boundary load of a unit flux on some faces, from the
            return self._operators(s, data).boundary_load  # run's (raw or corrected) gradient

        def flux_at_points(q: np.ndarray) -> np.ndarray:
            return np.asarray(q).reshape(d, n).T

        # P_n carries the prescribed wall load sum g A (as pairwise); `wall` keeps the load
        # the scheme applies beside it (the SBP closure applies exactly that load)
        out = Built(co.mass_T, co.mass_q, co.grad, co.div, co.laplacian, robin,
                    co.boundary_load, unit_load, flux_at_points,
                    wall=(float(s.bc.face_load(n).sum()), float(co.boundary_load.sum())),
                    notes=list(co.notes))
        self._advection(s, co, out)
        return out

    @staticmethod
    def _advection(s: SetUp, co, out: Built) -> None:
        mat, n, d = s.material, s.particles.n, s.particles.dim
        if s.v is not None:
            out.advect_T = (co.mass_T @ directional(co.gradient, n, s.v)).tocsr()
            out.advect_q = sp.kron(sp.identity(d), out.advect_T, format="csr")
        if s.variant.E3:  # K rows of the ch.-7 code: +V v.G T (no rho c), tau V v.G qC (no I)
            vG = (co.mass_T @ directional(co.gradient, n,
                                          moving_source_velocity(s.scene))).tocsr()
            out.advect_T = (-vG / (mat.rho * mat.c)).tocsr()
            if mat.has_cattaneo_flux:
                out.advect_q = (co.mass_q / mat.tau - sp.kron(sp.identity(d), vG)).tocsr()


@register
class Pairwise(Formulation):
    """Voronoi two-point edge fluxes (docs/mps.md#pairwise)."""

    name = "pairwise"

    def build(self, s: SetUp) -> Built:
        """Edge operators, face loads, the lazily built flux reconstruction, frame terms."""
        p, n, d = s.particles, s.particles.n, s.particles.dim
        edges = edges_for(p)
        po = pairwise_operators(p, edges, s.thick)
        recon: list = []

        def flux_at_points(q: np.ndarray) -> np.ndarray:
            # built on first use: 5.5 s of a 1e6-particle set-up that a run without flux
            # outputs never needs (measured, verification.bench.scaling)
            if not recon:
                recon.append(flux_reconstruction(p, edges))
            return np.asarray(recon[0] @ q).reshape(d, n).T

        out = Built(po.mass_T, po.mass_q, po.grad, po.div, po.laplacian, s.bc.robin(n),
                    s.bc.face_load(n), lambda data: data.face_load(n), flux_at_points,
                    n_edges=edges.n, edges=edges)
        if edges.n_dropped:
            out.notes.append(f"{edges.n_dropped} mesh edges with non-positive Voronoi face "
                             "dropped")
        if s.v is not None:
            self._frame(s, po, edges, out)
        self._extra(s, po, edges, out)
        return out

    @staticmethod
    def _frame(s: SetUp, po, edges, out: Built) -> None:
        p, d = s.particles, s.particles.dim
        out.advect_T = (po.mass_T @ directional(corrected_gradient(s.nb, d), p.n, s.v)).tocsr()
        if not s.material.has_cattaneo_flux:
            return
        if not p.is_lattice:
            raise SceneError("discretization.frame = 'source' with a pairwise C-flux "
                             "needs a lattice domain (use collocated on clouds)")
        t = p.points[edges.j] - p.points[edges.i]
        axis = np.argmax(np.abs(t), axis=1)
        groups = [np.flatnonzero(axis == k) for k in range(d) if np.any(axis == k)]
        mid = 0.5 * (p.points[edges.i] + p.points[edges.j])
        out.advect_q = (po.mass_q @ edge_advection(mid, groups, p.h, s.r_e, s.v)).tocsr()

    def _extra(self, s: SetUp, po, edges, out: Built) -> None:
        """Terms a derived formulation adds (none here)."""


@register
class PairwiseUpwind(Pairwise):
    """Pairwise plus characteristic dissipation nu = c_T h / 2 (docs/mps.md#pairwise)."""

    name = "pairwise-upwind"

    def _extra(self, s: SetUp, po, edges, out: Built) -> None:
        """K_T -= rho c nu L and the flux-row dissipation (`upwind_dissipation`)."""
        mat = s.material
        if not mat.has_cattaneo_flux:
            return
        c_C = math.sqrt((1.0 - mat.F_T) * mat.k / (mat.rho * mat.c * mat.tau))
        nu = 0.5 * c_C * s.particles.h
        k_T, adv_q = upwind_dissipation(po, edges, mat.rho * mat.c, nu, s.bc.fixed)
        out.robin = sparse_sum(out.robin, k_T)
        out.advect_q = sparse_sum(out.advect_q, adv_q)
        out.notes.append(f"pairwise-upwind: dissipation nu = c_T h / 2 = {nu:.4g} m^2/s")
