"""The type-I cosine transform at a prime N by two real cyclic correlations of length (N - 1)/2.

For m = N + 1 points with N an odd prime, the DCT-I (scipy's unnormalised type 1)

    X_k = sum_n c_n x_n cos(pi k n / N),  c_0 = c_N = 1, else 2,

splits as in `cfcore.cosine_transform.SplitCosine`: with P = (N + 1)/2, u_n = x_n + x_N-n and
v_n = x_n - x_N-n (n < P), the even outputs are X_2j = sum_n c_n u_n cos(2 pi j n / N), and,
from cos(pi (N - 2j) n / N) = (-1)^n cos(2 pi j n / N), the odd ones are
X_N-2j = sum_n c_n (-1)^n v_n cos(2 pi j n / N) (j < P). Both are the same sum

    Y_j = w_0 + sum_{n=1}^{P-1} w_n cos(2 pi j n / N),   Y_0 = sum_n w_n,

over w = c u or c (-1)^n v. Rader's idea (Proc. IEEE 56, 1968) for a prime length: with g a
generator of the integers modulo N, n = r(q) = min(g^q, N - g^q) mod N runs over 1 .. P-1
once as q runs over 0 .. R-1, R = (N - 1)/2, and cos(2 pi r(p) r(q) / N) = h(p + q) with
h(t) = cos(2 pi g^t / N), periodic in R (g^R = -1). So

    Y_r(p) = w_0 + sum_q w_r(q) h(p + q),

a cyclic correlation of length R: an FFT of the gathered w, a product with the fixed
spectrum of h, an inverse FFT. h is real, so the two halves go as one complex line
w_even + i w_odd (one complex FFT of R points costs 2.15 ns a point at R = 273 against 2.72
for two real ones, measured). Per line one FFT and one inverse at length R where
`SplitCosine` takes about m flops a point by dense matrices; where N is prime the FFT of 2N
or N that pocketfft and `HalfCosine` use goes the slow Bluestein way, R = (N - 1)/2 does not
(547: R = 273 = 3 7 13). The inverse is the same map over 2N (C C = 2N I). Natural order.

Measured (forward and inverse, CPU ns a point, one thread): on the 548^2 lattice 13.8
against the split's 21.3 and the half path's 35.8; the lattice solve there 5.3 against
7.4 ms with the split. Where R itself has a large prime factor the split stays cheaper
(174 points, R = 86 = 2 43: 23 against 10): `cfcore.cosine_axes` chooses by length.
"""

from __future__ import annotations

import numpy as np

from cfcore.cosine_transform import BLOCK, RFFT_OUT, NaturalOrderCosine, lines_of
from cfcore.step_kernels import njit


def is_odd_prime(n: int) -> bool:
    """n an odd prime (trial division: the lengths here are below 1e5)."""
    if n < 3 or n % 2 == 0:
        return False
    return all(n % d for d in range(3, int(n ** 0.5) + 1, 2))


