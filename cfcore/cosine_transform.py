"""The type-I cosine transform along axes of an array: pocketfft, or the even/odd matrix split.

The DCT-I of m = N + 1 points (scipy's unnormalised type 1) and its inverse are

    X_k = sum_n C_kn x_n,  C_kn = c_n cos(pi k n / N),  c_0 = c_N = 1, else 2;  C C = 2N I.

pocketfft computes it as a real FFT of 2N points; where 2N has a large prime factor (N prime:
the 174^2 and 548^2 lattices) that FFT takes the Bluestein path at about 42 ns a point against
7 for a smooth length. C_k,N-n = (-1)^k C_kn, so the even k see only u_n = x_n + x_N-n and the
odd k only v_n = x_n - x_N-n (n < N/2; u_N/2 = x_N/2 for N even): two matrices of about
(m/2)^2, m flops a point by BLAS, whatever the length's factors. `SplitCosine` keeps its
output in split order (the even k, then the odd k): the lattice solve's recursion runs per
mode, in any order, and its eigenvalues are taken in that order (`SplitCosine.order`).
"""

from __future__ import annotations

import numpy as np
import scipy.fft as fft


def _cosines(rows: np.ndarray, cols: np.ndarray, n_half: int) -> np.ndarray:
    """cos(pi r c / N), N = n_half, with r c reduced modulo 2N in integers (exact argument)."""
    prod = np.outer(rows, cols) % (2 * n_half)
    return np.cos(np.pi * prod / n_half)


