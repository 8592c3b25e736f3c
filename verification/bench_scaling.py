"""Scaling of setup and per-step time with N (2D Fourier, compact pairwise Laplacian).

t_step ~ N^p is fitted by least squares on log-log; direct (SuperLU, MMD_AT_PLUS_A) and
SA-AMG preconditioned CG solves are both timed at every size, and the fill-reducing order
is measured (MMD_AT_PLUS_A vs COLAMD factor time). Peak RSS from resource.getrusage.
"""

from __future__ import annotations

import resource
import time

import numpy as np

from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.solvers import AMGSolve, DirectSolve
from cfcore.system import build_cf_system
from verification.bench_common import best_time, fit_exponent, scene_variant, table
from verification.bench_step import resolution_for


def peak_rss_gb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6  # kB on Linux


def size_point(n_particles: float, steps: int, orderings: bool) -> dict:
    from mps import discretise

    scene = scene_variant("square-path-fourier", resolution=resolution_for(n_particles),
                          formulation="pairwise")
    clear_cache()
    t0 = time.perf_counter()
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(scene.integrator)
    stepper = GS4Stepper(system, scheme, scene.time.dt, solver="superlu")
    setup = time.perf_counter() - t0
    tr = integrate(system, scheme, scene.time.dt, steps, d.initial_T, output_steps=[steps],
                   stepper=stepper)
    total = time.perf_counter() - t0
    per_step = (tr.wall_time - tr.setup_time) / steps
    A = (scheme.L6W1 * system.M + scheme.L5W2 * scene.time.dt * system.K).tocsr()
    r = np.random.default_rng(0).standard_normal(A.shape[0])
    out = {"n": int(system.n), "setup_s": setup, "per_step_s": per_step, "steps": steps,
           "total_s": total, "direct_solve_s": best_time(lambda: stepper.solve(r), 3),
           "factor_nnz": stepper.solve.factor_nnz}
    t1 = time.perf_counter()
    amg = AMGSolve(A)
    out["amg_setup_s"] = time.perf_counter() - t1
    amg(r)  # first solve from x0 = 0; then warm-started as in a march
    out["amg_solve_s"] = best_time(lambda: amg(r * 1.001), 2)
    out["amg_iterations"] = amg.iterations[0]
    if orderings:
        for spec in ("MMD_AT_PLUS_A", "COLAMD"):
            t1 = time.perf_counter()
            DirectSolve(A, spec)
            out[f"factor_{spec}_s"] = time.perf_counter() - t1
    out["peak_rss_gb"] = peak_rss_gb()
    return out


def run(quick: bool) -> dict:
    sizes = (1e4, 3e4, 1e5) if quick else (1e4, 3e4, 1e5, 3e5, 1e6)
    rows = [size_point(n, 100 if n >= 1e6 else 20, orderings=n == 1e5) for n in sizes]
    n = np.array([r["n"] for r in rows])
    p_step = fit_exponent(n, [r["per_step_s"] for r in rows])
    p_setup = fit_exponent(n, [r["setup_s"] for r in rows])
    big = rows[-1] if rows[-1]["n"] >= 9e5 else None
    text = table("Scaling, 2D Fourier pairwise (target per-step exponent <= 1.15; 1e6 x 100 "
                 "steps < 60 s, < 4 GB)",
                 ["N", "setup [s]", "step [s]", "direct solve [s]", "AMG solve [s]",
                  "AMG its", "total [s]", "peak RSS [GB]"],
                 [[r["n"], r["setup_s"], r["per_step_s"], r["direct_solve_s"],
                   r["amg_solve_s"], r["amg_iterations"], r["total_s"], r["peak_rss_gb"]]
                  for r in rows])
    text += f"\nfitted exponents: per step {p_step:.3f}, setup {p_setup:.3f}"
    order = next(r for r in rows if "factor_COLAMD_s" in r)
    text += (f"\nordering at N = {order['n']}: MMD_AT_PLUS_A {order['factor_MMD_AT_PLUS_A_s']:.3g}"
             f" s, COLAMD {order['factor_COLAMD_s']:.3g} s")
    return {"rows": rows, "step_growth_exponent": p_step, "setup_growth_exponent": p_setup,
            "million_run": big, "text": text}
