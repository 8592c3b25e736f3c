"""Adaptive against fixed dt: wall time to the same time-discretisation error.

Two scenes from square-pulsed (steel square, T = 0 edges, the eq. (156) source): `pulsed`,
the source on in three 1 s windows (0-1, 4-5, 8-9 s) to t = 20 s, and `steady`, the source
always on to t = 1500 s (ten decay times of the slowest mode, L^2 / (2 pi^2 alpha) = 149 s).
Error: max over the output times of max |T - T_ref| / max |T_ref|, T_ref from scipy's BDF
at rtol 1e-10 on the same semi-discrete system, restarted at every window edge (so only
the time error counts, and the reference is not GS4). Fixed dt: dt0 2^-j, j = 0, 1, ...;
adaptive (`cfcore.adaptive`): an rtol sweep. For each adaptive run the best fixed dt is the
largest reaching its error; the ratio of wall times (min of REPEAT runs each, the two runs
interleaved, factor caches cleared before every run, so factorisations count; CPU times
beside) is the result; the plain fixed-dt march
(no restart at the window edges) is reported beside it. PETSc TS adaptive BDF2 runs where
the system python imports petsc4py (`verification.bench.adaptive_petsc`; not in the project venv).
In quick mode the fixed ladder stops at the first level as accurate as every adaptive run
(no finer level can be the largest dt reaching an adaptive error, so no ratio changes; the
quick sweep ran 18 fixed marches for the 2 it compares).
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
from scipy.integrate import solve_ivp

from cfcore.adaptive import break_times, integrate_adaptive
from cfcore.linsolve import clear_cache
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import Scene
from cfcore.system import build_cf_system
from verification.bench.adaptive_petsc import petsc_adaptive, petsc_rows
from verification.bench.common import scene_variant, table
from verification.bench.ivp import _ode
from verification.driver.run import discretise

WINDOWS = ((0.0, 1.0), (50.0, 51.0), (100.0, 101.0))
REPEAT = 3
SCENES = {  # name: (end, outputs, adaptive dt0, largest fixed dt, fixed levels (quick, full),
    #               rtols (quick, full))
    "pulsed": (150.0, (1.0, 25.0, 51.0, 75.0, 101.0, 150.0), 0.05, 0.5, (6, 8),
               ((1e-4,), (1e-3, 1e-4, 1e-5, 1e-6))),
    # steady quick: 7 levels, dt 64 .. 1 (dt 2 reached 3.87e-5, the rtol 1e-4 run 3.48e-5)
    "steady": (1536.0, (128.0, 512.0, 1536.0), 0.5, 64.0, (7, 10),
               ((1e-4,), (1e-3, 1e-4, 1e-5, 1e-6))),
}


def pulsed_scene(name: str = "pulsed", model: str = "fourier", resolution: int = 20) -> Scene:
    """square-pulsed-<model> with three on/off windows (pulsed) or always on (steady)."""
    end, outs, dt0, _, _, _ = SCENES[name]
    sc = scene_variant(f"square-pulsed-{model}", resolution=resolution)
    src = sc.sources[0]
    srcs = tuple(replace(src, on=w) for w in WINDOWS) if name == "pulsed" else (
        replace(src, on=(0.0, 1e30)),)
    return replace(sc, id=f"{name}-square-{model}", sources=srcs,
                   time=replace(sc.time, end=end, dt=dt0, outputs=outs))


def _parts(scene: Scene):
    d = discretise(scene, "mps")
    system = d.system or build_cf_system(d.operators, scene.material)
    return d, system, first_order_scheme(scene.integrator)


def ode_reference(scene: Scene, system, u0: np.ndarray) -> np.ndarray:
    """T at the output times by solve_ivp BDF (rtol 1e-10), restarted at the data breaks;
    the load is read strictly inside each segment (a window edge belongs to neither side)."""
    rhs, J, f = _ode(system)
    outs = scene.time.output_times
    edges = sorted({0.0, *break_times(scene), *outs})
    u = np.asarray(u0, dtype=float)[f]
    full, states = np.array(u0, dtype=float), []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        lo, hi = a + 1e-12 * b, b - 1e-12 * b

        def seg(t, y, lo=lo, hi=hi):
            return rhs(min(max(t, lo), hi), y)

        sol = solve_ivp(seg, (a, b), u, method="BDF", jac=J, rtol=1e-10,
                        atol=1e-14 * max(1.0, float(np.abs(u).max(initial=0.0))))
        u = sol.y[:, -1]
        if b in outs:
            full[f] = u
            states.append(full[: system.n_T].copy())
    return np.array(states)


class _Window:
    """The system with its load read inside [lo, hi] (a window edge counts for the segment)."""

    def __init__(self, system, lo: float, hi: float):
        self._system, self._lo, self._hi = system, lo, hi

    def __getattr__(self, name):
        return getattr(self._system, name)

    def load(self, t: float) -> np.ndarray:
        """F(t) with t clamped into the segment."""
        return self._system.load(min(max(t, self._lo), self._hi))


def fixed_segmented(scene: Scene, system, scheme, dt: float, u0: np.ndarray) -> np.ndarray:
    """Fixed dt, restarted consistently at every break (the fair fixed-dt baseline: no
    step straddles a window edge); T at the output times."""
    outs = scene.time.output_times
    edges = sorted({0.0, *break_times(scene), *outs})
    u, states = np.array(u0, dtype=float), []
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        eps = 1e-12 * b
        tr = integrate(_Window(system, a + eps, b - eps), scheme, dt, round((b - a) / dt), u,
                       output_steps=[round((b - a) / dt)], t0=a)
        u = tr.states[-1]
        if b in outs:
            states.append(u[: system.n_T].copy())
    return np.array(states)


def _timed(fn, repeat: int = REPEAT):
    best, out = math.inf, None
    for _ in range(repeat):
        clear_cache()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return out, best


def _interleaved(fns) -> list[tuple[float, float]]:
    """(min wall, min CPU) of each function over REPEAT rounds, the functions alternating
    within a round (a load change on the shared machine hits all of them alike); factor
    caches cleared before every run, so factorisations count."""
    wall, cpu = [math.inf] * len(fns), [math.inf] * len(fns)
    for _ in range(REPEAT):
        for i, fn in enumerate(fns):
            clear_cache()
            t0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[i] = min(wall[i], time.perf_counter() - t0)
            cpu[i] = min(cpu[i], time.process_time() - c0)
    return list(zip(wall, cpu, strict=True))


def measure(name: str, quick: bool = True, rtols=None, estimator: str = "doubling") -> dict:
    """Errors of the adaptive rtol sweep and of the fixed-dt ladder (quick: down to the first
    level as accurate as every adaptive run); each adaptive run timed against the largest
    fixed dt reaching its error, interleaved (`_interleaved`)."""
    end, _, dt0, top, levels, sweep = SCENES[name]
    scene = pulsed_scene(name)
    d, system, scheme = _parts(scene)
    outs, n_T = scene.time.output_times, system.n_T
    ref = ode_reference(scene, system, d.initial_T)
    size = float(np.abs(ref).max())

    def err(states):
        return float(np.abs(np.asarray(states)[:, :n_T] - ref).max() / size)

    def fixed_run(dt):
        return fixed_segmented(scene, system, scheme, dt, d.initial_T)

    def adaptive_run(rtol):
        return integrate_adaptive(system, scheme, end, d.initial_T, rtol=rtol, dt0=dt0,
                                  output_times=outs, breaks=break_times(scene),
                                  estimator=estimator)

    first = [(rtol, adaptive_run(rtol)) for rtol in rtols or sweep[0 if quick else 1]]
    errors = [err(tr.states) for _, tr in first]
    floor = min(errors) if quick else -math.inf
    fixed, plain = [], []
    for j in range(levels[0 if quick else 1]):
        dt = top * 2.0**-j
        fixed.append({"dt": dt, "steps": round(end / dt), "error": err(fixed_run(dt))})
        if not quick and name == "pulsed":  # the plain march: steps straddle no edge, but
            # F_n at an edge is the closed window's value on both sides
            tr, wall = _timed(lambda dt=dt: integrate(
                system, scheme, dt, round(end / dt), d.initial_T,
                output_steps=[round(t / dt) for t in outs]))
            plain.append({"dt": dt, "error": err(tr.states), "wall_s": wall})
        if fixed[-1]["error"] <= floor:
            break
    runs = [_compare(rtol, tr, e, estimator, fixed, lambda rtol=rtol: adaptive_run(rtol),
                     fixed_run) for (rtol, tr), e in zip(first, errors, strict=True)]
    return {"scene": name, "unknowns": int(system.M.shape[0]), "fixed": fixed,
            "fixed_plain": plain, "adaptive": runs}


def _compare(rtol: float, tr, e: float, estimator: str, fixed: list[dict], adaptive,
             fixed_run) -> dict:
    """One adaptive run (trajectory tr, error e) against the largest fixed dt reaching its
    error, the two timed interleaved (`_interleaved`)."""
    ok = [f for f in fixed if f["error"] <= e]
    best = max(ok, key=lambda f: f["dt"]) if ok else None
    fns = [adaptive] + ([lambda dt=best["dt"]: fixed_run(dt)] if best else [])
    times = _interleaved(fns)
    (wall, cpu), (f_wall, f_cpu) = times[0], times[1] if best else (None, None)
    return {"rtol": rtol, "estimator": estimator, "error": e, "wall_s": wall,
            "cpu_s": cpu, "steps": len(tr.dt_history), "setup_s": tr.setup_time,
            "rejected": tr.rejected, "factorisations": tr.factorisations,
            "levels": list(tr.levels), "dt_min": float(tr.dt_history.min()),
            "dt_max": float(tr.dt_history.max()),
            "best_fixed_dt": None if best is None else best["dt"],
            "best_fixed_error": None if best is None else best["error"],
            "best_fixed_wall_s": f_wall, "best_fixed_cpu_s": f_cpu,
            "wall_ratio": None if best is None else wall / f_wall,
            "cpu_ratio": None if best is None else cpu / f_cpu}


OFF_GRID = (0.37, 13.3, 25.7, 50.55, 77.7, 100.61, 123.4)  # outputs on no ladder grid


def measure_outputs(rtols=(1e-4, 1e-5, 1e-6)) -> list[dict]:
    """Off-grid outputs on the pulsed scene: landed on (one-off factors) against GS4's
    dense output (cubic Hermite of u, v): max error over the outputs and wall time."""
    scene = pulsed_scene("pulsed")
    scene = replace(scene, time=replace(scene.time, outputs=OFF_GRID))
    d, system, scheme = _parts(scene)
    ref = ode_reference(scene, system, d.initial_T)
    size, n_T, rows = float(np.abs(ref).max()), system.n_T, []
    for rtol in rtols:
        for dense in (False, True):
            tr, wall = _timed(lambda rtol=rtol, dense=dense: integrate_adaptive(
                system, scheme, scene.time.end, d.initial_T, rtol=rtol, dt0=0.05,
                output_times=scene.time.output_times, breaks=break_times(scene),
                dense=dense))
            rows.append({"rtol": rtol, "dense": dense, "wall_s": wall,
                         "error": float(np.abs(tr.states[:, :n_T] - ref).max() / size),
                         "factorisations": tr.factorisations})
    return rows


def petsc_compare(res: dict, quick: bool) -> tuple[list[dict], str]:
    """PETSc TS adaptive BDF2 on the pulsed system (`verification.bench.adaptive_petsc`), each run
    against our fastest adaptive run reaching its error, the two timed alternately (min of
    REPEAT: PETSc's TSSolve time in its process, ours in this one); skipped without petsc4py."""
    if quick:
        return [], "skipped in --quick"
    scene = pulsed_scene("pulsed")
    d, system, scheme = _parts(scene)
    ref = ode_reference(scene, system, d.initial_T)
    size, dt0 = float(np.abs(ref).max()), SCENES["pulsed"][2]
    rows = petsc_rows(scene, system, d.initial_T, ref, size, (1e-3, 1e-4, 1e-5, 1e-6), dt0)
    if not rows:
        return [], "skipped: no system python with petsc4py (apt-get install python3-petsc4py)"
    ours = res["pulsed"]["adaptive"]
    for r in rows:
        ok = [a for a in ours if a["error"] <= r["error"]]
        best = min(ok, key=lambda a: a["wall_s"]) if ok else None
        r["ours_rtol"] = None if best is None else best["rtol"]
        r["ours_wall_s"] = r["ours_over_petsc"] = None
        if best is None:
            continue
        mine, theirs = math.inf, math.inf
        for _ in range(REPEAT):
            theirs = min(theirs, petsc_adaptive(scene, system, d.initial_T, r["rtol"], dt0,
                                                size)["wall_s"])
            clear_cache()
            t0 = time.perf_counter()
            integrate_adaptive(system, scheme, scene.time.end, d.initial_T, rtol=best["rtol"],
                               dt0=dt0, output_times=scene.time.output_times,
                               breaks=break_times(scene))
            mine = min(mine, time.perf_counter() - t0)
        r["wall_s"], r["ours_wall_s"], r["ours_over_petsc"] = theirs, mine, mine / theirs
    return rows, "TS BDF2, TSAdapt basic, LU, restarted at the window edges; min of 3 alternating"


def run(quick: bool = False) -> dict:
    """Both scenes; headline: the worst (largest) adaptive / best-fixed wall ratio."""
    res = {name: measure(name, quick) for name in SCENES}
    rows, ratios = [], []
    for name, r in res.items():
        for a in r["adaptive"]:
            ratios.append(a["wall_ratio"] if a["wall_ratio"] is not None else math.inf)
            rows.append([name, a["rtol"], a["error"], a["steps"], a["rejected"],
                         a["factorisations"], a["setup_s"], a["wall_s"], a["best_fixed_dt"],
                         a["best_fixed_wall_s"], a["wall_ratio"], a["cpu_ratio"]])
    text = table("adaptive vs fixed dt (same error, min of 3 interleaved runs)",
                 ["scene", "rtol", "error", "steps", "rejected", "factors", "set-up s",
                  "wall s", "fixed dt", "fixed wall s", "ratio", "CPU ratio"], rows)
    outputs = [] if quick else measure_outputs()
    if outputs:
        text += "\n" + table("off-grid outputs: landed (one-off factors) or dense output",
                              ["rtol", "dense", "error", "factors", "wall s"],
                              [[o["rtol"], o["dense"], o["error"], o["factorisations"],
                                o["wall_s"]] for o in outputs])
    petsc, how = petsc_compare(res, quick)
    text += f"\nPETSc TS ({how})"
    if petsc:
        text += "\n" + table("PETSc TS adaptive BDF2 against ours at the same error",
                              ["rtol", "error", "steps", "rejected", "wall s", "ours wall s",
                               "ours / petsc"],
                              [[r["rtol"], r["error"], r["steps"], r["rejected"], r["wall_s"],
                                r["ours_wall_s"], r["ours_over_petsc"]] for r in petsc])
    return {"scenes": res, "outputs": outputs, "petsc": petsc, "petsc_note": how,
            "wall_ratio_max": max(ratios), "text": text}
