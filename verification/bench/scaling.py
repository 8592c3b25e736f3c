"""Scaling of set-up and per-step time with N: 2D and 3D Fourier, compact pairwise Laplacian.

t_step ~ N^p is fitted by least squares on log-log over the 2D sizes (1e4 .. 1e6 in the full
run); every point runs in its own interpreter, one at a time, with the solver the cost model
picks, so its peak RSS is its own: VmHWM of that process, read after its last step (the
high-water mark of its address space, which starts afresh at exec). The 1e6 runs (2D
square, 3D 100^3 box, 100 steps) give scale_2d_1e6_s and scale_3d_1e6_s: wall time from
scene to last step (discretise included); each phase is also timed in CPU time.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import time

import numpy as np

from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import fit_exponent, table
from verification.bench.step import _scene

WARM_STEPS = 10
# a warm sample is a pair of marches (WARM_STEPS, twice that), alternating: at least
# WARM_PAIRS_MIN pairs and WARM_CPU_S of CPU in them, at most WARM_PAIRS_MAX. With a fixed 5
# pairs two quiet full benches read the same 1e6 step at 20.4 and 25.2 ms (the step-cost
# part measured it at 20.3 and 20.0 in those runs; three later processes 18.9-20.0 ms)
WARM_PAIRS_MIN = 9
WARM_PAIRS_MAX = 60
WARM_CPU_S = 1.0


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
    """Scene to last step of one 2D square / 3D box Fourier run, timed by phase: wall time
    (`*_s`) and this process's CPU time (`*_cpu_s`, what the shared cores gave it).

    total: scene to last step; per_step: from two warm marches (WARM_STEPS, twice that),
    each the minimum over the warm pairs (WARM_PAIRS_MIN .. WARM_PAIRS_MAX, WARM_CPU_S)."""

    clear_cache()
    wall, cpu = [time.perf_counter()], [time.process_time()]

    def mark():
        wall.append(time.perf_counter())
        cpu.append(time.process_time())

    scene = _scene(dim, "fourier", n_particles)
    d = discretise(scene)
    mark()
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(scene.integrator)
    mark()
    stepper = GS4Stepper(system, scheme, scene.time.dt, solver=solver, steps=steps)
    mark()
    integrate(system, scheme, scene.time.dt, steps, d.initial_T, output_steps=[steps],
              stepper=stepper)
    mark()
    # the steady cost of a step: two more marches on the warm stepper, of k and 2k steps,
    # per step = their difference / k. The cold march carries ~1 s of compiled-kernel
    # loading and each march its start-up (consistent rate, loads at t0), which 20 steps of
    # a small run do not amortise: per-step exponents 0.63 and 0.66 from those (measured)
    # a pair is one sample: min over the pairs, short and long alternating, as the step-cost
    # part takes its minima (one pair gave the 1e4 point 0.088-0.279 ms a step and once
    # 4.1 ms at 1e6, below the solve alone, on shared cores: measured)
    warm = WARM_STEPS
    best = {k: [np.inf, np.inf] for k in (warm, 2 * warm)}
    pairs, spent = 0, 0.0
    while pairs < WARM_PAIRS_MAX and (pairs < WARM_PAIRS_MIN or spent < WARM_CPU_S):
        for k in (warm, 2 * warm):
            t0, c0 = time.perf_counter(), time.process_time()
            integrate(system, scheme, scene.time.dt, k, d.initial_T, output_steps=[k],
                      stepper=stepper)
            cpu_k = time.process_time() - c0
            best[k] = [min(best[k][0], time.perf_counter() - t0), min(best[k][1], cpu_k)]
            spent += cpu_k
        pairs += 1
    for k in (warm, 2 * warm):  # the series as one march of each length
        wall.append(wall[-1] + best[k][0])
        cpu.append(cpu[-1] + best[k][1])
    its = getattr(stepper.solve.inner, "iterations", [])
    out = {"dim": dim, "n": int(system.n), "steps": steps, "solver": stepper.solve.method,
           "factor_nnz": int(stepper.solve.factor_nnz),
           "iterations_mean": float(np.mean(its)) if its else None,
           "warm_pairs": pairs, "peak_rss_gb": peak_rss_gb()}
    for key, series in (("s", wall), ("cpu_s", cpu)):
        dis, build, factor, march, short, long = np.diff(series)
        out.update({f"discretise_{key}": dis, f"build_{key}": build, f"factor_{key}": factor,
                    f"setup_{key}": dis + build + factor, f"march_{key}": march,
                    f"per_step_{key}": (long - short) / warm,
                    f"total_{key}": series[4] - series[0]})
    return out


def point_in_subprocess(dim: int, n: float, steps: int, timeout: float = 1800.0) -> dict:
    """`size_point` in a fresh interpreter: its peak RSS is its own (VmHWM after exec)."""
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


def _table(rows: list[dict]) -> str:
    return table("Scaling, Fourier pairwise, one process per point (targets: 2D 1e6 x 100 steps "
                 "< 30 s, < 3 GB; 3D 100^3 x 100 < 180 s, < 8 GB; 2D per-step exponent <= 1.1)",
                 ["dim", "N", "solver", "discretise [s]", "factor [s]", "step [s]",
                  "step CPU [s]", "steps", "total [s]", "total CPU [s]", "peak RSS [GB]"],
                 [[r["dim"], r["n"], r.get("solver", r.get("failed")), r.get("discretise_s"),
                   r.get("factor_s"), r.get("per_step_s"), r.get("per_step_cpu_s"), r["steps"],
                   r.get("total_s"), r.get("total_cpu_s"), r.get("peak_rss_gb")]
                  for r in rows])


def run(quick: bool) -> dict:
    """The 2D sizes and one 3D box, one process at a time; the fitted exponents and keys.

    The per-step exponent is fitted to CPU times (the process is single-threaded; on the
    shared cores its wall time also counts other processes' turns), the wall-time fit beside
    it; scale_*_1e6_s are wall times as the targets state them, with their CPU times."""
    sizes = (1e4, 3e4, 1e5) if quick else (1e4, 3e4, 1e5, 3e5, 1e6)
    rows = [point_in_subprocess(2, n, 100 if n >= 1e6 else 20) for n in sizes]
    rows.append(point_in_subprocess(3, 2.7e4 if quick else 1e6, 20 if quick else 100))
    ok = [r for r in rows if "failed" not in r]
    ok2 = [r for r in ok if r["dim"] == 2]
    n2 = [r["n"] for r in ok2]
    fits = {key: fit_exponent(n2, [r[col] for r in ok2]) for key, col in (
        ("step_growth_exponent", "per_step_cpu_s"), ("step_growth_exponent_wall", "per_step_s"),
        ("setup_growth_exponent", "setup_s"))}
    big2 = next((r for r in ok2 if r["n"] >= 9e5), None)
    big3 = next((r for r in ok if r["dim"] == 3 and r["n"] >= 9e5), None)
    text = _table(rows) + ("\nfitted 2D exponents: per step {step_growth_exponent:.3f} (CPU), "
                           "{step_growth_exponent_wall:.3f} (wall), set-up "
                           "{setup_growth_exponent:.3f}").format(**fits)
    out = {"rows": rows, **fits, "million_run": big2,
           "peak_rss_gb": max((r["peak_rss_gb"] for r in ok), default=None), "text": text}
    for key, big in (("2d", big2), ("3d", big3)):
        out[f"scale_{key}_1e6_s"] = big["total_s"] if big else None
        out[f"scale_{key}_1e6_cpu_s"] = big["total_cpu_s"] if big else None
    return out
