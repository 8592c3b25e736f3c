"""One run: scene -> discretisation -> C/F system -> GS4 -> fields, errors, energy balance."""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import numpy as np

from cfcore.discretisation import Discretisation
from cfcore.march import Trajectory, integrate, solve_steady
from cfcore.newton import integrate_nonlinear
from cfcore.newton import solve_steady_nonlinear as steady_nonlinear
from cfcore.nonlinear import is_nonlinear
from cfcore.scene import IntegratorChoice, Scene, SceneError
from cfcore.system import build_cf_system
from cfcore.variant import Variant, explicit_scheme

SOLVERS = ("mps", "fem", "exact")
MAX_STEPS = 1e9  # a run's per-step records alone would not fit in memory beyond this


@dataclass
class RunResult:
    """Everything `verification.driver.results.write_run` writes.

    The files: docs/output-contract.md#result-json.
    """

    scene: Scene
    solver: str
    resolution: int
    dt: float
    integrator: str
    formulation: str
    unknowns: int
    steps: int
    wall_time: float
    times: np.ndarray
    points: np.ndarray
    weights: np.ndarray
    T: np.ndarray
    q: np.ndarray | None
    probe_times: np.ndarray
    probes: np.ndarray
    power: np.ndarray
    energy: dict
    errors: dict = field(default_factory=dict)
    mach: list = field(default_factory=list)
    cells: list = field(default_factory=list)
    info: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    adaptive: dict = field(default_factory=dict)  # --rtol/--atol runs (cfcore.adaptive)


def configure(scene: Scene, resolution=None, dt=None, integrator=None, formulation=None,
              variant=None, adaptive: bool = False) -> Scene:
    """Apply command-line overrides to a scene and re-check its time settings."""
    disc = scene.discretization
    if variant is not None:
        chosen = Variant.parse(variant)
        if chosen.raw and formulation not in (None, "collocated"):
            raise SceneError(f"variant {variant!r} is the thesis's collocated arrangement; "
                             f"drop --formulation {formulation}")
        disc = replace(disc, variant=chosen.name)
    if resolution is not None:
        if resolution < 2:
            raise SceneError(f"resolution must be >= 2, got {resolution}")
        disc = replace(disc, resolution=int(resolution))
    if formulation is not None:
        disc = replace(disc, formulation=formulation)
    time = scene.time if dt is None else replace(scene.time, dt=float(dt))
    if not time.steady and time.dt > time.end:
        raise SceneError(f"dt = {time.dt:g} exceeds the end time {time.end:g}")
    if not time.steady and time.end / time.dt > MAX_STEPS:
        raise SceneError(f"dt = {time.dt:g} makes {time.end / time.dt:.3g} steps to t = "
                         f"{time.end:g} (at most {MAX_STEPS:.0e}): choose a larger dt")
    if not time.steady and not adaptive:  # adaptive runs land on any output time
        time.output_steps()  # raises SceneError for outputs that are not multiples of dt
    choice = scene.integrator if integrator is None else IntegratorChoice(preset=integrator)
    return replace(scene, discretization=disc, time=time, integrator=choice)


def discretise(scene: Scene, solver: str, element: str = "P1") -> Discretisation:
    """The solver package's discretisation of the scene."""
    if solver == "fem":
        from fem_reference import discretise as fem_discretise

        formulation = scene.discretization.formulation
        kind = "dual" if formulation == "dual" else "primal"
        return fem_discretise(scene, element=element, formulation=kind)
    from mps import discretise as mps_discretise

    return mps_discretise(scene)


def _progress_callback(enabled: bool, steps: int, label: str):
    if not enabled or steps < 200:
        return None, None
    from tqdm import tqdm

    bar = tqdm(total=steps, desc=label, unit="step", mininterval=0.5, leave=False)
    return (lambda k, n: bar.update(1)), bar


