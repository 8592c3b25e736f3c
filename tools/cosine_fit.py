"""Re-measure the cost fits of `cfcore.cosine_axes` (NS_A_POINT) on this machine.

    python tools/cosine_fit.py sweep A.json      # every m in 3..1300, (128, m) arrays, ~3 min
    python tools/cosine_fit.py sweep B.json      # a second sweep
    python tools/cosine_fit.py fit A.json B.json
    python tools/cosine_fit.py solves            # the lattice solve per transform, ~1 min

`sweep` times a forward and an inverse DCT-I of each candidate (pocketfft, half, split and,
where m - 1 is an odd prime, Rader), CPU ns a point, the minimum of 7; run it on a quiet
machine with OMP_NUM_THREADS=1. `fit` prints the least-squares coefficients of each
candidate's form on the two sweeps' minima, and the pick's cost over the fastest candidate
when fitted on one sweep and judged on the other (and for the coefficients in use).
`solves` prints, as a Markdown table, the lattice solve S^-1 b on a few 2D and 3D lattices
with each transform forced and the default, alternating in SOLVE_ROUNDS rounds (minima).
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np
import scipy.fft as sf

from cfcore.cosine_axes import HALF_MAX, NS_A_POINT, bluestein, features
from cfcore.cosine_transform import HalfCosine, SplitCosine
from cfcore.lattice_solve import LatticeForm, LatticeSolve
from cfcore.rader_cosine import RaderCosine, is_odd_prime

ROWS, REPEATS, LENGTHS = 128, 7, range(3, 1301)
SOLVE_ROUNDS = 25
LATTICES = [(100, 100), (173, 173), (174, 174), (316, 316), (317, 317), (548, 548),
            (1000, 1000), (1001, 1001), (40, 40, 40), (100, 100, 100)]


def _best(fn, *args) -> float:
    out = np.inf
    for _ in range(REPEATS):
        t0 = time.process_time()
        fn(*args)
        out = min(out, time.process_time() - t0)
    return out


def _round_trip(t, y, out) -> None:
    t.inverse(t.forward(y), out)


def _pocketfft(y) -> None:
    sf.idct(sf.dct(y, type=1, axis=1, workers=1), type=1, axis=1, workers=1)


def sweep(path: str) -> None:
    """Write [{m, fft, half, split[, rader]}] (ns a point, forward + inverse) to path."""
    rows = []
    for m in LENGTHS:
        x = np.random.default_rng(m).standard_normal((ROWS, m))
        y, out = x.copy(), np.empty_like(x)
        row = {"m": m}
        kinds = {"split": SplitCosine, "half": HalfCosine}
        if m >= 6 and is_odd_prime(m - 1):
            kinds["rader"] = RaderCosine
        for name, kind in kinds.items():
            t = kind((ROWS, m), 1)
            _round_trip(t, y, out)  # prepared and compiled before timing
            row[name] = _best(_round_trip, t, y, out) / x.size * 1e9
        row["fft"] = _best(_pocketfft, y) / x.size * 1e9
        rows.append(row)
    with open(path, "w") as fh:
        json.dump(rows, fh)


def fit(rows: list[dict]) -> dict[str, np.ndarray]:
    """Least-squares coefficients of every candidate over the rows that time it."""
    out = {}
    for kind in ("fft", "half", "split", "rader"):
        sel = [r for r in rows if kind in r and (kind != "rader" or r["m"] >= 6)]
        X = np.array([features(kind, r["m"]) for r in sel])
        out[kind] = np.linalg.lstsq(X, np.array([r[kind] for r in sel]), rcond=None)[0]
    return out


def excess(rows: list[dict], coef) -> tuple[float, float, int]:
    """(mean, max, m at max) of the picked candidate's time over the fastest's, with
    `cheapest`'s exclusions (half above HALF_MAX or where its FFT is Bluestein)."""
    ratios = []
    for r in rows:
        m = r["m"]
        kinds = [k for k in ("fft", "half", "split", "rader") if k in r and k in coef
                 and (k != "rader" or m >= 6)]
        if m > HALF_MAX or bluestein(m - 1):
            kinds.remove("half")
        pick = min(kinds, key=lambda k: float(np.dot(coef[k], features(k, m))))
        ratios.append(r[pick] / min(r[k] for k in kinds))
    a = np.array(ratios)
    return float(a.mean()), float(a.max()), rows[int(a.argmax())]["m"]


def report(path_a: str, path_b: str) -> None:
    """Print the fits of the two sweeps' minima and the cross-validated excess."""
    with open(path_a) as fa, open(path_b) as fb:
        a, b = json.load(fa), json.load(fb)
    both = [{k: (ra[k] if k == "m" else min(ra[k], rb[k])) for k in ra} for ra, rb in zip(a, b)]
    for label, coef in (("minima of both", fit(both)), ("in use (NS_A_POINT)", NS_A_POINT)):
        print(f"{label}: " + ", ".join(f"{k} {np.round(np.asarray(v), 4).tolist()}"
                                       for k, v in coef.items()))
        for name, rows in (("A", a), ("B", b)):
            mean, worst, at = excess(rows, coef)
            print(f"  on {name}: pick / fastest mean {mean:.4f}, max {worst:.2f} at m = {at}")
    for train, test, label in ((a, b, "A -> B"), (b, a, "B -> A")):
        mean, worst, at = excess(test, fit(train))
        print(f"fitted {label}: mean {mean:.4f}, max {worst:.2f} at m = {at}")


def solves() -> None:
    """Print the lattice solve's CPU time per transform (module doc)."""
    print("| lattice | N = m - 1 | chosen | pocketfft | split | half | Rader "
          "| chosen / pocketfft |")
    print("|---|---|---|---|---|---|---|---|")
    for shape in LATTICES:
        form = LatticeForm(shape, 1.0, (1.0,) * len(shape))
        b = np.random.default_rng(0).random(int(np.prod(shape)))
        kinds = ["fft", "split", "half"]
        if all(is_odd_prime(m - 1) for m in shape[1:]):
            kinds.append("rader")
        solve = {k: LatticeSolve(form, k) for k in kinds + ["auto"]}
        best = dict.fromkeys(solve, np.inf)
        for fn in solve.values():
            fn(b)  # prepared and compiled before timing
        for _ in range(SOLVE_ROUNDS):
            for k, fn in solve.items():
                t0 = time.process_time()
                fn(b)
                best[k] = min(best[k], time.process_time() - t0)
        cells = [f"{best[k] * 1e3:.3g} ms" if k in best else "-"
                 for k in ("fft", "split", "half", "rader")]
        print(f"| {shape[0]}^{len(shape)} | {shape[0] - 1} | "
              f"{', '.join(solve['auto'].cosines.kinds)} | {' | '.join(cells)} | "
              f"{best['auto'] / best['fft']:.2f} |")


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "sweep":
        sweep(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "fit":
        report(sys.argv[2], sys.argv[3])
    elif sys.argv[1:] == ["solves"]:
        solves()
    else:
        sys.exit(__doc__)
