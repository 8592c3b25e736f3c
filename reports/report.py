"""Render results.json into summary.md and a self-contained index.html (reads results only)."""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections import Counter
from pathlib import Path

from reports import pyvista_snapshots
from reports.figures import (
    convergence_plot,
    field_snapshots,
    profile_plot,
    spectral_radius_plot,
    work_precision_plot,
)
from reports.html import embed_png, paragraph, render_page
from reports.tables import fmt, html_table, markdown_table

STUDY_HEADERS = ["resolution", "h", "dt", "unknowns", "error", "wall time [s]"]


OSCILLATION = ("tv_excess", "overshoot_all_steps", "undershoot_all_steps")


def _study_rows(study: dict) -> list[list]:
    return [[r["resolution"], r["h"], r["dt"], r["unknowns"], r["error"], r["wall_time"]]
            for r in study["runs"]]


def _oscillation_table(doc: _Doc, study: dict) -> None:
    """Front studies: total-variation excess and extrema over every step, per run."""
    runs = [r for r in study["runs"] if (r.get("errors") or {}).get("tv_excess") is not None]
    if not runs:
        return
    doc.text("Oscillations over every step (against the exact solution at the same points): "
             "tv_excess = the largest increase of the total variation over the exact one.")
    doc.table(["resolution", "dt", *OSCILLATION],
              [[r["resolution"], r["dt"], *(r["errors"].get(k) for k in OSCILLATION)]
               for r in runs])


def _output_time_table(doc: _Doc, study: dict) -> None:
    """The finest run's errors at every output time (not only the last)."""
    runs = [r for r in study["runs"] if r.get("errors")]
    if not runs:
        return
    errs = runs[-1]["errors"]
    times = [k for k in errs if k.startswith("t=") and isinstance(errs[k], dict)]
    if len(times) < 2:
        return
    cols = ["relative_l2", "l1", "max", "surface_flux_error"]
    cols = [c for c in cols if any(c in errs[t] for t in times)]
    doc.text(f"Finest run (resolution {runs[-1]['resolution']}, dt {fmt(runs[-1]['dt'])}): "
             "errors at every output time.")
    doc.table(["time", *cols], [[t[2:], *(errs[t].get(c) for c in cols)] for t in times])


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text).strip("-")[:80]


class _Doc:
    """Collects each section twice: Markdown (figures linked) and HTML (figures embedded)."""

    def __init__(self, fig_dir: Path):
        self.md: list[str] = []
        self.html: list[tuple[str, list[str]]] = []
        self.fig_dir = fig_dir

    def section(self, title: str) -> None:
        self.md.append(f"\n## {title}\n")
        self.html.append((title, []))

    def text(self, s: str) -> None:
        self.md.append(s + "\n")
        self.html[-1][1].append(paragraph(s))

    def table(self, headers, rows) -> None:
        self.md.append(markdown_table(headers, rows) + "\n")
        self.html[-1][1].append(html_table(headers, rows))

    def figure(self, path: Path, alt: str, scene: str = "") -> None:
        self.md.append(f"![{alt}](figures/{path.name})\n")
        self.html[-1][1].append(embed_png(path, alt, scene))


def _stability(doc: _Doc, results: dict) -> None:
    doc.section("GS4 presets: spectral radius and order")
    rows = [[r["preset"], r["system_order"], r["rho_inf"], r["rho_s"], r["spectral_radius_inf"],
             r["observed_order"]] for r in results.get("stability", [])]
    doc.table(["preset", "system order", "rho_inf", "rho_s", "spectral radius (Ω=1e8)",
               "observed order"], rows)
    curves = results.get("spectral_curves")
    if curves:
        path = spectral_radius_plot({k: (v["omega"], v["rho"]) for k, v in curves.items()},
                                    doc.fig_dir / "spectral-radius.png")
        doc.figure(path, "GS4 spectral radius")


def verdict(study: dict) -> str:
    """pass | fail | info (results written before verdicts existed: from `passed`)."""
    return study.get("verdict") or ("pass" if study.get("passed") else "fail")


