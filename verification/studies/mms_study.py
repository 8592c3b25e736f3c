"""Manufactured-solution runs: any solver, formulation, F_T, d, on lattices, clouds and meshes.

The chosen T(x, t) = (1 + t) (cos(pi x) sin(pi y) + x^2 y) (1D: y = 1/2; 3D cube:
(1 + t) (cos(pi x) sin(pi y) sin(pi z) + x^2 y z)) with the
quasi-static qC is forced on both rows (Roache 2002; verification.exact.mms):

    energy row load  = mass_T S_T(points, t)
    Cattaneo row load = mass_q (S_q(flux points, t) . e),   e the flux dof's direction,

with T = T_exact on every side. T is linear in t, so GS4's time error is negligible and the
error measures the space discretisation. Flux dof geometry comes from the operators: the
direction of dof r is grad @ x_k (exact for linear fields), its location the mean of the
particles/vertices of grad's row r (pairwise: the edge midpoint; P0: the centroid;
collocated: the particle itself).
"""

from __future__ import annotations

import time as _time
from dataclasses import replace
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from cfcore.march import integrate
from cfcore.material import Material
from cfcore.norms import errors as norm_errors
from cfcore.presets import first_order_scheme
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    IntegratorChoice,
    Scene,
    TimeSettings,
)
from cfcore.system import Constraint, build_cf_system
from verification.driver.run import discretise

TAU = 0.05
DOMAINS = {
    "interval": Domain("interval", size=(1.0,)),
    "rectangle": Domain("rectangle", size=(1.0, 1.0)),
    "disc": Domain("disc", radius=0.5),
    "annulus": Domain("annulus", radius=0.5, inner_radius=0.2),
    "box": Domain("box", size=(1.0, 1.0, 1.0)),  # 3D cube (issue 15)
}


def mms_id(shape: str, F_T: float) -> str:
    """The scene id of a manufactured run, e.g. mms-rectangle-ft0.5."""
    return f"mms-{shape}-ft{F_T:g}"


def parse_mms_id(sid: str) -> tuple[str, float]:
    """(shape, F_T) of a manufactured run's scene id."""
    _, shape, ft = sid.split("-")
    return shape, float(ft[2:])


@lru_cache(maxsize=16)
def manufactured(dim: int, material: Material):
    """The manufactured solution of the module docstring in `dim` dimensions, built once
    per (dim, material) in a process (sympy: 0.25-0.85 s a build, measured; the runs of a
    study at its resolutions and formulations share one)."""
    from verification.exact.mms import ManufacturedSolution  # lazy: sympy (0.3 s to import)

    T = {1: "(1 + t)*(cos(pi*x) + x**2/2)", 2: "(1 + t)*(cos(pi*x)*sin(pi*y) + x**2*y)",
         3: "(1 + t)*(cos(pi*x)*sin(pi*y)*sin(pi*z) + x**2*y*z)"}[dim]
    return ManufacturedSolution.from_material(T, material, dim=dim)


def mms_scene(shape: str, F_T: float, resolution: int, formulation: str | None) -> Scene:
    """The manufactured scene: T = T_exact on every side, t in [0, 0.1], dt = 0.01."""
    tau = 0.0 if F_T == 1.0 else TAU
    domain = DOMAINS[shape]
    disc = DiscretizationChoice(resolution=resolution, formulation=formulation or "collocated")
    return Scene(mms_id(shape, F_T), "manufactured solution", Material(1.0, 1.0, 1.0, tau, F_T),
                 domain, boundaries=(Boundary("all", "temperature", 0.0),),
                 time=TimeSettings(0.1, 0.01), discretization=disc)


def flux_geometry(d, dim: int) -> tuple[np.ndarray, np.ndarray]:
    """Location (n_q, d) and unit direction (n_q, d) of every flux dof."""
    ops = d.operators
    G = sp.csr_matrix(ops.grad)
    direction = np.stack([G @ d.points[:, k] for k in range(dim)], axis=1)
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    if d.info.get("formulation") == "collocated":
        n = len(d.points)
        return np.tile(d.points, (dim, 1)), direction if G.shape[0] == dim * n else direction
    support = G.copy()
    support.data[:] = 1.0
    counts = np.asarray(support.sum(axis=1)).ravel()
    return (support @ d.points) / counts[:, None], direction


def execute_mms(spec) -> tuple[dict, dict]:
    """Run one manufactured-solution spec: numbers and fields, as `studies.executor` does."""
    shape, F_T = parse_mms_id(spec.scene)
    scene = mms_scene(shape, F_T, spec.resolution, spec.formulation)
    wall0 = _time.perf_counter()
    d = discretise(scene, spec.solver, spec.element)
    mat = scene.material
    exact = manufactured(scene.dim, mat)
    ops = d.operators
    pts = d.points
    dofs = ops.constraint_T.dofs
    constraint = Constraint(dofs, lambda t: exact.T(pts[dofs], t))
    mass_T = ops.mass_T

    def load_T(t):
        return mass_T @ exact.source_T(pts, t)

    kw = {"load_T": load_T, "constraint_T": constraint}
    u0 = exact.T(pts, 0.0)
    if mat.has_cattaneo_flux:
        where, e = flux_geometry(d, scene.dim)

        def load_q(t):
            return ops.mass_q @ np.sum(exact.source_q(where, t) * e, axis=1)

        kw["load_q"] = load_q
        u0 = np.concatenate([u0, np.sum(exact.qC(where, 0.0) * e, axis=1)])
    system = build_cf_system(replace(ops, **kw), mat)
    scheme = first_order_scheme(IntegratorChoice(spec.integrator or "gear"))
    dt = spec.dt or scene.time.dt
    steps = int(round(scene.time.end / dt))
    tr = integrate(system, scheme, dt, steps, u0, output_steps=[steps])
    T = system.temperature(tr.states[-1])
    return final_state_record(spec, scene, d, system, scheme.name, dt, steps, T,
                              exact.T(pts, scene.time.end), wall0)


def discretise_spec(scene: Scene, spec):
    """The scene discretised at the spec's resolution, formulation (default pairwise), solver
    and element (`verification.driver.run.discretise`)."""
    return discretise(replace(scene, discretization=replace(
        scene.discretization, resolution=spec.resolution,
        formulation=spec.formulation or "pairwise")), spec.solver, spec.element)


def final_state_record(spec, scene: Scene, d, system, integrator: str, dt: float, steps: int,
                       T: np.ndarray, ref: np.ndarray, wall0: float,
                       **extra) -> tuple[dict, dict]:
    """(numbers, fields) of a run judged at its end time only, as `studies.executor` writes
    them: the weighted errors of T against ref (`cfcore.norms.errors`) and the final field."""
    numbers = {"scene": spec.scene, "solver": spec.solver, "resolution": spec.resolution,
               "h": scene.domain.extent / spec.resolution, "dt": dt,
               "integrator": integrator, "formulation": d.info.get("formulation", ""),
               "unknowns": system.n, "steps": steps,
               "wall_time": _time.perf_counter() - wall0,
               "errors": norm_errors(T, ref, d.weights), "energy": {}, "mach": []} | extra
    fields = {"points": d.points, "weights": d.weights, "times": np.array([scene.time.end]),
              "T": T[None], "probe_times": np.zeros(0), "probes": np.zeros((0, 0))}
    return numbers, fields
