"""Write a run's result.json, fields.npz and fields.xdmf (+ .h5) (DESIGN section 9)."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path

import numpy as np

from verification.run import RunResult

MAX_POWER_ENTRIES = 2000


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return _jsonable(x.tolist())
    if isinstance(x, (np.floating, float)):
        x = float(x)
        return x if np.isfinite(x) else str(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (str, int, bool)) or x is None:
        return x
    return str(x)


def write_json_atomic(path: Path, data) -> None:
    """Write JSON through a temporary file and rename, so readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    with os.fdopen(fd, "w") as fh:
        json.dump(_jsonable(data), fh, indent=1)
    os.replace(tmp, path)


def result_dict(r: RunResult) -> dict:
    """The result.json contents."""
    power, power_t = r.power, r.probe_times
    if len(power) > MAX_POWER_ENTRIES:  # long runs: power at the output times only
        idx = np.searchsorted(power_t, r.times - 1e-12 * max(1.0, r.times.max()))
        power, power_t = power[idx], power_t[idx]
    scene = r.scene
    return {
        "scene": scene.id, "title": scene.title, "solver": r.solver,
        "resolution": r.resolution, "dt": r.dt, "integrator": r.integrator,
        "formulation": r.formulation, "model": scene.model, "dim": scene.dim,
        "unknowns": r.unknowns, "steps": r.steps, "wall_time": r.wall_time,
        "output_times": r.times, "errors": r.errors, "energy": r.energy,
        "power": {"times": power_t, "values": power}, "mach": r.mach,
        "probes": {"points": [list(p) for p in scene.time.probes], "times": r.probe_times,
                   "T": r.probes.T if r.probes.size else []},
        "info": r.info, "notes": r.notes,
    }


def write_fields_npz(r: RunResult, path: Path) -> None:
    data = {"points": r.points, "weights": r.weights, "times": r.times, "T": r.T}
    if r.q is not None:
        data["q"] = r.q
    np.savez_compressed(path, **data)


def write_xdmf(r: RunResult, path: Path) -> None:
    """Time series for ParaView: point data T (and q) on the mesh or the particle cloud."""
    import meshio

    pts = np.zeros((len(r.points), 3))
    pts[:, : r.points.shape[1]] = r.points
    cells = r.cells or [("vertex", np.arange(len(pts))[:, None])]
    with meshio.xdmf.TimeSeriesWriter(str(path)) as writer:
        writer.write_points_cells(pts, cells)
        for k, t in enumerate(r.times):
            point_data = {"T": r.T[k]}
            if r.q is not None:
                q3 = np.zeros((len(pts), 3))
                q3[:, : r.q.shape[2]] = r.q[k]
                point_data["q"] = q3
            writer.write_data(float(t), point_data=point_data)


def write_run(r: RunResult, out: Path) -> str:
    """Write the three outputs into `out`; return a short human summary."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_json_atomic(out / "result.json", result_dict(r))
    write_fields_npz(r, out / "fields.npz")
    cwd = os.getcwd()
    try:  # meshio writes the .h5 next to the .xdmf by relative name
        os.chdir(out)
        write_xdmf(r, Path("fields.xdmf"))
    finally:
        os.chdir(cwd)
    lines = [f"{r.scene.id}: {r.solver} {r.formulation} resolution {r.resolution}, dt {r.dt:g}, "
             f"{r.integrator}, {r.unknowns} unknowns, {r.steps} steps, {r.wall_time:.3g} s"]
    for name in ("relative_l2", "l1", "max"):
        if name in r.errors:
            lines.append(f"  error {name}: {r.errors[name]:.3e}")
    if r.energy:
        e = r.energy
        errs = ", ".join(f"{k} {e[k]:.2e}" for k in ("conservation_error", "source_error")
                         if e.get(k) is not None)
        nominal = "-" if e.get("nominal") is None else f"{e['nominal']:.6e}"
        lines.append(f"  energy stored {e['stored']:.6e} J, injected {e['injected']:.6e} J, "
                     f"nominal {nominal} J" + (f"; {errs}" if errs else ""))
    if r.mach:
        lines.append("  thermal Mach numbers: " + ", ".join(f"{m:.3g}" for m in r.mach))
    lines.extend(f"  note: {n}" for n in r.notes[:3])
    lines.append(f"  written: {out}/result.json, fields.npz, fields.xdmf")
    return "\n".join(lines)
