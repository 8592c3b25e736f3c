"""Report figures match their headings: curve colours, holes, steady runs, 3D faces."""

import numpy as np
import pytest
from matplotlib.colors import to_hex

from cfcore.catalogue import SceneCatalogue
from reports.figures import curve_styles, long_triangles
from verification.studies.extras import FigureData, _centreline, _probe_histories, _snapshots


def test_same_time_same_colour_and_a_style_per_solver():
    times = [0.25, 1, 1.5, 2.5, 3.5, 4, 5, 6, 7, 8, 9, 10]  # 12 families: past one cycle
    labels = [f"{s} t={t:g}" for s in ("mps", "fem", "exact") for t in times]
    st = curve_styles(labels)
    colours = {lab: to_hex(st[lab]["color"]) for lab in labels}
    for t in times:
        trio = {colours[f"{s} t={t:g}"] for s in ("mps", "fem", "exact")}
        assert len(trio) == 1, (t, trio)
    assert len({colours[f"mps t={t:g}"] for t in times}) == len(times), colours
    assert [st[f"{s} t=1"]["linestyle"] for s in ("mps", "fem", "exact")] == ["-", ":", "--"]


def _ring(r_in, r_out, n):
    pts = []
    for r in np.linspace(r_in, r_out, n):
        m = max(8, int(2 * np.pi * r / ((r_out - r_in) / (n - 1))))
        a = np.linspace(0.0, 2 * np.pi, m, endpoint=False)
        pts.append(np.column_stack([r * np.cos(a), r * np.sin(a)]))
    return np.vstack(pts)


@pytest.mark.parametrize("r_in, masked", [(0.05, True), (0.0, False)])
def test_triangles_bridging_a_hole_are_masked(r_in, masked):
    """annulus-cattaneo's snapshot drew its hole filled (tripcolor's Delaunay triangles
    interpolated across it); a full disc keeps every triangle."""
    import matplotlib.tri as mtri

    pts = _ring(r_in, 0.1, 13) if r_in else np.vstack([[0.0, 0.0], _ring(0.1 / 12, 0.1, 12)])
    tri = mtri.Triangulation(pts[:, 0], pts[:, 1])
    mask = long_triangles(tri)
    centre = pts[tri.triangles].mean(axis=1)
    r = np.hypot(centre[:, 0], centre[:, 1])
    kept_in_hole = int(np.sum(~mask & (r < r_in - 1e-3)))
    assert kept_in_hole == 0, f"{kept_in_hole} triangles drawn inside the hole"
    assert bool(mask.any()) == masked, f"{int(mask.sum())} of {len(mask)} masked"
    assert np.mean(mask) < 0.2, f"{np.mean(mask):.2f} of the triangles masked"


def _fields(scene, points, times, probes=True):
    T = np.array([np.full(len(points), 1.0 + t) for t in times])
    p = np.ones((len(times), 3)) if probes else np.zeros((len(times), 0))
    return {"points": points, "T": T, "times": np.asarray(times, float),
            "probe_times": np.asarray(times, float), "probes": p, "cells": None}


def test_a_steady_run_draws_no_probe_history():
    """steady-square's 'probe time histories' was an empty figure: one sample per probe."""
    scene = SceneCatalogue().get("steady-square")
    pts = np.random.default_rng(0).random((50, 2))
    data = FigureData()
    assert _probe_histories(scene, {"mps": _fields(scene, pts, [0.0])}, data) == []
    hist = _probe_histories(scene, {"mps": _fields(scene, pts, [0.0, 1.0])}, data)
    assert len(hist) == 1 and len(hist[0]["lines"]) == 3, hist


def test_the_annulus_centreline_breaks_at_the_hole():
    scene = SceneCatalogue().get("annulus-cattaneo")
    dom = scene.domain
    pts = _ring(dom.inner_radius, dom.radius, 9)
    data = FigureData()
    fig = _centreline(scene, {"mps": _fields(scene, pts, [0.0, 5.0])}, None, data)
    x, y = data.arrays[fig["lines"]["mps t=5"]].T
    gap = np.isnan(y)
    assert gap[np.abs(x) < dom.inner_radius - 1e-6].all(), y  # the whole hole is a gap
    assert (np.abs(x[gap]) <= dom.inner_radius + 1e-6).all(), x[gap]  # and only the hole
    assert np.allclose(y[~gap], 6.0, atol=1e-5), y[~gap]


