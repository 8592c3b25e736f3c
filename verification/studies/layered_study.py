"""Scenes, reference and studies of several materials (`cfcore.regions`, issue 16 item 2).

Scenes (ids `regions-*`, built from scene-file text so the `[[regions]]` parsing is in
every run):

- regions-slab-node: two layers [0, 0.4] (k 1, rho c 1) and [0.4, 1] (k 5, rho c 0.25),
  T(0) = 1, T(1) = 0, T = 0 at t = 0, to t = 0.05. The interface x = 0.4 is a lattice
  node / mesh vertex at 20, 40, 80, 160 divisions: FEM element faces align with it, the
  MPS particle on it carries the cell average of rho c, every edge lies in one layer.
- regions-slab-face: the interface at x = 0.45, half-way between particles at 10, 30, 90,
  270 divisions (tripling keeps it on a Voronoi face): MPS cells are pure and the edge
  across carries the harmonic mean 2 k1 k2 / (k1 + k2).
- regions-slab-off: the interface at x = 0.4123, in general position at 20 ... 160: MPS
  edges take the series conductance of their cut segment and the split cell the average
  rho c; FEM elements take the material of their centroid (the interface moves by < h/2).
- regions-strip-node: the node slab as a strip [0, 1] x [0, 0.1] (insulated top and
  bottom, the exact solution still the 1D series), for the dual mixed FEM (RT0 x P0, a
  2D triangle mesh): the interface x = 0.4 lies on element faces at 20 ... 160.
- regions-bead-plate: a weld bead (a box with its own k, rho, c) in an insulated plate with
  a Gaussian source inside it: stored energy (per-region rho c) against the injected and
  the scene's nominal P t.
- regions-bead-var: the bead plate with k(T) in both materials (k = 1 + 0.5 T outside,
  4 (1 + 0.2 T) in the bead): the nonlinear step of several materials keeps energy.
- regions-bead-cvar: regions-bead-var with c = 2 + 0.5 T in the bead as well: the stored
  enthalpy against the injected energy, an O(dt^2) defect (`cfcore.newton`'s capacity).

Reference: `verification.exact.layered_slab.LayeredSlab` (eigenfunction series).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from cfcore.scene import Scene, SceneError
from cfcore.scene_file import scene_from_toml
from verification.exact.layered_slab import LayeredSlab

SLAB_TOML = """
id = "{sid}"
title = "two-layer slab, interface at x = {a}"
references = ["layered-slab"]
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "interval"
size = [1.0]
[[boundary]]
side = "left"
kind = "temperature"
value = 1.0
[[boundary]]
side = "right"
kind = "temperature"
value = 0.0
[time]
end = 0.05
dt = 5e-5
[discretization]
resolution = 40
formulation = "pairwise"
[[regions]]
name = "layer-2"
box = [[{a}], [1.0]]
k = 5.0
rho = 0.5
c = 0.5
"""

STRIP_TOML = """
id = "regions-strip-node"
title = "two-layer strip (the slab in 2D, insulated top and bottom), interface at x = 0.4"
references = ["layered-slab"]
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "rectangle"
size = [1.0, 0.1]
[[boundary]]
side = "left"
kind = "temperature"
value = 1.0
[[boundary]]
side = "right"
kind = "temperature"
value = 0.0
[[boundary]]
side = "bottom"
kind = "insulated"
[[boundary]]
side = "top"
kind = "insulated"
[time]
end = 0.05
dt = 5e-5
[discretization]
resolution = 40
[[regions]]
name = "layer-2"
box = [[0.4, 0.0], [1.0, 0.1]]
k = 5.0
rho = 0.5
c = 0.5
"""

BEAD_TOML = """
id = "regions-bead-plate"
title = "weld bead in a plate: a box of its own material around a Gaussian source"
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "rectangle"
size = [1.0, 0.5]
thickness = 0.01
[[boundary]]
side = "all"
kind = "insulated"
[[source]]
shape = "gaussian"
power = 1.0
position = [0.5, 0.4]
radius = 0.02
[time]
end = 0.02
dt = 1e-3
[discretization]
resolution = 40
formulation = "pairwise"
[[regions]]
name = "bead"
box = [[0.3, 0.3], [0.7, 0.5]]
k = 4.0
rho = 3.0
c = 2.0
"""

BEAD_VAR_TOML = BEAD_TOML.replace('id = "regions-bead-plate"', 'id = "regions-bead-var"') \
    .replace("[material]\nk = 1.0", '[material]\nk = "1 + 0.5*T"') \
    .replace("k = 4.0", 'k = "4*(1 + 0.2*T)"')

BEAD_CVAR_TOML = BEAD_VAR_TOML.replace('id = "regions-bead-var"', 'id = "regions-bead-cvar"') \
    .replace("c = 2.0", 'c = "2 + 0.5*T"')

# the notes of the studies in verification.studies.matrix_materials.region_studies
NOTES = {
    ("regions-slab-node", "mps"): "interface on a particle: its cell averages rho c, every "
                                  "edge lies in one layer",
    ("regions-slab-node", "fem"): "interface on a mesh vertex: per-element k, rho c exact",
    ("regions-slab-face", "mps"): "interface on a Voronoi face (tripling keeps it there): "
                                  "the edge across takes the harmonic mean",
    ("regions-slab-off", "mps"): "interface anywhere: series conductance of the cut edge, "
                                 "cell-averaged rho c (pairwise orders 1.07, 2.74, 2.05)",
    ("regions-slab-off", "fem"): "interface inside elements: the centroid rule moves it by "
                                 "up to h/2, the error follows that shift (first order at "
                                 "worst): shown, not held",
    ("regions-strip-node", "fem"): "interface on element faces, dual RT0 x P0: flux mass "
                                   "weighted by 1 / k per element",
    ("regions-mms-var-interval", "mps"): "material jump with k(T), c(T) on both sides: series "
                                         "mean of the per-material arithmetic means",
    ("regions-mms-var-interval", "fem"): "material jump with k(T), c(T): per-element k_m(T_h)",
    ("regions-mms-var-rectangle", "mps"): "material jump along x = 0.4 with k(T), c(T)",
    ("regions-mms-var-rectangle", "fem"): "material jump along x = 0.4 with k(T), c(T)",
    ("regions-mms-interval", "mps"): "material jump: T and k dT/dx continuous, forcing by side",
    ("regions-mms-interval", "fem"): "material jump: T and k dT/dx continuous, forcing by side",
    ("regions-mms-rectangle", "mps"): "material jump along x = 0.4: edges along it take the "
                                      "face average (k1 + k2) / 2",
    ("regions-mms-rectangle", "fem"): "material jump along x = 0.4 (element faces)",
}

INTERFACES = {"regions-slab-node": 0.4, "regions-slab-face": 0.45, "regions-slab-off": 0.4123}


@cache
def region_scene(sid: str) -> Scene:
    """The scene of a `regions-*` id (module docstring)."""
    if sid in INTERFACES:
        return scene_from_toml(SLAB_TOML.format(sid=sid, a=INTERFACES[sid]), name=sid)
    if sid == "regions-bead-plate":
        return scene_from_toml(BEAD_TOML, name=sid)
    if sid == "regions-bead-var":
        return scene_from_toml(BEAD_VAR_TOML, name=sid)
    if sid == "regions-bead-cvar":
        return scene_from_toml(BEAD_CVAR_TOML, name=sid)
    if sid == "regions-strip-node":
        return scene_from_toml(STRIP_TOML, name=sid)
    known = list(INTERFACES) + ["regions-bead-plate", "regions-bead-var", "regions-bead-cvar",
                                "regions-strip-node"]
    raise SceneError(f"unknown scene {sid!r}; regions scenes: {', '.join(known)}")


def layered_reference(scene: Scene):
    """ref(points, t) of a layered slab with both ends held (None if not that problem): 1D,
    or a rectangle whose layers span it in y with insulated bottom and top."""
    if scene.sources or not scene.regions or not _slab_like(scene):
        return None
    left, right = scene.boundary_on("left"), scene.boundary_on("right")
    if left.kind != "temperature" or right.kind != "temperature" or \
            left.history is not None or right.history is not None or left.gradient or \
            right.gradient or scene.initial.bump_amplitude or \
            any(r.material(scene.material).has_cattaneo_flux for r in scene.regions) or \
            scene.material.has_cattaneo_flux:
        return None
    edges, k, rc = _layers(scene)
    slabs: dict[int, LayeredSlab] = {}

    def slab_for(t_min: float) -> LayeredSlab:
        # lambda_max = 800 * 4^m >= 40 / t_min: one series per level, reused
        m = max(0, int(np.ceil(np.log(40.0 / (800.0 * t_min)) / np.log(4.0))))
        if m not in slabs:
            slabs[m] = LayeredSlab(edges, k, rc, scene.initial.T, left.value, right.value,
                                   800.0 * 4.0**m)
        return slabs[m]

    def history(p, times):
        times = np.asarray(times, dtype=float)
        return slab_for(float(times.min())).history(np.asarray(p)[:, 0], times)

    def ref(p, t):
        return history(p, [t])[0]

    ref.history = history
    ref.max_history = 200  # the oscillation monitor's budget of times
    return ref


def _slab_like(scene: Scene) -> bool:
    """1D, or a rectangle of x-layers (full-height boxes) insulated at bottom and top."""
    if scene.dim == 1:
        return True
    if scene.domain.shape != "rectangle":
        return False
    H = scene.domain.size[1]
    full = all(r.box and r.box[0][1] <= 0.0 and r.box[1][1] >= H for r in scene.regions)
    return full and all(scene.boundary_on(s).kind == "insulated" for s in ("bottom", "top"))


def _layers(scene: Scene):
    """Layer edges, k and rho c of a 1D scene from its box regions and base material."""
    L = scene.domain.size[0]
    cuts = sorted({0.0, L} | {b for r in scene.regions for b in (r.box[0][0], r.box[1][0])})
    mids = 0.5 * (np.array(cuts[1:]) + np.array(cuts[:-1]))
    materials = [scene.material]
    for r in scene.regions:
        materials.append(r.material(scene.material))
    idx = np.zeros(len(mids), dtype=int)
    for i, r in enumerate(scene.regions):
        idx[(mids >= r.box[0][0]) & (mids <= r.box[1][0])] = i + 1
    k = [materials[i].k for i in idx]
    rc = [materials[i].rho * materials[i].c for i in idx]
    return cuts, k, rc
