"""A direct spectral solve of S y = b when S is a lattice's Kronecker sum (fast Poisson solver).

On a rectangle or box lattice with m_k points per axis (natural order, last axis fastest),
the pairwise Laplacian with trapezoid face weights and insulated (or flux) walls, and the
trapezoid volumes V, give effective matrices of the form

    S = c_0 W_1 x ... x W_d + sum_k c_k W_1 x .. x K_k x .. x W_d

with W_k = diag(1/2, 1, ..., 1, 1/2) and K_k the 1D Neumann stiffness tridiag(-1, 2, -1)
(1 at both ends). Each W_k^-1 K_k is diagonalised by the type-I discrete cosine transform:
eigenvectors cos(pi j l / (m_k - 1)), eigenvalues lam_l = 2 - 2 cos(pi l / (m_k - 1)), so

    y = IDCT-I( DCT-I(W^-1 b) / (c_0 + sum_k c_k lam_k) )

with no factor. Each axis's DCT-I runs by pocketfft (O(n log n)), by a real FFT of half its
length, by the even/odd split of its matrix (m flops a point, whatever the length's factors)
or, where N = m - 1 is an odd prime (pocketfft's FFT then goes the slow Bluestein way), by
Rader's cyclic correlation of (N - 1)/2 points: whichever `cfcore.cosine_axes` predicts
cheapest.
`lattice_form` recognises S from its own entries (the strides of row 0 give the shape, an
interior row the c_k) and accepts it only when the rebuilt Kronecker sum equals S to
rounding; any other matrix (convection walls, fixed temperatures, clouds, advection) is left
to the other solvers of `cfcore.solvers`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cfcore.cosine_axes import CosineAxes
from cfcore.step_kernels import AVAILABLE, njit

MATCH_RTOL = 1e-12  # entries of S and the rebuilt Kronecker sum agree to this (x max |S|)
# Subnormal numbers (|x| < 2.2e-308) are flushed to zero before the forward and after the
# tridiagonal sweep: the far field of a localised source underflows gradually, and 2-3 % of
# subnormal entries made the DCT 3x and the sweep 3.4x slower (2.9 against 0.74 ms a solve
# on the 173^2 Cattaneo plate, measured); the change is below 2.2e-308 absolute.
TINY = float(np.finfo(float).tiny)


@dataclass(frozen=True)
class LatticeForm:
    """S = c_0 (x W_k) + sum_k c_k (.. x K_k x ..) on a lattice of `shape` points."""

    shape: tuple[int, ...]
    c0: float
    c: tuple[float, ...]


def _weights(m: int) -> np.ndarray:
    w = np.ones(m)
    w[[0, -1]] = 0.5
    return w


def _stiffness(m: int) -> sp.csr_matrix:
    main = np.full(m, 2.0)
    main[[0, -1]] = 1.0
    return sp.diags([-np.ones(m - 1), main, -np.ones(m - 1)], [-1, 0, 1], format="csr")


def kronecker_sum(form: LatticeForm) -> sp.csr_matrix:
    """The matrix of `form` (sparse, natural lattice order)."""
    W = [sp.diags(_weights(m)) for m in form.shape]
    out = form.c0 * _kron_all(W)
    for k, ck in enumerate(form.c):
        factors = list(W)
        factors[k] = _stiffness(form.shape[k])
        out = out + ck * _kron_all(factors)
    return out.tocsr()


def _kron_all(factors) -> sp.csr_matrix:
    out = factors[0]
    for f in factors[1:]:
        out = sp.kron(out, f, format="csr")
    return sp.csr_matrix(out)


def _shape_from_strides(A: sp.csr_matrix) -> tuple[int, ...] | None:
    """Lattice shape from the column offsets of row 0 (1, m_d, m_d m_(d-1), ...)."""
    n = A.shape[0]
    row0 = np.sort(A.indices[A.indptr[0]:A.indptr[1]])
    strides = [int(s) for s in row0[row0 > 0]]
    if not 1 <= len(strides) <= 3 or strides[0] != 1:
        return None
    strides.append(n)
    shape = []
    for lo, hi in zip(strides[:-1], strides[1:]):
        if hi % lo or hi // lo < 3:
            return None
        shape.append(hi // lo)
    return tuple(reversed(shape))


def lattice_form(A: sp.spmatrix, positive: bool = True) -> LatticeForm | None:
    """The Kronecker-sum form of A, or None when A is not one (to MATCH_RTOL); c_0 > 0
    unless `positive` is False (K itself, c_0 = 0 between insulated walls:
    `cfcore.lattice_step`)."""
    A = sp.csr_matrix(A)
    n = A.shape[0]
    if n < 27 or A.nnz > 7 * n:
        return None
    shape = _shape_from_strides(A)
    if shape is None:
        return None
    strides = np.cumprod((1,) + shape[::-1])[:-1][::-1]  # per axis, C order
    centre = int(sum((m // 2) * s for m, s in zip(shape, strides)))
    c = tuple(-float(A[centre, centre + int(s)]) for s in strides)
    c0 = float(A[centre, centre]) - 2.0 * sum(c)
    if not ((c0 > 0.0 or not positive) and all(ck > 0.0 for ck in c)):
        return None
    form = LatticeForm(shape, c0, c)
    if not A.has_canonical_format:
        A = A.copy()
        A.sum_duplicates()
    if AVAILABLE:
        pad = 3 - len(shape)
        worst, count = _mismatch_compiled(
            A.indptr, A.indices, A.data,
            np.array((1,) * pad + shape, dtype=np.int64), c0, np.array((0.0,) * pad + c))
        size = int(np.prod(shape))
        wanted = size + 2 * sum(size // m * (m - 1) for m in shape)
        ok = worst <= MATCH_RTOL * float(np.abs(A.data).max()) and count == wanted
        return form if ok else None
    return form if _matches(A, form) else None


@njit(cache=True, nogil=True)
def _mismatch_compiled(indptr, indices, data, shape, c0, c):  # pragma: no cover
    """(max |A - sum|, entries where the sum is nonzero) over A's pattern (`_matches`)."""
    worst, count = 0.0, 0
    ri = np.zeros(3, np.int64)
    w = np.ones(3)
    stride = np.array([shape[1] * shape[2], shape[2], 1])
    for i in range(indptr.shape[0] - 1):
        rem = i
        for a in range(2, -1, -1):
            ri[a] = rem % shape[a]
            rem //= shape[a]
            end = ri[a] == 0 or ri[a] == shape[a] - 1
            w[a] = 0.5 if end and shape[a] > 1 else 1.0
        prod = w[0] * w[1] * w[2]
        diag = c0 * prod
        for a in range(3):
            if shape[a] > 1:
                diag += c[a] * (1.0 if w[a] == 0.5 else 2.0) * prod / w[a]
        for k in range(indptr[i], indptr[i + 1]):
            delta = indices[k] - i
            expected = 0.0
            if delta == 0:
                expected = diag
            else:
                for a in range(3):  # a neighbour along axis a without wrapping round
                    if shape[a] > 1 and (delta == stride[a] and ri[a] + 1 < shape[a]
                                         or delta == -stride[a] and ri[a] > 0):
                        expected = -c[a] * prod / w[a]
            if expected != 0.0:
                count += 1
            worst = max(worst, abs(data[k] - expected))
    return worst, count