class SplitCosine:
    """The DCT-I along `axis` of arrays of `shape` (C order), by the even/odd split (module
    doc): `forward` writes the modes in split order into a buffer of its own, `inverse`
    takes them in that order and writes the points into a given array."""

    def __init__(self, shape: tuple[int, ...], axis: int):
        """Prepare the four half matrices (forward and inverse, even and odd k) and buffers."""
        m = shape[axis]
        N = m - 1
        self.shape, self.axis, self.m = tuple(shape), axis, m
        self.P, self.H = (N + 1) // 2, N // 2 + 1  # pairs n < N/2; even k (= u's length)
        batch = int(np.prod(shape[:axis], dtype=np.int64))
        inner = int(np.prod(shape[axis + 1:], dtype=np.int64))
        self.view = (batch, m, inner)
        c = np.full(m, 2.0)
        c[[0, -1]] = 1.0
        even, odd = np.arange(0, m, 2), np.arange(1, m, 2)
        n_u, n_v = np.arange(self.H), np.arange(self.P)
        self.order = np.concatenate([even, odd])
        E = c[n_u] * _cosines(even, n_u, N)  # (H, H): X_even = E u
        O = c[n_v] * _cosines(odd, n_v, N)  # (P, P): X_odd = O v
        Ei = c[even] * _cosines(n_u, even, N) / (2 * N)  # a = Ei X_even, n <= N/2
        Oi = c[odd] * _cosines(n_v, odd, N) / (2 * N)  # b = Oi X_odd, n < N/2
        if inner == 1:  # rows of an (batch, m) array: x @ M.T
            self.E, self.O, self.Ei, self.Oi = (np.ascontiguousarray(M.T) for M in (E, O, Ei, Oi))
        else:  # (batch, m, inner): M @ x per batch
            self.E, self.O, self.Ei, self.Oi = E, O, Ei, Oi
        half = (batch, self.H, inner)
        self.u, self.a = np.empty(half), np.empty(half)
        self.v, self.b = np.empty((batch, self.P, inner)), np.empty((batch, self.P, inner))
        self.out = np.empty(self.view)

    def _mul(self, M: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
        if self.view[2] == 1:
            np.matmul(x[:, :, 0], M, out=out[:, :, 0])
        else:
            np.matmul(M, x, out=out)

    def forward(self, x: np.ndarray) -> np.ndarray:
        """The modes of x (any array of `shape`'s size; read only), split order, in the
        transform's own buffer (of `shape`)."""
        x = x.reshape(self.view)
        N, P, H = self.m - 1, self.P, self.H
        lo, hi = x[:, :P], x[:, N:N - P:-1]
        np.add(lo, hi, out=self.u[:, :P])
        if H > P:
            self.u[:, P] = x[:, P]
        np.subtract(lo, hi, out=self.v)
        g = self.out
        self._mul(self.E, self.u, g[:, :H])
        self._mul(self.O, self.v, g[:, H:])
        return g.reshape(self.shape)

    def inverse(self, g: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The points of modes g (split order, of `shape`'s size; read only), written into
        `out` (of `shape`'s size, not g) and returned in `shape`."""
        g = g.reshape(self.view)
        y = out.reshape(self.view)
        N, P, H = self.m - 1, self.P, self.H
        self._mul(self.Ei, g[:, :H], self.a)
        self._mul(self.Oi, g[:, H:], self.b)
        a = self.a[:, :P]
        np.add(a, self.b, out=y[:, :P])
        np.subtract(a, self.b, out=y[:, N:N - P:-1])
        if H > P:
            y[:, P] = self.a[:, P]
        return y.reshape(self.shape)


# Per-point CPU cost of a forward + inverse pair, single thread, fitted to a sweep of every
# m from 3 to 1300 on (128, m) arrays (ns a point a transform; the sweep's medians: split
# 3.3 at m 50-100, 11.2 at 400-600, 22.9 at 1000-1300; pocketfft 7.1 .. 17.2, up to 60):
# split 2.40 + 0.0179 m; pocketfft 1.64 + 0.243 p, p its planner's cost a point of the real
# FFT of 2N points (`_fft_units`). Choosing by these costs 1.5 % more than the faster of
# the two on average over the sweep, 1.65x at worst (a few lengths near the crossing).
SPLIT_NS = (2.40, 0.0179)
FFT_NS = (1.64, 0.243)


def _factors(n: int) -> list[int]:
    out, p = [], 2
    while p * p <= n:
        while n % p == 0:
            out.append(p)
            n //= p
        p += 1
    return out + ([n] if n > 1 else [])


def _units(n: int) -> float:
    """pocketfft's cost guess of a length-n FFT (its `cost_guess`): n sum of its prime
    factors, those above 5 weighted 1.1."""
    return n * sum(p if p <= 5 else 1.1 * p for p in _factors(n))


def _good_size(n: int) -> int:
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


def _fft_units(m: int) -> float:
    """Planned cost a point of pocketfft's real FFT of L = 2(m - 1) points: its own factors,
    or Bluestein (three FFTs of a smooth length >= 2L - 1) where its rule picks that."""
    L = 2 * (m - 1)
    if L < 50 or max(_factors(L)) ** 2 <= L:
        return _units(L) / L
    return min(0.5 * _units(L), 3.0 * _units(_good_size(2 * L - 1))) / L


def split_is_faster(m: int) -> bool:
    """Whether `SplitCosine` is predicted cheaper than pocketfft's DCT-I at m points."""
    return SPLIT_NS[0] + SPLIT_NS[1] * m < FFT_NS[0] + FFT_NS[1] * _fft_units(m)


class CosineAxes:
    """The DCT-I along `axes` of arrays of `shape`, per axis by pocketfft or `SplitCosine`
    ("auto": the one `split_is_faster` predicts; "fft", "split": that one on every axis),
    applied from the last axis inwards; `order[axis]` is that axis's mode order."""

    def __init__(self, shape: tuple[int, ...], axes: tuple[int, ...], transform: str = "auto"):
        """Choose and prepare every axis's transform."""
        if transform not in ("auto", "fft", "split"):
            raise ValueError(f"transform {transform!r}: auto, fft or split")
        self.axes = tuple(sorted(axes, reverse=True))
        self.transforms: list[SplitCosine | None] = [
            SplitCosine(shape, axis)
            if transform == "split" or transform == "auto" and split_is_faster(shape[axis])
            else None for axis in self.axes]
        self.order = {axis: np.arange(shape[axis]) if t is None else t.order
                      for axis, t in zip(self.axes, self.transforms)}
        self.pocketfft_only = not any(t is not None for t in self.transforms)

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
