"""Inner solvers by measurement: set-up and per-step cost of each candidate of `cfcore.solvers`.

Each candidate prepares the condensed effective matrix of the same pairwise scene and marches
it; the cost model's pick (`method="auto"`) is set against the measured cheapest for `STEPS`
steps, and the states of all candidates are compared (they agree to the AMG tolerance).
Times are process CPU times with BLAS on one thread (`bench_common.single_threaded`, as every
benchmark here), after each candidate has marched a small copy of the scene once: the first
lattice solve of a process loads its compiled kernels (~1 s), which charged 2 s of set-up
and 86 ms a step to the lattice on a 1e4 plate whose warm steps take 1.4 ms (measured).
`solve_per_step_s` is the inner solve alone as the march calls it (warm starts included).
The gate (`auto_regret_verdict`): on every case the pick's measured total is within `WITHIN`
of the cheapest, measured in the same run; the unit tests check the pick against a recorded
table instead (tests/verification/data/solver_costs.json), as timings belong here.
"""

from __future__ import annotations

import math
import time

import numpy as np

from cfcore.lattice_solve import lattice_form
from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.solvers import cholmod_available, dominance, effective_dimension, predicted_costs
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import single_threaded, table, warm_up
from verification.bench.step import _in_march_solve, _scene

STEPS = 100
WITHIN = 1.3  # the pick is good when its measured total is within this factor of the best


def candidates() -> tuple[str, ...]:
    """The inner solvers installed here."""
    base = ("superlu", "cholmod") if cholmod_available() else ("superlu",)
    return (*base, "amg", "cg", "lattice")  # lattice: SuperLU where S is not a lattice sum


def _march_candidate(system, scheme, dt, steps, initial, method):
    clear_cache()
    t0 = time.process_time()
    st = GS4Stepper(system, scheme, dt, solver=method, steps=STEPS)
    setup = time.process_time() - t0

    def march():
        return integrate(system, scheme, dt, steps, initial, output_steps=[steps], stepper=st)

    t1 = time.process_time()
    tr = march()
    per_step = (time.process_time() - t1) / steps
    solve = _in_march_solve(st, march, steps)
    its = getattr(st.solve.inner, "iterations", [])
    return st, tr.states[-1], {"setup_s": setup, "per_step_s": per_step,
                               "solve_per_step_s": solve, "total_100_s": setup + STEPS * per_step,
                               "used": st.solve.method,
                               "iterations_mean": float(np.mean(its)) if its else None}


def _warm(model: str, dim: int, skip: tuple) -> None:
    """Every candidate marches a small copy of the scene (its kernels loaded, module doc)."""
    scene = _scene(dim, model, 900 if dim == 2 else 216)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(scene.integrator)
    for method in candidates():
        if method not in skip:
            _march_candidate(system, scheme, scene.time.dt, 2, d.initial_T, method)


def measure(model: str, dim: int, n: float, steps: int = 10, skip: tuple = ()) -> dict:
    """Set-up and per-step cost of every candidate on one scene, and their agreement."""
    with single_threaded():
        _warm(model, dim, skip)
        return _measure(model, dim, n, steps, skip)


def _measure(model: str, dim: int, n: float, steps: int, skip: tuple) -> dict:
    scene = _scene(dim, model, n)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme, dt = first_order_scheme(scene.integrator), scene.time.dt
    out = {"model": model, "dim": dim, "unknowns": int(system.n), "candidates": {}}
    finals = {}
    for method in candidates():
        if method in skip:
            continue
        _, finals[method], out["candidates"][method] = _march_candidate(
            system, scheme, dt, steps, d.initial_T, method)
    clear_cache()
    st = _auto_stepper(system, scheme, dt)
    out["auto"] = st.solve.method
    S = st.solve.reduced
    out["reduced_unknowns"] = int(S.shape[0])
    out["dominance"] = dominance(S)
    out["predicted"] = predicted_costs(S.shape[0], effective_dimension(S), S.nnz / S.shape[0],
                                       STEPS, st.solve.symmetric, out["dominance"],
                                       lattice_form(S) is not None)
    totals = {k: c["total_100_s"] for k, c in out["candidates"].items()}
    out["best"] = min(totals, key=lambda k: totals[k])
    out["regret"] = regret(totals, st.solve.method)
    ref = next(finals[k] for k in ("superlu", "cholmod", "amg", "cg") if k in finals)
    scale = float(np.abs(ref).max()) or 1.0
    out["max_rel_difference"] = max(float(np.abs(f - ref).max()) / scale
                                    for f in finals.values())
    return out


