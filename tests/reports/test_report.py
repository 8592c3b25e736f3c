"""Report rendering from a results.json (reports only reads results)."""

import json

import numpy as np
import pytest

from reports.report import render_report
from reports.tables import fmt, markdown_table, text_table
from verification.studies.study import gci, observed_orders


def synthetic_results():
    h = np.array([0.1, 0.05, 0.025])
    runs = [{"resolution": int(1 / x), "h": float(x), "dt": 1e-3, "unknowns": int(1 / x) + 1,
             "error": float(3 * x**2), "wall_time": 0.01 / x} for x in h]
    study = {"name": "demo space", "scene": "erf-bar", "solver": "mps", "kind": "space",
             "norm": "relative_l2", "expected_order": 2.0, "observed_order": 2.0,
             "pairwise_orders": [2.0, 2.0], "formulation": "collocated", "integrator": "gear",
             "reference": "exact", "gate": "order 2.0 >= 1.9", "passed": True, "runs": runs,
             "note": ""}
    return {"quick": True, "generated": "now", "studies": [study], "runs": runs,
            "stability": [{"preset": "gear", "system_order": 1, "rho_inf": 0.0, "rho_s": 0.0,
                           "spectral_radius_inf": 1e-8, "observed_order": 2.0}],
            "spectral_curves": {"gear": {"omega": [0.1, 1.0, 10.0], "rho": [0.9, 0.5, 0.1]}},
            "wall_time": 1.0,
            "bench": {"headline": {"step_cost_ratio": 1.7}, "text": "table text",
                      "ivp_curves": {"erf-bar": {"GS4 gear (dt sweep)": [[0.01, 1e-3],
                                                                         [0.02, 2.5e-4]]}}}}


def test_verdicts_counted_apart_and_scene_figures_under_their_heading(tmp_path):
    """info is counted separately (never as passed); each scene group's figures follow its
    own heading, with their arrays read from the figures npz."""
    res = synthetic_results()
    info = dict(res["studies"][0], name="shown only", verdict="info", passed=False, gate="")
    res["studies"] = [dict(res["studies"][0], verdict="pass"), info]
    x = np.linspace(0.0, 1.0, 11)
    pts = np.random.default_rng(3).random((50, 2))
    np.savez(tmp_path / "figures.npz", a0=np.column_stack([x, x**2]),
             a1=np.column_stack([x, 1 - x]), a2=np.column_stack([pts, pts[:, 0]]))
    res["figure_data"] = "figures.npz"
    res["scenes"] = [
        {"scene": "s1", "section": "Scene s1 (t): one", "figures": [
            {"kind": "profile", "scene": "s1", "title": "s1: T(x)", "lines": {"a": "a0"},
             "xlabel": "x"}]},
        {"scene": "s2", "section": "Scene s2 (t): two", "figures": [
            {"kind": "snapshot", "scene": "s2", "title": "s2: T at the last output",
             "panels": {"mps": "a2"}},
            {"kind": "profile", "scene": "s2", "title": "s2: centreline", "lines": {"b": "a1"},
             "xlabel": "x"}]},
    ]
    (tmp_path / "results.json").write_text(json.dumps(res))
    html = render_report(tmp_path / "results.json", tmp_path).read_text()
    assert "2 studies: 1 passed their gates, 0 failed, 1 info (no gate)." in html
    assert "<td>INFO</td>" in html and "<td>PASS</td>" in html
    s1, s2 = html.index("Scene s1 (t): one</h2>"), html.index("Scene s2 (t): two</h2>")
    assert s1 < html.index('alt="s1: T(x)" data-scene="s1"') < s2
    assert s2 < html.index('alt="s2: T at the last output" data-scene="s2"')
    assert s2 < html.index('alt="s2: centreline" data-scene="s2"')
    md = (tmp_path / "summary.md").read_text()
    assert "1 info (no gate)" in md


def test_render_writes_self_contained_html(tmp_path):
    (tmp_path / "results.json").write_text(json.dumps(synthetic_results()))
    index = render_report(tmp_path / "results.json", tmp_path)
    html = index.read_text()
    assert html.count("<table>") >= 3
    assert html.count("data:image/png;base64,") >= 4  # convergence, wp, spectral, ivp
    assert "Performance benchmarks" in html and "<pre>table text</pre>" in html
    md = (tmp_path / "summary.md").read_text()
    assert "| demo space | erf-bar | mps |" in md
    assert len(list((tmp_path / "figures").glob("*.png"))) >= 3
    assert not list(tmp_path.glob(".report-*"))  # staging folder cleaned up


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_observed_orders_recover_slope(p):
    x = np.array([0.4, 0.2, 0.1, 0.05])
    slope, pairs = observed_orders(x, 7.0 * x**p)
    assert abs(slope - p) < 1e-12 and np.allclose(pairs, p)
    assert gci(0.01, 2.0, p) == pytest.approx(1.25 * 0.01 / (2.0**p - 1.0))


def test_tables_format_numbers():
    assert fmt(1.234567e-7) == "1.235e-07" and fmt(0.5) == "0.5" and fmt(None) == "-"
    text = text_table(["a", "b"], [[1, 2.5]])
    assert text.splitlines()[2].split() == ["1", "2.5"]
    assert markdown_table(["a"], [[3]]).splitlines()[-1] == "| 3 |"


