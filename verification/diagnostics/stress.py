"""Stability stress: long insulated runs must not gain quadratic energy
(docs/model.md#qf-elimination, docs/gs4.md#gs4-1).

For M u' + K u = 0 with u = [T, qC] and the energy inner product

    E = 1/2 (rho c T^T mass_T T + tau / ((1 - F_T) k) qC^T mass_q qC)

an energy-stable discretisation has dE/dt = -u^T sym(S K) u <= 0 (S = 1 on T rows,
1/((1-F_T) k) on qC rows). GS4(1, 1) is Crank-Nicolson for u: E_{n+1} <= E_n exactly.
GS4(0, 0) is BDF2 from step 2, G-stable: the G-energy (|u_{n+1}|^2 + |2 u_{n+1} - u_n|^2)/4
(in the same inner product) never grows, while E itself may wiggle. `energy_run` reports
the largest rise of each above its running minimum, relative to E_0. Also: random scenes
(each runs with a closed energy balance or fails with a one-line message) and the explicit
GS4-2 variant just below / above its critical step.
"""

from __future__ import annotations

import math
import time as _time

import numpy as np
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder, IntegratorError
from cfcore.march import DivergenceError, GS4Stepper
from cfcore.material import Material, MaterialError
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    Initial,
    Scene,
    SceneError,
    TimeSettings,
)
from cfcore.system import build_cf_system

MODELS = {"cattaneo": 0.0, "jeffreys": 0.5}
GEOMETRIES = {"bar": (Domain("interval", size=(1.0,)), 24),
              "plate": (Domain("rectangle", size=(1.0, 1.0)), 8)}
SOLVERS = ("mps", "fem")
FAILURES = (SceneError, MaterialError, IntegratorError, DivergenceError)


def bump_scene(model: str, geometry: str, dt: float, steps: int) -> Scene:
    """Insulated, source-free bar or plate from a Gaussian bump (tau = 1, k = rho = c = 1)."""
    domain, res = GEOMETRIES[geometry]
    centre = tuple(0.4 * s for s in domain.size)
    return Scene(
        id=f"stress-{model}-{geometry}", title="stress", domain=domain,
        material=Material(1.0, 1.0, 1.0, tau=1.0, F_T=MODELS[model]),
        initial=Initial(0.0, 1.0, centre, 0.1), boundaries=(Boundary("all", "insulated"),),
        time=TimeSettings(steps * dt, dt),
        discretization=DiscretizationChoice(resolution=res, formulation="pairwise"),
    )


def _system(scene: Scene, solver: str):
    if solver == "fem":
        from fem_reference import discretise
    else:
        from mps import discretise
    d = discretise(scene)
    system = getattr(d, "system", None) or build_cf_system(d.operators, scene.material)
    return d, system


def flux_weight_ratio(ops) -> np.ndarray:
    """c per flux dof with div = -c (mass_q grad)^T row by row: the flux energy weight is
    c mass_q (pairwise edges in d dimensions: c = d, mass_q = h^d / d; FEM, 1D: c = 1)."""
    A = sp.csr_matrix(ops.mass_q @ ops.grad)
    B = sp.csr_matrix(-ops.div.T)
    num = np.asarray(A.multiply(B).sum(axis=1)).ravel()
    den = np.asarray(A.multiply(A).sum(axis=1)).ravel()
    return np.where(den > 0.0, num / np.where(den > 0.0, den, 1.0), 1.0)


def energy_matrix(system) -> tuple[sp.csr_matrix, float]:
    """S M with E = 1/2 u^T S M u (S = 1 on T rows, c / ((1-F_T) k) on qC rows), and the
    relative defect |div + c (mass_q grad)^T| / |div| of the skew coupling."""
    mat, ops = system.material, system.operators
    s = np.ones(system.n)
    defect = 0.0
    if system.n_q:
        c = flux_weight_ratio(ops)
        s[system.n_T:] = c / ((1.0 - mat.F_T) * mat.k)
        D = ops.div + (sp.diags(c) @ ops.mass_q @ ops.grad).T
        defect = float(abs(D).max() / max(abs(ops.div).max(), 1e-300))
    return (sp.diags(s) @ sp.csr_matrix(system.M)).tocsr(), defect