def verdict_counts(studies: list[dict]) -> str:
    """One sentence counting the studies that passed, failed and hold no gate."""
    n = {v: sum(1 for s in studies if verdict(s) == v) for v in ("pass", "fail", "info")}
    return (f"{len(studies)} studies: {n['pass']} passed their gates, {n['fail']} failed, "
            f"{n['info']} info (no gate).")


def order_cell(study: dict):
    """The observed order for the gates table: the number, or "n/a (round-off)" when the
    study's errors sit at round-off (`verification.studies.study.fitted_orders`)."""
    if study["observed_order"] is None and study.get("order_note"):
        return "n/a (round-off)"
    return study["observed_order"]


def _order_text(study: dict) -> str:
    if study.get("order_note"):
        return f"Observed order {study['order_note']}. "
    if study["observed_order"] is None:
        return ""
    return (f"Observed order {fmt(study['observed_order'])} (pairwise "
            + ", ".join(fmt(p) for p in study["pairwise_orders"]) + "). ")


def _studies(doc: _Doc, results: dict) -> None:
    studies = results.get("studies", [])
    doc.section("Verification gates")
    doc.text(verdict_counts(studies) + " A study marked info holds nothing (no gate): it is "
             "shown for reference and never counted as passed.")
    doc.table(["study", "scene", "solver", "norm", "observed order", "expected", "gate",
               "verdict"],
              [[s["name"], s["scene"], s["solver"], s["norm"], order_cell(s),
                s["expected_order"], s["gate"], verdict(s).upper()] for s in studies])
    for s in studies:
        if s["kind"] == "agreement":  # shown in the per-scene sections
            continue
        doc.section(f"Study: {s['name']}")
        doc.text(f"scene {s['scene']}, solver {s['solver']}"
                 + (f", formulation {s['formulation']}" if s.get("formulation") else "")
                 + (f", integrator {s['integrator']}" if s.get("integrator") else "")
                 + f", {s['kind']} study, norm {s['norm']}, reference {s['reference']}. "
                 + _order_text(s)
                 + (f"GCI {fmt(s.get('gci'))}. " if s.get("gci") is not None else "")
                 + s.get("note", ""))
        doc.table(STUDY_HEADERS, _study_rows(s))
        if s["kind"] in ("space", "time"):
            _output_time_table(doc, s)
            _oscillation_table(doc, s)
        if s["kind"] in ("space", "time") and (s["observed_order"] is not None
                                               or s.get("order_note")):
            path = convergence_plot(s, doc.fig_dir / f"conv-{_slug(s['name'])}.png")
            doc.figure(path, s["name"])


def work_precision_series(studies: list[dict]) -> dict[str, dict[str, list]]:
    """{scene: {label: [(wall_time, error) per run, in the study's ladder order]}} of the
    space and time studies; two studies with the same solver, formulation, integrator and
    kind (carey-tsai's Crank-Nicolson at dt 1.25e-4 and 1e-3) are told apart by their
    fixed dt (space) or resolution (time): one label had kept only the last of them."""
    curves = [(s, " ".join(str(x) for x in (s["solver"], s.get("formulation") or "",
                                            s.get("integrator") or "", s["kind"]) if x))
              for s in studies if s["kind"] in ("space", "time")]
    count = Counter((s["scene"], label) for s, label in curves)
    by_scene: dict[str, dict[str, list]] = {}
    for s, label in curves:
        if count[s["scene"], label] > 1:
            label += _fixed(s)
        by_scene.setdefault(s["scene"], {})[label] = [(r["wall_time"], r["error"])
                                                       for r in s["runs"] if r["error"]]
    return by_scene


def _fixed(study: dict) -> str:
    """What a space study holds fixed (its dt) or a time study (its resolution)."""
    if study["kind"] == "time":
        return f" at resolution {(study.get('resolutions') or ['-'])[0]}"
    return f" at dt {fmt((study.get('dts') or [None])[0])}"


