"""Two computations of the type-I cosine transform along one axis besides pocketfft's.

The DCT-I of m = N + 1 points (scipy's unnormalised type 1) and its inverse are

    X_k = sum_n C_kn x_n,  C_kn = c_n cos(pi k n / N),  c_0 = c_N = 1, else 2;  C C = 2N I.

pocketfft computes it as a real FFT of 2N points on the mirrored row; where 2N has a large
prime factor (N prime: the 174^2 and 548^2 lattices) that FFT takes the Bluestein path at
about 40 ns a point against 5-9 for a smooth length.

- `SplitCosine`: C_k,N-n = (-1)^k C_kn, so the even k see only u_n = x_n + x_N-n and the odd
  k only v_n = x_n - x_N-n (n < N/2; u_N/2 = x_N/2 for N even): two matrices of about
  (m/2)^2, m flops a point by BLAS, whatever the length's factors. Its output comes in split
  order (the even k, then the odd k): the lattice solve's recursion runs per mode, in any
  order, and takes its eigenvalues in that order (`SplitCosine.order`).
- `HalfCosine`: a real FFT of N points instead of 2N, with one pass before and one after.

`cfcore.cosine_axes` chooses per length among these, pocketfft's and, where N is an odd
prime, `cfcore.rader_cosine.RaderCosine`.
"""

from __future__ import annotations

import numpy as np

from cfcore.step_kernels import njit

BLOCK = 65536  # points a block of `HalfCosine` (0.5 MB, in cache between its passes)
# SplitCosine's forward into x, not into a buffer of the array's size: on the rows axis of a
# 109^3 box (11881 x 109, out of cache) 8.5 against 11.0 ns a point (t18review, measured)
IN_PLACE = True
RFFT_OUT = np.lib.NumpyVersion(np.__version__) >= "2.0.0"  # numpy.fft.rfft's `out`


def _rfft_into(y: np.ndarray, Y: np.ndarray) -> None:
    """Y = rfft(y) along axis 1, into Y (numpy >= 2; before it, scipy's result copied)."""
    if RFFT_OUT:
        np.fft.rfft(y, axis=1, out=Y)
    else:
        import scipy.fft

        Y[...] = scipy.fft.rfft(y, axis=1, workers=1)


def lines_of(a: np.ndarray, view: tuple[int, int, int]) -> np.ndarray:
    """a as (batch, m, inner), a view of it: where that reshape would copy (a non-C-order
    array whose leading axes cannot merge) the writes would go into the copy and the caller
    would read its array unchanged (a Fortran-order (5, 6, 548) along axis 2: error 1.0
    of max |X|, measured), so it is refused."""
    out = a.reshape(view)
    if not a.flags.c_contiguous and not np.may_share_memory(out, a):  # C order: 0.2 us a call
        raise ValueError(f"an array of shape {a.shape} and strides {a.strides} cannot be "
                         f"written as {view} in place: pass a C-order array")
    return out


def _cosines(rows: np.ndarray, cols: np.ndarray, n_half: int) -> np.ndarray:
    """cos(pi r c / N), N = n_half, with r c reduced modulo 2N in integers (exact argument)."""
    prod = np.outer(rows, cols) % (2 * n_half)
    return np.cos(np.pi * prod / n_half)


