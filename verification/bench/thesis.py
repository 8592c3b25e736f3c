"""The thesis's stepping reimplemented (Henry 2018, ch. 5) against ours on the same scene.

Thesis: a two-row "quasi-1D" strip of 2(N+1) particles, all five fields u = [T, qF, qC]
(5 x 2(N+1) unknowns) in DENSE matrices, GS4-1 written as a residual in dv,

    r(dv) = M (v_n + L6W1 dv) + K (u_n + L4W1 dt v_n + L5W2 dt dv) - (1-W1) F_n - W1 F_{n+1},

with the Jacobian J = L6W1 M + L5W2 dt K rebuilt and Newton iterated (three dense solves a
step, docs/performance.md#measured: 57 solves for 19 steps) every step, from v0 = 0 (erratum E4),
and round(end/dt) - 1 steps (erratum E9). Ours: the 1D scene, sparse, qF eliminated, condensed,
factorised once, consistent start, in the formulation (pairwise or collocated) that is fastest
among those at least as accurate as the thesis run, timed as the fastest of three runs (the
thesis run takes seconds to minutes, ours milliseconds). Both run single-threaded (BLAS and
OpenMP limited to one thread, `bench_common.single_threaded`) and are timed in process CPU
time, so other processes on shared cores do not enter either side. Both errors are relative
L2 against the analytic reference at the time each run actually reaches.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from cfcore.linsolve import clear_cache
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import Domain
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import rel_l2, scene_variant, single_threaded, table
from verification.exact.references import reference_for

NEWTON_ITERATIONS = 3
FORMULATIONS = ("pairwise", "collocated")  # ours: the fastest as accurate as the thesis
OURS_REPEAT = 3  # ours takes milliseconds: the fastest of three (the thesis runs once)


def thesis_run(scene, steps: int) -> dict:
    """Dense 5N stepping on the two-row strip; returns wall time, x, T at steps * dt."""
    L = scene.domain.size[0]
    res = scene.discretization.resolution
    h = L / res
    strip = replace(scene, domain=Domain("rectangle", size=(L, h)),
                    time=replace(scene.time, probes=()),
                    discretization=replace(scene.discretization, formulation="collocated"))
    t_wall = time.process_time()
    d = discretise(strip)
    ops, mat = d.operators, scene.material
    n, nq = ops.n_T, ops.n_q
    V = ops.mass_T.toarray()
    G, D = ops.grad.toarray(), ops.div.toarray()
    Mq = ops.mass_q.toarray()
    Iq = np.eye(nq)
    R = np.zeros((n, n)) if ops.robin is None else ops.robin.toarray()
    rc, k, tau, F_T = mat.rho * mat.c, mat.k, mat.tau, mat.F_T
    Z = np.zeros
    # rows: energy, qF (algebraic: qF + F_T k G T = 0), qC (tau qC' + qC + (1-F_T) k G T = 0)
    M = np.block([[rc * V, Z((n, nq)), Z((n, nq))], [Z((nq, n)), Z((nq, nq)), Z((nq, nq))],
                  [Z((nq, n)), Z((nq, nq)), tau * Mq]])
    K = np.block([[R, D, D], [F_T * k * G, Iq, Z((nq, nq))],
                  [(1 - F_T) * k * Mq @ G, Z((nq, nq)), Mq if tau > 0 else Iq]])
    N5 = n + 2 * nq
    fixed = np.asarray(ops.constraint_T.dofs, np.int64)
    g = ops.constraint_T.values
    s, dt = first_order_scheme(scene.integrator), scene.time.dt

    def F(t):
        out = np.zeros(N5)
        out[:n] = ops.load_T(t)
        return out

    u = np.zeros(N5)
    u[:n] = d.initial_T
    v = np.zeros(N5)  # thesis start v0 = 0
    for step in range(steps):
        t_new = (step + 1) * dt
        load = (1 - s.W1) * F(step * dt) + s.W1 * F(t_new)
        dv = np.zeros(N5)
        for _ in range(NEWTON_ITERATIONS):
            J = s.L6W1 * M + s.L5W2 * dt * K  # rebuilt every iteration, dense
            r = M @ (v + s.L6W1 * dv) + K @ (u + s.L4W1 * dt * v + s.L5W2 * dt * dv) - load
            # essential temperature rows: u_{n+1} = g(t_{n+1})
            J[fixed] = 0.0
            J[fixed, fixed] = s.lam5 * dt
            r[fixed] = u[fixed] + s.lam4 * dt * v[fixed] + s.lam5 * dt * dv[fixed] - g(t_new)
            dv = dv - np.linalg.solve(J, r)
        u = u + s.lam4 * dt * v + s.lam5 * dt * dv
        v = v + dv
    wall = time.process_time() - t_wall
    return {"wall_s": wall, "unknowns": N5, "particles": n, "points": d.points,
            "weights": d.weights, "T": u[:n], "t": steps * dt}


def ours_run(scene, steps: int, repeat: int = OURS_REPEAT) -> dict:
    """Discretise, assemble, factorise and march the 1D scene (fastest of `repeat` runs)."""
    wall = float("inf")
    for _ in range(repeat):
        clear_cache()  # the factorisation counts every time
        t0 = time.process_time()
        d = discretise(scene)
        system = build_cf_system(d.operators, scene.material)
        tr = integrate(system, first_order_scheme(scene.integrator), scene.time.dt, steps,
                       d.initial_T, output_steps=[steps])
        wall = min(wall, time.process_time() - t0)
    return {"wall_s": wall, "unknowns": int(system.n), "points": d.points, "weights": d.weights,
            "T": system.temperature(tr.states[-1]), "t": steps * scene.time.dt,
            "formulation": scene.discretization.formulation}


def best_ours(scene, steps: int, ref, thesis_error: float) -> dict:
    """Ours in each formulation; the fastest at least as accurate as the thesis run (the
    most accurate if none is): a user picks the formulation, as for solve_ivp's method."""
    runs = []
    for form in dict.fromkeys((scene.discretization.formulation, *FORMULATIONS)):
        sc = replace(scene, discretization=replace(scene.discretization, formulation=form))
        r = ours_run(sc, steps)
        r["error"] = rel_l2(r["T"], ref(r["points"], r["t"]), r["weights"])
        runs.append(r)
    good = [r for r in runs if r["error"] <= thesis_error]
    return (min(good, key=lambda r: r["wall_s"]) if good
            else min(runs, key=lambda r: r["error"]))


