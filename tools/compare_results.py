"""Compare the numbers of two `python -m verification all` outputs (results.json and runs).

    python tools/compare_results.py BEFORE AFTER [--rtol 0] [--ignore KEY ...]

BEFORE and AFTER are output folders (or results.json files). Every number and string of
results.json is compared, except what differs between any two runs of the same code: wall
times, dates, provenance, cache keys and cache flags (`VOLATILE`). Lists of runs are matched
by their spec (the run's scene, solver, resolution, dt, integrator, formulation, element),
studies by name, other lists by position. With folders, the arrays of figures.npz are
compared too. A number differs when |a - b| > rtol max(|a|, |b|) (rtol = 0: bit for bit;
NaN equals NaN). Prints one line per difference and the largest relative difference; the
exit status is 1 when anything differs, else 0.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

VOLATILE = frozenset({"wall_time", "wall_time_other", "generated", "date", "provenance",
                      "key", "cached", "bench_wall_s", "wall_s", "ours_s", "peer_s"})
RUN_FIELDS = ("scene", "solver", "resolution", "dt", "integrator", "formulation", "element")


def _run_id(run: dict) -> str:
    """A run's identity: its spec's fields (manufactured runs carry no spec: their numbers);
    a KeyError for what is not a run."""
    if "dt" not in run:
        raise KeyError("dt")
    spec = run.get("spec") or {}
    return json.dumps({k: spec.get(k, run.get(k)) for k in RUN_FIELDS}, sort_keys=True)


def _is_number(x) -> bool:
    return isinstance(x, int | float) and not isinstance(x, bool)


class Comparison:
    """The differences found, and the largest relative difference between numbers."""

    def __init__(self, rtol: float, ignore: frozenset[str]) -> None:
        self.rtol, self.ignore = rtol, VOLATILE | ignore
        self.diffs: list[str] = []
        self.max_rel = 0.0
        self.numbers = 0

    def number(self, path: str, a: float, b: float) -> None:
        """Compare two numbers: NaN equals NaN, infinities must match."""
        self.numbers += 1
        if (math.isnan(a) and math.isnan(b)) or a == b:
            return
        scale = max(abs(a), abs(b))
        rel = abs(a - b) / scale if math.isfinite(scale) and scale > 0 else math.inf
        self.max_rel = max(self.max_rel, rel)
        if rel > self.rtol:
            self.diffs.append(f"{path}: {a!r} != {b!r} (relative {rel:.3g})")

    def value(self, path: str, a, b) -> None:
        """Compare two JSON values recursively."""
        if _is_number(a) and _is_number(b):
            self.number(path, float(a), float(b))
        elif isinstance(a, dict) and isinstance(b, dict):
            self.mapping(path, a, b)
        elif isinstance(a, list) and isinstance(b, list):
            self.sequence(path, a, b)
        elif a != b:
            self.diffs.append(f"{path}: {a!r} != {b!r}")

    def mapping(self, path: str, a: dict, b: dict) -> None:
        """Compare two dicts key by key; a key on one side only is a difference."""
        for k in sorted(set(a) | set(b), key=str):
            if k in self.ignore:
                continue
            if k not in a or k not in b:
                self.diffs.append(f"{path}.{k}: only in {'after' if k in b else 'before'}")
                continue
            self.value(f"{path}.{k}", a[k], b[k])

    def sequence(self, path: str, a: list, b: list) -> None:
        """Runs by spec, studies by name, anything else by position."""
        for ident in (_run_id, lambda s: s["name"]):  # keyed, where the keys are unique
            try:
                ka, kb = [ident(x) for x in a], [ident(y) for y in b]
            except (KeyError, TypeError, AttributeError):
                continue
            if ka and len(set(ka)) == len(ka) and len(set(kb)) == len(kb):
                self.mapping(path, dict(zip(ka, a)), dict(zip(kb, b)))
                return
        if len(a) != len(b):
            self.diffs.append(f"{path}: length {len(a)} != {len(b)}")
        else:
            for i, (x, y) in enumerate(zip(a, b)):
                self.value(f"{path}[{i}]", x, y)

    def arrays(self, path: str, a: np.ndarray, b: np.ndarray) -> None:
        """Compare two arrays element by element (shape first)."""
        if a.shape != b.shape:
            self.diffs.append(f"{path}: shape {a.shape} != {b.shape}")
            return
        a, b = a.astype(float).ravel(), b.astype(float).ravel()
        self.numbers += a.size
        same = (a == b) | (np.isnan(a) & np.isnan(b))
        if same.all():
            return
        scale = np.maximum(np.abs(a), np.abs(b))[~same]
        with np.errstate(divide="ignore", invalid="ignore"):
            rel = np.where(scale > 0, np.abs(a - b)[~same] / scale, np.inf)
        self.max_rel = max(self.max_rel, float(rel.max()))
        if (rel > self.rtol).any():
            self.diffs.append(f"{path}: {int((rel > self.rtol).sum())} of {a.size} values "
                              f"differ (largest relative {float(rel.max()):.3g})")


def _results(path: Path) -> Path:
    return path / "results.json" if path.is_dir() else path


def compare(before: Path, after: Path, rtol: float = 0.0,
            ignore: frozenset[str] = frozenset()) -> Comparison:
    """Compare two outputs (folders or results.json files); see the module docstring."""
    c = Comparison(rtol, ignore)
    a = json.loads(_results(before).read_text())
    b = json.loads(_results(after).read_text())
    c.value("results", a, b)
    if before.is_dir() and after.is_dir():
        for name in sorted({p.name for p in before.glob("*.npz")}
                           | {p.name for p in after.glob("*.npz")}):
            if not ((before / name).exists() and (after / name).exists()):
                side = "after" if (after / name).exists() else "before"
                c.diffs.append(f"{name}: only in {side}")
                continue
            with np.load(before / name) as x, np.load(after / name) as y:
                for k in sorted(set(x.files) | set(y.files)):
                    if k in x.files and k in y.files:
                        c.arrays(f"{name}[{k}]", x[k], y[k])
                    else:
                        c.diffs.append(f"{name}[{k}]: only in one output")
    return c


def main(argv: list[str] | None = None) -> int:
    """Command line: print the differences; exit status 1 when there are any."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("before", type=Path)
    p.add_argument("after", type=Path)
    p.add_argument("--rtol", type=float, default=0.0, help="relative tolerance (default 0)")
    p.add_argument("--ignore", nargs="*", default=[], help="further keys to skip")
    args = p.parse_args(argv)
    c = compare(args.before, args.after, args.rtol, frozenset(args.ignore))
    for line in c.diffs:
        print(line)
    print(f"{c.numbers} numbers compared, {len(c.diffs)} differences, largest relative "
          f"difference {c.max_rel:.3g}")
    return 1 if c.diffs else 0


if __name__ == "__main__":
    sys.exit(main())
