"""Time to an exact error against the tools a user would pick: PETSc TS, scikit-fem by hand.

On the four problems of `verification.bench.peers_problems` (erf bar, a moving Gaussian on a plate,
carey-tsai's Cattaneo front, a Goldak source moving on a 3D block), each on a shared ladder
of (resolution, steps):

- ours: the ladder of `verification.bench.ours_ladder` (solver, formulation/element, preset);
- PETSc TS: TSBDF2 (and TSCN where the data are smooth) on the finite differences of
  `verification.bench.peers_fd` (`verification.bench.peers_petsc`,
  Debian's python3-petsc4py under the system python);
- scikit-fem by hand: P1/Q1, consistent mass, BDF2, splu reused (`verification.bench.peers_skfem`).

Wall time = set-up (mesh, operators) + factorisation + stepping, min over the repeats (at
least three, until they add up to 0.03 s, 40 at most; one run when it takes over 5 s:
`verification.bench.peers_petsc.again`, every side alike), in one process per side,
single-threaded when OMP_NUM_THREADS = OPENBLAS_NUM_THREADS = 1 (the text says when they
are not). Time to a target = the fastest run of a side whose error is at or below it (nan:
no run reached it); ours names its winning rung. Before any peer counts, the comparison is
fed a field with a known error (the peer's own field against the exact solution at nodes
moved by 5 % of the domain must show a large error: `sanity_moved`). Each peer is skipped
with a message when it cannot be imported or run.
"""

from __future__ import annotations

import math
import os

import numpy as np

from verification.bench.common import table, warm_up
from verification.bench.ours_ladder import ours_runs
from verification.bench.peers_fd import cattaneo_fd, fourier_fd
from verification.bench.peers_petsc import again, petsc_python, petsc_run
from verification.bench.peers_problems import Problem, exact_at, field_error, peer_source, problems

QUICK_PROBLEMS = ("erf-bar", "gaussian-plate", "carey-tsai")


def _fd_build(problem: Problem, res: int):
    fn = cattaneo_fd if problem.scene.material.model == "cattaneo" else fourier_fd
    return lambda: fn(problem.scene, res)


def _record(problem, peer, n, steps, wall, T, pts, w, t, cpu=math.nan) -> dict:
    exact = exact_at(problem, pts, t)
    shift = np.zeros(pts.shape[1])
    shift[0] = 0.05 * problem.scene.domain.size[0]  # the known wrong answer
    moved = exact_at(problem, pts + shift, t)
    return {"peer": peer, "n": n, "steps": steps, "wall_s": wall, "cpu_s": cpu,
            "error": field_error(T, exact, w, problem.norm),
            "error_moved": field_error(T, moved, w, problem.norm)}


def _best_of(fn, repeat: int) -> dict:
    """The fastest of the calls of fn (`again`: at least `repeat`, until they add up to
    SAMPLE_S; one call if it takes over LONG_RUN_S), with the least CPU time of the calls
    as its `cpu_s`."""
    best = fn()
    cpu = best.get("cpu_s", math.nan)
    k, total = 1, best["wall_s"]
    while again(k, total, best["wall_s"], repeat):
        r = fn()
        cpu = min(cpu, r.get("cpu_s", math.nan))
        best = r if r["wall_s"] < best["wall_s"] else best
        k, total = k + 1, total + r["wall_s"]
    return best | {"cpu_s": cpu}


def peer_runs(problem: Problem, quick: bool, repeat: int, py) -> tuple[list[dict], list[str]]:
    """The peers' runs on the problem's ladder, and a note for each peer skipped."""
    ladder = problem.quick if quick else problem.ladder
    runs, notes = [], []
    try:
        from verification.bench.peers_skfem import skfem_run  # lazy: a peer may be missing
    except ImportError as exc:
        notes.append(f"scikit-fem skipped: {exc}")
    else:
        for n, s in ladder:
            best = _best_of(lambda n=n, s=s: skfem_run(problem.scene, n, s), repeat)
            runs.append(_record(problem, "scikit-fem P1 BDF2", n, s, best["wall_s"], best["T"],
                                best["points"], best["weights"], best["t"], best["cpu_s"]))
    if py is None:
        notes.append("PETSc TS skipped: no system python with petsc4py (apt-get install "
                     "python3-petsc4py-real; tools/ensure_system.sh with CFHEAT_PEERS=1)")
        return runs, notes
    # TSCN only where the data are smooth (a source from zero): on the erf bar's wall step
    # the run measured 8e-2 .. 1.2e-1 from PETSc's CN, which does not damp it
    methods = ("bdf2", "cn") if problem.scene.sources else ("bdf2",)
    try:
        for method in methods:
            for n, s in ladder:
                r = petsc_run(_fd_build(problem, n), problem.scene.time.end, s,
                              peer_source(problem.scene), py, repeat, method)
                fd = r["fd"]
                runs.append(_record(problem, f"PETSc TS {method.upper()} (FD)", n, s,
                                    r["wall_s"], fd.field(r["u"]), fd.points, fd.weights,
                                    r["t"], r["cpu_s"]))
    except (RuntimeError, ValueError, OSError) as exc:
        notes.append(f"PETSc TS failed on {problem.name}: {str(exc)[:200]}")
    return runs, notes


