"""Report data beyond the study tables: spectral-radius curves, errata, profiles, snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from verification.executor import RunSpec, load_fields
from verification.studies import Study

MAX_PANEL_POINTS = 6000


def spectral_curves(n: int = 60) -> dict:
    """Spectral radius against Omega = lambda dt for every preset (first and second order)."""
    from cfcore.presets import get_preset, list_presets

    omega = np.logspace(-2, 6, n)
    curves = {}
    for info in list_presets():
        preset = get_preset(getattr(info, "example", info.name))
        scheme = preset.scheme
        if hasattr(scheme, "spectral_radius"):
            curves[preset.name] = {"omega": omega.tolist(),
                                   "rho": [float(scheme.spectral_radius(w)) for w in omega]}
    return curves


def _thin(points: np.ndarray, values: np.ndarray) -> tuple[list, list]:
    step = max(1, len(points) // MAX_PANEL_POINTS)
    return points[::step, :2].tolist(), values[::step].tolist()


def scene_figures(studies: list[Study], numbers: dict[RunSpec, dict], cache: Path) -> tuple:
    """Per agreement study: 1D profiles (MPS, FEM, exact) at every output time, 2D snapshots
    at the last output time, and the probe time histories of both solvers."""
    from cfcore.catalogue import SceneCatalogue
    from verification.references import reference_for

    cat = SceneCatalogue()
    profiles, snapshots = [], []
    for st in studies:
        if st.kind != "agreement":
            continue
        scene = cat.get(st.scene)
        specs = st.specs()[-2:]
        fields = {s.solver: load_fields(cache, numbers[s]["key"]) for s in specs}
        ref = reference_for(scene)
        section = f"Scene {scene.id} ({scene.thesis_ref}): {scene.title}"
        if scene.dim == 1:
            lines = {}
            for solver, f in fields.items():
                order = np.argsort(f["points"][:, 0])
                for k, t in enumerate(f["times"]):
                    lines[f"{solver} t={t:g}"] = (f["points"][order, 0].tolist(),
                                                  f["T"][k][order].tolist())
            if ref is not None:
                f = fields["mps"]
                x = np.linspace(0.0, scene.domain.size[0], 801)[:, None]
                for t in f["times"]:
                    if t > 0 or scene.time.steady:
                        lines[f"exact t={t:g}"] = (x[:, 0].tolist(), ref(x, float(t)).tolist())
            profiles.append({"section": section, "title": f"{scene.id}: T(x) MPS / FEM / exact",
                             "lines": lines, "xlabel": "x [m]"})
        else:
            panels = {}
            for solver, f in fields.items():
                top = _top_face(scene, f["points"])
                panels[f"{solver} t={f['times'][-1]:g}"] = _thin(f["points"][top],
                                                                 f["T"][-1][top])
            if ref is not None:
                f = fields["mps"]
                t = float(f["times"][-1])
                top = _top_face(scene, f["points"])
                panels[f"exact t={t:g}"] = _thin(f["points"][top], ref(f["points"][top], t))
            snapshots.append({"section": section, "title": f"{scene.id}: T at the last output",
                              "panels": panels})
            profiles.append(_centreline(scene, fields, ref))
        hist = {}
        for solver, f in fields.items():
            if f["probes"].size:
                for j, p in enumerate(scene.time.probes[:3]):
                    hist[f"{solver} at {tuple(round(c, 4) for c in p)}"] = (
                        f["probe_times"].tolist(), f["probes"][:, j].tolist())
        if hist:
            profiles.append({"title": f"{scene.id}: probe time histories", "lines": hist,
                             "xlabel": "t [s]"})
    return profiles, snapshots


def _top_face(scene, points: np.ndarray) -> np.ndarray:
    """All points in 2D; in a box the points on its top face z = L_z (the heated face)."""
    if scene.dim != 3:
        return np.ones(len(points), dtype=bool)
    return np.abs(points[:, 2] - scene.domain.size[2]) <= 1e-9 * scene.domain.extent


def _simplices(fields: dict):
    """The mesh cells a field lives on (FEM), or None (particles)."""
    cells = fields.get("cells")
    return cells if cells is not None and cells.size else None


def _centreline(scene, fields: dict, ref) -> dict:
    """T along the horizontal centreline (y = Ly/2, or y = 0 on discs) at every output time."""
    from cfcore.transfer import transfer_matrix

    dom = scene.domain
    if dom.shape in ("disc", "annulus"):
        x0, x1, y = -dom.radius, dom.radius, 0.0
    else:
        x0, x1, y = 0.0, dom.size[0], 0.5 * dom.size[1]
    xs = np.linspace(x0, x1, 201)
    line = np.stack([xs, np.full_like(xs, y)], axis=1)
    if dom.dim == 3:  # 3D scenes: the centreline of the heated top face z = L_z
        line = np.column_stack([line, np.full_like(xs, dom.size[2])])
    if dom.shape == "annulus":
        line = line[np.abs(xs) >= dom.inner_radius]
    lines = {}
    for solver, f in fields.items():
        W = transfer_matrix(f["points"][:, : line.shape[1]], line, _simplices(f))
        for k, t in enumerate(f["times"]):
            vals = W @ f["T"][k]
            lines[f"{solver} t={t:g}"] = (line[:, 0].tolist(), np.nan_to_num(vals).tolist())
    if ref is not None:
        for t in fields["mps"]["times"]:
            if t > 0 or scene.time.steady:
                lines[f"exact t={t:g}"] = (line[:, 0].tolist(), ref(line, float(t)).tolist())
    return {"title": f"{scene.id}: centreline y = {y:g} m", "lines": lines, "xlabel": "x [m]"}


def report_extras(studies: list[Study], numbers: dict[RunSpec, dict], cache: Path) -> dict:
    """Everything the report shows besides studies and the stability table."""
    from verification.errata import errata_table

    profiles, snapshots = scene_figures(studies, numbers, cache)
    return {"spectral_curves": spectral_curves(), "errata": errata_table(),
            "profiles": profiles, "snapshots": snapshots}
