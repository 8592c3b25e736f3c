"""The bench's time-to-error section: error against wall time, ours and each peer (matplotlib).

Reads `bench/peers.json` next to results.json (written by `verification.bench.peers`): per
problem, every run's (wall_s, error) by side; ours' rungs are grouped by solver and
formulation. Each side's lower envelope (the fastest run at or below each error) is the line;
the targets are dashed. Runs no solver.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def envelope(points) -> list[tuple[float, float]]:
    """The lower-left front of (wall, error) points: each kept run is faster than every run
    with a smaller error, sorted by wall time."""
    pts = sorted((w, e) for w, e in points if w > 0 and e > 0 and np.isfinite(e))
    front, best = [], np.inf
    for w, e in pts:
        if e < best:
            front.append((w, e))
            best = e
    return front


def _family(run: dict) -> str:
    if run["peer"] != "ours":
        return run["peer"]
    solver, form = run["config"].split()[:2]
    return f"ours: {solver} {form}"


def tte_plot(case: dict, title: str, path: Path) -> Path:
    """Error against wall time per side of one problem, with its targets."""
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    fams: dict[str, list] = {}
    for r in case["runs"]:
        fams.setdefault(_family(r), []).append((r["wall_s"], r["error"]))
    ours_all = [p for k, v in fams.items() if k.startswith("ours") for p in v]
    front = envelope(ours_all)
    if front:
        ax.loglog(*zip(*front), "k-", lw=2.2, label="ours (best rung)", zorder=5)
    for label, pts in sorted(fams.items()):
        f = envelope(pts)
        if not f:
            continue
        style = ":" if label.startswith("ours") else "-"
        ax.loglog(*zip(*f), style, marker="o", ms=3, lw=1.2, label=label)
    for t in case.get("targets", []):
        ax.axhline(t, color="grey", ls="--", lw=0.8)
    ax.set_xlabel("wall time (set-up + stepping) [s]")
    ax.set_ylabel(f"relative {case.get('norm', 'l2').upper()} error against the exact solution")
    ax.set_title(title, fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def time_to_error_section(doc, results: dict) -> None:
    """Rows and one figure per problem from bench/peers.json, if the bench wrote one."""
    src = Path(results.get("_dir", ".")) / "bench" / "peers.json"
    if not src.exists():
        return
    peers = json.loads(src.read_text())
    rows = peers.get("time_to_error", [])
    doc.text("Time to an error against the exact solution, ours (fastest rung of its "
             "ladder) against the tools a user would pick instead, all single-threaded"
             f"{'' if peers.get('single_threaded') else ' (NOT: this run had more threads)'}; "
             "wall time = set-up + stepping, minimum of the repeats; speedup = peer / ours.")
    doc.table(["problem", "target", "ours [s]", "ours rung", "peer", "peer [s]", "speedup"],
              [[a["problem"], a["target"], a["ours_s"], a["ours_config"], a["peer"],
                a["peer_s"], a["speedup"]] for a in rows])
    for note in peers.get("notes", []):
        doc.text(note)
    for name, case in peers.get("cases", {}).items():
        path = tte_plot(case, f"{name}: time to error, ours vs peers",
                        doc.fig_dir / f"tte-{name}.png")
        doc.figure(path, f"time to error {name}")
