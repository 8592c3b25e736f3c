"""Report data beyond the study tables: spectral-radius curves, errata, profiles, snapshots."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cfcore.catalogue import SceneCatalogue
from cfcore.presets import get_preset, list_presets
from cfcore.transfer import transfer_matrix
from verification.diagnostics.errata import errata_table
from verification.exact.references import reference_for
from verification.studies.executor import RunSpec, load_fields
from verification.studies.study import Study

MAX_PANEL_POINTS = 6000


def spectral_curves(n: int = 60) -> dict:
    """Spectral radius against Omega = lambda dt for every preset (first and second order)."""
    omega = np.logspace(-2, 6, n)
    curves = {}
    for info in list_presets():
        preset = get_preset(getattr(info, "example", info.name))
        scheme = preset.scheme
        if hasattr(scheme, "spectral_radius"):
            curves[preset.name] = {"omega": omega.tolist(),
                                   "rho": [float(scheme.spectral_radius(w)) for w in omega]}
    return curves


class FigureData:
    """The arrays behind the report's figures, kept out of results.json: each series is
    stored under a key of one npz file and the figure lists its keys."""

    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}

    def put(self, *columns) -> str:
        """Store columns as one float32 array; return its key."""
        key = f"a{len(self.arrays)}"
        self.arrays[key] = np.asarray(np.column_stack([np.asarray(c, dtype=float).ravel()
                                                       for c in columns]), dtype=np.float32)
        return key

    def save(self, path: Path) -> None:
        """Write every array to one compressed npz file."""
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **self.arrays)


def _thin(data: FigureData, points: np.ndarray, values: np.ndarray) -> str:
    step = max(1, len(points) // MAX_PANEL_POINTS)
    return data.put(points[::step, 0], points[::step, 1], values[::step])


def _scene_study(studies: list[Study]) -> dict[str, Study]:
    """One agreement study per scene (the scene run where there are two): one figure set."""
    chosen: dict[str, Study] = {}
    for st in studies:
        if st.kind == "agreement" and (st.scene not in chosen or st.name.endswith("MPS vs FEM")):
            chosen[st.scene] = st
    return chosen


def scene_figures(studies: list[Study], numbers: dict[RunSpec, dict], cache: Path,
                  data: FigureData) -> list[dict]:
    """Per scene, in one group under its heading: 1D profiles (MPS, FEM, exact) at every
    output time, or the 2D snapshots at the last output time and the centreline; then the
    probe time histories of both solvers. Every figure records its scene."""
    cat = SceneCatalogue()
    groups = []
    chosen = _scene_study(studies)
    for scene_id in [i for i in cat.ids() if i in chosen]:  # catalogue order
        st = chosen[scene_id]
        scene = cat.get(scene_id)
        specs = st.specs()[-2:]
        fields = {s.solver: load_fields(cache, numbers[s]["key"]) for s in specs}
        ref = reference_for(scene)
        if scene.dim == 1:
            figures = [_profiles(scene, fields, ref, data)]
        else:
            figures = [_snapshots(scene, fields, ref, data), _centreline(scene, fields, ref, data)]
            if scene.dim == 3 and "fem" in fields and any(
                    s.shape == "goldak" for s in scene.sources):
                figures.append(_volume(scene, fields["fem"], data))
        figures += _probe_histories(scene, fields, data)
        for fig in figures:
            fig["scene"] = scene.id
        errors = {s.solver: {k: v for k, v in (numbers[s].get("errors") or {}).items()
                             if k.startswith("t=") or k == "steady"} for s in specs}
        groups.append({"scene": scene.id, "study": st.name, "figures": figures,
                       "errors": errors, "resolution": numbers[specs[0]]["resolution"],
                       "dt": numbers[specs[0]]["dt"],
                       "section": f"Scene {scene.id} ({scene.thesis_ref}): {scene.title}"})
    return groups


def _when(scene, t: float) -> str:
    """A curve's time label: "steady" for a steady scene (its one output is not a time)."""
    return "steady" if scene.time.steady else f"t={float(t):g}"


def _profiles(scene, fields: dict, ref, data: FigureData) -> dict:
    """1D: T(x) of each solver at every output time, and the exact one at t > 0."""
    lines = {}
    for solver, f in fields.items():
        order = np.argsort(f["points"][:, 0])
        for k, t in enumerate(f["times"]):
            lines[f"{solver} {_when(scene, t)}"] = data.put(f["points"][order, 0],
                                                            f["T"][k][order])
    if ref is not None:
        x = np.linspace(0.0, scene.domain.size[0], 801)[:, None]
        for t in fields["mps"]["times"]:
            if t > 0 or scene.time.steady:
                lines[f"exact {_when(scene, t)}"] = data.put(x[:, 0], ref(x, float(t)))
    return {"kind": "profile", "title": f"{scene.id}: T(x) MPS / FEM / exact",
            "lines": lines, "xlabel": "x [m]"}


