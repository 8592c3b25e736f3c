"""The particles of a scene domain: a lattice or a gmsh node cloud (docs/mps.md#particles).

Kept apart from `mps.particles` (the data classes and lattices) and `mps.cloud` (gmsh
clouds), so neither of those imports the other's caller.
"""

from __future__ import annotations

from cfcore.scene import Domain
from mps.cloud import gmsh_cloud
from mps.particles import ParticleSet, lattice

LATTICE_SHAPES = ("interval", "rectangle", "box")


def particles_for(domain: Domain, resolution: int) -> ParticleSet:
    """Lattice for interval/rectangle/box, gmsh node cloud for disc/annulus/gmsh."""
    if domain.shape in LATTICE_SHAPES:
        return lattice(domain, resolution)
    return gmsh_cloud(domain, resolution)
