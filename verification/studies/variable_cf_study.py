"""Studies of Cattaneo and Jeffreys with T-dependent k, c, tau (issue 16 item 1): runs, errors.

    cf-mms-space  bar, k(T), c(T), tau(T), T = T_exact at both ends, quasi-static qC
                  (`exact.mms_variable.VariableCFMMS`), both rows forced: relative L2 of T
                  at t = 0.1 over the resolutions, dt small
    cf-mms-time   the same bar at a fine resolution, T oscillating in t, dt halved
    square        the unit square (2D), space as cf-mms-space
    cf-energy     bar at 1000 K radiating from x = 0 with k(T), tau(T): stored - stored_0
                  against the injected energy (the GS4 recursion of the step's P_n) and
                  against the trapezoid rule of P_n (the source error);
                  with c(T) as well, the enthalpy defect (O(dt^2), as for Fourier)

The flux-row forcing is mass_q (S_q . e) at each flux dof's location and direction
(`studies.mms_study.flux_geometry`: edge midpoints for MPS pairwise, centroids for P0).
`forcing` scales both forcings: 2.0 (a wrong forcing) must fail the gates; so must a
material whose `tau` differs from the one the forcing was derived with (e.g. frozen at
tau(1), which shows the runs see the T-dependence of tau).
"""

from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np

from cfcore.newton import integrate_nonlinear
from cfcore.presets import first_order_scheme
from cfcore.properties import Property, make_material
from cfcore.scene import Boundary, Domain, IntegratorChoice
from cfcore.system import Constraint
from verification.exact.mms_variable import VariableCFMMS
from verification.studies import variable_study as vs
from verification.studies.mms_study import flux_geometry

CF_K, CF_C, CF_TAU = "1 + 0.5*T**2", "1 + 0.2*T", "0.05*(1 + 0.5*T)"
CF_T = {"space": "1 + (1 + t)*(cos(pi*x) + x**2/2)/2",
        "time": "1 + cos(pi*x)*(1 + sin(4*t))/2",
        "square": "1 + (1 + t)*(cos(pi*x)*sin(pi*y) + x**2*y)/2"}
MODELS = {"cattaneo": 0.0, "jeffreys": 0.5}  # F_T
CF_SPACE_RES, CF_SPACE_DT, CF_SPACE_END = (20, 40, 80, 160), 0.001, 0.1
CF_TIME_RES, CF_TIME_DTS, CF_TIME_END = 2000, (0.04, 0.02, 0.01, 0.005), 0.4
CF_SQUARE_RES, CF_SQUARE_DT = (10, 20, 40), 0.002
CF_ENERGY = {"tau": "2*(1 + 5e-4*(T - 1000))", "F_T": 0.5}
CF_ENERGY_RES, CF_ENERGY_DTS = 20, (1.0, 0.5, 0.25)


def cf_material(F_T: float, k=CF_K, c=CF_C, tau=CF_TAU, T_ref: float = 1.0):
    """The variable C/F material of the manufactured runs (rho = 1)."""
    p = {key: Property.parse(v, f"material.{key}") if isinstance(v, str) else v
         for key, v in (("k", k), ("c", c), ("tau", tau))}
    return make_material(p["k"], p["c"], 1.0, p["tau"], F_T, T_ref)