def _snapshots(scene, fields: dict, ref, data: FigureData) -> dict:
    """2D and 3D (top face): T of each solver and the exact T at the last output time."""
    panels = {}
    for solver, f in fields.items():
        top = _top_face(scene, f["points"])
        panels[f"{solver} {_when(scene, f['times'][-1])}"] = _thin(data, f["points"][top],
                                                         f["T"][-1][top])
    if ref is not None:
        f = fields["mps"]
        t = float(f["times"][-1])
        top = _top_face(scene, f["points"])
        panels[f"exact {_when(scene, t)}"] = _thin(data, f["points"][top],
                                                   ref(f["points"][top], t))
    where = f" (top face z = {scene.domain.size[2]:g} m)" if scene.dim == 3 else ""
    return {"kind": "snapshot", "title": f"{scene.id}: T at the last output{where}",
            "panels": panels}


def _probe_histories(scene, fields: dict, data: FigureData) -> list[dict]:
    """The time histories at the first three probes of both solvers ([] without probes)."""
    hist = {}
    for solver, f in fields.items():
        # a steady run has one sample: its "history" drew an empty figure (steady-square)
        if f["probes"].size and len(f["probe_times"]) >= 2:
            for j, p in enumerate(scene.time.probes[:3]):
                where = ", ".join(f"{c:.4g}" for c in p)  # 1D: "x = 0.1 m", not "(0.1,)"
                where = f"x = {where} m" if len(p) == 1 else f"({where}) m"
                hist[f"{solver} at {where}"] = data.put(
                    f["probe_times"], f["probes"][:, j])
    if not hist:
        return []
    return [{"kind": "profile", "title": f"{scene.id}: probe time histories", "lines": hist,
             "xlabel": "t [s]"}]


def _top_face(scene, points: np.ndarray) -> np.ndarray:
    """All points in 2D; in a box the points on its top face z = L_z (the heated face)."""
    if scene.dim != 3:
        return np.ones(len(points), dtype=bool)
    return np.abs(points[:, 2] - scene.domain.size[2]) <= 1e-9 * scene.domain.extent


def _volume(scene, f: dict, data: FigureData) -> dict:
    """A weld pass's last FEM field on its tetrahedra, for the report's 3D snapshots: the
    longitudinal section through the source's line and an isotherm at half the peak rise
    (the melt-pool-like surface)."""
    T = f["T"][-1]
    T0 = float(scene.initial.T)
    src = scene.sources[0].position_at(float(f["times"][-1]))
    return {"kind": "volume", "title": f"{scene.id}: section y = {src[1]:g} m and the "
                                       f"isotherm T0 + (T_max - T0) / 2 (FEM P1)",
            "field": data.put(f["points"][:, 0], f["points"][:, 1], f["points"][:, 2], T),
            "cells": data.put(*np.asarray(f["cells"]).T), "iso": T0 + 0.5 * (T.max() - T0),
            "slice_y": float(src[1]), "size": [float(v) for v in scene.domain.size]}


def _simplices(fields: dict):
    """The mesh cells a field lives on (FEM), or None (particles)."""
    cells = fields.get("cells")
    return cells if cells is not None and cells.size else None


def _centreline(scene, fields: dict, ref, data: FigureData) -> dict:
    """T along the horizontal centreline (y = Ly/2, or y = 0 on discs) at every output time."""
    dom = scene.domain
    if dom.shape in ("disc", "annulus"):
        x0, x1, y = -dom.radius, dom.radius, 0.0
    else:
        x0, x1, y = 0.0, dom.size[0], 0.5 * dom.size[1]
    xs = np.linspace(x0, x1, 201)
    line = np.stack([xs, np.full_like(xs, y)], axis=1)
    if dom.dim == 3:  # 3D scenes: the centreline of the heated top face z = L_z
        line = np.column_stack([line, np.full_like(xs, dom.size[2])])
    # an annulus's hole holds no body: NaN there breaks the plotted line (dropping the points
    # drew a straight segment across the hole)
    body = np.abs(xs) >= dom.inner_radius if dom.shape == "annulus" else np.ones(len(xs), bool)

    def on_line(values_in_body) -> np.ndarray:
        out = np.full(len(xs), np.nan)
        out[body] = values_in_body
        return out

    lines = {}
    for solver, f in fields.items():
        W = transfer_matrix(f["points"][:, : line.shape[1]], line[body], _simplices(f))
        for k, t in enumerate(f["times"]):
            vals = np.nan_to_num(W @ f["T"][k])
            lines[f"{solver} {_when(scene, t)}"] = data.put(xs, on_line(vals))
    if ref is not None:
        for t in fields["mps"]["times"]:
            if t > 0 or scene.time.steady:
                exact = ref(line[body], float(t))
                lines[f"exact {_when(scene, t)}"] = data.put(xs, on_line(exact))
    where = f", top face z = {dom.size[2]:g} m" if dom.dim == 3 else ""
    return {"kind": "profile", "title": f"{scene.id}: centreline y = {y:g} m{where}",
            "lines": lines, "xlabel": "x [m]"}


FIGURE_DATA = "figures.npz"


def report_extras(studies: list[Study], numbers: dict[RunSpec, dict], cache: Path,
                  out: Path) -> dict:
    """Everything the report shows besides studies and the stability table; the figures'
    arrays go to out/figures.npz (results.json keeps numbers, not fields)."""
    data = FigureData()
    groups = scene_figures(studies, numbers, cache, data)
    data.save(Path(out) / FIGURE_DATA)
    return {"spectral_curves": spectral_curves(), "errata": errata_table(),
            "scenes": groups, "figure_data": FIGURE_DATA}