def test_pyvista_probe_and_snapshot(tmp_path):
    from reports import pyvista_snapshots

    if not pyvista_snapshots.can_render():
        pytest.skip("no offscreen OpenGL here: the matplotlib snapshots are used")
    pts = np.random.default_rng(1).random((300, 2))
    out = pyvista_snapshots.snapshots({"a": (pts, pts[:, 0]), "b": (pts, pts[:, 1])}, "t",
                                      tmp_path / "s.png")
    assert out.stat().st_size > 1000


def _cube_field(n: int = 6):
    """A field on the tetrahedra of a unit cube (scipy's Delaunay) with a hot corner."""
    from scipy.spatial import Delaunay

    g = np.linspace(0.0, 1.0, n)
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    T = np.exp(-np.sum((pts - [1.0, 0.5, 1.0]) ** 2, axis=1) / 0.1)
    return pts, T, Delaunay(pts).simplices


def test_pyvista_volume_section_and_isotherm(tmp_path):
    """The weld-pass figure: the section's colours and the isotherm's orange reach the PNG."""
    from PIL import Image

    from reports import pyvista_snapshots

    if not pyvista_snapshots.can_render():
        pytest.skip("no offscreen OpenGL here: the matplotlib section is used")
    pts, T, tets = _cube_field()
    out = pyvista_snapshots.volume(pts, T, tets, 0.5, 0.5, "cube", tmp_path / "v.png")
    rgb = np.asarray(Image.open(out).convert("RGB"), dtype=int)
    left, right = rgb[:, : rgb.shape[1] // 2], rgb[:, rgb.shape[1] // 2:]
    orange = (right[..., 0] > 180) & (right[..., 1] > 80) & (right[..., 1] < 200) & (
        right[..., 2] < 90)
    assert orange.sum() > 200, f"isotherm pixels {orange.sum()}"
    assert (left.sum(axis=2) < 100).sum() > 1000, "the section's dark (cold) part is missing"


@pytest.mark.parametrize("pyvista_off", [True, False])
def test_volume_figures_render_with_or_without_pyvista(tmp_path, monkeypatch, pyvista_off):
    from reports import pyvista_snapshots, report

    pts, T, tets = _cube_field()
    data = {"f": np.column_stack([pts, T]), "c": tets.astype(float)}
    fig = {"field": "f", "cells": "c", "iso": 0.5, "slice_y": 0.5, "size": [1.0, 1.0, 1.0],
           "title": "cube"}
    monkeypatch.setattr(pyvista_snapshots, "can_render", lambda: not pyvista_off)
    called = []
    monkeypatch.setattr(pyvista_snapshots, "volume", lambda *a: called.append(a) or a[-1])
    report._volume_figure(fig, lambda k: np.asarray(data[k], dtype=float), tmp_path / "v.png")
    assert bool(called) is not pyvista_off
    if pyvista_off:  # the matplotlib section
        assert (tmp_path / "v.png").stat().st_size > 1000


def test_an_order_at_round_off_is_shown_not_applicable(tmp_path):
    """A study whose errors sit at round-off shows "n/a (round-off)" and the reason, in the
    gates table, the study text and the convergence figure's legend, never a number."""
    res = synthetic_results()
    note = "not applicable: differences at round-off (2 of 2 errors <= 1e-12, largest 5.40e-15)"
    flat = dict(res["studies"][0], name="flat space", observed_order=None, pairwise_orders=[],
                order_note=note, runs=[dict(r, error=e) for r, e in
                                       zip(res["studies"][0]["runs"], [1.38e-15, 5.40e-15])])
    res["studies"] = [res["studies"][0], flat]
    (tmp_path / "results.json").write_text(json.dumps(res))
    render_report(tmp_path / "results.json", tmp_path)
    md = (tmp_path / "summary.md").read_text()
    assert "| flat space | erf-bar | mps | relative_l2 | n/a (round-off) |" in md, md[:2000]
    assert f"Observed order {note}." in md
    assert "| demo space | erf-bar | mps | relative_l2 | 2 |" in md, md[:2000]
    assert (tmp_path / "figures" / "conv-flat-space.png").exists()


def test_work_precision_keeps_two_studies_that_differ_only_in_dt():
    """carey-tsai's Crank-Nicolson space studies at dt 1.25e-4 and 1e-3 share solver,
    formulation, integrator and kind: both curves are drawn, each named by its dt, in the
    ladder's order (one label had kept the second only)."""
    from reports.report import work_precision_series

    def study(dt, errors, walls):
        runs = [{"resolution": r, "wall_time": w, "error": e}
                for r, e, w in zip((100, 200, 400), errors, walls)]
        return {"name": f"ct {dt}", "scene": "carey-tsai", "solver": "mps", "kind": "space",
                "formulation": "collocated", "integrator": "crank-nicolson", "dts": [dt],
                "runs": runs}

    fine = study(1.25e-4, (3.5e-2, 2.5e-2, 1.87e-2), (0.07, 0.06, 0.11))
    thesis = study(1e-3, (3.5e-2, 2.5e-2, 1.93e-2), (0.016, 0.018, 0.023))
    gear = dict(fine, integrator="gear", name="gear")
    series = work_precision_series([fine, thesis, gear])["carey-tsai"]
    assert set(series) == {"mps collocated crank-nicolson space at dt 1.250e-04",
                           "mps collocated crank-nicolson space at dt 0.001",
                           "mps collocated gear space"}, series
    ladder = series["mps collocated crank-nicolson space at dt 1.250e-04"]
    assert [e for _, e in ladder] == [3.5e-2, 2.5e-2, 1.87e-2], ladder
