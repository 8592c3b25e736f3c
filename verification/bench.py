"""`python -m verification bench`: every benchmark of DESIGN section 10 / issue 6 in one run.

Each benchmark returns a dict with a printable table under "text"; all are written as JSON to
`out` and summarised by the four headline ratios step_cost_ratio, speedup_vs_solve_ivp,
speedup_vs_thesis and step_growth_exponent.
"""

from __future__ import annotations

import time
from pathlib import Path

from verification.safe_io import jsonable, write_json_atomic

BENCHMARKS = ("step_cost", "ivp", "thesis", "scaling", "mps_fem", "skips")


def _module(name: str):
    import importlib

    mod = {"step_cost": "bench_step", "ivp": "bench_ivp", "thesis": "bench_thesis",
           "scaling": "bench_scaling", "mps_fem": "bench_mpsfem", "skips": "bench_skips"}[name]
    return importlib.import_module(f"verification.{mod}")


NOT_STORED = frozenset({"points"})  # large per-particle arrays stay out of the JSON


def run_bench(quick: bool = False, out: Path | str = Path("build/bench"),
              only: tuple[str, ...] | None = None) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    results, texts = {}, []
    for name in only or BENCHMARKS:
        t0 = time.perf_counter()
        res = _module(name).run(quick)
        res["bench_wall_s"] = time.perf_counter() - t0
        results[name] = res
        texts.append(res["text"])
        write_json_atomic(out / f"{name}.json", jsonable(res, NOT_STORED))
    summary = {
        "quick": quick,
        "step_cost_ratio": results.get("step_cost", {}).get("step_cost_ratio"),
        "speedup_vs_solve_ivp": results.get("ivp", {}).get("speedup_vs_solve_ivp"),
        "speedup_vs_thesis": results.get("thesis", {}).get("speedup_vs_thesis"),
        "step_growth_exponent": results.get("scaling", {}).get("step_growth_exponent"),
        "benchmarks": {k: {kk: vv for kk, vv in v.items() if kk != "text"}
                       for k, v in results.items()},
    }
    summary = jsonable(summary, NOT_STORED)
    write_json_atomic(out / "summary.json", summary)
    summary["text"] = "\n\n".join(texts)
    return summary
