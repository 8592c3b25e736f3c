"""Manufactured solution with a material jump at x = a (several materials, Fourier).

With k, rho c constant on each side of the interface x = a (region [a, 1] x ...) take

    w(x) = (x - a) / k(x) + cos(2 pi (x - a)),   T = (1 + t) w(x) g(y),   g = 1 + y^2
    (1D: g = 1),

so T is continuous at x = a (w(a) = 1 on both sides) and so is the normal flux
k dT/dx = (1 + t) g (1 - 2 pi k sin(2 pi (x - a))) (= (1 + t) g at x = a); the tangential
flux k dT/dy jumps, as it must. The forcing, per side (Roache 2002),

    S = rho c w g - (1 + t) (k w'' g + k w g''),   w'' = -(2 pi)^2 cos(2 pi (x - a)),

jumps at the interface; the discrete loads integrate it by side: MPS V_i sum_m f_im S_m(x_i)
(f_im the share of particle i's cell in material m), FEM (S_m(K), phi_i) by quadrature on
each element K. T = T_exact on every side, T linear in t: the error is the space error.
"""

from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np
from skfem import LinearForm

from cfcore.march import integrate
from cfcore.norms import errors as norm_errors
from cfcore.presets import first_order_scheme
from cfcore.regions import RegionMap
from cfcore.scene import IntegratorChoice, Scene
from cfcore.scene_file import scene_from_toml
from cfcore.system import Constraint
from fem_reference.regions import element_index
from mps.regions import lattice_cells
from verification.driver.run import discretise
from verification.studies.mms_study import discretise_spec, final_state_record

MMS_TOML = """
id = "{sid}"
title = "manufactured solution with a material jump at x = {a}"
[material]
k = 1.0
rho = 1.0
c = 1.0
[domain]
shape = "{shape}"
size = {size}
[[boundary]]
side = "all"
kind = "temperature"
value = 0.0
[time]
end = 0.1
dt = 0.01
[discretization]
resolution = 20
formulation = "pairwise"
[[regions]]
name = "right"
box = [{lo}, {hi}]
k = 4.0
rho = 2.0
c = 0.25
"""
# scene id -> (shape, interface a)
MMS_SCENES = {"regions-mms-interval": ("interval", 0.4),
              "regions-mms-rectangle": ("rectangle", 0.4)}


def mms_region_scene(sid: str) -> Scene:
    """The scene of a `regions-mms-*` id."""
    shape, a = MMS_SCENES[sid]
    d = 1 if shape == "interval" else 2
    size = [1.0] * d
    lo, hi = [a] + [0.0] * (d - 1), [1.0] * d
    return scene_from_toml(MMS_TOML.format(sid=sid, a=a, shape=shape, size=size, lo=lo,
                                           hi=hi), name=sid)


class JumpSolution:
    """T, and the forcing of material m, at points (N, d) and time t (module docstring)."""

    def __init__(self, a: float, dim: int):
        """Interface at x = a in `dim` dimensions."""
        self.a, self.dim = a, dim

    def _w(self, x, k):
        s = 2.0 * np.pi * (x - self.a)
        return (x - self.a) / k + np.cos(s), -(2.0 * np.pi) ** 2 * np.cos(s)

    def _g(self, p):
        return (1.0 + p[:, 1] ** 2, 2.0) if self.dim == 2 else (1.0, 0.0)

    def T(self, p: np.ndarray, t: float, k: np.ndarray) -> np.ndarray:
        """T at points with the conductivity k of each point's side."""
        w, _ = self._w(p[:, 0], k)
        return (1.0 + t) * w * self._g(p)[0]

    def source(self, p: np.ndarray, t: float, k, rc) -> np.ndarray:
        """S of the side with conductivity k, heat capacity rc (arrays or numbers)."""
        w, w2 = self._w(p[:, 0], k)
        g, g2 = self._g(p)
        return rc * w * g - (1.0 + t) * (k * w2 * g + k * w * g2)


