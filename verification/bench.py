"""`python -m verification bench`: every benchmark of DESIGN section 10 / issue 6 in one run.

Each benchmark returns a dict with a printable table under "text"; all are written as JSON to
`out` and summarised by the headline keys: step_cost_ratio(_max), speedup_vs_solve_ivp(_min),
speedup_vs_thesis(_min), step_growth_exponent, scale_2d_1e6_s, scale_3d_1e6_s, peak_rss_gb
and time_to_error (a list of {problem, target, ours_s, peer, peer_s}).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np

BENCHMARKS = ("step_cost", "solvers", "ivp", "peers", "thesis", "scaling", "mps_fem", "skips")


def _module(name: str):
    import importlib

    mod = {"step_cost": "bench_step", "solvers": "bench_solvers", "ivp": "bench_ivp",
           "peers": "bench_peers", "thesis": "bench_thesis", "scaling": "bench_scaling",
           "mps_fem": "bench_mpsfem", "skips": "bench_skips"}[name]
    return importlib.import_module(f"verification.{mod}")


def _clean(x):
    """JSON-safe copy: arrays to lists, non-finite floats to None."""
    if isinstance(x, dict):
        return {str(k): _clean(v) for k, v in x.items() if k != "points"}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, np.ndarray):
        return _clean(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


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
        (out / f"{name}.json").write_text(json.dumps(_clean(res), indent=1))
    def get(bench: str, key: str):
        return results.get(bench, {}).get(key)

    tte = (get("ivp", "time_to_error") or []) + (get("peers", "time_to_error") or [])
    summary = {
        "quick": quick,
        "step_cost_ratio": get("step_cost", "step_cost_ratio"),
        "step_cost_ratio_max": get("step_cost", "step_cost_ratio_max"),
        "speedup_vs_solve_ivp": get("ivp", "speedup_vs_solve_ivp"),
        "speedup_vs_solve_ivp_min": get("ivp", "speedup_vs_solve_ivp_min"),
        "speedup_vs_thesis": get("thesis", "speedup_vs_thesis"),
        "speedup_vs_thesis_min": get("thesis", "speedup_vs_thesis"),
        "step_growth_exponent": get("scaling", "step_growth_exponent"),
        "scale_2d_1e6_s": get("scaling", "scale_2d_1e6_s"),
        "scale_3d_1e6_s": get("scaling", "scale_3d_1e6_s"),
        "peak_rss_gb": get("scaling", "peak_rss_gb"),
        "time_to_error": [{k: a.get(k) for k in ("problem", "target", "ours_s", "peer",
                                                  "peer_s")} for a in tte],
        "benchmarks": {k: {kk: vv for kk, vv in v.items() if kk != "text"}
                       for k, v in results.items()},
    }
    summary = _clean(summary)
    (out / "summary.json").write_text(json.dumps(summary, indent=1))
    summary["text"] = "\n\n".join(texts)
    return summary