def _auto_stepper(system, scheme, dt) -> GS4Stepper:
    return GS4Stepper(system, scheme, dt, steps=STEPS)  # method="auto": the cost model


def cost_model_pick(model: str, dim: int, n: float) -> tuple[str, int]:
    """The cost model's pick for `STEPS` steps of a case's scene, and its unknowns (close
    calls settled by the timed trial of `cfcore.solver_trial`)."""
    scene = _scene(dim, model, n)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    clear_cache()
    st = _auto_stepper(system, scheme=first_order_scheme(scene.integrator), dt=scene.time.dt)
    return st.solve.method, int(system.n)


def regret(totals: dict[str, float], pick: str) -> float:
    """The pick's measured total over the cheapest measured total (nan: pick not measured)."""
    best = min(totals.values())
    return totals[pick] / best if pick in totals else math.nan


def verdict(regrets) -> str:
    """The gate: "pass" when every case's regret is <= `WITHIN` (a nan regret fails)."""
    values = list(regrets)
    return "pass" if values and all(r <= WITHIN for r in values) else "fail"


def cases(quick: bool) -> list[tuple[str, int, float, tuple]]:
    """(model, dim, particles, skipped candidates) measured."""
    if quick:
        return [("fourier", 2, 1e4, ()), ("cattaneo", 2, 3e4, ()), ("fourier", 3, 2.7e4, ())]
    # 3D at 125k: both factorisations took > 130 s (measured), so only the iterative ones
    return [("fourier", 2, 1e4, ()), ("fourier", 2, 1e5, ()), ("fourier", 2, 1e6, ()),
            ("cattaneo", 2, 1e5, ()), ("fourier", 3, 2.7e4, ()),
            ("fourier", 3, 1.25e5, ("superlu", "cholmod")), ("cattaneo", 3, 2.7e4, ())]


def run(quick: bool) -> dict:
    """Every case's candidates, the cost model's pick and the table."""
    warm_up()
    rows = [measure(m, dim, n, skip=skip) for m, dim, n, skip in cases(quick)]
    lines = []
    for r in rows:
        for k, c in r["candidates"].items():
            name = k if c["used"] == k else f"{k} ({c['used']})"  # a fallback shows
            lines.append([r["model"], r["dim"], r["unknowns"], name, c["setup_s"], c["per_step_s"],
                          c["solve_per_step_s"], c["iterations_mean"], c["total_100_s"],
                          "<- auto" if k == r["auto"] else "",
                          "best" if k == r["best"] else ""])
    agree = sum(r["auto"] == r["best"] for r in rows)
    near = sum(r["regret"] <= WITHIN for r in rows)
    text = table(f"Inner solvers: CPU set-up and per-step cost, BLAS on one thread (auto = cost "
                 f"model's pick for {STEPS} steps)",
                 ["model", "dim", "unknowns", "solver", "set-up [s]", "step [s]", "solve [s]",
                  "iterations", f"{STEPS} steps [s]", "auto", "measured"], lines)
    worst = max(r["max_rel_difference"] for r in rows)
    worst_regret = max((r["regret"] for r in rows), default=math.nan)
    gate = verdict(r["regret"] for r in rows)
    text += (f"\ncost model picked the measured best in {agree}/{len(rows)} cases, within "
             f"{WITHIN}x of it in {near}/{len(rows)} (worst {worst_regret:.2f}x; gate <= "
             f"{WITHIN}: {gate}); largest difference between candidates' final states "
             f"{worst:.2g} (relative)")
    return {"rows": rows, "auto_is_best": agree, "auto_within": near, "cases": len(rows),
            "auto_regret_max": worst_regret, "auto_regret_gate": WITHIN,
            "auto_regret_verdict": gate, "max_rel_difference": worst, "text": text}