def compare(sid: str, resolution: int, steps: int | None = None) -> dict:
    """The thesis's run and ours on one scene: times, errors, speedup."""
    scene = scene_variant(sid, resolution=resolution)
    ref = reference_for(scene)
    steps = steps if steps is not None else scene.time.steps - 1  # thesis: one step short
    with single_threaded():  # both sides: a threaded BLAS on shared cores spins
        th = thesis_run(scene, steps)
        th["error"] = rel_l2(th["T"], ref(th["points"], th["t"]), th["weights"])
        ours = best_ours(scene, steps, ref, th["error"])
    out = {"scene": sid, "resolution": resolution, "steps": steps, "dt": scene.time.dt,
           "formulation": ours["formulation"]}
    for name, r in (("thesis", th), ("ours", ours)):
        out[name] = {"wall_s": r["wall_s"], "unknowns": r["unknowns"], "error": r["error"]}
    out["speedup"] = th["wall_s"] / ours["wall_s"]
    out["ours_as_accurate"] = out["ours"]["error"] <= out["thesis"]["error"]
    return out


def run(quick: bool) -> dict:
    """The comparisons (reduced strips when quick) and the smallest speedup."""
    # quick: smaller strips (the full erf strip, 802 particles, takes ~46 s dense)
    cases = ([("erf-bar", 40, None), ("carey-tsai", 25, 50)] if quick
             else [("erf-bar", 400, None), ("carey-tsai", 200, 100)])
    rows = [compare(*c) for c in cases]
    text = table("Thesis algorithm (dense 5N strip, Newton, v0 = 0) vs ours (target >= 10000x, "
                 "ours at least as accurate: the fastest formulation that is; CPU time, one "
                 "thread)" + (" [quick: reduced strips]" if quick else ""),
                 ["scene", "res", "steps", "thesis N", "thesis [s]", "thesis err", "ours N",
                  "ours", "ours [s]", "ours err", "speedup"],
                 [[r["scene"], r["resolution"], r["steps"], r["thesis"]["unknowns"],
                   r["thesis"]["wall_s"], r["thesis"]["error"], r["ours"]["unknowns"],
                   r["formulation"], r["ours"]["wall_s"], r["ours"]["error"], r["speedup"]]
                  for r in rows])
    return {"cases": rows, "speedup_vs_thesis": min(r["speedup"] for r in rows),
            "quick_reduced": quick, "text": text}
