"""Studies of T-dependent properties and radiation (issue 16): scenes, runs, errors.

    kirchhoff   steady bar, k = exp(T/2), uniform generation, against
                `verification.exact.kirchhoff` (max nodal error)
    mms-space   unit square, k(T), c(T), T_exact on the walls (`exact.mms_variable`),
                dt small: relative L2 at t = 0.1 over the resolutions
    mms-time    bar at 1000 divisions (space error ~1e-7), dt halved: relative L2 at t = 0.4
    radiation   bar at 1000 K radiating from x = 0 (eps 0.8, T_inf 300 K), k(T): the end
                field against a dt/64 run of itself, and stored - stored_0 against the heat
                input with the radiated power (the GS4 recursion of the step's P_n, and the
                trapezoid rule of P_n, independent of the scheme's weights)
    enthalpy    the radiating bar with c(T) too: the stored enthalpy against the injected
                energy, an O(dt^2) defect (`cfcore.newton`'s capacity term)

`execute_variable(spec)` runs one `RunSpec` whose scene id is `var-<study>-...` for the
study matrix (`verification.studies.matrix`).
"""

from __future__ import annotations

import time as _time
from dataclasses import replace

import numpy as np

from cfcore.newton import integrate_nonlinear, solve_steady_nonlinear
from cfcore.presets import first_order_scheme
from cfcore.properties import Property, make_material
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    Initial,
    IntegratorChoice,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.system import Constraint
from verification.driver.run import discretise as run_discretise
from verification.exact.kirchhoff import kirchhoff_exp
from verification.exact.mms_variable import VariableMMS

KIRCHHOFF = {"k0": 1.0, "b": 0.5, "S": 4.0, "L": 1.0, "T0": 0.0, "TL": 1.0}
MMS_K, MMS_C = "1 + 0.5*T**2", "1 + 0.2*T"
MMS_T = {2: "1 + (1 + t)*(cos(pi*x)*sin(pi*y) + x**2*y)/2",
         1: "1 + cos(pi*x)*(1 + sin(4*t))/2"}
# the study sizes (tests and verification.studies.matrix read them)
KIRCHHOFF_RES = (10, 20, 40, 80)
MMS_SPACE_RES, MMS_SPACE_DT = (10, 20, 40), 0.005
MMS_TIME_RES, MMS_TIME_DTS = 4000, (0.04, 0.02, 0.01, 0.005)  # space error ~3e-8 at 4000
RADIATION_RES, RADIATION_DT = 50, 1.0
ENTHALPY_RES, ENTHALPY_DTS = 20, (1.0, 0.5, 0.25)
RADIATION_TIME_DTS = (8.0, 4.0, 2.0, 1.0)
RADIATION = {"k": "20*(1 + 5e-4*(T - 1000))", "rho": 7800.0, "c": 500.0, "L": 0.1,
             "T0": 1000.0, "eps": 0.8, "T_inf": 300.0, "end": 200.0}


def discretise(scene: Scene, solver: str):
    """The solver's discretisation (MPS pairwise or FEM P1 primal)."""
    return run_discretise(scene, solver)


def _scene(sid, material, domain, boundaries, resolution, sources=(), T0=0.0, end=1.0, dt=0.1,
           steady=False) -> Scene:
    return Scene(sid, sid, material, domain, Initial(T0), tuple(boundaries), tuple(sources),
                 TimeSettings(end, dt, steady=steady),
                 discretization=DiscretizationChoice(resolution=resolution,
                                                     formulation="pairwise"))


def kirchhoff_error(solver: str, resolution: int) -> dict:
    """Max nodal error of the steady k(T) bar against the Kirchhoff solution."""
    p = KIRCHHOFF
    mat = make_material(Property.parse(f"{p['k0']}*exp({p['b']}*T)", "material.k"), 1.0, 1.0,
                        0.0, 1.0, 0.0)
    scene = _scene("kirchhoff-bar", mat, Domain("interval", size=(p["L"],)),
                   [Boundary("left", "temperature", p["T0"]),
                    Boundary("right", "temperature", p["TL"])], resolution,
                   sources=[Source("uniform", p["S"], (0.5 * p["L"],))], steady=True)
    d = discretise(scene, solver)
    u = solve_steady_nonlinear(d.system, d.initial_T)
    exact = kirchhoff_exp(d.points[:, 0], **p)
    return {"h": p["L"] / resolution, "max": float(np.abs(u - exact).max()),
            "unknowns": int(d.system.n)}


