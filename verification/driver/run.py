"""One run: scene -> discretisation -> C/F system -> GS4 -> fields, errors, energy balance."""

from __future__ import annotations

import time as _time
from dataclasses import dataclass, field, replace

import numpy as np
from tqdm import tqdm

from cfcore.adaptive import break_times, integrate_adaptive
from cfcore.discretisation import Discretisation
from cfcore.march import Trajectory, integrate, solve_steady
from cfcore.newton import integrate_nonlinear
from cfcore.newton import solve_steady_nonlinear as steady_nonlinear
from cfcore.nonlinear import is_nonlinear
from cfcore.norms import errors as norm_errors
from cfcore.presets import first_order_scheme
from cfcore.scene import IntegratorChoice, Scene, SceneError
from cfcore.system import build_cf_system
from cfcore.variant import Variant, explicit_scheme
from fem_reference import discretise as fem_discretise
from mps import discretise as mps_discretise
from verification.driver.energy import energy_block, nominal_energy
from verification.driver.oscillation import OscillationMonitor, monitor_for
from verification.exact.references import reference_for, surface_flux_for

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
        formulation = scene.discretization.formulation
        kind = "dual" if formulation == "dual" else "primal"
        return fem_discretise(scene, element=element, formulation=kind)
    return mps_discretise(scene)


def _progress_callback(enabled: bool, steps: int, label: str):
    """A tqdm bar's step callback for runs of >= 200 steps, and the bar (None, None else)."""
    if not enabled or steps < 200:
        return None, None
    bar = tqdm(total=steps, desc=label, unit="step", mininterval=0.5, leave=False)
    return (lambda k, n: bar.update(1)), bar


@dataclass
class Marched:
    """What one mode hands back: output times, T at the output points, and the march."""

    times: np.ndarray
    T: np.ndarray
    states: np.ndarray | None = None  # None: the exact "solver" has no states
    traj: Trajectory | None = None
    monitor: OscillationMonitor | None = None
    probe_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    probes: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))


def march_exact(scene: Scene, d: Discretisation) -> Marched:
    """The `exact` solver: the analytic reference on the discretisation's points."""
    ref = reference_for(scene)
    if ref is None:
        raise SceneError(f"scene {scene.id} has no analytic reference; use --solver mps|fem")
    times = np.array(scene.time.output_times)
    T = np.array([ref(d.points, t) for t in times])
    return Marched(times, T, probe_times=np.zeros(1) if scene.time.steady else np.zeros(0))


def march_steady(d: Discretisation, system) -> Marched:
    """A steady scene: one solve of K u = F (`cfcore.march.solve_steady`), Newton for k(T)."""
    u = steady_nonlinear(system, d.initial_T) if is_nonlinear(system) \
        else solve_steady(system)  # issue 16: k(T) -> cfcore.newton
    T_dofs = system.temperature(u)
    return Marched(np.array([0.0]), (d.point_values @ T_dofs)[None, :], states=u[None, :],
                   probe_times=np.zeros(1), probes=(d.probe_matrix @ T_dofs)[None, :])


def march_transient(scene: Scene, d: Discretisation, system, scheme, start: str,
                    progress: bool, observe) -> Marched:
    """A transient scene: GS4-1 over its steps with the oscillation monitor watching."""
    tset = scene.time
    callback, bar = _progress_callback(progress, tset.steps, scene.id)
    monitor = monitor_for(scene, d, reference_for(scene), tset.steps)
    march = integrate_nonlinear if is_nonlinear(system) else integrate  # issue 16
    try:
        traj = march(system, scheme, tset.dt, tset.steps, d.initial_T,
                     output_steps=tset.output_steps(), probe_matrix=d.probe_matrix,
                     on_step=callback, start=start, observe=_chain(monitor, observe))
    finally:
        if bar is not None:
            bar.close()
    T = np.array([d.point_values @ system.temperature(u) for u in traj.states])
    return Marched(traj.times, T, states=traj.states, traj=traj, monitor=monitor,
                   probe_times=traj.probe_times, probes=traj.probes)


def march_adaptive(scene: Scene, d: Discretisation, system, scheme, start: str, rtol, atol,
                   observe) -> Marched:
    """A transient scene with --rtol/--atol: adaptive steps (`cfcore.adaptive`) from its dt,
    landing on its outputs and data breaks."""
    for name, x in (("rtol", rtol), ("atol", atol)):
        if x is not None and not (np.isfinite(x) and x >= 0.0):
            raise SceneError(f"--{name} must be a finite number >= 0, got {x}")
    if not ((rtol or 0.0) > 0.0 or (atol or 0.0) > 0.0):
        raise SceneError("adaptive steps need --rtol > 0 or --atol > 0")
    if is_nonlinear(system):  # cfcore.adaptive steps the linear M, K only (was a traceback)
        raise SceneError("adaptive steps (--rtol/--atol) are not available with T-dependent "
                         "properties or radiation (the nonlinear step); give a fixed dt")
    tset = scene.time
    traj = integrate_adaptive(
        system, scheme, tset.end, d.initial_T, rtol=float(rtol or 0.0), atol=float(atol or 0.0),
        dt0=tset.dt, output_times=tset.output_times, breaks=break_times(scene), start=start,
        probe_matrix=d.probe_matrix, observe=observe)
    T = np.array([d.point_values @ system.temperature(u) for u in traj.states])
    return Marched(traj.times, T, states=traj.states, traj=traj,
                   probe_times=traj.probe_times, probes=traj.probes)


