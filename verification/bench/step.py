"""Step cost against its floor: per-step time / (one solve with the reused factor + one matvec).

The floor is what a linear GS4 step cannot avoid (docs/performance.md#cost-of-a-step): the
triangular solves of the factor the step uses (`inner.solve_permuted`: SuperLU, CHOLMOD or
the banded LU, without the condensation's flux-block products) and one product K u by the
fastest kernel at hand (the compiled CSR loop of `cfcore.step_kernels` when numba is
present, scipy's otherwise; scipy's dispatch alone was 3 us of a 4 us product at 401
unknowns). `ratio` divides by that; `solve_ratio` by the whole prepared (condensed) solve
`stepper.solve(r)` plus scipy's K u, the looser floor of earlier runs. An iterative inner
solve (AMG, CG) is timed inside the march, where its warm start is the previous increment
(its wrapped `solve_permuted` called from Python, one call a step, where the chunk loop
would otherwise run it compiled, `cfcore.cg_step`). Times are process CPU times, minimum of
repeats, step and floor (the solve inside the march too: as one sample against the step's
three, six runs of the 3D 2.5e5 Cattaneo row gave 1.09-1.39, its samples spreading
2.8-3.7 ms on the loaded cores) measured alternately, so other processes on shared cores
change both alike: `SAMPLES` rounds a repeat, each one sample of the march and one of each
floor part. `first_run_s` is the first march's CPU time on the new stepper, with what the
stepper builds on first use (a lattice step's passes, the flux edges): set-up that
`setup_s` (the stepper's construction) does not hold.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cfcore import step_loop
from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.step_kernels import FastCSR
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import box_variant, cpu_best, scene_variant, table

SCENES = {"fourier": "square-path-fourier", "cattaneo": "square-path-cattaneo"}
ONE_D = {"fourier": "erf-bar", "cattaneo": "carey-tsai"}
TARGET = 1.5
# rounds a repeat, each one sample of the march and of each floor part: with one march
# against three samples of each floor part taken one after another, two full benches on a
# quiet host read 202 and 310 us a step for the same 3D 8e3 row (a slow spell of memory
# bandwidth over one of three marches)
SAMPLES = 3


def resolution_for(n_particles: float) -> int:
    """Lattice resolution giving ~n particles on the square ((res + 1)^2)."""
    return max(int(round(math.sqrt(n_particles))) - 1, 4)


def _scene(dim: int, model: str, n_particles: float):
    if dim == 1:
        return scene_variant(ONE_D[model], resolution=int(n_particles), formulation="pairwise")
    if dim == 2:
        return scene_variant(SCENES[model], resolution=resolution_for(n_particles),
                             formulation="pairwise")
    return box_variant(SCENES[model], max(int(round(n_particles ** (1 / 3))) - 1, 4))


def step_cost(model: str, n_particles: float, steps: int = 20, dim: int = 2,
              repeat: int = 3) -> dict:
    """Per-step CPU time of a pairwise run and its floor, one scene and size."""
    scene = _scene(dim, model, n_particles)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(scene.integrator)
    clear_cache()
    t0 = time.perf_counter()
    stepper = GS4Stepper(system, scheme, scene.time.dt, steps=steps)
    setup = time.perf_counter() - t0

    def march():
        return integrate(system, scheme, scene.time.dt, steps, d.initial_T,
                         output_steps=[steps], probe_matrix=d.probe_matrix, stepper=stepper)

    t0 = time.process_time()
    tr = march()  # the first run also prepares what the stepper builds lazily (its passes)
    first_run = time.process_time() - t0
    in_march = _in_march_solve(stepper, march, steps)  # also compiles the timed path
    r = np.random.default_rng(0).standard_normal(len(stepper.f))
    u = tr.states[-1][stepper.f]
    inner = stepper.solve.inner
    b = r[: stepper.solve.reduced_n].copy()
    K_fast = FastCSR(stepper.K_ff)
    Ku = np.empty(len(u))
    per_step, t_solve, t_bare, t_matvec, t_fast = (math.inf,) * 5
    reps = 0
    for _ in range(repeat * SAMPLES):  # rounds of one sample each, so a busy spell hits all
        per_step = min(per_step, cpu_best(march, 1) / steps)
        if in_march is not None:  # the same rule as the step: minimum over the rounds
            in_march = min(in_march, _in_march_solve(stepper, march, steps) or math.inf)
        reps = reps or max(int(0.02 / per_step), 1)  # ~20 ms a floor sample

        def rep(fn, reps=reps):
            return cpu_best(lambda: [fn() for _ in range(reps)], 1) / reps

        t_solve = min(t_solve, rep(lambda: stepper.solve(r)))
        t_bare = min(t_bare, rep(lambda: inner.solve_permuted(b)))
        t_matvec = min(t_matvec, rep(lambda: stepper.K_ff @ u))
        t_fast = min(t_fast, rep(lambda: K_fast(u, out=Ku)))
    if stepper.solve.method in ("amg", "cg") and in_march is not None:
        # an iterative solve costs what its warm start leaves: the one inside the march
        t_solve, t_bare = in_march + max(t_solve - t_bare, 0.0), in_march
    floor = t_bare + min(t_fast, t_matvec)
    return {"model": model, "dim": dim, "scene": scene.id, "n_particles": int(system.n_T),
            "unknowns": int(system.n), "condensed": bool(stepper.solve.condensed),
            "solver": stepper.solve.method, "fused": stepper.fused(),
            "compiled_loop": step_loop.applies(stepper, False) and step_loop.compiled_solve(
                stepper), "chunked_loop": step_loop.applies(stepper, False), "setup_s": setup,
            "first_run_s": first_run,
            "per_step_s": per_step, "solve_s": t_solve, "bare_solve_s": t_bare,
            "matvec_s": t_matvec, "fast_matvec_s": t_fast, "floor_s": floor,
            "ratio": per_step / floor, "solve_ratio": per_step / (t_solve + t_matvec),
            "strict_ratio": per_step / floor}


def _in_march_solve(stepper, march, steps: int) -> float | None:
    """CPU time per step of the inner solve as the march calls it (warm starts included)."""
    if not stepper.fused():
        return None
    packed = stepper._packed
    inner, spent = packed.solve, [0.0]

    def timed(b):
        t0 = time.process_time()
        y = inner(b)
        spent[0] += time.process_time() - t0
        return y

    packed.solve = timed
    try:
        march()
    finally:
        packed.solve = inner
    return spent[0] / steps


def cases(quick: bool) -> list[tuple[int, float, int]]:
    """(dim, particles, steps) measured."""
    out = [(1, 400, 1000), (2, 1e4, 50), (2, 1e5, 10), (3, 8e3, 30)]
    if not quick:
        out += [(2, 1e6, 10), (3, 6.4e4, 30)]
    return out


def run(quick: bool) -> dict:
    """Every (model, dim, size) row and the worst ratio (`step_cost_ratio_max`)."""
    rows = []
    for model in SCENES:
        for dim, n, steps in cases(quick):
            t0 = time.perf_counter()
            rows.append(step_cost(model, n, steps=steps, dim=dim, repeat=2 if quick else 3))
            rows[-1]["bench_wall_s"] = time.perf_counter() - t0
    worst = max(r["ratio"] for r in rows)
    text = table(f"Step cost vs floor (pairwise; 1D bars, 2D square path, 3D box; CPU time; "
                 f"target ratio <= {TARGET})",
                 ["model", "dim", "N", "unknowns", "solver", "loop", "step [s]",
                  "solve [s]", "K u [s]", "ratio", "vs prepared solve"],
                 [[r["model"], r["dim"], r["n_particles"], r["unknowns"], r["solver"],
                   "compiled" if r["compiled_loop"] else ("chunked" if r["chunked_loop"] else
                                                          "fused" if r["fused"] else "numpy"),
                   r["per_step_s"], r["bare_solve_s"], min(r["fast_matvec_s"], r["matvec_s"]),
                   r["ratio"], r["solve_ratio"]] for r in rows])
    return {"rows": rows, "step_cost_ratio": worst, "step_cost_ratio_max": worst,
            "target": TARGET, "met": worst <= TARGET, "text": text}