class SplitCosine:
    """The DCT-I along `axis` of arrays of `shape` (C order), by the even/odd split (module
    doc): `forward` writes the modes in split order into x itself (IN_PLACE), `inverse`
    takes them in that order and writes the points into a given array (may be the modes').
    A block's sums and differences (u, v) and products (a, b) are in buffers of their own,
    formed before the block is written."""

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
        self.block = max(1, min(batch, BLOCK // (m * inner)))
        half = (self.block, self.H, inner)
        self.u, self.a = np.empty(half), np.empty(half)
        self.v, self.b = (np.empty((self.block, self.P, inner)) for _ in range(2))
        self.out = None if IN_PLACE else np.empty(self.view)

    def _mul(self, M: np.ndarray, x: np.ndarray, out: np.ndarray) -> None:
        if self.view[2] == 1:
            np.matmul(x[:, :, 0], M, out=out[:, :, 0])
        else:
            np.matmul(M, x, out=out)

    def forward(self, x: np.ndarray) -> np.ndarray:
        """The modes of x (of `shape`'s size), split order, written into x (IN_PLACE; else
        into the transform's own buffer, x read only); in blocks of `block` batch entries."""
        x = lines_of(x, self.view) if IN_PLACE else x.reshape(self.view)
        modes = x if self.out is None else self.out
        N, P, H = self.m - 1, self.P, self.H
        for b0 in range(0, self.view[0], self.block):
            xb, g = x[b0:b0 + self.block], modes[b0:b0 + self.block]
            u, v = self.u[:len(xb)], self.v[:len(xb)]
            lo, hi = xb[:, :P], xb[:, N:N - P:-1]
            np.add(lo, hi, out=u[:, :P])
            if H > P:
                u[:, P] = xb[:, P]
            np.subtract(lo, hi, out=v)
            self._mul(self.E, u, g[:, :H])
            self._mul(self.O, v, g[:, H:])
        return modes.reshape(self.shape)

    def inverse(self, g: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The points of modes g (split order, of `shape`'s size; read only unless it is
        `out`), written into `out` (of `shape`'s size, may be g) and returned in `shape`."""
        g = g.reshape(self.view)
        y = lines_of(out, self.view)
        N, P, H = self.m - 1, self.P, self.H
        for b0 in range(0, self.view[0], self.block):
            gb, yb = g[b0:b0 + self.block], y[b0:b0 + self.block]
            a, b = self.a[:len(gb)], self.b[:len(gb)]
            self._mul(self.Ei, gb[:, :H], a)
            self._mul(self.Oi, gb[:, H:], b)
            np.add(a[:, :P], b, out=yb[:, :P])
            np.subtract(a[:, :P], b, out=yb[:, N:N - P:-1])
            if H > P:
                yb[:, P] = a[:, P]
        return y.reshape(self.shape)


class NaturalOrderCosine:
    """A DCT-I in natural mode order by one map `_apply(x, out, scale)` run both ways: the
    inverse is the forward over 2N (C C = 2N I)."""

    m: int

    def _apply(self, x: np.ndarray, out: np.ndarray, scale: float) -> np.ndarray:
        raise NotImplementedError

    def forward(self, x: np.ndarray) -> np.ndarray:
        """The modes of x (read only), natural order, written into x."""
        return self._apply(x, x, 1.0)

    def inverse(self, g: np.ndarray, out: np.ndarray) -> np.ndarray:
        """The points of the modes g (read only), written into `out` (may be g)."""
        return self._apply(g, out, 0.5 / (self.m - 1))


class HalfCosine(NaturalOrderCosine):
    """The DCT-I along `axis` by a real FFT of N points (FFTPACK's `cost`): with
    T1_n = x_n + x_N-n, T2_n = x_n - x_N-n and y_n = T1_n - 2 sin(pi n / N) T2_n (n < N),
    Y = rfft(y) gives X_2k = Re Y_k and X_2k+1 = X_2k-1 - Im Y_k from X_1 = sum_n c_n T2_n
    cos(pi n / N) (n < N/2). Half the FFT length of pocketfft's DCT-I (a real FFT of 2N on
    the mirrored row); natural mode order; the inverse is the same map over 2N."""

    def __init__(self, shape: tuple[int, ...], axis: int):
        """Prepare the sines, the X_1 weights and the buffer of y."""
        m = shape[axis]
        N = m - 1
        self.shape, self.axis, self.m = tuple(shape), axis, m
        self.order = np.arange(m)
        batch = int(np.prod(shape[:axis], dtype=np.int64))
        inner = int(np.prod(shape[axis + 1:], dtype=np.int64))
        self.view = (batch, m, inner)
        n = np.arange((N + 1) // 2)
        self.sines = 2.0 * np.sin(np.pi * np.arange(N) / N)
        self.w1 = np.where(n == 0, 1.0, 2.0) * _cosines(n, np.ones(1, dtype=np.int64), N)[:, 0]
        self.block = max(1, min(batch, BLOCK // (m * inner)))
        self.y = np.empty((self.block, N, inner))
        self.x1 = np.empty((self.block, inner))
        self.Y = np.empty((self.block, N // 2 + 1, inner), dtype=complex)

    def _apply(self, x: np.ndarray, out: np.ndarray, scale: float) -> np.ndarray:
        """In blocks of `block` batch entries: pre-pass, FFT and post-pass on one block
        while it is in cache (one pass over memory; unblocked, the three passes cost a
        1000^2 solve 16.2 ms against pocketfft's 13.8). numpy's FFT (pocketfft too) writes
        into a buffer of its own: scipy's allocated every block's result, 150 against 200 us
        at 207 x 315."""
        xs, outs = x.reshape(self.view), lines_of(out, self.view)
        batch, m, inner = self.view
        for lo in range(0, batch, self.block):
            hi = min(lo + self.block, batch)
            y, x1, Y = self.y[:hi - lo], self.x1[:hi - lo], self.Y[:hi - lo]
            if inner == 1:  # rows: the kernels on 2D views
                _half_pre_rows(xs[lo:hi, :, 0], self.sines, self.w1, y[:, :, 0], x1[:, 0])
                _rfft_into(y[:, :, 0], Y[:, :, 0])
                _half_post_rows(Y[:, :, 0].view(np.float64), x1[:, 0], scale,
                                outs[lo:hi, :, 0])
            else:
                _half_pre(xs[lo:hi], self.sines, self.w1, y, x1)
                _rfft_into(y, Y)
                _half_post(Y, x1, scale, outs[lo:hi])
        return out.reshape(self.shape)


@njit(cache=True, nogil=True)
def _half_pre(x, sines, w1, y, x1):  # pragma: no cover
    """y and X_1 of `HalfCosine` from x (batch, m, inner)."""
    batch, m, inner = x.shape
    N = m - 1
    P = (N + 1) // 2
    for b in range(batch):
        for i in range(inner):
            y[b, 0, i] = x[b, 0, i] + x[b, N, i]
            x1[b, i] = w1[0] * (x[b, 0, i] - x[b, N, i])
        for n in range(1, P):
            for i in range(inner):
                lo, hi = x[b, n, i], x[b, N - n, i]
                t1, t2 = lo + hi, lo - hi
                y[b, n, i] = t1 - sines[n] * t2
                y[b, N - n, i] = t1 + sines[n] * t2
                x1[b, i] += w1[n] * t2
        if N % 2 == 0:
            for i in range(inner):
                y[b, P, i] = 2.0 * x[b, P, i]


@njit(cache=True, nogil=True)
def _half_post(Y, x1, scale, out):  # pragma: no cover
    """X of `HalfCosine` from Y = rfft(y) and X_1, times `scale`, into out (batch, m, inner)."""
    batch, m, inner = out.shape
    for b in range(batch):
        for i in range(inner):
            out[b, 0, i] = Y[b, 0, i].real * scale
            out[b, 1, i] = x1[b, i] * scale
        for k in range(1, (m + 1) // 2):
            for i in range(inner):
                out[b, 2 * k, i] = Y[b, k, i].real * scale
        for k in range(1, m // 2):
            for i in range(inner):
                out[b, 2 * k + 1, i] = out[b, 2 * k - 1, i] - Y[b, k, i].imag * scale


@njit(cache=True, nogil=True)
def _half_pre_rows(x, sines, w1, y, x1):  # pragma: no cover
    """`_half_pre` on rows (batch, m): one row at a time, contiguous (1.8 -> 0.? ms at 1e6)."""
    batch, m = x.shape
    N = m - 1
    P = (N + 1) // 2
    for b in range(batch):
        acc = w1[0] * (x[b, 0] - x[b, N])
        y[b, 0] = x[b, 0] + x[b, N]
        for n in range(1, P):
            lo, hi = x[b, n], x[b, N - n]
            t1, t2 = lo + hi, lo - hi
            y[b, n] = t1 - sines[n] * t2
            y[b, N - n] = t1 + sines[n] * t2
            acc += w1[n] * t2
        if N % 2 == 0:
            y[b, P] = 2.0 * x[b, P]
        x1[b] = acc


@njit(cache=True, nogil=True)
def _half_post_rows(Yr, x1, scale, out):  # pragma: no cover
    """`_half_post` on rows, Yr the rfft as (batch, 2 (N // 2 + 1)) reals (re, im pairs)."""
    batch, m = out.shape
    for b in range(batch):
        out[b, 0] = Yr[b, 0] * scale
        odd = x1[b] * scale
        out[b, 1] = odd
        for k in range(1, (m + 1) // 2):
            out[b, 2 * k] = Yr[b, 2 * k] * scale
        for k in range(1, m // 2):
            odd -= Yr[b, 2 * k + 1] * scale
            out[b, 2 * k + 1] = odd