def energy_run(model: str, geometry: str, solver: str, rho_inf: float, steps: int,
               dt: float = 1e-4) -> dict:
    """March `steps` GS4 steps; E_n and the G-energy every step; their largest rises."""
    scene = bump_scene(model, geometry, dt, steps)
    d, system = _system(scene, solver)
    scheme = GS4FirstOrder.from_spectral_radii(rho_inf, rho_inf)
    stepper = GS4Stepper(system, scheme, dt)
    W, defect = energy_matrix(system)
    W = W[stepper.f][:, stepper.f]
    u = np.concatenate([d.initial_T, np.zeros(system.n - len(d.initial_T))])[stepper.f]
    R = np.zeros_like(u)
    v = stepper.initial_rate(u, R, R)
    t0 = _time.perf_counter()
    E = np.empty(steps + 1)
    G = np.full(steps + 1, np.nan)
    E[0] = 0.5 * u @ (W @ u)
    for k in range(1, steps + 1):
        u_old = u
        u, v = stepper.step(u, v, R, R)
        E[k] = 0.5 * u @ (W @ u)
        if rho_inf == 0.0 and k >= 2:
            w = 2.0 * u - u_old
            G[k] = 0.25 * (u @ (W @ u) + w @ (W @ w)) * 0.5
    wall = _time.perf_counter() - t0
    finite = bool(np.isfinite(E).all())

    def rise(x: np.ndarray) -> float:
        x = x[np.isfinite(x)]
        return float(np.max(x - np.minimum.accumulate(x)) / E[0]) if len(x) else math.nan

    return {"model": model, "geometry": geometry, "solver": solver, "rho_inf": rho_inf,
            "unknowns": int(system.n), "coupling_defect": defect, "steps": steps, "dt": dt,
            "wall_time": wall,
            "E0": float(E[0]), "E_end_over_E0": float(E[-1] / E[0]), "finite": finite,
            "max_energy_rise": rise(E), "max_G_energy_rise": rise(G) if rho_inf == 0 else None}


def random_scene_dict(p: dict) -> dict:
    """A TOML-shaped scene dict from drawn parameters (see `random_parameters`)."""
    dim = p["dim"]
    size = [1.0] if dim == 1 else [1.0, 0.5]
    d = {"id": "random", "material": {"k": p["k"], "rho": p["rho"], "c": p["c"],
                                      "tau": p["tau"], "F_T": p["F_T"]},
         "domain": {"shape": "interval" if dim == 1 else "rectangle", "size": size},
         "initial": {"T": p["T0"]}, "boundary": [{"side": "all", "kind": "insulated"}],
         "time": {"end": p["dt"] * p["steps"], "dt": p["dt"]},
         "integrator": {"rho_inf": p["rho_inf"]},
         "discretization": {"resolution": p["resolution"], "formulation": "pairwise"}}
    d["source"] = [{"shape": "gaussian", "power": p["power"], "radius": p["radius"],
                    "position": [x * s for x, s in zip(p["position"], size)]}]
    return d


def random_parameters(rng: np.random.Generator) -> dict:
    """Material, F_T, tau, dt, resolution and one source, log-uniform where scales vary."""
    def log(lo, hi):
        return float(10.0 ** rng.uniform(np.log10(lo), np.log10(hi)))

    return {"dim": int(rng.integers(1, 3)), "k": log(0.1, 100), "rho": log(0.1, 1e4),
            "c": log(0.1, 1e3), "tau": float(rng.choice([0.0, log(1e-4, 10)])),
            "F_T": float(rng.uniform(-0.1, 1.1)), "dt": log(1e-4, 1e-1),
            "steps": int(rng.integers(1, 40)), "resolution": int(rng.integers(1, 14)),
            "rho_inf": float(rng.uniform(0, 1)), "T0": float(rng.uniform(-10, 10)),
            "power": log(1e-3, 1e3), "radius": float(rng.uniform(-0.02, 0.3)),
            "position": [float(rng.uniform(-0.1, 1.1)) for _ in range(2)]}


