"""GS4 against scipy's solve_ivp (BDF, Radau, sparse Jacobian): time to an EXACT error.

The same semi-discrete system M u' + K u = F on the free dofs (M diagonal here, so
u' = M^-1 (R(t) - K u), Jacobian -M^-1 K, sparse and constant) is integrated by GS4 over a
dt sweep and presets and by solve_ivp over a tolerance sweep, at each resolution. Error:
relative L2 (L1 for carey-tsai's front) of T at the final time against the analytic
solution, so space and time error both count, as they do for a user. Time: integration
time (the discretisation is shared; GS4's includes its factorisation), process CPU time with
BLAS and OpenMP on one thread for both sides (`bench_common.single_threaded`), so other
processes on the shared cores enter neither. Time to a target = lower envelope of all runs.
"""

from __future__ import annotations

import math
import time

import numpy as np
import scipy.sparse as sp
from scipy.integrate import solve_ivp

from cfcore.linsolve import clear_cache
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import IntegratorChoice
from cfcore.system import build_cf_system
from verification.bench.common import (
    rel_l2,
    scene_variant,
    single_threaded,
    table,
    time_at_error,
    warm_up,
)

# scene, end, resolutions (quick, full), presets, norm, targets
CASES = {
    "erf-bar": ("erf-bar", None, ((200, 400), (100, 200, 400, 800)), ("gear", "crank-nicolson"),
                "l2", (1e-3, 1e-4)),
    "gaussian-plate": ("square-path-fourier", 0.25, ((50, 100), (50, 100, 200)),
                       ("gear", "crank-nicolson"), "l2", (3e-3, 1e-3)),
    "carey-tsai": ("carey-tsai", None, ((400, 800), (400, 800, 1600)),
                   ("gear", "generalized-alpha(0.5)"), "l1", (2e-2, 1e-2)),
}
FACTORS = ((2, 1, 0.5), (4, 2, 1, 0.5, 0.25))
TOLS = ((1e-3, 1e-4, 1e-5), (1e-3, 1e-4, 1e-5, 1e-6))
REPEAT = (1, 1)  # runs per setting; the fastest counts (the same for GS4 and solve_ivp)


def _ode(system):
    """(f, jac, free dofs) of the free-dof ODE u' = M^-1 (R(t) - K u)."""
    from cfcore.march import _free_dofs

    n = system.M.shape[0]
    con = system.constraint
    f_idx, c_idx = _free_dofs(n, con), np.asarray(con.dofs, np.int64)
    M = sp.csr_matrix(system.M)
    K = sp.csr_matrix(system.K)
    m = M.diagonal()[f_idx]
    K_ff, K_fc = K[f_idx][:, f_idx], K[f_idx][:, c_idx]
    g = con.values(0.0) if len(c_idx) else np.zeros(0)  # constant essential values here
    Kg = K_fc @ g if len(c_idx) else 0.0
    J = (-(sp.diags(1.0 / m) @ K_ff)).tocsc()
    load = system.load

    def rhs(t, u):
        return (load(t)[f_idx] - Kg - K_ff @ u) / m

    return rhs, J, f_idx


def _error(T, exact, w, norm):
    if norm == "l1":
        return float(np.sum(w * np.abs(T - exact)) / max(np.sum(w * np.abs(exact)), 1e-300))
    return rel_l2(T, exact, w)