def test_3d_figures_name_the_face_they_show():
    scene = SceneCatalogue().get("gaussian-block")
    lz = scene.domain.size[2]
    g = np.linspace(0.0, 1.0, 4)
    pts = np.array([[x * scene.domain.size[0], y * scene.domain.size[1], z * lz]
                    for x in g for y in g for z in g])
    data = FigureData()
    fields = {"mps": _fields(scene, pts, [0.0, 1.0])}
    assert _snapshots(scene, fields, None, data)["title"].endswith(f"(top face z = {lz:g} m)")
    assert _centreline(scene, fields, None, data)["title"].endswith(f"top face z = {lz:g} m")


def test_a_steady_scene_labels_its_curves_steady_not_t0():
    """steady-square's centreline legend read "mps t=0": its one output is not a time."""
    scene = SceneCatalogue().get("steady-square")
    pts = np.random.default_rng(1).random((60, 2))
    data = FigureData()
    fig = _centreline(scene, {"mps": _fields(scene, pts, [0.0])}, lambda x, t: x[:, 0], data)
    assert set(fig["lines"]) == {"mps steady", "exact steady"}, fig["lines"]
    panels = _snapshots(scene, {"mps": _fields(scene, pts, [0.0])}, None, data)["panels"]
    assert set(panels) == {"mps steady"}, panels
    transient = SceneCatalogue().get("annulus-cattaneo")
    ring = _ring(transient.domain.inner_radius, transient.domain.radius, 9)
    fig = _centreline(transient, {"mps": _fields(transient, ring, [0.0, 5.0])}, None, data)
    assert set(fig["lines"]) == {"mps t=0", "mps t=5"}, fig["lines"]


def test_convergence_axis_labelled_at_the_refinement(tmp_path):
    """Inside one decade log axes labelled minor ticks (3e-2 and 4e-2 overlapped); the x
    ticks are now the study's own h values."""
    from reports.figures import convergence_plot

    study = {"name": "s", "solver": "mps", "kind": "space", "observed_order": 2.0,
             "expected_order": 2, "runs": [{"h": h, "error": h * h} for h in
                                          (0.05, 0.025, 0.0125, 0.00625)]}
    import matplotlib.pyplot as plt

    captured = {}
    real_close = plt.close
    plt.close = lambda fig: captured.setdefault("fig", fig)
    try:
        convergence_plot(study, tmp_path / "c.png")
    finally:
        plt.close = real_close
    ax = captured["fig"].axes[0]
    labels = [t.get_text() for t in ax.get_xticklabels()]
    assert labels == ["0.00625", "0.0125", "0.025", "0.05"], labels
    real_close(captured["fig"])



def test_every_gs4_preset_curve_has_its_own_style():
    """The spectral-radius figure's 20 presets: 20 different (colour, line style) pairs."""
    from reports.figures import distinct_styles

    labels = [f"preset {i}" for i in range(20)]
    styles = distinct_styles(labels)
    pairs = {(s["color"], s["linestyle"]) for s in styles.values()}
    assert len(pairs) == len(labels), f"{len(pairs)} styles for {len(labels)} curves"


@pytest.mark.parametrize("scene_id,label", [("carey-tsai", "mps at x = 0.1 m"),
                                            ("square-path-fourier", "mps at (0.025, 0.025) m")])
def test_probe_legends_name_the_point_with_its_unit(scene_id, label):
    """1D probes read "x = 0.1 m" (the legend had shown the tuple "(0.1,)")."""
    scene = SceneCatalogue().get(scene_id)
    pts = np.random.default_rng(0).random((20, scene.dim))
    hist = _probe_histories(scene, {"mps": _fields(scene, pts, [0.0, 1.0])}, FigureData())
    assert label in hist[0]["lines"], list(hist[0]["lines"])