def generator(N: int) -> int:
    """The smallest generator of the multiplicative group modulo the odd prime N: g with
    g^((N-1)/p) != 1 for every prime p dividing N - 1."""
    order, rest, primes, p = N - 1, N - 1, [], 2
    while p * p <= rest:
        if rest % p == 0:
            primes.append(p)
            while rest % p == 0:
                rest //= p
        p += 1
    if rest > 1:
        primes.append(rest)
    return next(g for g in range(2, N) if all(pow(g, order // q, N) != 1 for q in primes))


class RaderCosine(NaturalOrderCosine):
    """The DCT-I along `axis` of arrays of `shape` (C order), m - 1 an odd prime (module
    doc): `forward` writes the modes into x, `inverse` the points into a given array; in
    blocks of about BLOCK points kept in cache between the gather, the FFTs and the scatter."""

    def __init__(self, shape: tuple[int, ...], axis: int):
        """Prepare the generator's index maps, the spectrum of h and the buffers."""
        m = shape[axis]
        N = m - 1
        if not is_odd_prime(N):
            raise ValueError(f"RaderCosine needs m - 1 an odd prime, got m = {m}")
        self.shape, self.axis, self.m = tuple(shape), axis, m
        self.order = np.arange(m)
        batch = int(np.prod(shape[:axis], dtype=np.int64))
        inner = int(np.prod(shape[axis + 1:], dtype=np.int64))
        self.view = (batch, m, inner)
        R = (N - 1) // 2
        g = generator(N)
        powers = np.array([pow(g, q, N) for q in range(R)], dtype=np.int64)
        self.r = np.minimum(powers, N - powers)  # output j = r(p) of correlation entry p
        # the correlation sum_q f(q) h(p + q) as a convolution: the input gathered at -q
        self.gather = self.r[(-np.arange(R)) % R]
        self.h_hat = np.fft.fft(np.cos(2.0 * np.pi * powers / N))
        self.block = max(1, min(batch, BLOCK // (m * inner)))
        lines = self.block * inner
        self.w = np.empty((lines, R), dtype=complex)  # w_even + i w_odd, gathered
        self.ends = np.empty((2, 2, lines))  # (even, odd) x (w_0, sum of w) per line

    def _apply(self, x: np.ndarray, out: np.ndarray, scale: float) -> np.ndarray:
        xs, outs = x.reshape(self.view), lines_of(out, self.view)
        batch, m, inner = self.view
        for lo in range(0, batch, self.block):
            hi = min(lo + self.block, batch)
            lines = (hi - lo) * inner
            w, ends = self.w[:lines], self.ends[:, :, :lines]
            _rader_gather(xs[lo:hi], self.gather, w, ends)
            if RFFT_OUT:
                np.fft.fft(w, axis=1, out=w)
                w *= self.h_hat
                np.fft.ifft(w, axis=1, out=w)
            else:
                w[...] = np.fft.ifft(np.fft.fft(w, axis=1) * self.h_hat, axis=1)
            _rader_scatter(w, ends, self.r, scale, outs[lo:hi])
        return out.reshape(self.shape)


@njit(cache=True, nogil=True)
def _rader_gather(x, gather, w, ends):  # pragma: no cover
    """Per line (b, i) of x (batch, m, inner): c u + i c (-1)^n v gathered at `gather` into
    w (line b inner + i), the two halves' w_0 and sums into ends."""
    batch, m, inner = x.shape
    N = m - 1
    R = gather.shape[0]
    for b in range(batch):
        for i in range(inner):
            line = b * inner + i
            x0, xN = x[b, 0, i], x[b, N, i]
            su, sv = 0.0, 0.0
            for s in range(R):
                n = gather[s]
                lo, hi = x[b, n, i], x[b, N - n, i]
                wu = 2.0 * (lo + hi)
                wv = 2.0 * (lo - hi) if n % 2 == 0 else 2.0 * (hi - lo)
                w[line, s] = complex(wu, wv)
                su += wu
                sv += wv
            ends[0, 0, line] = x0 + xN
            ends[1, 0, line] = x0 - xN
            ends[0, 1, line] = su + x0 + xN
            ends[1, 1, line] = sv + x0 - xN


@njit(cache=True, nogil=True)
def _rader_scatter(z, ends, r, scale, out):  # pragma: no cover
    """X_2j (real part) and X_N-2j (imaginary part): j = r(p) w_0 + z[p], j = 0 the sum;
    times scale, into out (batch, m, inner)."""
    batch, m, inner = out.shape
    N = m - 1
    R = r.shape[0]
    for b in range(batch):
        for i in range(inner):
            line = b * inner + i
            out[b, 0, i] = ends[0, 1, line] * scale
            out[b, N, i] = ends[1, 1, line] * scale
            w0u, w0v = ends[0, 0, line], ends[1, 0, line]
            for p in range(R):
                j = r[p]
                out[b, 2 * j, i] = (w0u + z[line, p].real) * scale
                out[b, N - 2 * j, i] = (w0v + z[line, p].imag) * scale
