"""GS4 against scipy's solve_ivp (BDF, Radau, sparse Jacobian): time to an EXACT error.

The same semi-discrete system M u' + K u = F on the free dofs (M diagonal here, so
u' = M^-1 (R(t) - K u), Jacobian -M^-1 K, sparse and constant) is integrated by GS4 over a
dt sweep and presets and by solve_ivp on a tolerance ladder, at each resolution. Error:
relative L2 (relative L1 for carey-tsai's front, `cfcore.norms`) of T at the final time
against the analytic solution, so space and time error both count, as they do for a user.
Time: integration time (the discretisation is shared; GS4's includes its factorisation),
process CPU time with BLAS and OpenMP on one thread for both sides
(`bench_common.single_threaded`), so other processes on the shared cores enter neither.
Time to a target = lower envelope of all runs.

solve_ivp's ladder (per method and resolution) runs from the loosest tolerance down and
stops once a run reaches the smallest target (a tighter one costs more and cannot lower the
envelope at any target), once the error improves by less than STALL (the space error floor:
0.0047 at every tolerance of the 100^2 plate), or when an attempt exceeds BUDGET_S of CPU
time (checked at every right-hand side call: it is stopped, not waited for, and reported
"not reached within X s"; the larger resolutions of that method are then not tried). A
target neither solver reached within its budget gives the lower bound budget / ours_s
(`speedup_at_least`), which enters the headline minimum as the conservative value.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp
from scipy.integrate import solve_ivp

from cfcore.linsolve import clear_cache
from cfcore.march import _free_dofs, integrate
from cfcore.norms import relative_l1, relative_l2
from cfcore.presets import first_order_scheme
from cfcore.scene import IntegratorChoice
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import scene_variant, single_threaded, table, time_at_error, warm_up
from verification.exact.references import reference_for

# scene, end, resolutions (quick, full), presets, norm, targets. The plate is full-mode only:
# its pairwise space error is 1.67e-2 at 50^2 and 4.7e-3 at 100^2 (no target reachable; the
# quick sweep spent 20 of its 25 s CPU there), 1.37e-3 at 200^2 and 5.3e-4 at 400^2 (GS4,
# dt 0.005; so 1e-3 needs 400^2, and 50^2 lies above every target)
CASES = {
    "erf-bar": ("erf-bar", None, ((200, 400), (100, 200, 400, 800)), ("gear", "crank-nicolson"),
                "l2", (1e-3, 1e-4)),
    "gaussian-plate": ("square-path-fourier", 0.25, ((), (100, 200, 400)),
                       ("gear", "crank-nicolson"), "l2", (3e-3, 1e-3)),
    "carey-tsai": ("carey-tsai", None, ((400, 800), (400, 800, 1600)),
                   ("gear", "generalized-alpha(0.5)"), "l1", (2e-2, 1e-2)),
}
FACTORS = ((2, 1, 0.5), (4, 2, 1, 0.5, 0.25))
TOLS = ((1e-3, 1e-4, 1e-5), (1e-3, 1e-4, 1e-5, 1e-6))
REPEAT = 3  # runs per setting, the fastest counts, for runs under SHORT_S (either side)
SHORT_S = 0.1  # the erf bar's runs take 1-20 ms: one run of GS4 read 1.5 ms and 3.4 ms in
# two quick sweeps under load; longer runs vary less than the envelope's interpolation
BUDGET_S = (10.0, 60.0)  # CPU seconds per solve_ivp attempt (quick, full)
STALL = 0.9  # a tighter tolerance whose error is above STALL x the previous one ends a ladder
METHODS = ("BDF", "Radau")


class OverBudget(Exception):
    """A solve_ivp attempt ran past its CPU-time budget."""


def _ode(system):
    """(f, jac, free dofs) of the free-dof ODE u' = M^-1 (R(t) - K u) = A u + c(t)."""
    n = system.M.shape[0]
    con = system.constraint
    f_idx, c_idx = _free_dofs(n, con), np.asarray(con.dofs, np.int64)
    M = sp.csr_matrix(system.M)
    K = sp.csr_matrix(system.K)
    m = M.diagonal()[f_idx]
    K_ff, K_fc = K[f_idx][:, f_idx], K[f_idx][:, c_idx]
    g = con.values(0.0) if len(c_idx) else np.zeros(0)  # constant essential values here
    Kg = K_fc @ g if len(c_idx) else 0.0
    A = (-(sp.diags(1.0 / m) @ K_ff)).tocsr()
    J = A.tocsc()
    load, cache = system.load, {}

    def rhs(t, u):
        # the forcing at t is kept for the next calls: solve_ivp's Newton iterations (BDF)
        # and stages (Radau) ask for the same few t again, and on the plate the
        # cell-averaged source dominated the right-hand side (py-spy)
        c = cache.get(t)
        if c is None:
            if len(cache) >= 8:
                cache.clear()
            c = cache[t] = (load(t)[f_idx] - Kg) / m
        return A @ u + c

    return rhs, J, f_idx


