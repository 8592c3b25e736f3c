"""Offscreen pyvista snapshots of 2D fields and 3D sections/isotherms, where this machine renders.

pyvista segfaults instead of raising when neither EGL nor OSMesa is present
(docs/environment.md#library-facts), so rendering is probed once in a subprocess; without it the
matplotlib figures are used.
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
from pathlib import Path

import numpy as np

PROBE = """
import pyvista as pv
p = pv.Plotter(off_screen=True, window_size=(64, 64))
p.add_mesh(pv.Sphere())
p.screenshot("{path}")
"""


@functools.lru_cache(maxsize=1)
def can_render() -> bool:
    """True when an offscreen pyvista screenshot works here (tested in a subprocess)."""
    if os.environ.get("CF_HEAT_NO_PYVISTA"):
        return False
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "probe.png"
        env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
        try:
            proc = subprocess.run([sys.executable, "-c", PROBE.format(path=out)], env=env,
                                  capture_output=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired):
            return False
        return proc.returncode == 0 and out.exists()


def snapshots(panels: dict[str, tuple[np.ndarray, np.ndarray]], title: str, path: Path) -> Path:
    """Point clouds coloured by T side by side with one colour range."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    lo = min(float(np.min(v)) for _, v in panels.values())
    hi = max(float(np.max(v)) for _, v in panels.values())
    n = len(panels)
    plotter = pv.Plotter(off_screen=True, shape=(1, n), window_size=(360 * n, 380))
    # a vertical bar right of the last panel: the horizontal one's title "T" sat on its
    # middle label (0.5 of steady-square, full report 2026-12-16)
    bar = {"fmt": "%.3g", "title": "T", "vertical": True, "position_x": 0.76,
           "position_y": 0.15, "height": 0.6, "width": 0.06, "title_font_size": 14,
           "label_font_size": 11}
    for col, (label, (pts, vals)) in enumerate(panels.items()):
        plotter.subplot(0, col)
        xyz = np.zeros((len(pts), 3))
        xyz[:, :2] = pts[:, :2]
        cloud = pv.PolyData(xyz)
        cloud["T"] = np.asarray(vals, dtype=float)
        plotter.add_mesh(cloud, scalars="T", clim=(lo, hi), cmap="inferno",
                         style="points", point_size=max(2.0, 300.0 / np.sqrt(len(pts))),
                         show_scalar_bar=col == n - 1, scalar_bar_args=bar)
        plotter.add_text(label, font_size=9)
        (x0, y0), (x1, y1) = pts[:, :2].min(axis=0), pts[:, :2].max(axis=0)
        plotter.add_text(f"x {x0:.3g} .. {x1:.3g} m, y {y0:.3g} .. {y1:.3g} m",
                         position="lower_right", font_size=7)  # no axes: the extent
        plotter.view_xy()
        plotter.camera.zoom(0.7)  # room for the bar, every panel at one scale
    plotter.add_text(title, position="lower_left", font_size=8)
    plotter.screenshot(str(path))
    plotter.close()
    return path


def volume(points: np.ndarray, T: np.ndarray, tets: np.ndarray, slice_y: float, iso: float,
           title: str, path: Path) -> Path:
    """A 3D field on tetrahedra: its section at y = slice_y (left) and the isotherm T = iso
    inside the body's outline (right), one colour range, viewed obliquely from above."""
    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    tets = np.asarray(tets, dtype=np.int64)
    cells = np.column_stack([np.full(len(tets), 4), tets]).ravel()
    grid = pv.UnstructuredGrid(cells, np.full(len(tets), pv.CellType.TETRA, dtype=np.uint8),
                               np.asarray(points, dtype=float))
    grid["T"] = np.asarray(T, dtype=float)
    clim = (float(np.min(T)), float(np.max(T)))
    # the bar's title sits above its top label: a 0.7 high bar from 0.15 put "T" on "900"
    bar = {"fmt": "%.3g", "title": "T", "vertical": True, "position_x": 0.86,
           "position_y": 0.12, "height": 0.62, "title_font_size": 14, "label_font_size": 12}
    plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=(1100, 420))
    plotter.subplot(0, 0)
    section = grid.slice(normal="y", origin=(0.0, slice_y, 0.0))
    plotter.add_mesh(section, scalars="T", clim=clim, cmap="inferno", show_scalar_bar=False)
    plotter.add_mesh(grid.outline(), color="grey")
    plotter.add_text(f"section y = {slice_y:g} m", font_size=9)
    plotter.view_xz()
    plotter.enable_parallel_projection()  # the section and the outline at one scale
    width = float(np.ptp(np.asarray(points)[:, 0]))
    plotter.camera.parallel_scale = 0.55 * width * 420 / 550  # the section's length fills it
    plotter.subplot(0, 1)
    surface = grid.contour([iso], scalars="T")
    if surface.n_points:
        plotter.add_mesh(surface, color="orange", smooth_shading=True)
    plotter.add_mesh(grid.extract_surface(algorithm=None), scalars="T", clim=clim, cmap="inferno",
                     opacity=0.35, scalar_bar_args=bar)
    plotter.add_mesh(grid.outline(), color="grey")
    plotter.add_text(f"isotherm T = {iso:.4g}", font_size=9)
    plotter.view_isometric()
    plotter.add_text(title, position="lower_left", font_size=8)
    plotter.screenshot(str(path))
    plotter.close()
    return path
