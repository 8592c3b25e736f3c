"""Figures from results: convergence, work-precision, spectral radius, profiles (matplotlib).

Each function takes plain data read from results.json and writes one PNG; none runs a solver.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path: Path) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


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
    ax.set_xlabel("dt" if x_key == "dt" else "h")
    ax.set_ylabel(study.get("norm", "error"))
    ax.set_title(study["name"], fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def work_precision_plot(series: dict[str, Sequence[tuple[float, float]]], title: str,
                        path: Path) -> Path:
    """Error against wall time, one line per method: {label: [(wall_time, error), ...]}."""
    fig, ax = plt.subplots(figsize=(5.2, 4.0))
    for label, pts in series.items():
        pts = sorted((w, e) for w, e in pts if e and e > 0 and w > 0)
        if pts:
            w, e = zip(*pts)
            ax.loglog(w, e, "o-", label=label)
    ax.set_xlabel("wall time [s]")
    ax.set_ylabel("error")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def spectral_radius_plot(curves: dict[str, tuple[Sequence[float], Sequence[float]]],
                         path: Path) -> Path:
    """Spectral radius of the amplification matrix against Omega = lambda dt, per preset."""
    fig, ax = plt.subplots(figsize=(6.0, 4.2))
    for label, (omega, rho) in curves.items():
        ax.semilogx(omega, rho, label=label)
    ax.set_xlabel("Ω = λ Δt")
    ax.set_ylabel("spectral radius")
    ax.set_ylim(-0.02, 1.05)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return _save(fig, path)


def profile_plot(lines: dict[str, tuple[Sequence[float], Sequence[float]]], title: str,
                 xlabel: str, path: Path, ylabel: str = "T") -> Path:
    """Centreline or time-history curves: {label: (x, y)}."""
    fig, ax = plt.subplots(figsize=(5.6, 3.8))
    for label, (x, y) in lines.items():
        style = "k--" if label.startswith("exact") else "-"
        ax.plot(x, y, style, label=label, lw=1.2)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def field_snapshots(panels: dict[str, tuple[np.ndarray, np.ndarray]], title: str,
                    path: Path) -> Path:
    """2D scatter/tripcolor snapshots side by side: {label: (points (N, 2), values (N,))}."""
    n = len(panels)
    fig, axes = plt.subplots(1, n, figsize=(4.0 * n, 3.6), squeeze=False)
    vals = [v for _, v in panels.values()]
    lo = min(float(np.min(v)) for v in vals)
    hi = max(float(np.max(v)) for v in vals)
    for ax, (label, (pts, v)) in zip(axes[0], panels.items()):
        im = ax.tripcolor(pts[:, 0], pts[:, 1], v, shading="gouraud", vmin=lo, vmax=hi,
                          cmap="inferno")
        ax.set_aspect("equal")
        ax.set_title(label, fontsize=9)
    fig.colorbar(im, ax=list(axes[0]), shrink=0.8)
    fig.suptitle(title, fontsize=10)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