def _error(T, exact, w, norm: str) -> float:
    return relative_l1(T, exact, w) if norm == "l1" else relative_l2(T, exact, w)


def solve_within(rhs, J, u0, t_end: float, method: str, tol: float, budget: float,
                 scale: float) -> tuple[float, np.ndarray | None]:
    """(CPU time, final free-dof state or None on failure) of one solve_ivp setting (the
    fastest of REPEAT runs when under SHORT_S); raises OverBudget once a run has used
    `budget` CPU seconds, tested at every rhs call from 2000 unknowns, every 32nd below (a
    clock read costs ~1 us, a 200-unknown rhs ~10 us; at 160k unknowns Radau's complex LU
    between two calls took seconds: tested every 32nd, a 60 s budget ended at 64.5 s)."""
    t0 = time.process_time()
    deadline, calls, stride = t0 + budget, 0, 0 if len(u0) >= 2000 else 31

    def guarded(t, u):
        nonlocal calls
        calls += 1
        if not calls & stride and time.process_time() > deadline:
            raise OverBudget
        return rhs(t, u)

    def once():
        return solve_ivp(guarded, (0.0, t_end), u0, method=method, jac=J, rtol=tol,
                         atol=tol * scale, t_eval=[t_end])

    sol = once()
    wall = time.process_time() - t0
    for _ in range(REPEAT - 1):
        if wall >= SHORT_S:
            break
        t0 = time.process_time()
        deadline, calls = t0 + budget, 0
        sol = once()
        wall = min(wall, time.process_time() - t0)
    return wall, (sol.y[:, -1] if sol.success else None)


def _ivp_ladder(method, ode, tols, budget: float, smallest: float, error) -> tuple:
    """One method's tolerance ladder at one resolution: (runs, the cut attempt or None)."""
    rhs, J, u0, t_end, scale = ode
    runs, prev = [], math.inf
    for tol in tols:
        try:
            wall, y = solve_within(rhs, J, u0, t_end, method, tol, budget, scale)
        except OverBudget:
            return runs, {"method": method, "tol": tol, "budget_s": budget}
        err = error(y) if y is not None else math.nan
        runs.append({"method": method, "tol": tol, "wall_s": wall, "error": err})
        if not err > smallest or err > STALL * prev:  # reached, failed (nan) or stalled
            break
        prev = err
    return runs, None


def _resolution_runs(name: str, res: int, quick: bool, skip: set) -> tuple[list, list]:
    """solve_ivp's ladders (methods not in `skip`) and GS4's dt sweep at one resolution."""
    sid, end, _, presets, norm, targets = CASES[name]
    q = 0 if quick else 1
    scene = scene_variant(sid, resolution=res, end=end, formulation="pairwise")
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    T_end = scene.time.end
    exact = reference_for(scene)(d.points, T_end)
    w, nT = d.weights, system.n_T
    rhs, J, f_idx = _ode(system)
    u_full0 = np.concatenate([d.initial_T, np.zeros(system.n - len(d.initial_T))])
    full = u_full0.copy()

    def error(y):
        full[f_idx] = y
        return _error(full[:nT], exact, w, norm)

    ode = (rhs, J, u_full0[f_idx], T_end, max(float(np.abs(u_full0).max()), 1.0))
    runs, cuts = [], []
    for method in METHODS:
        if method in skip:
            continue
        done, cut = _ivp_ladder(method, ode, TOLS[q], BUDGET_S[q], min(targets), error)
        runs += [r | {"res": res} for r in done]
        cuts += [cut | {"res": res}] if cut else []
    for preset in presets:
        scheme = first_order_scheme(IntegratorChoice(preset))
        for fac in FACTORS[q]:
            dt = scene.time.dt * fac
            steps = int(round(T_end / dt))
            if steps < 2 or abs(steps * dt - T_end) > 1e-9 * T_end:
                continue
            wall = math.inf
            for _ in range(REPEAT):
                clear_cache()  # the factorisation counts every time
                t0 = time.process_time()
                tr = integrate(system, scheme, dt, steps, d.initial_T, output_steps=[steps])
                wall = min(wall, time.process_time() - t0)
                if wall >= SHORT_S:
                    break
            runs.append({"method": f"GS4 {preset}", "res": res, "dt": dt, "wall_s": wall,
                         "error": _error(tr.states[-1][:nT], exact, w, norm)})
    return runs, cuts


