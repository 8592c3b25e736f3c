"""Offscreen pyvista snapshots of 2D fields, used when this machine can render.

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
    for col, (label, (pts, vals)) in enumerate(panels.items()):
        plotter.subplot(0, col)
        xyz = np.zeros((len(pts), 3))
        xyz[:, :2] = pts[:, :2]
        cloud = pv.PolyData(xyz)
        cloud["T"] = np.asarray(vals, dtype=float)
        plotter.add_mesh(cloud, scalars="T", clim=(lo, hi), cmap="inferno",
                         style="points", point_size=max(2.0, 300.0 / np.sqrt(len(pts))),
                         show_scalar_bar=col == n - 1,
                         scalar_bar_args={"fmt": "%.3g", "title": "T"})
        plotter.add_text(label, font_size=9)
        plotter.view_xy()
    plotter.add_text(title, position="lower_left", font_size=8)
    plotter.screenshot(str(path))
    plotter.close()
    return path