def _work_precision(doc: _Doc, results: dict) -> None:
    by_scene = work_precision_series(results.get("studies", []))
    if not by_scene:
        return
    norms = {s["scene"]: s["norm"] for s in results.get("studies", [])
             if s["kind"] in ("space", "time")}
    doc.section("Work-precision (error against wall time)")
    for scene, series in by_scene.items():
        path = work_precision_plot(series, scene, doc.fig_dir / f"wp-{_slug(scene)}.png",
                                   ylabel=f"{norms[scene]} error", ladder=True)
        doc.figure(path, f"work-precision {scene}")


def _errata(doc: _Doc, results: dict) -> None:
    """The errata table, and ours / the thesis's variant / exact for one quantity each."""
    errata = results.get("errata")
    if errata:
        doc.section("Thesis errata and their measured effect")
        doc.table(["erratum", "what", "ours", "thesis", "measured effect"],
                  [[e["id"], e["what"], e.get("ours"), e.get("thesis"), e.get("effect", "")]
                   for e in errata])
        same = [e for e in errata if "ours_value" in e]
        if same:  # one quantity of one scene: ours, the thesis's variant, the exact solution
            doc.table(["erratum", "scene", "quantity", "ours", "thesis's variant", "exact"],
                      [[e["id"], e["scene"], e["quantity"], e["ours_value"], e["thesis_value"],
                        e["exact_value"]] for e in same])


def _extras(doc: _Doc, results: dict) -> None:
    """The errata, then per scene its agreement, errors and figures."""
    _errata(doc, results)
    import numpy as np

    agreement: dict[str, list] = {}
    for s in results.get("studies", []):
        if s["kind"] == "agreement":
            agreement.setdefault(s["scene"], []).append(s)
    data_name = results.get("figure_data")
    data = {}
    if data_name and (Path(results["_dir"]) / data_name).exists():
        with np.load(Path(results["_dir"]) / data_name) as npz:
            data = {k: npz[k] for k in npz.files}

    def series(key: str) -> np.ndarray:
        return np.asarray(data[key], dtype=float)

    # pyvista (slower, ~1 s an image) for the full report where it renders; matplotlib else
    use_pyvista = not results.get("quick") and pyvista_snapshots.can_render()
    for group in results.get("scenes", []):
        doc.section(group["section"])
        for st in agreement.get(group["scene"], []):
            runs = "; ".join(f"resolution {r['resolution']}: {fmt(r['error'])} (wall time MPS "
                             f"{fmt(r['wall_time'])} s, FEM {fmt(r['wall_time_other'])} s)"
                             for r in st["runs"])
            doc.text(f"{st['name']}, relative L2 difference at the last output time: {runs}. "
                     f"Verdict {verdict(st)}: {st['gate']}.")
        _scene_errors(doc, group)
        for fig in group["figures"]:
            path = doc.fig_dir / f"{_slug(fig['title'])}.png"
            if fig["kind"] == "volume":
                _volume_figure(fig, series, path)
            elif fig["kind"] == "snapshot":
                panels = {k: (series(v)[:, :2], series(v)[:, 2])
                          for k, v in fig["panels"].items()}
                if use_pyvista:
                    pyvista_snapshots.snapshots(panels, fig["title"], path)
                else:
                    field_snapshots(panels, fig["title"], path)
            else:
                lines = {k: (series(v)[:, 0], series(v)[:, 1]) for k, v in fig["lines"].items()}
                profile_plot(lines, fig["title"], fig.get("xlabel", "x"), path)
            doc.figure(path, fig["title"], scene=fig["scene"])


def _volume_figure(fig: dict, series, path: Path) -> None:
    """pyvista's section and isotherm where it renders (CF_HEAT_NO_PYVISTA=1 disables it),
    else the section's points coloured by T (matplotlib)."""
    import numpy as np

    field = series(fig["field"])
    points, T = field[:, :3], field[:, 3]
    if pyvista_snapshots.can_render():
        cells = series(fig["cells"]).astype(np.int64)
        pyvista_snapshots.volume(points, T, cells, fig["slice_y"], fig["iso"], fig["title"],
                                 path)
        return
    dist = np.abs(points[:, 1] - fig["slice_y"])  # the layer of nodes nearest the section
    near = dist <= dist.min() + 1e-9 * fig["size"][1]
    field_snapshots({f"section y = {fig['slice_y']:g} m": (points[near][:, [0, 2]], T[near])},
                    fig["title"], path)


