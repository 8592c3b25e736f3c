"""Inner solvers by measurement: set-up and per-step cost of SuperLU, CHOLMOD and SA-AMG CG.

Each candidate of `cfcore.solvers` prepares the condensed effective matrix of the same
pairwise scene and marches it; the cost model's pick (`method="auto"`) is set against the
measured cheapest for `STEPS` steps, and the states of all candidates are compared (they
agree to the AMG tolerance).
"""

from __future__ import annotations

import math
import time

import numpy as np

from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.solvers import cholmod_available, dominance, effective_dimension, predicted_costs
from cfcore.system import build_cf_system
from verification.bench.common import table, warm_up
from verification.bench.step import _scene

STEPS = 100


def candidates() -> tuple[str, ...]:
    base = ("superlu", "cholmod") if cholmod_available() else ("superlu",)
    return (*base, "amg", "cg")


def measure(model: str, dim: int, n: float, steps: int = 10, skip: tuple = ()) -> dict:
    from mps import discretise

    scene = _scene(dim, model, n)
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme, dt = first_order_scheme(scene.integrator), scene.time.dt
    out = {"model": model, "dim": dim, "unknowns": int(system.n), "candidates": {}}
    finals = {}
    for method in candidates():
        if method in skip:
            continue
        clear_cache()
        t0 = time.perf_counter()
        st = GS4Stepper(system, scheme, dt, solver=method, steps=STEPS)
        setup = time.perf_counter() - t0
        t1 = time.perf_counter()
        tr = integrate(system, scheme, dt, steps, d.initial_T, output_steps=[steps], stepper=st)
        per_step = (time.perf_counter() - t1) / steps
        finals[method] = tr.states[-1]
        out["candidates"][method] = {"setup_s": setup, "per_step_s": per_step,
                                     "total_100_s": setup + STEPS * per_step,
                                     "used": st.solve.method}
    clear_cache()
    st = GS4Stepper(system, scheme, dt, steps=STEPS)
    out["auto"] = st.solve.method
    S = st.solve.reduced
    out["predicted"] = predicted_costs(S.shape[0], effective_dimension(S), S.nnz / S.shape[0],
                                       STEPS, st.solve.symmetric, dominance(S))
    best = min(out["candidates"], key=lambda k: out["candidates"][k]["total_100_s"])
    out["best"] = best
    ref = next(finals[k] for k in ("superlu", "cholmod", "amg", "cg") if k in finals)
    scale = float(np.abs(ref).max()) or 1.0
    out["max_rel_difference"] = max(float(np.abs(f - ref).max()) / scale
                                    for f in finals.values())
    return out


def cases(quick: bool) -> list[tuple[str, int, float, tuple]]:
    if quick:
        return [("fourier", 2, 1e4, ()), ("cattaneo", 2, 3e4, ()), ("fourier", 3, 2.7e4, ())]
    # 3D at 125k: both factorisations took > 130 s (measured), so only the iterative ones
    return [("fourier", 2, 1e4, ()), ("fourier", 2, 1e5, ()), ("fourier", 2, 1e6, ()),
            ("cattaneo", 2, 1e5, ()), ("fourier", 3, 2.7e4, ()),
            ("fourier", 3, 1.25e5, ("superlu", "cholmod")), ("cattaneo", 3, 2.7e4, ())]


def run(quick: bool) -> dict:
    warm_up()
    rows = [measure(m, dim, n, skip=skip) for m, dim, n, skip in cases(quick)]
    lines = []
    for r in rows:
        for k, c in r["candidates"].items():
            lines.append([r["model"], r["dim"], r["unknowns"], k, c["setup_s"], c["per_step_s"],
                          c["total_100_s"], "<- auto" if k == r["auto"] else "",
                          "best" if k == r["best"] else ""])
    agree = sum(r["auto"] == r["best"] for r in rows)
    text = table(f"Inner solvers: set-up and per-step cost (auto = cost model's pick for "
                 f"{STEPS} steps)",
                 ["model", "dim", "unknowns", "solver", "set-up [s]", "step [s]",
                  f"{STEPS} steps [s]", "auto", "measured"], lines)
    worst = max(r["max_rel_difference"] for r in rows)
    text += (f"\ncost model picked the measured best in {agree}/{len(rows)} cases; largest "
             f"difference between candidates' final states {worst:.2g} (relative)")
    regret = [r["candidates"][r["auto"]]["total_100_s"] / r["candidates"][r["best"]][
        "total_100_s"] for r in rows if r["auto"] in r["candidates"]]
    return {"rows": rows, "auto_is_best": agree, "cases": len(rows),
            "auto_regret_max": max(regret, default=math.nan),
            "max_rel_difference": worst, "text": text}