def _mps_load(scene, d, exact):
    rmap = RegionMap(scene.material, scene.regions)
    cells = lattice_cells(d.points, d.info["spacing"], scene.domain.size)
    frac = rmap.cell_fractions(*cells)
    k, rc = rmap.values("k"), rmap.values("rc")
    V, p = d.weights, d.points

    def load(t):
        return V * sum(frac[:, m] * exact.source(p, t, k[m], rc[m]) for m in range(len(k)))

    return load


def _fem_load(scene, d, exact):
    rmap = RegionMap(scene.material, scene.regions)
    idx = element_index(scene, d.basis_T.mesh)
    k, rc = rmap.values("k")[idx][:, None], rmap.values("rc")[idx][:, None]
    x = np.asarray(d.basis_T.global_coordinates())  # (d, n_elem, n_qp)
    pts = np.moveaxis(x, 0, -1).reshape(-1, x.shape[0])
    form = LinearForm(lambda v, w: w.S * v)

    def load(t):
        S = exact.source(pts, t, np.broadcast_to(k, x.shape[1:]).ravel(),
                         np.broadcast_to(rc, x.shape[1:]).ravel()).reshape(x.shape[1:])
        return d.scale * form.assemble(d.basis_T, S=S)

    return load


def execute_region_mms(spec) -> tuple[dict, dict]:
    """Run one `regions-mms-*` spec: numbers and fields like `verification.studies.executor`."""
    scene = mms_region_scene(spec.scene)
    wall0 = _time.perf_counter()
    d = discretise_spec(scene, spec)
    exact = JumpSolution(MMS_SCENES[spec.scene][1], scene.dim)
    rmap = RegionMap(scene.material, scene.regions)
    k_pt = rmap.values("k")[(d.points[:, 0] > exact.a).astype(int)]

    def T_at(t):
        return exact.T(d.points, t, k_pt)

    dofs = d.system.constraint.dofs
    load = _mps_load(scene, d, exact) if spec.solver == "mps" else _fem_load(scene, d, exact)
    system = replace(d.system, load=load,
                     constraint=Constraint(dofs, lambda t: T_at(t)[dofs]))
    scheme = first_order_scheme(IntegratorChoice(spec.integrator or "gear"))
    dt = spec.dt or scene.time.dt
    steps = int(round(scene.time.end / dt))
    tr = integrate(system, scheme, dt, steps, T_at(0.0), output_steps=[steps])
    return final_state_record(spec, scene, d, system, scheme.name, dt, steps,
                              system.temperature(tr.states[-1]), T_at(scene.time.end), wall0)


def execute_region_cells(spec) -> tuple[dict, dict]:
    """A layered slab or strip (`studies.layered_study`) with the dual mixed FEM: the error of
    the P0 temperatures at the element centroids (their nodes; the vertex output averages
    neighbouring cells, an O(h) interpolation at the held ends that would hide the order)."""
    from verification.studies.layered_study import layered_reference, region_scene

    scene = region_scene(spec.scene)
    wall0 = _time.perf_counter()
    d = discretise(replace(scene, discretization=replace(
        scene.discretization, resolution=spec.resolution, formulation="dual")), "fem")
    mesh = d.basis_T.mesh
    centroids = mesh.p[:, mesh.t].mean(axis=1).T
    dt = spec.dt or scene.time.dt
    steps = int(round(scene.time.end / dt))
    scheme = first_order_scheme(IntegratorChoice(spec.integrator or "gear"))
    tr = integrate(d.system, scheme, dt, steps, d.initial_T, output_steps=[steps])
    T = d.system.temperature(tr.states[-1])
    ref = layered_reference(scene)(centroids, scene.time.end)
    errors = norm_errors(T, ref, d.system.operators.mass_T.diagonal())
    numbers = {"scene": spec.scene, "solver": "fem", "resolution": spec.resolution,
               "h": scene.domain.extent / spec.resolution, "dt": dt,
               "integrator": scheme.name, "formulation": "dual", "unknowns": d.system.n,
               "steps": steps, "wall_time": _time.perf_counter() - wall0, "errors": errors,
               "energy": {}, "mach": []}
    fields = {"points": centroids, "weights": d.system.operators.mass_T.diagonal(),
              "times": np.array([scene.time.end]), "T": T[None], "probe_times": np.zeros(0),
              "probes": np.zeros((0, 0))}
    return numbers, fields