def mms_error(solver: str, dim: int, resolution: int, dt: float, end: float,
              integrator: str = "gear") -> dict:
    """Relative L2 (and max) error of the k(T), c(T) manufactured solution at `end`."""
    exact = VariableMMS(MMS_T[dim], MMS_K, MMS_C, 1.0, dim)
    mat = make_material(Property.parse(MMS_K, "material.k"), Property.parse(MMS_C, "c"),
                        1.0, 0.0, 1.0, 1.0)
    domain = Domain("interval", size=(1.0,)) if dim == 1 else Domain("rectangle",
                                                                      size=(1.0, 1.0))
    scene = _scene(f"mms-variable-{dim}d", mat, domain, [Boundary("all", "temperature", 1.0)],
                   resolution, T0=1.0, end=end, dt=dt)
    d = discretise(scene, solver)
    pts, mass = d.points, d.system.operators.mass_T
    dofs = d.system.constraint.dofs
    system = replace(d.system, load=lambda t: mass @ exact.source(pts, t),
                     constraint=Constraint(dofs, lambda t: exact.T(pts[dofs], t),
                                           lambda t: exact.rate(pts[dofs], t)))
    steps = int(round(end / dt))
    scheme = first_order_scheme(IntegratorChoice(integrator))
    tr = integrate_nonlinear(system, scheme, dt, steps, exact.T(pts, 0.0),
                             output_steps=[steps])
    err, ref, w = tr.states[-1] - exact.T(pts, end), exact.T(pts, end), d.weights
    return {"h": 1.0 / resolution, "dt": dt, "steps": steps,
            "relative_l2": float(np.sqrt(np.sum(w * err**2) / np.sum(w * ref**2))),
            "max": float(np.abs(err).max()), "unknowns": int(system.n),
            "newton_iterations": tr.iterations / max(steps, 1),
            "factorisations": tr.factorisations}


def radiation_scene(resolution: int, dt: float) -> Scene:
    """The radiating bar (module docstring)."""
    p = RADIATION
    mat = make_material(Property.parse(p["k"], "material.k"), p["c"], p["rho"], 0.0, 1.0,
                        p["T0"])
    return _scene("radiation-bar", mat, Domain("interval", size=(p["L"],)),
                  [Boundary("left", "radiation", emissivity=p["eps"], T_inf=p["T_inf"])],
                  resolution, T0=p["T0"], end=p["end"], dt=dt)


def radiation_run(solver: str, resolution: int, dt: float):
    """(trajectory, system) of the radiating bar."""
    scene = radiation_scene(resolution, dt)
    d = discretise(scene, solver)
    steps = int(round(scene.time.end / dt))
    tr = integrate_nonlinear(d.system, first_order_scheme(IntegratorChoice("gear")), dt, steps,
                             d.initial_T, output_steps=[0, steps])
    return tr, d


def radiation_energy(solver: str, resolution: int, dt: float) -> dict:
    """Stored - stored_0 against the GS4 recursion and the trapezoid rule of the heat input
    P_n = -radiated(T_n) (relative to |stored - stored_0|)."""
    tr, d = radiation_run(solver, resolution, dt)
    sysm = d.system
    change = sysm.stored_energy(tr.states[-1]) - sysm.stored_energy(tr.states[0])
    trapezoid = float(np.sum(0.5 * (tr.power[1:] + tr.power[:-1])) * dt)
    return {"dt": dt, "h": RADIATION["L"] / resolution, "stored_change": change,
            "radiated": float(-trapezoid),
            "conservation_error": abs(change - tr.injected_energy[-1]) / abs(change),
            "trapezoid_error": abs(change - trapezoid) / abs(change),
            "newton_iterations": tr.iterations / tr.steps, "factorisations": tr.factorisations,
            "T_end": tr.states[-1]}


