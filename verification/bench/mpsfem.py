"""MPS vs FEM time-to-error: wall time of `run_scene` against its error over a resolution
sweep on the same scene (erf bar against the exact finite-bar image sum)."""

from __future__ import annotations

import numpy as np

from verification.bench.common import table, time_at_error


def run(quick: bool) -> dict:
    from verification.driver.run import run_scene

    resolutions = (50, 100, 200) if quick else (50, 100, 200, 400, 800)
    rows, curves = [], {}
    for solver in ("mps", "fem"):
        for res in resolutions:
            r = run_scene(_scene(), solver=solver, resolution=res)
            err = float(r.errors.get("relative_l2", np.nan))
            rows.append([solver, res, r.unknowns, r.wall_time, err])
            curves.setdefault(solver, ([], []))
            curves[solver][0].append(err)
            curves[solver][1].append(r.wall_time)
    target = float(max(min(curves["mps"][0]), min(curves["fem"][0])))
    tm, tf = (time_at_error(*curves[s], target) for s in ("mps", "fem"))
    text = table("MPS vs FEM, erf bar: wall time and relative L2 error",
                 ["solver", "res", "unknowns", "wall [s]", "rel L2"], rows)
    text += f"\ntime to error {target:.3g}: MPS {tm:.3g} s, FEM {tf:.3g} s"
    return {"rows": [dict(zip(["solver", "resolution", "unknowns", "wall_s", "error"], r))
                     for r in rows], "target_error": target, "mps_s": tm, "fem_s": tf,
            "fem_over_mps": tf / tm, "text": text}


def _scene():
    from cfcore.catalogue import SceneCatalogue

    return SceneCatalogue().get("erf-bar")