def _resolution_runs(name: str, res: int, quick: bool) -> list[dict]:
    from mps import discretise
    from verification.exact.references import reference_for

    sid, end, _, presets, norm, _ = CASES[name]
    scene = scene_variant(sid, resolution=res, end=end, formulation="pairwise")
    d = discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    T_end = scene.time.end
    exact = reference_for(scene)(d.points, T_end)
    w, nT = d.weights, system.n_T
    rhs, J, f_idx = _ode(system)
    u_full0 = np.concatenate([d.initial_T, np.zeros(system.n - len(d.initial_T))])
    full = u_full0.copy()
    runs = []
    for method in ("BDF", "Radau"):
        for tol in TOLS[0 if quick else 1]:
            wall = math.inf
            for _ in range(REPEAT[0 if quick else 1]):
                t0 = time.process_time()
                sol = solve_ivp(rhs, (0.0, T_end), u_full0[f_idx], method=method, jac=J,
                                rtol=tol, atol=tol * max(np.abs(u_full0).max(), 1.0),
                                t_eval=[T_end])
                wall = min(wall, time.process_time() - t0)
            full[f_idx] = sol.y[:, -1]
            runs.append({"method": method, "res": res, "tol": tol, "wall_s": wall,
                         "error": _error(full[:nT], exact, w, norm)})
    for preset in presets:
        scheme = first_order_scheme(IntegratorChoice(preset))
        for fac in FACTORS[0 if quick else 1]:
            dt = scene.time.dt * fac
            steps = int(round(T_end / dt))
            if steps < 2 or abs(steps * dt - T_end) > 1e-9 * T_end:
                continue
            wall = math.inf
            for _ in range(REPEAT[0 if quick else 1]):
                clear_cache()  # the factorisation counts every time
                t0 = time.process_time()
                tr = integrate(system, scheme, dt, steps, d.initial_T, output_steps=[steps])
                wall = min(wall, time.process_time() - t0)
            runs.append({"method": f"GS4 {preset}", "res": res, "dt": dt, "wall_s": wall,
                         "error": _error(tr.states[-1][:nT], exact, w, norm)})
    return runs


def _case(name: str, quick: bool) -> dict:
    resolutions, targets = CASES[name][2][0 if quick else 1], CASES[name][5]
    runs = [r for res in resolutions for r in _resolution_runs(name, res, quick)]
    ours = [r for r in runs if r["method"].startswith("GS4")]
    at = []
    for target in targets:
        t_ours = time_at_error([r["error"] for r in ours], [r["wall_s"] for r in ours], target)
        best = {m: time_at_error([r["error"] for r in runs if r["method"] == m],
                                 [r["wall_s"] for r in runs if r["method"] == m], target)
                for m in ("BDF", "Radau")}
        peer = min(best, key=lambda m: np.nan_to_num(best[m], nan=np.inf))
        at.append({"problem": name, "target": target, "ours_s": t_ours,
                   "peer": f"solve_ivp {peer}", "peer_s": best[peer],
                   "speedup": best[peer] / t_ours if math.isfinite(t_ours) else math.nan})
    return {"runs": runs, "time_to_error": at, "norm": CASES[name][4]}


def run(quick: bool) -> dict:
    warm_up()
    with single_threaded():
        cases = {name: _case(name, quick) for name in CASES}
    rows = [[a["problem"], a["target"], a["ours_s"], a["peer"], a["peer_s"], a["speedup"]]
            for c in cases.values() for a in c["time_to_error"]]
    text = table("GS4 vs scipy solve_ivp on the same semi-discrete system, wall time to an "
                 "error against the EXACT solution (targets: >= 5x parabolic, >= 1x "
                 "carey-tsai); nan: target not reached in the sweep",
                 ["problem", "target", "GS4 [s]", "peer", "peer [s]", "speedup"], rows)
    tte = [a for c in cases.values() for a in c["time_to_error"]]
    finite = [a["speedup"] for a in tte if math.isfinite(a["speedup"])]
    parabolic = [a["speedup"] for a in tte if a["problem"] != "carey-tsai"
                 and math.isfinite(a["speedup"])]
    return {"cases": cases, "time_to_error": tte,
            "speedup_vs_solve_ivp": min(finite, default=math.nan),
            "speedup_vs_solve_ivp_min": min(finite, default=math.nan),
            "speedup_parabolic_min": min(parabolic, default=math.nan), "text": text}
