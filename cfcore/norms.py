"""Discrete error norms with particle / lumped-mass weights, and observed orders.

With weights w_i (particle volumes or lumped P1 masses, times the plate thickness in 2D),
e = u - u_ref (docs/reading-the-report.md#norms):

    relative_l2 = sqrt(sum w e^2) / sqrt(sum w u_ref^2)   (absolute when u_ref vanishes)
    relative_l1 = sum w |e| / sum w |u_ref|               (absolute when u_ref vanishes)
    l1          = sum w |e| / sum w                       (mean absolute error)
    max         = max |e|

and the observed order p of e ~ x^p (x = h or dt) is the least-squares slope of
log e against log x; pairwise orders log(e_i / e_{i+1}) / log(x_i / x_{i+1}).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

ArrayLike = np.ndarray | Sequence[float]


def _weights(ref: np.ndarray, w: ArrayLike | None) -> np.ndarray:
    return np.ones_like(ref, dtype=float) if w is None else np.asarray(w, dtype=float)


def relative_l2(u: ArrayLike, ref: ArrayLike, w: ArrayLike | None = None) -> float:
    """Weighted relative L2 error; the one zero guard: a vanishing reference norm gives the
    absolute weighted L2 error (denominator 1), never a division by zero."""
    u, ref = np.asarray(u, dtype=float), np.asarray(ref, dtype=float)
    w = _weights(ref, w)
    norm = float(np.sqrt(np.sum(w * ref**2)))
    return float(np.sqrt(np.sum(w * (u - ref) ** 2))) / (norm if norm > 0.0 else 1.0)


def relative_l1(u: ArrayLike, ref: ArrayLike, w: ArrayLike | None = None) -> float:
    """Weighted relative L1 error (a moving front's norm, e.g. carey-tsai's); the same zero
    guard as relative_l2: a vanishing reference gives the absolute weighted L1 error."""
    u, ref = np.asarray(u, dtype=float), np.asarray(ref, dtype=float)
    w = _weights(ref, w)
    norm = float(np.sum(w * np.abs(ref)))
    return float(np.sum(w * np.abs(u - ref))) / (norm if norm > 0.0 else 1.0)


def l1(u: ArrayLike, ref: ArrayLike, w: ArrayLike | None = None) -> float:
    """Weighted mean absolute error sum w |u - ref| / sum w."""
    u, ref = np.asarray(u, dtype=float), np.asarray(ref, dtype=float)
    w = _weights(ref, w)
    return float(np.sum(w * np.abs(u - ref)) / np.sum(w))


def max_error(u: ArrayLike, ref: ArrayLike) -> float:
    """Largest pointwise error max |u - ref| (0 for empty arrays)."""
    e = np.abs(np.asarray(u, dtype=float) - np.asarray(ref, dtype=float))
    return float(e.max(initial=0.0))


def errors(u: ArrayLike, ref: ArrayLike, w: ArrayLike | None = None) -> dict[str, float]:
    """{relative_l2, l1, max} of u against ref (module docstring)."""
    return {"relative_l2": relative_l2(u, ref, w), "l1": l1(u, ref, w),
            "max": max_error(u, ref)}


def observed_order(x: ArrayLike, e: ArrayLike) -> float:
    """Least-squares slope of log(e) against log(x); NaN (which fails every gate) unless
    there are >= 2 pairs, all positive and finite."""
    x, e = np.asarray(x, dtype=float), np.asarray(e, dtype=float)
    if len(x) < 2 or not (np.all(x > 0.0) and np.all(e > 0.0) and np.isfinite(e).all()):
        return float("nan")
    return float(np.polyfit(np.log(x), np.log(e), 1)[0])


def observed_orders(x: ArrayLike, e: ArrayLike) -> tuple[float | None, list[float]]:
    """(least-squares slope, pairwise orders) over the pairs with x > 0 and finite e > 0;
    (None, []) when fewer than two remain (a study that cannot be fitted)."""
    x, e = np.asarray(x, dtype=float), np.asarray(e, dtype=float)
    ok = (x > 0) & (e > 0) & np.isfinite(e)
    x, e = x[ok], e[ok]
    if len(x) < 2:
        return None, []
    slope = float(np.polyfit(np.log(x), np.log(e), 1)[0])
    pairs = [float(np.log(e[i] / e[i + 1]) / np.log(x[i] / x[i + 1])) for i in range(len(x) - 1)]
    return slope, pairs