def run_scene(scene: Scene, solver: str = "mps", resolution=None, dt=None, integrator=None,
              formulation=None, element: str = "P1", progress: bool = False,
              start: str = "consistent", variant=None, observe=None,
              discretisation: Discretisation | None = None, rtol=None,
              atol=None) -> RunResult:
    """Run one scene with one solver; exact solver = the analytic reference on MPS points.

    observe(k, t, u): an extra per-step hook of `cfcore.march.integrate` (full state, a reused
    buffer); discretisation: one already made of this scene by `discretise` (not rebuilt);
    rtol/atol: adaptive steps (`cfcore.adaptive`) from the scene's dt instead of fixed dt.
    """
    from cfcore.presets import first_order_scheme
    from verification.driver.oscillation import monitor_for
    from verification.exact.references import reference_for

    if solver not in SOLVERS:
        raise SceneError(f"unknown solver {solver!r}; choose one of {', '.join(SOLVERS)}")
    adaptive = rtol is not None or atol is not None
    scene = configure(scene, resolution, dt, integrator, formulation, variant, adaptive)
    chosen = Variant.parse(scene.discretization.variant).for_scene(scene)
    chosen.check(scene, solver)  # the thesis's way (cfcore.variant); default: ours
    if chosen.explicit and integrator is not None:
        raise SceneError(f"variant {chosen.name!r} runs the chapter-7 code's explicit GS4-2; "
                         f"drop --integrator {integrator}")
    scheme = explicit_scheme() if chosen.explicit else first_order_scheme(scene.integrator)
    start = "zero" if chosen.E4 else start
    wall0 = _time.perf_counter()
    d = discretisation or discretise(scene, "mps" if solver == "exact" else solver, element)
    system = d.system or build_cf_system(d.operators, scene.material)
    tset = scene.time
    if solver == "exact":
        ref = reference_for(scene)
        if ref is None:
            raise SceneError(f"scene {scene.id} has no analytic reference; use --solver mps|fem")
        times = np.array(tset.output_times)
        T = np.array([ref(d.points, t) for t in times])
        traj = monitor = None
    elif tset.steady:
        monitor = None
        u = steady_nonlinear(system, d.initial_T) if is_nonlinear(system) \
            else solve_steady(system)  # issue 16: k(T) -> cfcore.newton
        times, traj = np.array([0.0]), None
        T = (d.point_values @ system.temperature(u))[None, :]
        states = u[None, :]
        steady_probes = (d.probe_matrix @ system.temperature(u))[None, :]
    elif adaptive:  # --- adaptive hook: cfcore.adaptive instead of the fixed-dt march ---
        monitor = None
        traj = _adaptive_run(system, scheme, scene, d, start, rtol, atol, observe)
        times, states = traj.times, traj.states
        T = np.array([d.point_values @ system.temperature(u) for u in states])
    else:
        steps = tset.steps
        callback, bar = _progress_callback(progress, steps, scene.id)
        monitor = monitor_for(scene, d, reference_for(scene), steps)
        try:
            march = integrate_nonlinear if is_nonlinear(system) else integrate  # issue 16
            traj = march(system, scheme, tset.dt, steps, d.initial_T,
                             output_steps=tset.output_steps(), probe_matrix=d.probe_matrix,
                             on_step=callback, start=start, observe=_chain(monitor, observe))
        finally:
            if bar is not None:
                bar.close()
        times, states = traj.times, traj.states
        T = np.array([d.point_values @ system.temperature(u) for u in states])
    q = None
    if solver != "exact" and d.flux_at_points is not None:
        q = np.array([d.flux_at_points(system.total_flux(u)) for u in states])
    wall = _time.perf_counter() - wall0
    energy = _energy(scene, system, d, traj, states if solver != "exact" else None)
    result = RunResult(
        scene=scene, solver=solver, resolution=scene.discretization.resolution,
        dt=tset.dt, integrator=scheme.name, formulation=d.info.get("formulation", ""),
        unknowns=int(system.n if solver != "exact" else len(d.points)),
        steps=0 if traj is None else traj.steps, wall_time=wall, times=times,
        points=d.points, weights=d.weights, T=T, q=q,
        probe_times=(np.zeros(1) if tset.steady else np.zeros(0)) if traj is None
        else traj.probe_times,
        probes=(steady_probes if tset.steady and solver != "exact" else np.zeros((0, 0)))
        if traj is None else traj.probes,
        power=np.zeros(0) if traj is None else traj.power, energy=energy,
        mach=list(scene.mach_numbers()), cells=d.cells, info=dict(d.info),
        notes=list(scene.notes) + list(getattr(system, "notes", ()))
        + ([] if chosen.is_ours else [f"variant {chosen.name}: {', '.join(chosen.flags)}"]),
    )
    if adaptive and traj is not None:
        result.adaptive = adaptive_block(traj)
    if solver != "exact":
        ref = reference_for(scene)
        if ref is not None:
            result.errors = field_errors(ref, d.points, d.weights, times, T, tset.steady)
            if traj is not None and monitor is not None:
                result.errors |= monitor.metrics(ref)
            _surface_flux_errors(scene, result)
    return result


def _adaptive_run(system, scheme, scene: Scene, d: Discretisation, start, rtol, atol, observe):
    """The adaptive march of a scene: from its dt, landing on its outputs and data breaks."""
    from cfcore.adaptive import break_times, integrate_adaptive

    for name, x in (("rtol", rtol), ("atol", atol)):
        if x is not None and not (np.isfinite(x) and x >= 0.0):
            raise SceneError(f"--{name} must be a finite number >= 0, got {x}")
    if not ((rtol or 0.0) > 0.0 or (atol or 0.0) > 0.0):
        raise SceneError("adaptive steps need --rtol > 0 or --atol > 0")
    tset = scene.time
    return integrate_adaptive(
        system, scheme, tset.end, d.initial_T, rtol=float(rtol or 0.0), atol=float(atol or 0.0),
        dt0=tset.dt, output_times=tset.output_times, breaks=break_times(scene), start=start,
        probe_matrix=d.probe_matrix, observe=observe)


