"""Write a run's result.json, fields.npz and fields.xdmf (+ .h5) as one set.

The four files are written together (verification.driver.safe_io.write_set): an interrupted or
killed run leaves the previous complete set in the folder, never a mixture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verification.driver.run import RunResult
from verification.driver.safe_io import dumps, write_json_atomic, write_set

MAX_POWER_ENTRIES = 2000
OUTPUTS = ("fields.npz", "fields.xdmf", "fields.h5", "result.json")
__all__ = ["OUTPUTS", "result_dict", "write_json_atomic", "write_run"]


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
    } | ({"adaptive": r.adaptive} if r.adaptive else {})


def write_fields_npz(r: RunResult, path: Path) -> None:
    data = {"points": r.points, "weights": r.weights, "times": r.times, "T": r.T}
    if r.q is not None:
        data["q"] = r.q
    np.savez_compressed(path, **data)


def _series_writer(path: Path):
    """meshio's XDMF time-series writer with the .h5 beside the .xdmf: meshio 5.3 opens it by
    the bare file name, i.e. in the working directory."""
    import h5py
    import meshio

    class Writer(meshio.xdmf.TimeSeriesWriter):
        def __enter__(self):
            self.h5_filename = str(self.filename.with_suffix(".h5"))
            self.h5_file = h5py.File(self.h5_filename, "w")
            return self

    return Writer(path)


def write_xdmf(r: RunResult, path: Path) -> None:
    """Time series for ParaView: point data T (and q) on the mesh or the particle cloud."""
    pts = np.zeros((len(r.points), 3))
    pts[:, : r.points.shape[1]] = r.points
    cells = r.cells or [("vertex", np.arange(len(pts))[:, None])]
    with _series_writer(Path(path)) as writer:
        writer.write_points_cells(pts, cells)
        for k, t in enumerate(r.times):
            point_data = {"T": r.T[k]}
            if r.q is not None:
                q3 = np.zeros((len(pts), 3))
                q3[:, : r.q.shape[2]] = r.q[k]
                point_data["q"] = q3
            writer.write_data(float(t), point_data=point_data)


def write_outputs(r: RunResult, folder: Path) -> None:
    """The four files, written straight into `folder` (a private staging folder)."""
    (folder / "result.json").write_text(dumps(result_dict(r)), encoding="utf-8")
    write_fields_npz(r, folder / "fields.npz")
    write_xdmf(r, folder / "fields.xdmf")


def write_run(r: RunResult, out: Path) -> str:
    """Write the three outputs into `out`; return a short human summary."""
    out = Path(out)
    write_set(out, OUTPUTS, lambda folder: write_outputs(r, folder))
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