def cf_mms_error(solver: str, model: str, kind: str, resolution: int, dt: float,
                 forcing: float = 1.0, tau: str = CF_TAU) -> dict:
    """Relative L2 (and max) error of T at the end of a `kind` run: 'space', 'time' (the
    bar) or 'square' (the unit square, space)."""
    F_T, end = MODELS[model], CF_TIME_END if kind == "time" else CF_SPACE_END
    dim = 2 if kind == "square" else 1
    exact = VariableCFMMS(CF_T[kind], CF_K, CF_C, CF_TAU, F_T, 1.0, dim)
    domain = Domain("rectangle", size=(1.0, 1.0)) if dim == 2 else Domain("interval",
                                                                          size=(1.0,))
    scene = vs._scene(f"cf-mms-{model}", cf_material(F_T, tau=tau), domain,
                      [Boundary("all", "temperature", 1.0)], resolution, T0=1.0, end=end,
                      dt=dt)
    d = vs.discretise(scene, solver)
    sysm, ops, pts = d.system, d.operators, d.points
    where, e = flux_geometry(d, dim)
    dofs = sysm.constraint.dofs
    assert sysm.n_q and np.all(dofs < sysm.n_T), "the manufactured run needs the C/F system"

    def load(t: float) -> np.ndarray:
        return forcing * np.concatenate([ops.mass_T @ exact.source(pts, t),
                                         ops.mass_q @ np.sum(exact.source_q(where, t) * e, 1)])

    system = replace(sysm, load=load, constraint=Constraint(
        dofs, lambda t: exact.T(pts[dofs], t), lambda t: exact.rate(pts[dofs], t)))
    steps = int(round(end / dt))
    u0 = np.concatenate([exact.T(pts, 0.0), np.sum(exact.qC(where, 0.0) * e, axis=1)])
    tr = integrate_nonlinear(system, first_order_scheme(IntegratorChoice("gear")), dt, steps,
                             u0, output_steps=[steps])
    ref = exact.T(pts, end)
    err, w = system.temperature(tr.states[-1]) - ref, d.weights
    return {"h": 1.0 / resolution, "dt": dt, "steps": steps,
            "relative_l2": float(np.sqrt(np.sum(w * err**2) / np.sum(w * ref**2))),
            "max": float(np.abs(err).max()), "unknowns": int(system.n),
            "newton_iterations": tr.iterations / max(steps, 1),
            "factorisations": tr.factorisations}


def cf_energy(solver: str, resolution: int, dt: float, c_of_T: bool = False) -> dict:
    """The radiating bar with tau(T), F_T = 0.5 (module docstring): |stored change -
    injected| / |stored change|; with `c_of_T` c = 450 + 0.15 (T - 300) (enthalpy form)."""
    scene = vs.radiation_scene(resolution, dt)
    p = vs.RADIATION
    c = Property.parse("450 + 0.15*(T - 300)", "material.c") if c_of_T else p["c"]
    mat = make_material(scene.material.k_of_T, c, p["rho"],
                        Property.parse(CF_ENERGY["tau"], "material.tau"), CF_ENERGY["F_T"],
                        p["T0"])
    d = vs.discretise(replace(scene, material=mat), solver)
    steps = int(round(scene.time.end / dt))
    tr = integrate_nonlinear(d.system, first_order_scheme(IntegratorChoice("gear")), dt, steps,
                             d.initial_T, output_steps=[0, steps])
    change = d.system.stored_energy(tr.states[-1]) - d.system.stored_energy(tr.states[0])
    trapezoid = float(np.sum(0.5 * (tr.power[1:] + tr.power[:-1])) * dt)
    return {"dt": dt, "stored_change": change, "injected": float(tr.injected_energy[-1]),
            "defect": float(abs(change - tr.injected_energy[-1]) / abs(change)),
            "trapezoid_error": abs(change - trapezoid) / abs(change),
            "unknowns": int(d.system.n), "steps": steps,
            "newton_iterations": tr.iterations / max(steps, 1)}


def execute_variable_cf(spec) -> tuple[dict, dict]:
    """Run one `cfvar-*` spec of the study matrix: cfvar-mms-<space|time|square>-<model>,
    cfvar-energy or cfvar-enthalpy (numbers and empty fields, like `execute_variable`)."""
    wall0 = _time.perf_counter()
    parts = spec.scene.split("-")
    if parts[1] == "mms":
        r = cf_mms_error(spec.solver, parts[3], parts[2], spec.resolution, spec.dt)
        errors, energy, h = {"relative_l2": r["relative_l2"], "max": r["max"]}, {}, r["h"]
    else:
        r = cf_energy(spec.solver, spec.resolution, spec.dt, c_of_T=parts[1] == "enthalpy")
        h = vs.RADIATION["L"] / spec.resolution
        errors = {"defect": r["defect"]} if parts[1] == "enthalpy" else {}
        energy = {} if parts[1] == "enthalpy" else {"conservation_error": r["defect"],
                                                    "source_error": r["trapezoid_error"]}
    numbers = {"scene": spec.scene, "solver": spec.solver, "resolution": spec.resolution,
               "h": h, "dt": spec.dt, "integrator": "gear",
               "formulation": spec.formulation or "", "unknowns": r["unknowns"],
               "steps": r["steps"], "wall_time": _time.perf_counter() - wall0,
               "errors": errors, "energy": energy, "mach": []}
    fields = {"points": np.zeros((0, 1)), "weights": np.zeros(0), "T": np.zeros((0, 0)),
              "times": np.zeros(0), "probe_times": np.zeros(0), "probes": np.zeros((0, 0))}
    return numbers, fields