def random_run(params: dict, solver: str, tol: float = 1e-8) -> dict:
    """Run a random scene: closed energy balance within tol, or a one-line failure."""
    from cfcore.scene_file import scene_from_dict
    from verification.driver.run import run_scene

    try:
        scene = scene_from_dict(random_scene_dict(params))
        r = run_scene(scene, solver=solver)
    except FAILURES as exc:
        msg = str(exc)
        return {"ok": False, "message": msg, "one_line": "\n" not in msg and bool(msg)}
    m = r.scene.material
    # round-off scale: the total stored energy (a large T0 makes stored - stored_0 a small
    # difference of large numbers), not only the change
    scale = max(abs(r.energy["injected"]), abs(r.energy["stored"]),
                m.rho * m.c * float(np.sum(r.weights * np.abs(r.T[-1]))), 1e-300)
    err = abs(r.energy["stored"] - r.energy["injected"]) / scale
    return {"ok": True, "relative_error": err, "within": err < tol, "steps": r.steps,
            "unknowns": r.unknowns}


def explicit_runs(steps: int, factors=(0.98, 1.02)) -> list[dict]:
    """Explicit GS4-2 (central differences) on the MPS bar wave equation W T'' - k L T = 0."""
    from cfcore.march_second import SecondOrderSystem, critical_time_step, integrate_second

    scene = bump_scene("cattaneo", "bar", 1e-3, 1)
    d, system = _system(scene, "mps")
    ops = system.operators
    K = -scene.material.k * sp.csr_matrix(ops.laplacian)
    M = scene.material.rho * scene.material.c * scene.material.tau * sp.csr_matrix(ops.mass_T)
    n = M.shape[0]
    sec = SecondOrderSystem(M, K, lambda t: np.zeros(n))
    from cfcore.presets import get_preset

    scheme = get_preset("newmark").scheme.explicit()
    dt_c = critical_time_step(scheme, M, K)
    out = []
    for f in factors:
        row = {"factor": f, "dt_crit": dt_c, "dt": f * dt_c, "steps": steps}
        try:
            integrate_second(sec, scheme, f * dt_c, steps, d.initial_T, output_steps=[])
            row["refused"] = False
        except IntegratorError as exc:
            row |= {"refused": True, "message": str(exc)}
        try:
            with np.errstate(all="ignore"):
                tr = integrate_second(sec, scheme, f * dt_c, steps, d.initial_T, force=True,
                                      output_steps=[steps])
            row["amplitude"] = float(np.abs(tr.u[-1]).max() / np.abs(d.initial_T).max())
        except DivergenceError as exc:
            row |= {"amplitude": math.inf, "diverged": str(exc)}
        out.append(row)
    return out


def stress_summary(steps: int = 100_000, random_scenes: int = 20, seed: int = 7) -> dict:
    """Everything `python -m verification stability --stress` prints."""
    runs = [energy_run(m, g, s, r, steps) for m in MODELS for g in GEOMETRIES
            for s in SOLVERS for r in (1.0, 0.0)]
    rng = np.random.default_rng(seed)
    rand = [random_run(random_parameters(rng), s) | {"solver": s}
            for _ in range(random_scenes) for s in SOLVERS]
    bad = [r for r in runs if not r["finite"] or (r["rho_inf"] == 1.0 and r["max_energy_rise"]
                                                  > 1e-12) or (r["rho_inf"] == 0.0
                                                               and r["max_G_energy_rise"] > 1e-12)]
    bad += [r for r in rand if (r["ok"] and not r["within"]) or (not r["ok"]
                                                                  and not r["one_line"])]
    return {"energy_runs": runs, "random_scenes": rand, "explicit": explicit_runs(steps),
            "failures": bad}