def _tte(runs: list[dict], target: float) -> float:
    return time_at_error([r["error"] for r in runs], [r["wall_s"] for r in runs], target)


def target_row(name: str, target: float, runs: list[dict], cuts: list[dict],
               budget: float) -> dict:
    """Time to `target`: GS4's, the faster solve_ivp method's, the speedup; when neither
    method reached it and one was stopped at its budget, the bound budget / ours_s."""
    t_ours = _tte([r for r in runs if r["method"].startswith("GS4")], target)
    best = {m: _tte([r for r in runs if r["method"] == m], target) for m in METHODS}
    reached = {m: t for m, t in best.items() if math.isfinite(t)}
    row = {"problem": name, "target": target, "ours_s": t_ours, "speedup_at_least": None}
    if reached:
        peer = min(reached, key=lambda m: reached[m])
        row |= {"peer": f"solve_ivp {peer}", "peer_s": reached[peer], "note": ""}
    else:
        cut = sorted({c["method"] for c in cuts})
        row |= {"peer": "solve_ivp " + "/".join(METHODS), "peer_s": math.nan,
                "note": f"not reached within {budget:g} s ({', '.join(cut)})" if cut
                else "not reached in the sweep"}
        if cut and math.isfinite(t_ours):
            row["speedup_at_least"] = budget / t_ours
    row["speedup"] = row["peer_s"] / t_ours if math.isfinite(t_ours) else math.nan
    return row


def _case(name: str, quick: bool) -> dict:
    q = 0 if quick else 1
    runs, cuts, skip = [], [], set()
    for res in CASES[name][2][q]:
        r, c = _resolution_runs(name, res, quick, skip)
        runs, cuts = runs + r, cuts + c
        skip |= {x["method"] for x in c}  # a larger resolution costs more still
    at = [target_row(name, t, runs, cuts, BUDGET_S[q]) for t in CASES[name][5]]
    return {"runs": runs, "over_budget": cuts, "time_to_error": at, "norm": CASES[name][4]}


def _value(a: dict) -> float:
    """A row's speedup, else its lower bound, else nan."""
    if math.isfinite(a["speedup"]):
        return a["speedup"]
    return a["speedup_at_least"] if a["speedup_at_least"] is not None else math.nan


def run(quick: bool) -> dict:
    """Every case's runs, the time-to-error rows and the headline speedups."""
    warm_up()
    names = [n for n in CASES if CASES[n][2][0 if quick else 1]]
    with single_threaded():
        cases = {name: _case(name, quick) for name in names}
    tte = [a for c in cases.values() for a in c["time_to_error"]]
    rows = [[a["problem"], a["target"], a["ours_s"], a["peer"], a["peer_s"], a["speedup"],
             a["speedup_at_least"], a["note"]] for a in tte]
    text = table("GS4 vs scipy solve_ivp on the same semi-discrete system, CPU time to an "
                 "error against the EXACT solution (targets: >= 5x parabolic, >= 1x "
                 "carey-tsai); nan: target not reached",
                 ["problem", "target", "GS4 [s]", "peer", "peer [s]", "speedup", ">=", "note"],
                 rows)
    skipped = [n for n in CASES if n not in cases]
    if skipped:
        text += f"\n{', '.join(skipped)}: full mode only (no target reachable at quick sizes)"
    per_problem = {n: min((v for a in c["time_to_error"] if math.isfinite(v := _value(a))),
                          default=math.nan) for n, c in cases.items()}
    vals = [v for v in per_problem.values() if math.isfinite(v)]
    parabolic = [v for n, v in per_problem.items() if n != "carey-tsai" and math.isfinite(v)]
    return {"cases": cases, "time_to_error": tte, "speedup_per_problem": per_problem,
            "speedup_vs_solve_ivp": min(vals, default=math.nan),
            "speedup_vs_solve_ivp_min": min(vals, default=math.nan),
            "speedup_min_is_bound": any(_value(a) == min(vals, default=math.nan)
                                        and not math.isfinite(a["speedup"]) for a in tte),
            "speedup_parabolic_min": min(parabolic, default=math.nan),
            "skipped": skipped, "text": text}