def _matches(A: sp.csr_matrix, form: LatticeForm) -> bool:
    """Every stored entry of A equals the Kronecker sum's, and none of its entries is absent
    (entry by entry on A's pattern: building the sum and subtracting took 3 s at 1e6)."""
    shape, n = form.shape, A.shape[0]
    rows = np.repeat(np.arange(n), np.diff(A.indptr))
    ri = np.unravel_index(rows, shape)
    ci = np.unravel_index(A.indices, shape)
    w = [_weights(m)[r] for m, r in zip(shape, ri)]
    prod = np.prod(w, axis=0)
    expected = np.zeros(A.nnz)
    diag = rows == A.indices
    expected[diag] = form.c0 * prod[diag]
    step = np.zeros(A.nnz, dtype=np.int64)  # number of axes in which row and column differ
    for r, c in zip(ri, ci):
        step += r != c
    for k, (m, ck) in enumerate(zip(shape, form.c)):
        others = prod / w[k]  # weights of the other axes (all >= 1/2, no zero division)
        end = (ri[k] == 0) | (ri[k] == m - 1)
        expected[diag] += (ck * np.where(end, 1.0, 2.0) * others)[diag]
        nbr = (step == 1) & (np.abs(ri[k] - ci[k]) == 1)
        expected[nbr] = -ck * others[nbr]
    scale = float(np.abs(A.data).max())
    if float(np.abs(A.data - expected).max()) > MATCH_RTOL * scale:
        return False
    size = np.prod(shape)
    wanted = size + 2 * sum(size // m * (m - 1) for m in shape)
    return int(np.count_nonzero(expected)) == wanted


class LatticeSolve:
    """y = S^-1 b: DCT-I along every axis but the first, then per cosine mode the
    tridiagonal system along the first axis by a prepared Thomas recursion (module doc).

    Per mode l (eigenvalues lam of the transformed axes) the first axis carries
    T_l = (c_0 + sum_{k>0} c_k lam_k) W_1 + c_1 K_1, symmetric positive definite and
    diagonally dominant, so the recursion without pivoting is stable. The transforms along
    contiguous axes only: DCT-I along all axes of a 1000^2 lattice took 0.32 s a solve,
    this 2-4x less (measured, `verification.bench.scaling`). The modes of a split axis come
    in its split order (even l, then odd), their eigenvalues in the same order."""

    kind = "lattice"
    perm = None

    def __init__(self, form: LatticeForm, transform: str = "auto"):
        """Prepare the transforms, the eigenvalues and the Thomas coefficients of every mode;
        `transform`: "auto" (per axis the one predicted cheapest), "fft" (pocketfft),
        "half", "split" or "rader" (`cfcore.cosine_axes.CosineAxes`)."""
        self.form = form
        shape = form.shape
        m1, rest = shape[0], shape[1:]
        self.rest_axes = tuple(range(1, len(shape)))
        self.cosines = CosineAxes(shape, self.rest_axes, transform)
        w_rest = np.ones(rest)
        a = np.full(rest, form.c0)
        for k, m in enumerate(rest):
            view = [1] * len(rest)
            view[k] = m
            w_rest = w_rest * _weights(m).reshape(view)
            modes = self.cosines.order[k + 1]  # the transform's mode order
            lam = 2.0 - 2.0 * np.cos(np.pi * modes / (m - 1))
            a = a + form.c[k + 1] * lam.reshape(view)
        self.inv_w_rest = 1.0 / w_rest
        # T_l: diagonal a_l w_i + c_1 k_ii, off-diagonals -c_1 (Thomas: off = -c_1)
        c1 = form.c[0]
        w1, k1 = _weights(m1), _stiffness(m1).diagonal()
        diag = w1[:, None] * a.ravel()[None, :] + c1 * k1[:, None]  # (m1, modes)
        # the back substitution's c'_i = -c_1 / den_i is -c_1 inv_den_i, not stored: one
        # array fewer to read (a 1000^2 recursion 1.63 -> 1.36 ms, 8 MB less)
        self.inv_den = np.empty_like(diag)
        den = diag[0]
        for i in range(m1):
            if i:
                den = diag[i] - c1 * c1 * self.inv_den[i - 1]
            self.inv_den[i] = 1.0 / den
        self.c1 = c1
        self.factor_nnz = diag.size
        self.solve_permuted = self.__call__

    def __call__(self, b: np.ndarray) -> np.ndarray:
        """S^-1 b (a new array)."""
        shape = self.form.shape
        if AVAILABLE:
            f = np.empty(shape)
            _scaled_flushed(np.asarray(b, dtype=float).reshape(shape[0], -1),
                            self.inv_w_rest.reshape(-1), f.reshape(shape[0], -1))
        else:
            f = np.asarray(b, dtype=float).reshape(shape) * self.inv_w_rest
            f[np.abs(f) < TINY] = 0.0
        y = self.core(f)
        if self.rest_axes:
            if AVAILABLE:
                _flushed(y)
            else:
                y[np.abs(y) < TINY] = 0.0
        return y

    def core(self, f: np.ndarray) -> np.ndarray:
        """The transforms and the recursion on f = W_rest^-1 b, flushed (any shape of
        `form.shape`'s size; overwritten), unflushed: the lattice step of
        `cfcore.lattice_step` scales and flushes in its own passes."""
        shape = self.form.shape
        g, inputs = self.cosines.forward(f.reshape(shape))
        self._recursion(g)
        return self.cosines.inverse(g, inputs).ravel()

    def _recursion(self, x: np.ndarray) -> None:
        g = x.reshape(self.form.shape[0], -1)
        if AVAILABLE:
            _thomas_compiled(g, self.inv_den, self.c1)
        else:
            _thomas(g, self.inv_den, self.c1)


def _thomas(g: np.ndarray, inv_den: np.ndarray, c1: float) -> None:
    """The prepared Thomas recursion along axis 0 of g (every column a mode), in place."""
    g[0] *= inv_den[0]
    for i in range(1, g.shape[0]):
        g[i] += c1 * g[i - 1]
        g[i] *= inv_den[i]
    for i in range(g.shape[0] - 2, -1, -1):
        g[i] += c1 * inv_den[i] * g[i + 1]
    g[np.abs(g) < TINY] = 0.0


@njit(cache=True, nogil=True)
def _thomas_compiled(g, inv_den, c1):  # pragma: no cover
    """`_thomas` compiled: the numpy loop cost ~3 us a row, most of a 1e4-1e5 solve.
    Subnormal results are flushed to zero (module doc)."""
    m, modes = g.shape
    for j in range(modes):
        g[0, j] *= inv_den[0, j]
    for i in range(1, m):
        for j in range(modes):
            g[i, j] = (g[i, j] + c1 * g[i - 1, j]) * inv_den[i, j]
    for j in range(modes):
        if abs(g[m - 1, j]) < TINY:
            g[m - 1, j] = 0.0
    for i in range(m - 2, -1, -1):
        for j in range(modes):
            v = g[i, j] + c1 * inv_den[i, j] * g[i + 1, j]
            g[i, j] = v if abs(v) >= TINY else 0.0


@njit(cache=True, nogil=True)
def _scaled_flushed(b, w, out):  # pragma: no cover
    """out[i, j] = b[i, j] w[j], subnormal products flushed to zero."""
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            v = b[i, j] * w[j]
            out[i, j] = v if abs(v) >= TINY else 0.0


@njit(cache=True, nogil=True)
def _flushed(a):  # pragma: no cover
    """Subnormal entries of a set to zero, in place."""
    for i in range(a.shape[0]):
        if abs(a[i]) < TINY:
            a[i] = 0.0
