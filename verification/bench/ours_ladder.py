"""Ours on the time-to-error problems: a small ladder of solver, formulation, preset and dt.

Every rung is one (solver, formulation/element, resolution, preset, steps). Its wall time is
the set-up (mesh or particles, operators: `discretise`, min over the repeats, done once per
resolution) plus the system build, the factorisation and the stepping (`integrate`, min over
the repeats, the factor cache cleared every time; repeats as every side's:
`verification.bench.peers_petsc.again`), with
the CPU time of the same parts beside it (`cpu_s`). The error is `field_error` of the
output field against the exact solution at the run's own points with its own weights.
"""

from __future__ import annotations

import time

import numpy as np

from cfcore.linsolve import clear_cache
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import IntegratorChoice
from cfcore.system import build_cf_system
from fem_reference import discretise as fem_discretise
from mps import discretise as mps_discretise
from verification.bench.peers_petsc import again
from verification.bench.peers_problems import Problem, exact_at, field_error, with_resolution

# solvers ours tries, per dimension: (solver, formulation or element, largest resolution)
# collocated capped in 2D/3D: its discretise took 2.9 s at 100^2 (pairwise 31 ms)
CANDIDATES = {
    1: (("mps", "pairwise", None), ("mps", "collocated", None), ("fem", "P1", None)),
    2: (("mps", "pairwise", None), ("mps", "collocated", 100), ("fem", "P1", 150)),
    3: (("mps", "pairwise", None), ("mps", "collocated", 20), ("fem", "P1", 40)),
}
# quick: pairwise and P1 FEM; FEM capped in 2D/3D only (in 1D it is the fastest to carey-tsai's
# targets: L1 1.05e-2 at 200 nodes and 250 steps, where pairwise needs 1600 nodes and 2000
# steps for 8.95e-3; the cap had left carey-tsai to pairwise in the quick bench)
QUICK_CANDIDATES = {1: (("mps", "pairwise", None), ("fem", "P1", None)),
                    2: (("mps", "pairwise", None), ("fem", "P1", 100)),
                    3: (("mps", "pairwise", None), ("fem", "P1", 100))}
PRESETS = {"fourier": ("gear", "crank-nicolson"), "cattaneo": ("gear", "generalized-alpha(0.5)")}


def candidates(dim: int, quick: bool) -> tuple:
    """(solver, formulation or element, largest resolution) ours tries in `dim` dimensions."""
    return (QUICK_CANDIDATES if quick else CANDIDATES)[dim]


def _discretise(scene, solver: str, form: str):
    """The run's discretisation by the solver package named `solver`."""
    if solver == "mps":
        return mps_discretise(scene, formulation=form)
    return fem_discretise(scene, element=form)


def _timed_setup(scene, solver, form, repeat):
    """(discretisation, min wall, min CPU time) of the discretisations (`again`)."""
    best, cpu, d = np.inf, np.inf, None
    k, total = 0, 0.0
    while k == 0 or again(k, total, best, repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        d = _discretise(scene, solver, form)
        wall = time.perf_counter() - t0
        best, total, k = min(best, wall), total + wall, k + 1
        cpu = min(cpu, time.process_time() - c0)
    return d, best, cpu


def _timed_march(scene, d, preset, steps, repeat):
    """(final field at the points, min wall, min CPU time) of system build + march."""
    best, cpu, tr, system = np.inf, np.inf, None, None
    scheme = first_order_scheme(IntegratorChoice(preset))
    end = scene.time.end
    k, total = 0, 0.0
    while k == 0 or again(k, total, best, repeat):
        clear_cache()  # the factorisation counts every time
        t0, c0 = time.perf_counter(), time.process_time()
        system = d.system if d.system is not None else build_cf_system(d.operators,
                                                                       scene.material)
        tr = integrate(system, scheme, end / steps, steps, d.initial_T, output_steps=[steps])
        wall = time.perf_counter() - t0
        best, total, k = min(best, wall), total + wall, k + 1
        cpu = min(cpu, time.process_time() - c0)
    return d.point_values @ tr.states[-1][: system.n_T], best, cpu


def ours_runs(problem: Problem, quick: bool, repeat: int) -> list[dict]:
    """Every rung of ours' ladder on the problem: wall time, set-up share and exact error."""
    dim = problem.scene.dim
    cands = candidates(dim, quick)
    presets = PRESETS[problem.scene.material.model][: 1 if quick else 2]
    ladder = problem.quick if quick else problem.ladder
    runs = []
    for res in sorted({n for n, _ in ladder}):
        scene = with_resolution(problem, res)
        for solver, form, cap in cands:
            if cap is not None and res > cap:
                continue
            d, t_setup, c_setup = _timed_setup(scene, solver, form, repeat)
            exact = exact_at(problem, d.points, scene.time.end)
            for preset in presets:
                for steps in sorted(s for n, s in ladder if n == res):
                    T, t_march, c_march = _timed_march(scene, d, preset, steps, repeat)
                    runs.append({"peer": "ours", "config": f"{solver} {form} {preset}",
                                 "n": res, "steps": steps, "setup_s": t_setup,
                                 "wall_s": t_setup + t_march, "cpu_s": c_setup + c_march,
                                 "error": field_error(T, exact, d.weights, problem.norm)})
    return runs