def adaptive_block(traj) -> dict:
    """The result keys of an adaptive run (docs/output-contract.md#adaptive)."""
    return {"rtol": traj.rtol, "atol": traj.atol, "estimator": traj.estimator,
            "accepted": int(len(traj.dt_history)), "rejected": int(traj.rejected),
            "forced": int(traj.forced), "factorisations": int(traj.factorisations),
            "levels": [traj.dt_max * 2.0**-k for k in traj.levels],
            "dt_min": float(traj.dt_history.min()), "dt_max": float(traj.dt_history.max()),
            "dt_history": {"t": traj.step_times, "dt": traj.dt_history}}


def _chosen_variant(scene: Scene, solver: str, integrator) -> Variant:
    """The scene's variant (cfcore.variant; default: ours), checked against the run."""
    chosen = Variant.parse(scene.discretization.variant).for_scene(scene)
    chosen.check(scene, solver)
    if chosen.explicit and integrator is not None:
        raise SceneError(f"variant {chosen.name!r} runs the chapter-7 code's explicit GS4-2; "
                         f"drop --integrator {integrator}")
    return chosen


def run_scene(scene: Scene, solver: str = "mps", resolution=None, dt=None, integrator=None,
              formulation=None, element: str = "P1", progress: bool = False,
              start: str = "consistent", variant=None, observe=None,
              discretisation: Discretisation | None = None, rtol=None,
              atol=None) -> RunResult:
    """Run one scene with one solver; exact solver = the analytic reference on MPS points.

    observe(k, t, u): an extra per-step hook of `cfcore.march.integrate` (full state, a reused
    buffer); discretisation: one already made of this scene by `discretise` (not rebuilt);
    rtol/atol: adaptive steps (`cfcore.adaptive`) from the scene's dt instead of fixed dt.
    Each mode is one function: `march_exact`, `march_steady`, `march_adaptive`,
    `march_transient`.
    """
    if solver not in SOLVERS:
        raise SceneError(f"unknown solver {solver!r}; choose one of {', '.join(SOLVERS)}")
    adaptive = rtol is not None or atol is not None
    scene = configure(scene, resolution, dt, integrator, formulation, variant, adaptive)
    chosen = _chosen_variant(scene, solver, integrator)
    scheme = explicit_scheme() if chosen.explicit else first_order_scheme(scene.integrator)
    wall0 = _time.perf_counter()
    d = discretisation or discretise(scene, "mps" if solver == "exact" else solver, element)
    system = d.system or build_cf_system(d.operators, scene.material)
    if solver == "exact":
        m = march_exact(scene, d)
    elif scene.time.steady:
        m = march_steady(d, system)
    elif adaptive:
        m = march_adaptive(scene, d, system, scheme, "zero" if chosen.E4 else start, rtol,
                           atol, observe)
    else:
        m = march_transient(scene, d, system, scheme, "zero" if chosen.E4 else start,
                            progress, observe)
    q = None
    if m.states is not None and d.flux_at_points is not None:
        q = np.array([d.flux_at_points(system.total_flux(u)) for u in m.states])
    wall = _time.perf_counter() - wall0
    result = RunResult(
        scene=scene, solver=solver, resolution=scene.discretization.resolution,
        dt=scene.time.dt, integrator=scheme.name, formulation=d.info.get("formulation", ""),
        unknowns=int(len(d.points) if solver == "exact" else system.n),
        steps=0 if m.traj is None else m.traj.steps, wall_time=wall, times=m.times,
        points=d.points, weights=d.weights, T=m.T, q=q, probe_times=m.probe_times,
        probes=m.probes, power=np.zeros(0) if m.traj is None else m.traj.power,
        energy=_energy(scene, system, d, m.traj, m.states), mach=list(scene.mach_numbers()),
        cells=d.cells, info=dict(d.info),
        notes=list(scene.notes) + list(getattr(system, "notes", ()))
        + ([] if chosen.is_ours else [f"variant {chosen.name}: {', '.join(chosen.flags)}"]),
    )
    if adaptive and m.traj is not None:
        result.adaptive = adaptive_block(m.traj)
    if solver != "exact":
        _attach_errors(scene, d, m, result)
    return result


def _attach_errors(scene: Scene, d: Discretisation, m: Marched, result: RunResult) -> None:
    """Field errors at the output times, the monitor's step metrics and the wall flux."""
    ref = reference_for(scene)
    if ref is None:
        return
    result.errors = field_errors(ref, d.points, d.weights, m.times, m.T, scene.time.steady)
    if m.traj is not None and m.monitor is not None:
        result.errors |= m.monitor.metrics(ref)
    _surface_flux_errors(scene, result)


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
        key = "steady" if steady else f"t={float(t):.6g}"
        out[key] = norm_errors(T[k], exact, weights) | {
            "overshoot": float(max(0.0, T[k].max() - exact.max())),
            "undershoot": float(max(0.0, exact.min() - T[k].min())),
        }
    if out:
        last = out[list(out)[-1]]
        out.update({name: last[name] for name in ("relative_l2", "l1", "max")})
    return out