def _scene_errors(doc: _Doc, group: dict) -> None:
    """Each solver's error against the exact solution at every output time."""
    errors = group.get("errors") or {}
    times = sorted({t for e in errors.values() for t in e},
                   key=lambda t: float(t[2:]) if t.startswith("t=") else 0.0)
    if not times:
        return
    cols = [(solver, c) for solver in errors for c in ("relative_l2", "max", "surface_flux_error")
            if any(c in (errors[solver].get(t) or {}) for t in times)]
    doc.text(f"Errors against the exact solution at every output time (resolution "
             f"{group.get('resolution')}, dt {fmt(group.get('dt'))}).")
    doc.table(["time", *(f"{solver} {c}" for solver, c in cols)],
              [[t[2:] if t.startswith("t=") else t,
                *((errors[solver].get(t) or {}).get(c) for solver, c in cols)] for t in times])


def _bench(doc: _Doc, results: dict) -> None:
    bench = results.get("bench")
    if not bench:
        return
    from html import escape

    doc.section("Performance benchmarks (ratios measured in the same run)")
    doc.table(["measure", "value"], [[k, v] for k, v in bench["headline"].items()])
    doc.md.append("```\n" + bench["text"] + "\n```\n")
    doc.html[-1][1].append(f"<pre>{escape(bench['text'])}</pre>")
    if bench.get("ivp_curves"):  # verification/bench/ivp.py: what the curves measure
        doc.text("GS4 against scipy solve_ivp: error of T at the final time against the exact "
                 "solution (relative L2; relative L1 for carey-tsai's front), so space and "
                 "time error both count; integration CPU time on one thread; one curve per "
                 "method and resolution, in its dt or tolerance order.")
    for scene, series in bench.get("ivp_curves", {}).items():
        path = work_precision_plot(series, f"{scene}: GS4 vs scipy solve_ivp",
                                   doc.fig_dir / f"ivp-{_slug(scene)}.png",
                                   ylabel="error against the exact solution", ladder=True,
                                   xlabel="CPU time, one thread [s]")
        doc.figure(path, f"GS4 vs solve_ivp {scene}")
    from reports.bench_figures import time_to_error_section

    time_to_error_section(doc, results)


def render_report(results_json: Path, out: Path) -> Path:
    """Write out/summary.md, out/index.html and out/figures/ atomically; return index.html."""
    results = json.loads(Path(results_json).read_text())
    results["_dir"] = str(Path(results_json).parent)  # figure arrays live next to it
    out = Path(out)
    staging = Path(tempfile.mkdtemp(dir=out, prefix=".report-"))
    fig_dir = staging / "figures"
    fig_dir.mkdir()
    doc = _Doc(fig_dir)
    doc.section("Overview")
    studies = results.get("studies", [])
    doc.text(f"{'Quick' if results.get('quick') else 'Full'} matrix generated "
             f"{results.get('generated')}: {verdict_counts(studies)} "
             f"{len(results.get('runs', []))} runs, wall time "
             f"{fmt(results.get('wall_time'))} s. Reproduce with `python -m verification all"
             f"{' --quick' if results.get('quick') else ''}`.")
    prov = results.get("provenance")
    if prov:
        doc.text("Provenance: " + ", ".join(f"{k} {v}" for k, v in prov.items()) + ".")
    _studies(doc, results)
    _work_precision(doc, results)
    _stability(doc, results)
    _bench(doc, results)
    _extras(doc, results)
    title = "C/F heat conduction: MPS vs FEM vs exact, verification report"
    (staging / "summary.md").write_text(f"# {title}\n" + "\n".join(doc.md))
    (staging / "index.html").write_text(render_page(title, doc.html))
    old_figs = out / "figures"
    if old_figs.exists():
        shutil.rmtree(old_figs)
    os.replace(fig_dir, old_figs)
    for name in ("summary.md", "index.html"):
        os.replace(staging / name, out / name)
    shutil.rmtree(staging, ignore_errors=True)
    return out / "index.html"
