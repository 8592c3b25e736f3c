"""The DCT-I along the axes of a lattice, each by the transform predicted cheapest at its length.

Candidates: pocketfft's DCT-I (a real FFT of 2N points on the mirrored row), `HalfCosine` (a
real FFT of N points with one pass before and after it), `SplitCosine` (two dense matrices
of about (m/2)^2, m flops a point, whatever the length's factors; all three in
`cfcore.cosine_transform`) and, where N = m - 1 is an odd prime, `RaderCosine` (one complex
FFT and one inverse of R = (N - 1)/2 points, `cfcore.rader_cosine`). Their single-thread CPU
time a point of a forward and an inverse transform, least squares on the minima of two
sweeps of every m from 3 to 1300 on (128, m) arrays, one thread (2026-12-16):

    pocketfft  a + b p(2N)     half  a + b p(N)     split  a + b m     rader  a + b q(R) + c / R

ns, p(L) pocketfft's planned cost a point of a real FFT of L points (`fft_units`: its factors,
or Bluestein where its planner takes that), q(L) the same for a complex FFT; the coefficients
are NS_A_POINT (`tools/cosine_fit.py` re-measures them). Fitted on one sweep and judged on
the other, the pick cost 0.6 % and 0.9 % more than the fastest candidate on average (1.39x
and 1.91x at worst, near a crossing); the previous coefficients (an earlier sweep, no Rader)
2.0 % and 1.8 % over the fastest of their three on these sweeps (2.4x at worst). At m = 548
(N = 547) the measured ns were pocketfft 86, split 23, half 35, Rader 13.5.
"""

from __future__ import annotations

import numpy as np
import scipy.fft as fft

from cfcore.cosine_transform import HalfCosine, SplitCosine
from cfcore.rader_cosine import RaderCosine, is_odd_prime
from cfcore.step_kernels import AVAILABLE

NS_A_POINT = {"fft": (2.8781, 0.4636), "half": (5.5043, 0.2358), "split": (2.6398, 0.0401),
              "rader": (7.9852, 0.2198, 67.9858)}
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


def bluestein(L: int, real: bool = True) -> bool:
    """pocketfft's planner takes Bluestein for an FFT of L points (real or complex): a prime
    factor p with p^2 > L, and three FFTs of a smooth length >= 2L - 1 (its fudge 1.5)
    estimated cheaper than its own factors (half of them for a real FFT)."""
    if L < 50 or max(_factors(L)) ** 2 <= L:
        return False
    return 3.0 * _units(good_size(2 * L - 1)) < (0.5 if real else 1.0) * _units(L)


def fft_units(L: int, real: bool = True) -> float:
    """Planned cost a point of pocketfft's FFT of L points (real, or complex): its own
    factors (half of them for a real FFT where it weighs Bluestein against them), or
    Bluestein (three FFTs of a smooth length >= 2L - 1) where its rule picks that."""
    if L < 50 or max(_factors(L)) ** 2 <= L:
        return _units(L) / L if L > 1 else 1.0
    return min((0.5 if real else 1.0) * _units(L), 3.0 * _units(good_size(2 * L - 1))) / L


def features(kind: str, m: int) -> tuple[float, ...]:
    """The terms of `kind`'s fitted cost form at m points (module doc; "rader": m - 1 an odd
    prime >= 5), each weighted by NS_A_POINT[kind]."""
    if kind == "fft":
        return (1.0, fft_units(2 * (m - 1)))
    if kind == "half":
        return (1.0, fft_units(m - 1))
    if kind == "split":
        return (1.0, float(m))
    R = (m - 2) // 2
    return (1.0, fft_units(R, real=False), 1.0 / R)


def predicted_ns(m: int) -> dict[str, float]:
    """Predicted CPU ns a point of each candidate's DCT-I at m points (module doc); "rader"
    only where m - 1 is an odd prime >= 5."""
    kinds = ["fft", "half", "split"] + (["rader"] if m >= 6 and is_odd_prime(m - 1) else [])
    return {k: float(np.dot(NS_A_POINT[k], features(k, m))) for k in kinds}


def cheapest(m: int) -> str:
    """The candidate predicted cheapest at m points ("half" and "rader", whose passes are
    compiled, only with numba; "half" only up to HALF_MAX and not where its FFT of N points
    goes the Bluestein way: there its round trip reached 1.2e-13 of max |x| (m = 934,
    N = 3 311), and leaving it out there cost the two sweeps 0.1 % less on average)."""
    ns = predicted_ns(m)
    if not AVAILABLE:
        ns.pop("rader", None)
    if not AVAILABLE or m > HALF_MAX or bluestein(m - 1):
        del ns["half"]
    return min(ns, key=lambda k: ns[k])


class CosineAxes:
    """The DCT-I along `axes` of arrays of `shape`, applied from the last axis inwards; per
    axis `transform` ("fft", "half", "split", "rader"), or "auto": `cheapest`. `order[axis]`
    is that axis's mode order (the split's: even modes, then odd)."""

    def __init__(self, shape: tuple[int, ...], axes: tuple[int, ...], transform: str = "auto"):
        """Choose and prepare every axis's transform."""
        if transform not in ("auto", "fft", "half", "split", "rader"):
            raise ValueError(f"transform {transform!r}: auto, fft, half, split or rader")
        self.axes = tuple(sorted(axes, reverse=True))
        self.kinds = [cheapest(shape[a]) if transform == "auto" else transform
                      for a in self.axes]
        made = {"fft": lambda a: None, "half": lambda a: HalfCosine(shape, a),
                "split": lambda a: SplitCosine(shape, a),
                "rader": lambda a: RaderCosine(shape, a)}
        self.transforms: list[HalfCosine | SplitCosine | RaderCosine | None] = [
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
