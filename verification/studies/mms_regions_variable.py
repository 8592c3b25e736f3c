"""Material-jump MMS with T-dependent k and c (several materials, Fourier, nonlinear GS4).

The scene: base material k = 1 + 0.1 T^2, c = 1 + 0.2 T, rho 1 on [0, a]; region [a, 1]
(x ...) with k = 4 + T, c = 0.25 + 0.1 T, rho 2; T = T_exact on every side
(`verification.exact.mms_jump_variable`). Loads integrate the forcing by side like
`studies.mms_regions`: MPS V_i sum_m f_im S_m(x_i) (f_im the share of particle i's cell in
material m), FEM (S_m(K), phi_i) by quadrature on each element K. Errors at t = 0.1.
`execute_region_enthalpy` runs a bead scene with c(T) (`studies.layered_study`) and reports
its enthalpy defect |stored - injected| / |injected| as the error of a time study.
"""

from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np
from skfem import LinearForm

from cfcore.newton import integrate_nonlinear
from cfcore.presets import first_order_scheme
from cfcore.regions import RegionMap
from cfcore.scene import IntegratorChoice, Scene
from cfcore.scene_file import scene_from_toml
from cfcore.system import Constraint
from fem_reference.regions import element_index
from mps.regions import lattice_cells
from verification.exact.mms_jump_variable import JumpVariableMMS
from verification.studies.mms_study import discretise_spec, final_state_record

SIDES = (("1 + 0.1*T**2", "1 + 0.2*T", 1.0), ("4 + T", "0.25 + 0.1*T", 2.0))
VAR_TOML = """
id = "{sid}"
title = "manufactured solution with a material jump at x = {a} and k(T), c(T) on both sides"
[material]
k = "{k0}"
c = "{c0}"
rho = {r0}
[domain]
shape = "{shape}"
size = {size}
[initial]
T = 3.0
[[boundary]]
side = "all"
kind = "temperature"
value = 3.0
[time]
end = 0.1
dt = 0.01
[discretization]
resolution = 20
formulation = "pairwise"
[[regions]]
name = "right"
box = [{lo}, {hi}]
k = "{k1}"
c = "{c1}"
rho = {r1}
"""
# scene id -> (shape, interface a)
VAR_SCENES = {"regions-mms-var-interval": ("interval", 0.4),
              "regions-mms-var-rectangle": ("rectangle", 0.4)}


def variable_mms_scene(sid: str) -> Scene:
    """The scene of a `regions-mms-var-*` id."""
    shape, a = VAR_SCENES[sid]
    d = 1 if shape == "interval" else 2
    (k0, c0, r0), (k1, c1, r1) = SIDES
    text = VAR_TOML.format(sid=sid, a=a, shape=shape, size=[1.0] * d, lo=[a] + [0.0] * (d - 1),
                           hi=[1.0] * d, k0=k0, c0=c0, r0=r0, k1=k1, c1=c1, r1=r1)
    return scene_from_toml(text, name=sid)


def _load(scene: Scene, d, exact: JumpVariableMMS, solver: str):
    """t -> the discrete load of the forcing, integrated by side (module docstring)."""
    rmap = RegionMap(scene.material, scene.regions)
    if solver == "mps":
        frac = rmap.cell_fractions(*lattice_cells(d.points, d.info["spacing"],
                                                  scene.domain.size))
        return lambda t: d.weights * sum(frac[:, m] * exact.source(d.points, t, m)
                                         for m in range(frac.shape[1]))
    idx = element_index(scene, d.basis_T.mesh)
    x = np.asarray(d.basis_T.global_coordinates())  # (d, n_elem, n_qp)
    pts = np.moveaxis(x, 0, -1).reshape(-1, x.shape[0])
    side = np.broadcast_to(idx[:, None], x.shape[1:]).ravel()
    form = LinearForm(lambda v, w: w.S * v)

    def load(t):
        S = np.where(side == 1, exact.source(pts, t, 1), exact.source(pts, t, 0))
        return d.scale * form.assemble(d.basis_T, S=S.reshape(x.shape[1:]))

    return load


def execute_region_mms_variable(spec) -> tuple[dict, dict]:
    """Run one `regions-mms-var-*` spec: numbers and fields like `studies.executor`."""
    scene = variable_mms_scene(spec.scene)
    wall0 = _time.perf_counter()
    d = discretise_spec(scene, spec)
    exact = JumpVariableMMS(VAR_SCENES[spec.scene][1], scene.dim, SIDES)
    pts, dofs = d.points, d.system.constraint.dofs
    system = replace(d.system, load=_load(scene, d, exact, spec.solver),
                     constraint=Constraint(dofs, lambda t: exact.T(pts[dofs], t),
                                           lambda t: exact.rate(pts[dofs], t)))
    scheme = first_order_scheme(IntegratorChoice(spec.integrator or "gear"))
    dt = spec.dt or scene.time.dt
    steps = int(round(scene.time.end / dt))
    tr = integrate_nonlinear(system, scheme, dt, steps, exact.T(pts, 0.0), output_steps=[steps])
    return final_state_record(spec, scene, d, system, scheme.name, dt, steps, tr.states[-1],
                              exact.T(pts, scene.time.end), wall0,
                              newton_iterations=tr.iterations / max(steps, 1))


def execute_region_enthalpy(spec) -> tuple[dict, dict]:
    """The enthalpy defect of a several-material scene with c(T) at spec.dt (`run_scene`)."""
    from verification.driver.run import run_scene
    from verification.studies.layered_study import region_scene

    scene = region_scene(spec.scene)
    r = run_scene(scene, solver=spec.solver, resolution=spec.resolution, dt=spec.dt,
                  formulation=spec.formulation)
    numbers = {"scene": spec.scene, "solver": spec.solver, "resolution": r.resolution,
               "h": scene.domain.extent / r.resolution, "dt": r.dt,
               "integrator": r.integrator, "formulation": r.formulation,
               "unknowns": r.unknowns, "steps": r.steps, "wall_time": r.wall_time,
               "errors": {"defect": r.energy["conservation_error"]}, "energy": r.energy,
               "mach": []}
    fields = {"points": r.points, "weights": r.weights, "times": r.times, "T": r.T,
              "probe_times": r.probe_times, "probes": r.probes}
    return numbers, fields
