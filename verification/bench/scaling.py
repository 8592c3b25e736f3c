"""Scaling of set-up and per-step time with N: 2D and 3D Fourier, compact pairwise Laplacian.

t_step ~ N^p is fitted by least squares on log-log over the 2D sizes (1e4 .. 1e6 in the full
run); every point runs in its own process, so its peak RSS (getrusage) is its own, with the
solver the cost model picks. The 1e6 runs (2D square, 3D 100^3 box, 100 steps) give
scale_2d_1e6_s and scale_3d_1e6_s: wall time from scene to last step (discretise included).
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

from verification.bench.common import fit_exponent, table


def peak_rss_gb() -> float:
    """This process's peak resident set (VmHWM). getrusage's ru_maxrss is not used: Linux
    carries the forking parent's high-water mark into it across exec (every subprocess of
    the first full run reported the bench process's 4.88 GB)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return float(line.split()[1]) / 1e6  # kB
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6


def size_point(dim: int, n_particles: float, steps: int, solver: str = "auto") -> dict:
    """Scene to last step of one 2D square / 3D box Fourier run, timed by phase."""
    from cfcore.linsolve import clear_cache
    from cfcore.march import GS4Stepper, integrate
    from cfcore.presets import first_order_scheme
    from cfcore.system import build_cf_system
    from mps import discretise
    from verification.bench.step import _scene

    clear_cache()
    t0 = time.perf_counter()
    scene = _scene(dim, "fourier", n_particles)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(scene.integrator)
    t1 = time.perf_counter()
    c1 = time.process_time()
    stepper = GS4Stepper(system, scheme, scene.time.dt, solver=solver, steps=steps)
    t2 = time.perf_counter()
    integrate(system, scheme, scene.time.dt, steps, d.initial_T, output_steps=[steps],
              stepper=stepper)
    t3 = time.perf_counter()
    cpu = time.process_time() - c1
    its = getattr(stepper.solve.inner, "iterations", [])
    return {"dim": dim, "n": int(system.n), "steps": steps, "solver": stepper.solve.method,
            "discretise_s": t1 - t0, "factor_s": t2 - t1, "setup_s": t2 - t0,
            "per_step_s": (t3 - t2) / steps, "total_s": t3 - t0, "solve_cpu_s": cpu,
            "factor_nnz": int(stepper.solve.factor_nnz),
            "iterations_mean": float(np.mean(its)) if its else None,
            "peak_rss_gb": peak_rss_gb()}


def point_in_subprocess(dim: int, n: float, steps: int, timeout: float = 1800.0) -> dict:
    code = ("import json, sys; from verification.bench.scaling import size_point; "
            f"print(json.dumps(size_point({dim}, {n!r}, {steps})))")
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    try:
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             timeout=timeout, env=env, check=True)
    except (subprocess.CalledProcessError, subprocess.TimeoutExpired) as exc:
        tail = (getattr(exc, "stderr", "") or "").strip().splitlines()[-1:]
        return {"dim": dim, "n": int(n), "steps": steps, "failed": f"{type(exc).__name__} "
                f"{tail[0] if tail else ''}"}
    return json.loads(out.stdout.strip().splitlines()[-1])


def run(quick: bool) -> dict:
    sizes = (1e4, 3e4, 1e5) if quick else (1e4, 3e4, 1e5, 3e5, 1e6)
    rows = [point_in_subprocess(2, n, 100 if n >= 1e6 else 20) for n in sizes]
    rows.append(point_in_subprocess(3, 2.7e4 if quick else 1e6, 20 if quick else 100))
    ok2 = [r for r in rows if r["dim"] == 2 and "failed" not in r]
    p_step = fit_exponent([r["n"] for r in ok2], [r["per_step_s"] for r in ok2])
    p_setup = fit_exponent([r["n"] for r in ok2], [r["setup_s"] for r in ok2])
    big2 = next((r for r in ok2 if r["n"] >= 9e5), None)
    big3 = next((r for r in rows if r["dim"] == 3 and r["n"] >= 9e5 and "failed" not in r),
                None)
    text = table("Scaling, Fourier pairwise, one process per point (targets: 2D 1e6 x 100 steps "
                 "< 30 s, < 3 GB; 3D 100^3 x 100 < 180 s, < 8 GB; 2D per-step exponent <= 1.1)",
                 ["dim", "N", "solver", "discretise [s]", "factor [s]", "step [s]",
                  "steps", "total [s]", "peak RSS [GB]"],
                 [[r["dim"], r["n"], r.get("solver", r.get("failed")), r.get("discretise_s"),
                   r.get("factor_s"), r.get("per_step_s"), r["steps"], r.get("total_s"),
                   r.get("peak_rss_gb")] for r in rows])
    text += f"\nfitted 2D exponents: per step {p_step:.3f}, set-up {p_setup:.3f}"
    ok = [r for r in rows if "failed" not in r]
    return {"rows": rows, "step_growth_exponent": p_step, "setup_growth_exponent": p_setup,
            "million_run": big2, "scale_2d_1e6_s": big2["total_s"] if big2 else None,
            "scale_3d_1e6_s": big3["total_s"] if big3 else None,
            "peak_rss_gb": max((r["peak_rss_gb"] for r in ok), default=None), "text": text}
