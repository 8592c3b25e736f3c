"""`verification all`: run the study matrix, analyse it, write results.json and the report."""

from __future__ import annotations

import sys
import time as _time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from cfcore.norms import relative_l2
from cfcore.transfer import transfer_matrix
from fem_reference.outputs import vertex_field_transfer
from reports.report import render_report
from verification.bench.registry import run_bench
from verification.diagnostics.stability import stability_table
from verification.driver.provenance import provenance
from verification.driver.safe_io import write_json_atomic
from verification.studies.executor import RunSpec, load_fields, run_specs
from verification.studies.extras import report_extras
from verification.studies.matrix import study_matrix
from verification.studies.study import Study, fitted_orders, gate, gci, run_error


def field_transfer(source: dict, target_points: np.ndarray):
    """Matrix mapping a cached field onto target points: identity/injection where points
    coincide, an FE field with its own P1 basis on its mesh, otherwise the interpolating
    point-cloud transfer (`cfcore.transfer`). Never a smoothing fit: the linear MLS used
    before changed a field mapped onto its own points by 5.5 % (disc-source-fourier, 40)."""
    points = source["points"]
    cells = source.get("cells")
    if cells is not None and cells.size and points.shape[1] > 1:
        return vertex_field_transfer(points, cells, target_points)
    return transfer_matrix(points, target_points)


def _agreement(study: Study, numbers: dict[RunSpec, dict], cache: Path) -> list[dict]:
    """Relative weighted L2 difference of two solvers at the final time, per resolution,
    on the first solver's points (the nodal difference where both share their points)."""
    rows = []
    specs = study.specs()
    for a, b in zip(specs[::2], specs[1::2]):
        fa, fb = load_fields(cache, numbers[a]["key"]), load_fields(cache, numbers[b]["key"])
        Ta, Tb = fa["T"][-1], fb["T"][-1]
        Tb_on_a = field_transfer(fb, fa["points"]) @ Tb
        diff = relative_l2(Ta, Tb_on_a, fa["weights"])
        rows.append({"resolution": numbers[a]["resolution"], "h": numbers[a]["h"],
                     "dt": numbers[a]["dt"], "error": diff,
                     "wall_time": numbers[a]["wall_time"], "unknowns": numbers[a]["unknowns"],
                     "wall_time_other": numbers[b]["wall_time"],
                     "unknowns_other": numbers[b]["unknowns"]})
    return rows


def _successive_differences(study: Study, runs: list[dict], numbers, cache: Path) -> None:
    """Without an exact solution: error of run i = ||u_i - u_{i+1}|| / ||u_{i+1}|| on the
    coarser run's points, the finer field taken there by injection (nested lattices) or
    interpolation (`field_transfer`), never by a fit that smooths. These differences scale
    like x_i^p exactly in the asymptotic range, so their slope is the order; a difference
    to the finest run alone (C (x_i^p - x_f^p)) would bias the slope upwards (2.13 for a
    true order 2)."""
    specs = study.specs()
    fields = [load_fields(cache, numbers[spec]["key"]) for spec in specs]
    for row, coarse, fine in zip(runs[:-1], fields[:-1], fields[1:]):
        T, w = coarse["T"][-1], coarse["weights"]
        ref = fine["T"][-1]
        if T.shape != ref.shape or not np.array_equal(coarse["points"], fine["points"]):
            ref = field_transfer(fine, coarse["points"]) @ ref
        row["error"] = relative_l2(T, ref, w)
    runs[-1]["error"] = None


