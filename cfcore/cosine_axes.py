"""The DCT-I along the axes of a lattice, each by the transform predicted cheapest at its length.

Candidates (`cfcore.cosine_transform`): pocketfft's DCT-I (a real FFT of 2N points on the
mirrored row), `HalfCosine` (a real FFT of N points with one pass before and after it) and
`SplitCosine` (two dense matrices of about (m/2)^2, m flops a point, whatever the length's
factors). Their single-thread CPU time a point a transform (forward and inverse), fitted to a
sweep of every m from 3 to 1300 on (128, m) arrays, one run:

    pocketfft  4.13 + 0.261 p(2N)       half  4.66 + 0.138 p(N)       split  4.78 + 0.0157 m

ns, p(L) pocketfft's planned cost a point of a real FFT of L points (`fft_units`: its factors,
or Bluestein where its planner takes that). The sweep's medians over m 600-1000: pocketfft
16.5, split 18.0, half 10.1; at m = 548 (N prime) 39.8, 12.1, 19.4. Choosing by these fits
cost 1.8 % more than the fastest of the three on average over the sweep (1.94x at worst, a
few lengths near a crossing); pocketfft alone 2.18x on average, 13x at worst.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as fft

from cfcore.cosine_transform import HalfCosine, SplitCosine
from cfcore.step_kernels import AVAILABLE

NS_A_POINT = {"fft": (4.13, 0.261), "half": (4.66, 0.138), "split": (4.78, 0.0157)}
# the half path's round trip error grows with N and with the FFT length's factors: on 3
# rows, every length it is chosen for up to 1100 stays below 1e-13, but 122 of the 846 in
# 1101..2049 did not (first 1177; 2.17e-13 at 2032, measured): it serves the tested range
HALF_MAX = 1100


def _factors(n: int) -> list[int]:
    out, p = [], 2
    while p * p <= n:
        while n % p == 0:
            out.append(p)
            n //= p
        p += 1
    return out + ([n] if n > 1 else [])


def _units(n: int) -> float:
    """pocketfft's cost guess of a length-n FFT (its `cost_guess`): n times the sum of its
    prime factors, those above 5 weighted 1.1."""
    return n * sum(p if p <= 5 else 1.1 * p for p in _factors(n))


def good_size(n: int) -> int:
    """The smallest 2^a 3^b 5^c 7^d 11^e >= n (pocketfft's Bluestein length)."""
    best = 2 ** int(np.ceil(np.log2(n)))
    for f11 in (11 ** e for e in range(int(np.log(best) / np.log(11)) + 1)):
        for f7 in (7 ** e for e in range(int(np.log(best) / np.log(7)) + 1)):
            for f5 in (5 ** e for e in range(int(np.log(best) / np.log(5)) + 1)):
                for f3 in (3 ** e for e in range(int(np.log(best) / np.log(3)) + 1)):
                    x = f11 * f7 * f5 * f3
                    while 0 < x < n:
                        x *= 2
                    if n <= x < best:
                        best = x
    return best


def fft_units(L: int) -> float:
    """Planned cost a point of pocketfft's real FFT of L points: its own factors, or
    Bluestein (three FFTs of a smooth length >= 2L - 1) where its rule picks that."""
    if L < 50 or max(_factors(L)) ** 2 <= L:
        return _units(L) / L if L > 1 else 1.0
    return min(0.5 * _units(L), 3.0 * _units(good_size(2 * L - 1))) / L


def predicted_ns(m: int) -> dict[str, float]:
    """Predicted CPU ns a point of each candidate's DCT-I at m points (module doc)."""
    size = {"fft": fft_units(2 * (m - 1)), "half": fft_units(m - 1), "split": float(m)}
    return {k: a + b * size[k] for k, (a, b) in NS_A_POINT.items()}


def cheapest(m: int) -> str:
    """The candidate predicted cheapest at m points ("half" only with numba, m <= HALF_MAX)."""
    ns = predicted_ns(m)
    if not AVAILABLE or m > HALF_MAX:
        del ns["half"]
    return min(ns, key=lambda k: ns[k])


class CosineAxes:
    """The DCT-I along `axes` of arrays of `shape`, applied from the last axis inwards; per
    axis `transform` ("fft", "half", "split"), or "auto": `cheapest`. `order[axis]` is that
    axis's mode order (the split's: even modes, then odd)."""

    def __init__(self, shape: tuple[int, ...], axes: tuple[int, ...], transform: str = "auto"):
        """Choose and prepare every axis's transform."""
        if transform not in ("auto", "fft", "half", "split"):
            raise ValueError(f"transform {transform!r}: auto, fft, half or split")
        self.axes = tuple(sorted(axes, reverse=True))
        self.kinds = [cheapest(shape[a]) if transform == "auto" else transform
                      for a in self.axes]
        made = {"fft": lambda a: None, "half": lambda a: HalfCosine(shape, a),
                "split": lambda a: SplitCosine(shape, a)}
        self.transforms: list[HalfCosine | SplitCosine | None] = [
            made[k](a) for k, a in zip(self.kinds, self.axes)]
        self.order = {a: np.arange(shape[a]) if t is None else t.order
                      for a, t in zip(self.axes, self.transforms)}
        self.pocketfft_only = all(t is None for t in self.transforms)

    def forward(self, x: np.ndarray) -> tuple[np.ndarray, list[np.ndarray]]:
        """(the modes of x, the inputs `inverse` writes back into); x is overwritten."""
        if not self.axes:
            return x, []
        if self.pocketfft_only:  # one call
            return fft.dctn(x, type=1, axes=self.axes, overwrite_x=True, workers=1), []
        inputs = []
        for axis, t in zip(self.axes, self.transforms):
            inputs.append(x)
            x = (fft.dct(x, type=1, axis=axis, overwrite_x=True, workers=1) if t is None
                 else t.forward(x))
        return x, inputs

    def inverse(self, g: np.ndarray, inputs: list[np.ndarray]) -> np.ndarray:
        """The points of the modes g (overwritten), `inputs` from `forward`."""
        if not self.axes:
            return g
        if self.pocketfft_only:
            return fft.idctn(g, type=1, axes=self.axes, overwrite_x=True, workers=1)
        for axis, t, into in zip(self.axes[::-1], self.transforms[::-1], inputs[::-1]):
            g = (fft.idct(g, type=1, axis=axis, overwrite_x=True, workers=1) if t is None
                 else t.inverse(g, into))
        return g