def adaptive_block(traj) -> dict:
    """The result keys of an adaptive run (docs/output-contract.md#adaptive)."""
    return {"rtol": traj.rtol, "atol": traj.atol, "estimator": traj.estimator,
            "accepted": int(len(traj.dt_history)), "rejected": int(traj.rejected),
            "forced": int(traj.forced), "factorisations": int(traj.factorisations),
            "levels": [traj.dt_max * 2.0**-k for k in traj.levels],
            "dt_min": float(traj.dt_history.min()), "dt_max": float(traj.dt_history.max()),
            "dt_history": {"t": traj.step_times, "dt": traj.dt_history}}


def _chain(*hooks):
    """One `observe` hook calling each given (not None) hook in turn; None if there is none."""
    hooks = tuple(h for h in hooks if h is not None)
    if len(hooks) <= 1:
        return hooks[0] if hooks else None

    def observe(k: int, t: float, u: np.ndarray) -> None:
        for h in hooks:
            h(k, t, u)

    return observe


def _surface_flux_errors(scene: Scene, r: RunResult) -> None:
    """Heat flux into the bar at x = 0 against the exact one at every output time (erf-bar:
    the thesis states 7979, 5642, 2523 W/m^2 at 0.0005, 0.001, 0.005 s)."""
    from verification.exact.references import surface_flux_for

    exact = surface_flux_for(scene)
    if exact is None or r.q is None:
        return
    wall = int(np.argmin(r.points[:, 0]))
    for k, t in enumerate(r.times):
        key = f"t={float(t):.6g}"
        if key in r.errors:
            q, q_ex = float(r.q[k][wall, 0]), exact(float(t))
            r.errors[key] |= {"surface_flux": q, "surface_flux_exact": q_ex,
                              "surface_flux_error": abs(q - q_ex) / abs(q_ex)}


def closed_energy_balance(scene: Scene) -> bool:
    """True when every side is insulated or carries a prescribed flux: then all heat that
    enters is in the discrete power P_n (sources + boundary fluxes)."""
    sides = scene.domain.sides or ("all",)
    # radiation: the nonlinear step's P_n carries the radiated power (cfcore.newton)
    return all(scene.boundary_on(s).kind in ("insulated", "flux", "radiation") for s in sides)


def _energy(scene: Scene, system, d: Discretisation, traj: Trajectory | None, states) -> dict:
    """stored, injected, nominal and their relative errors (`verification.driver.energy`)."""
    from verification.driver.energy import energy_block, nominal_energy

    if traj is None or states is None:
        return {}
    stored0 = system.stored_energy(np.concatenate([d.initial_T, np.zeros(system.n_q)]))
    stored = system.stored_energy(states[-1]) - stored0
    injected = float(traj.injected_energy[-1])
    t_end = float(traj.probe_times[-1]) if len(traj.probe_times) else scene.time.end
    nominal, how = nominal_energy(scene, t_end)
    mat = system.material
    T_end = system.temperature(states[-1])
    content = float(mat.rho * mat.c * np.sum(np.abs(system.operators.mass_T @ T_end)))
    out = energy_block(stored, injected, nominal, closed_energy_balance(scene), content)
    out["nominal_from"] = how
    wall = d.info.get("wall_power")
    if wall:  # collocated: the wall load the scheme applies differs from the prescribed one
        out["wall_power"] = dict(wall) | {
            "relative_deficit": (wall["applied"] - wall["prescribed"]) / wall["prescribed"]}
    return out


def field_errors(ref, points, weights, times, T, steady: bool = False) -> dict:
    """Weighted relative L2, L1 and max errors at every output time against a reference."""
    out: dict = {}
    for k, t in enumerate(times):
        if t <= 0.0 and not steady:
            continue
        exact = ref(points, float(t))
        e = T[k] - exact
        norm2 = np.sqrt(np.sum(weights * exact**2)) or 1.0
        key = "steady" if steady else f"t={float(t):.6g}"
        out[key] = {
            "relative_l2": float(np.sqrt(np.sum(weights * e**2)) / norm2),
            "l1": float(np.sum(weights * np.abs(e)) / np.sum(weights)),
            "max": float(np.max(np.abs(e))),
            "overshoot": float(max(0.0, T[k].max() - exact.max())),
            "undershoot": float(max(0.0, exact.min() - T[k].min())),
        }
    if out:
        last = out[list(out)[-1]]
        out.update({name: last[name] for name in ("relative_l2", "l1", "max")})
    return out