def analyse(study: Study, numbers: dict[RunSpec, dict], cache: Path) -> dict:
    """One study's table: runs, observed order (slope and pairwise), GCI, gates."""
    if study.kind == "agreement":
        runs = _agreement(study, numbers, cache)
    elif study.kind == "consistency":
        from verification.studies.consistency import rows  # lazy: import cycle

        runs = rows(study, numbers, cache)
    else:
        runs = []
        for spec in study.specs():
            n = numbers[spec]
            runs.append({"resolution": n["resolution"], "h": n["h"], "dt": n["dt"],
                         "error": run_error(n, study.norm), "wall_time": n["wall_time"],
                         "unknowns": n["unknowns"], "steps": n["steps"],
                         "energy": n.get("energy"), "errors": n.get("errors")})
        if study.reference == "finest":
            _successive_differences(study, runs, numbers, cache)
    x_key = "dt" if study.kind == "time" else "h"
    valid = [r for r in runs if r["error"] is not None]
    x = np.array([r[x_key] for r in valid], dtype=float)
    e = np.array([r["error"] for r in valid], dtype=float)
    slope, pairs, note = (None, [], "") if study.kind == "energy" else fitted_orders(x, e)
    out = asdict(study) | {"runs": runs, "observed_order": slope, "pairwise_orders": pairs,
                           "order_note": note}
    if study.reference == "finest" and slope is not None and len(x) >= 2:
        # the finest pair: its difference is e[-1] (run N-1 vs N), ratio x_{N-1} / x_N
        x_all = [r[x_key] for r in runs]
        out["gci"] = gci(e[-1], x_all[-2] / x_all[-1], slope)
    out["verdict"], out["gate"] = gate(study, slope, [float(v) for v in e], runs, note)
    out["passed"] = out["verdict"] == "pass"
    return out


def bench_summary(out: Path) -> dict:
    """Headline ratios, tables and the GS4-vs-solve_ivp work-precision curves."""
    summary = run_bench(quick=True, out=out)
    curves = ivp_curves(summary["benchmarks"].get("ivp", {}).get("cases", {}))
    keys = ("step_cost_ratio", "speedup_vs_solve_ivp", "speedup_vs_thesis",
            "step_growth_exponent")
    return {"headline": {k: summary.get(k) for k in keys}, "text": summary["text"],
            "ivp_curves": curves}


def ivp_curves(cases: dict) -> dict[str, dict[str, list]]:
    """{case: {label: [(CPU s, error) in sweep order]}}: one curve per method and, when the
    case has several, resolution (the quick bench's 200 and 400 erf bars had shared one
    line, drawn as a zigzag)."""
    curves = {}
    for name, case in cases.items():
        lines: dict[str, list] = {}
        several = len({r.get("res") for r in case["runs"]}) > 1
        for r in case["runs"]:
            sweep = "tolerance sweep" if "tol" in r else "dt sweep"
            label = f"{r['method']} ({sweep}" + (f", {r['res']}" if several else "") + ")"
            lines.setdefault(label, []).append((r["wall_s"], r["error"]))
        curves[name] = lines
    return curves


def _stderr_progress(done: int, total: int, label: str) -> None:
    print(f"[{done}/{total}] {label}", file=sys.stderr, flush=True)


def run_all(out: Path, quick: bool = False, jobs: int = 2, executor: str = "local",
            scheduler: str | None = None, progress: bool = True,
            select: str | None = None) -> Path:
    """Run the matrix (only studies whose name contains `select`, if given), write
    out/results.json, out/summary.md, out/index.html."""
    t0 = _time.perf_counter()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cache = out / "cache"
    studies = study_matrix(quick)
    if select:
        studies = [st for st in studies if select in st.name]
        if not studies:
            raise ValueError(f"--studies {select!r} matches no study name")
    specs = [s for st in studies for s in st.specs()]
    numbers = run_specs(specs, cache, jobs=jobs, executor=executor, scheduler=scheduler,
                        progress=_stderr_progress if progress else None)
    analysed = [analyse(st, numbers, cache) for st in studies]

    results = {
        "quick": quick, "generated": _time.strftime("%Y-%m-%d %H:%M:%S"),
        "provenance": provenance(), "studies": analysed,
        "stability": [asdict(r) for r in stability_table()],
        "runs": [numbers[s] for s in dict.fromkeys(specs)],
    }

    results |= report_extras(studies, numbers, cache, out)
    if not quick:  # the full report carries the (quick-sized) benchmarks too
        results["bench"] = bench_summary(out / "bench")
    results["wall_time"] = _time.perf_counter() - t0
    write_json_atomic(out / "results.json", results)
    return render_report(out / "results.json", out)
