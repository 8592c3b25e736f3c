"""Figures from results: convergence, work-precision, spectral radius, profiles (matplotlib).

Each function takes plain data read from results.json and writes one PNG; none runs a solver.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import matplotlib.tri as mtri  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _ticks_at(ax, x: np.ndarray) -> None:
    """Label the x axis at the refinement's own h or dt (log axes label minor ticks inside
    one decade, and 3e-2 and 4e-2 overlapped); the values are the table's."""
    x = np.unique(x[np.isfinite(x) & (x > 0)])
    if not 1 < len(x) <= 10:
        return
    ax.xaxis.set_major_locator(matplotlib.ticker.FixedLocator(x))
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.xaxis.set_major_formatter(matplotlib.ticker.FixedFormatter([f"{v:.3g}" for v in x]))
    ax.tick_params(axis="x", labelsize=8, labelrotation=30)


def convergence_plot(study: dict, path: Path) -> Path:
    """Log-log error against h (space) or dt (time) with a reference slope."""
    runs = [r for r in study["runs"] if r.get("error") is not None and r["error"] > 0]
    x_key = "dt" if study.get("kind") == "time" else "h"
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    x = np.array([r[x_key] for r in runs], dtype=float)
    e = np.array([r["error"] for r in runs], dtype=float)
    if len(x):
        p_obs = study.get("observed_order")
        obs = (("n/a, round-off" if study.get("order_note") else "-") if p_obs is None
               else f"{p_obs:.3f}")
        ax.loglog(x, e, "o-", label=f"{study['solver']} (observed {obs})")
        p = study.get("expected_order")
        if p:
            ax.loglog(x, e[0] * (x / x[0]) ** p, "k--", lw=0.8, label=f"slope {p}")
    _ticks_at(ax, x)
    ax.set_xlabel("dt [s]" if x_key == "dt" else "h [m]")
    ax.set_ylabel(study.get("norm", "error"))
    ax.set_title(study["name"], fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def work_precision_plot(series: dict[str, Sequence[tuple[float, float]]], title: str,
                        path: Path, ylabel: str = "error", ladder: bool = False,
                        xlabel: str = "wall time [s]") -> Path:
    """Error against wall time, one line per method: {label: [(wall_time, error), ...]},
    joined in wall-time order, or in the given (refinement) order when `ladder`: sorted by
    time, a ladder whose times are not monotone (a few ms, noisy) drew its errors as a
    zigzag, an error that seemed to rise with the refinement."""
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    for label, pts in series.items():
        pts = [(w, e) for w, e in pts if e and e > 0 and w > 0]
        pts = pts if ladder else sorted(pts)
        if pts:
            w, e = zip(*pts)
            ax.loglog(w, e, "o-", label=label)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def spectral_radius_plot(curves: dict[str, tuple[Sequence[float], Sequence[float]]],
                         path: Path) -> Path:
    """Spectral radius of the amplification matrix against Omega = lambda dt, per preset;
    each preset its own colour and line style (`distinct_styles`)."""
    styles = distinct_styles(list(curves))
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    for label, (omega, rho) in curves.items():
        ax.semilogx(omega, rho, label=label, **styles[label])
    ax.set_xlabel("Ω = λ Δt")
    ax.set_ylabel("spectral radius")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def distinct_styles(labels: Sequence[str]) -> dict[str, dict]:
    """A different (colour, line style) pair per label: with the default ten-colour cycle
    the report's 20 GS4 presets shared colours (gear and v0-da(0.8) both orange)."""
    cmap = plt.get_cmap("tab10")
    dashes = ("-", "--", ":", "-.")
    return {label: {"color": cmap(i % 10), "linestyle": dashes[(i // 10) % len(dashes)]}
            for i, label in enumerate(labels)}


# line style per solver, colour per curve family (the label after the solver: "t=1",
# "at (0.1,)"): with one colour cycle over every label, "mps t=1" and "fem t=10" shared a
# colour once a figure had more than 10 curves (square-pulsed-*, square-path-*)
SOLVER_STYLE = {"mps": "-", "fem": ":", "exact": "--"}


def curve_styles(labels: Sequence[str]) -> dict[str, dict]:
    """matplotlib styles: the same colour for the same time or probe, a style per solver."""
    families = list(dict.fromkeys(label.partition(" ")[2] for label in labels))
    cmap = plt.get_cmap("tab10" if len(families) <= 10 else "tab20")
    out = {}
    for label in labels:
        solver, _, family = label.partition(" ")
        out[label] = {"color": cmap(families.index(family) % cmap.N),
                      "linestyle": SOLVER_STYLE.get(solver, "-"),
                      "lw": 1.0 if solver == "exact" else 1.5}
    return out


def profile_plot(lines: dict[str, tuple[Sequence[float], Sequence[float]]], title: str,
                 xlabel: str, path: Path, ylabel: str = "T") -> Path:
    """Centreline or time-history curves: {label: (x, y)}; NaN values break a line (the
    hole of an annulus)."""
    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    styles = curve_styles(list(lines))
    for label, (x, y) in lines.items():
        ax.plot(x, y, label=label, **styles[label])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def long_triangles(tri, factor: float = 4.0) -> np.ndarray:
    """Mask of the Delaunay triangles with an edge over `factor` x the median edge: they
    bridge a hole or a concave notch (an annulus's hole was drawn filled, interpolated
    from its inner wall), never the body of a cloud of near-uniform spacing."""
    xy = np.column_stack([tri.x, tri.y])[tri.triangles]  # (n, 3, 2)
    edges = np.linalg.norm(xy - np.roll(xy, 1, axis=1), axis=2)  # (n, 3)
    return edges.max(axis=1) > factor * np.median(edges)


def field_snapshots(panels: dict[str, tuple[np.ndarray, np.ndarray]], title: str,
                    path: Path) -> Path:
    """2D scatter/tripcolor snapshots side by side: {label: (points (N, 2), values (N,))}."""
    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(4.0 * n, 3.6), squeeze=False)
    vals = [v for _, v in panels.values()]
    lo = min(float(np.min(v)) for v in vals)
    hi = max(float(np.max(v)) for v in vals)
    for ax, (label, (pts, v)) in zip(axes[0], panels.items()):
        tri = mtri.Triangulation(pts[:, 0], pts[:, 1])
        tri.set_mask(long_triangles(tri))
        im = ax.tripcolor(tri, v, shading="gouraud", vmin=lo, vmax=hi, cmap="inferno")
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=9)
    fig.colorbar(im, ax=list(axes[0]), shrink=0.8)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