def enthalpy_defect(solver: str, resolution: int, dt: float) -> float:
    """|stored enthalpy change - injected| / |stored change| of the radiating bar with
    c(T) = 450 + 0.15 (T - 300) as well (the enthalpy form of the energy check)."""
    scene = radiation_scene(resolution, dt)
    c = Property.parse("450 + 0.15*(T - 300)", "material.c")
    mat = make_material(scene.material.k_of_T, c, scene.material.rho, 0.0, 1.0,
                        RADIATION["T0"])
    d = discretise(replace(scene, material=mat), solver)
    steps = int(round(scene.time.end / dt))
    tr = integrate_nonlinear(d.system, first_order_scheme(IntegratorChoice("gear")), dt, steps,
                             d.initial_T, output_steps=[0, steps])
    change = d.system.stored_energy(tr.states[-1]) - d.system.stored_energy(tr.states[0])
    return float(abs(change - tr.injected_energy[-1]) / abs(change))


def radiation_time_errors(solver: str, resolution: int, dts, ref_factor: int = 64) -> list:
    """Max error of the end field at each dt against the run at min(dts) / ref_factor."""
    ref, _ = radiation_run(solver, resolution, min(dts) / ref_factor)
    out = []
    for dt in dts:
        tr, _ = radiation_run(solver, resolution, dt)
        out.append(float(np.abs(tr.states[-1] - ref.states[-1]).max()))
    return out


def execute_variable(spec) -> tuple[dict, dict]:
    """Run one `var-*` spec of the study matrix: numbers and fields like the executor."""
    wall0 = _time.perf_counter()
    kind = spec.scene
    field = {"points": np.zeros((0, 1)), "weights": np.zeros(0), "T": np.zeros((0, 0))}
    if kind == "var-kirchhoff":
        r = kirchhoff_error(spec.solver, spec.resolution)
        errors, h, dt = {"max": r["max"]}, r["h"], 0.0
    elif kind.startswith("var-mms"):
        dim = 1 if kind == "var-mms-time" else 2
        end = 0.4 if dim == 1 else 0.1
        r = mms_error(spec.solver, dim, spec.resolution, spec.dt, end)
        errors, h, dt = {"relative_l2": r["relative_l2"], "max": r["max"]}, r["h"], spec.dt
    elif kind == "var-radiation-time":  # the end field; errors by successive differences
        tr, d = radiation_run(spec.solver, spec.resolution, spec.dt)
        r, errors, h, dt = {"steps": tr.steps}, {}, RADIATION["L"] / spec.resolution, spec.dt
        field = {"points": d.points, "weights": d.weights, "T": tr.states[-1:]}
    elif kind == "var-enthalpy":
        r = {"defect": enthalpy_defect(spec.solver, spec.resolution, spec.dt)}
        errors, h, dt = r, RADIATION["L"] / spec.resolution, spec.dt
    else:  # var-radiation: the energy balance
        r = radiation_energy(spec.solver, spec.resolution, spec.dt)
        errors, h, dt = {}, r["h"], spec.dt
        r["energy"] = {"conservation_error": r["conservation_error"],
                       "source_error": r["trapezoid_error"]}
    numbers = {"scene": kind, "solver": spec.solver, "resolution": spec.resolution, "h": h,
               "dt": dt, "integrator": "gear", "formulation": spec.formulation or "",
               "unknowns": r.get("unknowns", spec.resolution + 1),
               "steps": r.get("steps", 0), "wall_time": _time.perf_counter() - wall0,
               "errors": errors, "energy": r.get("energy", {}), "mach": []}
    fields = field | {"times": np.zeros(len(field["T"])), "probe_times": np.zeros(0),
                      "probes": np.zeros((0, 0))}
    return numbers, fields
