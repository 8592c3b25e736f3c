"""`python -m verification bench`: every benchmark of docs/performance.md in one run.

Each benchmark returns a dict with a printable table under "text"; all are written as JSON to
`out` and summarised by the headline keys: step_cost_ratio(_max), speedup_vs_solve_ivp(_min),
speedup_vs_thesis(_min), step_growth_exponent, scale_2d_1e6_s, scale_3d_1e6_s, peak_rss_gb,
adaptive_wall_ratio_max (adaptive over the best fixed dt at the same error) and
time_to_error (a list of {problem, target, ours_s, peer, peer_s}); beside them the
solve_ivp speedup per problem and over the parabolic ones, and each part's wall and CPU time
(`bench_times`).
"""

from __future__ import annotations

import importlib
import resource
import time
from pathlib import Path

from verification.driver.safe_io import jsonable, write_json_atomic

# The registry: each benchmark's name (its JSON file and summary key) and its module, whose
# run(quick) returns the benchmark's dict; `run_bench` runs them in this order. The modules
# are imported when run, so the names are known without importing scipy and the solvers
# (`bench --only` checks them before anything runs).
REGISTRY = {"step_cost": "step", "solvers": "solvers", "ivp": "ivp", "peers": "peers",
            "thesis": "thesis", "scaling": "scaling", "mps_fem": "mpsfem", "skips": "skips",
            "adaptive": "adaptive"}
BENCHMARKS = tuple(REGISTRY)


def check_names(names) -> tuple[str, ...]:
    """The benchmark names, unchanged; ValueError (one line, the known names) for any other."""
    unknown = [n for n in names if n not in REGISTRY]
    if unknown or not names:
        raise ValueError(f"unknown benchmark {', '.join(unknown) or '(none given)'}; known: "
                         f"{', '.join(BENCHMARKS)}")
    return tuple(names)


def module(name: str):
    """The module of benchmark `name` (imported on first use)."""
    return importlib.import_module(f"verification.bench.{REGISTRY[name]}")


def __getattr__(name: str):
    """`from verification.bench.registry import adaptive` (a benchmark module) still works."""
    if name in REGISTRY.values():
        return importlib.import_module(f"verification.bench.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


NOT_STORED = frozenset({"points"})  # large per-particle arrays stay out of the JSON


def run_bench(quick: bool = False, out: Path | str = Path("build/bench"),
              only: tuple[str, ...] | None = None) -> dict:
    """Run the benchmarks (`only`; default all), write each as JSON in `out`; the summary."""
    names = BENCHMARKS if only is None else check_names(only)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, texts = {}, []
    for name in names:
        t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
        res = module(name).run(quick)
        res["bench_wall_s"] = time.perf_counter() - t0
        res["bench_cpu_s"] = time.process_time() - c0  # this process
        res["bench_child_cpu_s"] = _children_cpu() - k0  # its finished subprocesses (PETSc,
        # the scaling points): CPU time is the measure of the bench's own cost on shared cores
        results[name] = res
        texts.append(res["text"])
        write_json_atomic(out / f"{name}.json", jsonable(res, NOT_STORED))

    def get(bench: str, key: str):
        return results.get(bench, {}).get(key)

    tte = (get("ivp", "time_to_error") or []) + (get("peers", "time_to_error") or [])
    summary = {
        "quick": quick,
        "step_cost_ratio": get("step_cost", "step_cost_ratio"),
        "step_cost_ratio_max": get("step_cost", "step_cost_ratio_max"),
        "speedup_vs_solve_ivp": get("ivp", "speedup_vs_solve_ivp"),
        "speedup_vs_solve_ivp_min": get("ivp", "speedup_vs_solve_ivp_min"),
        "speedup_vs_solve_ivp_per_problem": get("ivp", "speedup_per_problem"),
        "speedup_vs_solve_ivp_parabolic_min": get("ivp", "speedup_parabolic_min"),
        "speedup_vs_thesis": get("thesis", "speedup_vs_thesis"),
        "speedup_vs_thesis_min": get("thesis", "speedup_vs_thesis"),
        "step_growth_exponent": get("scaling", "step_growth_exponent"),
        "scale_2d_1e6_s": get("scaling", "scale_2d_1e6_s"),
        "scale_3d_1e6_s": get("scaling", "scale_3d_1e6_s"),
        "peak_rss_gb": get("scaling", "peak_rss_gb"),
        "adaptive_wall_ratio_max": get("adaptive", "wall_ratio_max"),
        "time_to_error": [{k: a.get(k) for k in ("problem", "target", "ours_s", "peer",
                                                  "peer_s")} for a in tte],
        "bench_times": {k: {t: v[f"bench_{t}"] for t in ("wall_s", "cpu_s", "child_cpu_s")}
                        for k, v in results.items()},
        "benchmarks": {k: {kk: vv for kk, vv in v.items() if kk != "text"}
                       for k, v in results.items()},
    }
    summary = jsonable(summary, NOT_STORED)
    write_json_atomic(out / "summary.json", summary)
    summary["text"] = "\n\n".join([*texts, _times_text(summary["bench_times"])])
    return summary


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _times_text(times: dict) -> str:
    """The cost of each part: wall time, and CPU time (this process + subprocesses)."""
    from verification.bench.common import table  # lazy: scipy

    rows = [[k, v["wall_s"], v["cpu_s"], v["child_cpu_s"], v["cpu_s"] + v["child_cpu_s"]]
            for k, v in times.items()]
    rows.append(["total", *(sum(r[i] for r in rows) for i in range(1, 5))])
    return table("Bench parts: wall and CPU time [s] (CPU: load-independent)",
                 ["part", "wall", "CPU", "subprocess CPU", "CPU total"], rows)