def _fastest(runs: list[dict], target: float, key: str = "wall_s") -> dict | None:
    ok = [r for r in runs if math.isfinite(r["error"]) and r["error"] <= target
          and math.isfinite(r.get(key, math.nan))]
    return min(ok, key=lambda r: r[key]) if ok else None


def tte_rows(problem: Problem, ours: list[dict], peers: list[dict]) -> list[dict]:
    """{problem, target, ours_s, ours_config, peer, peer_s, speedup} per target and peer
    (wall time; the CPU times of the same winning runs beside them, and the fastest by CPU
    time as `speedup_cpu`)."""
    rows = []
    for target in problem.targets:
        o = _fastest(ours, target)
        o_cpu = _fastest(ours, target, "cpu_s")
        t_ours = o["wall_s"] if o else math.nan
        for peer in sorted({r["peer"] for r in peers}):
            mine = [r for r in peers if r["peer"] == peer]
            p, p_cpu = _fastest(mine, target), _fastest(mine, target, "cpu_s")
            t_peer = p["wall_s"] if p else math.nan
            rows.append({"problem": problem.name, "target": target, "norm": problem.norm,
                         "ours_s": t_ours,
                         "ours_config": f"{o['config']} n={o['n']} steps={o['steps']}"
                         if o else "not reached",
                         "peer": peer, "peer_s": t_peer,
                         "peer_config": f"n={p['n']} steps={p['steps']}" if p else "-",
                         "speedup": t_peer / t_ours if o and p else math.nan,
                         "ours_cpu_s": o_cpu["cpu_s"] if o_cpu else math.nan,
                         "peer_cpu_s": p_cpu["cpu_s"] if p_cpu else math.nan,
                         "speedup_cpu": p_cpu["cpu_s"] / o_cpu["cpu_s"] if o_cpu and p_cpu
                         else math.nan})
    return rows


def single_threaded() -> bool:
    """Whether this process was started with one BLAS/OpenMP thread."""
    return all(os.environ.get(v) == "1" for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS"))


def run(quick: bool) -> dict:
    """Every problem (quick: the three cheap ones on short ladders), ours and the peers."""
    warm_up()
    repeat = 2 if quick else 3
    py = petsc_python()
    allp = problems()
    names = QUICK_PROBLEMS if quick else tuple(allp)
    cases, tte, notes = {}, [], []
    for name in names:
        prob = allp[name]
        ours = ours_runs(prob, quick, repeat)
        peers, skipped = peer_runs(prob, quick, repeat, py)
        notes += [s for s in skipped if s not in notes]
        rows = tte_rows(prob, ours, peers)
        cases[name] = {"norm": prob.norm, "targets": list(prob.targets), "runs": ours + peers}
        tte += rows
    sane = all(r["error_moved"] > 10 * r["error"] for c in cases.values() for r in c["runs"]
               if "error_moved" in r and r["error"] < 1e-2)
    ran = [a for a in tte if math.isfinite(a["peer_s"])]
    text = table("Time to an EXACT error: ours (fastest rung of its ladder) vs peers by hand, "
                 "wall = set-up + stepping, min of repeats; nan: not reached on the ladder; "
                 "CPU: this process's CPU time (PETSc: its subprocess's), fastest by CPU",
                 ["problem", "target", "ours [s]", "ours rung", "peer", "peer [s]", "speedup",
                  "ours CPU [s]", "peer CPU [s]", "CPU speedup"],
                 [[a["problem"], a["target"], a["ours_s"], a["ours_config"], a["peer"],
                   a["peer_s"], a["speedup"], a["ours_cpu_s"], a["peer_cpu_s"],
                   a["speedup_cpu"]] for a in tte])
    if not single_threaded():
        notes.append("not single-threaded: run with OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1")
    if not sane:
        notes.append("SANITY FAILED: a peer's field at moved nodes did not show a larger error")
    if notes:
        text += "\n" + "\n".join(notes)
    return {"cases": cases, "time_to_error": tte, "notes": notes, "sanity_moved": sane,
            "ours_faster_everywhere": bool(ran) and all(a["speedup"] > 1.0 for a in ran),
            "single_threaded": single_threaded(), "text": text}
