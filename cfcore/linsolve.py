"""Prepared solves of the GS4 effective matrix, condensing a block-diagonal flux block.

For A = [[A_TT, A_Tq], [A_qT, A_qq]] with A_qq block diagonal in small blocks (collocated and
pairwise MPS in the lab frame, FEM with discontinuous fluxes; docs/performance.md#condensation) the
Schur complement S = A_TT - A_Tq A_qq^-1 A_qT is prepared once and every solve is

    y = A_qq^-1 r_q,  x_T = S^-1 (r_T - A_Tq y),  x_q = A_qq^-1 (r_q - A_qT x_T).

S^-1 is one of the inner solvers of `cfcore.solvers` (SuperLU, CHOLMOD, SA-AMG CG, Jacobi-CG,
the lattice solve), picked by its cost model, close calls settled by a trial on S
(`cfcore.solver_trial`), unless `method` names one. `factorise` caches prepared solvers by the
matrix content (so by operator, dt and scheme). `kernel_parts` hands the folded matrices to
the compiled step of `cfcore.step_kernels`.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph

from cfcore import csr
from cfcore.banded import BandedSolve, banded_order
from cfcore.lattice_solve import LatticeForm, LatticeSolve, lattice_form
from cfcore.solver_trial import settle
from cfcore.solvers import (  # noqa: F401  (re-exported: DirectSolve, AMGSolve, SolverError)
    SMALL,
    AMGSolve,
    CholmodSolve,
    DirectSolve,
    JacobiCGSolve,
    SolverError,
    is_symmetric,
    predicted_totals,
    structurally_symmetric,
)
from cfcore.step_kernels import INDEX, csr_parts, indices

MAX_LOCAL_BLOCK = 32
CACHE_SIZE = 8
CACHE_MAX_NNZ = 120_000_000  # ~1.4 GB of factor entries kept across runs at most
METHODS = ("auto", "direct", "superlu", "cholmod", "amg", "cg", "banded", "lattice")
LATTICE_MIN = SMALL  # the cost model's small-system floor


def block_diagonal_inverse(A: sp.spmatrix,
                           max_block: int = MAX_LOCAL_BLOCK) -> sp.csr_matrix | None:
    """Inverse of a block-diagonal sparse matrix by batched dense inverses, None if not local."""
    A = sp.csr_matrix(A)
    n = A.shape[0]
    if n == 0:
        return sp.csr_matrix((0, 0))
    row_of_entry = np.repeat(np.arange(n), np.diff(A.indptr))
    if A.nnz == n and np.array_equal(A.indices, row_of_entry):  # plain diagonal
        return sp.diags(1.0 / A.diagonal(), format="csr")
    n_comp, labels = csgraph.connected_components(A, directed=False)
    sizes = np.bincount(labels, minlength=n_comp)
    if sizes.max() > max_block:
        return None
    order = np.argsort(labels, kind="stable")
    starts = np.concatenate([[0], np.cumsum(sizes)])
    rows, cols, vals = [], [], []
    for s in np.unique(sizes):
        comps = np.flatnonzero(sizes == s)
        # dofs of every component of size s as an (nb, s) array; its blocks as (nb, s, s)
        idx = order[starts[comps][:, None] + np.arange(s)[None, :]]
        ii = np.repeat(idx, s, axis=1).ravel()
        jj = np.tile(idx, (1, s)).ravel()
        dense = np.asarray(A[ii, jj]).reshape(len(comps), s, s)
        rows.append(ii)
        cols.append(jj)
        vals.append(np.linalg.inv(dense).ravel())
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )


def as_slice(idx: np.ndarray) -> slice | np.ndarray:
    """A slice when idx is a contiguous range (views instead of fancy-index copies)."""
    if len(idx) and idx[-1] - idx[0] == len(idx) - 1:
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def submatrix(A: sp.csr_matrix, rows: np.ndarray, cols: np.ndarray) -> sp.csr_matrix:
    """A[rows][:, cols] as CSR, by slices where the index sets are contiguous ranges (fancy
    indexing was half of a 1D stepper's set-up: 16 selections at ~60 us each)."""
    return sp.csr_matrix(A[as_slice(rows)][:, as_slice(cols)])


@dataclass(frozen=True)
class KernelParts:
    """Index maps and folded CSR matrices of a prepared solve (for `cfcore.step_kernels`)."""

    p: np.ndarray
    q: np.ndarray
    B: tuple
    Q: tuple
    C: tuple
    perm: np.ndarray
    solve_permuted: object


_NO_INDEX = indices(np.zeros(0, np.int64))  # shared: the kernels' packing copies them
_NO_VALUES = np.zeros(0)


def _empty_csr(rows: int) -> tuple:
    return np.zeros(rows + 1, dtype=INDEX), _NO_INDEX, _NO_VALUES


class FactorisedSolve:
    """x = A^-1 r with A prepared once; condensed onto `primary` dofs when the rest is local.

    steps feeds the cost model of `cfcore.solvers.predicted_totals` (method "auto").
    """

    method: str
    symmetric: bool

    def __init__(self, A: sp.spmatrix, local: np.ndarray | None = None,
                 permc_spec: str | None = None, method: str = "auto", steps: int = 1000,
                 like: FactorisedSolve | None = None):
        """Prepare from the arguments (see the class docstring); like: a solve of a matrix
        with the same pattern (another dt of one operator) whose band or RCM order, method
        and symmetry are reused when its reduced pattern is equal (banded or SuperLU)."""
        if method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {method!r}")
        A = csr.as_csr(A)
        self.n = A.shape[0]
        self.condensed = False
        self.p, self.q = np.arange(self.n, dtype=np.int64), np.zeros(0, np.int64)
        local = np.zeros(0, dtype=np.int64) if local is None else np.asarray(local, np.int64)
        if len(local):
            mask = np.zeros(self.n, dtype=bool)
            mask[local] = True
            p, q = np.flatnonzero(~mask), np.flatnonzero(mask)
            Aqq_inv = block_diagonal_inverse(submatrix(A, q, q))
            if Aqq_inv is not None:
                self.condensed = True
                self.p, self.q = p.astype(np.int64), q.astype(np.int64)
                self.p_view, self.q_view = as_slice(p), as_slice(q)
                A_pq, A_qp = submatrix(A, p, q), submatrix(A, q, p)
                # folded products: B = A_pq A_qq^-1, C = A_qq^-1 A_qp (one matvec each)
                self.B = (A_pq @ Aqq_inv).tocsr()
                self.C = (Aqq_inv @ A_qp).tocsr()
                self.Aqq_inv = Aqq_inv.tocsr()
                diag = Aqq_inv.nnz == Aqq_inv.shape[0] and np.array_equal(
                    Aqq_inv.indices, np.arange(Aqq_inv.shape[0]))
                self.dq = Aqq_inv.diagonal() if diag else None
                A = (submatrix(A, p, p) - self.B @ A_qp).tocsr()
        self.reduced_n = A.shape[0]
        src = like if like is not None and _reusable(like, A) else None
        self.symmetric = bool(src.symmetric) if src else bool(A.shape[0]) and \
            is_symmetric(A)
        band, form = (src.band, None) if src else _structure(A, method, self.symmetric)
        self.band: tuple[np.ndarray, int, int] | None = band
        if permc_spec is None and self.symmetric:  # no second pattern check
            permc_spec = "MMD_AT_PLUS_A"
        self.inner: Any = None
        self.trial: dict[str, float] = {}  # measured totals of a trial (`cfcore.solver_trial`)
        if src:
            method = src.method
        elif method == "auto":
            method = self._auto(A, steps, band, form, permc_spec)
        self.method = "superlu" if method == "direct" else method
        if A.shape[0]:
            order = None
            if src and self.method == "superlu":
                # its RCM order composed with SuperLU's column order, so no order is sought
                # again (NATURAL): the same fill, the factor 0.45 -> 0.32 ms at 361 unknowns
                inner: Any = src.inner
                order = inner.perm[np.argsort(inner.lu.perm_c)]
                permc_spec = "NATURAL"
            if self.inner is None:
                self.inner = _inner(A, self.method, permc_spec, band, form, order)
            self.method = self.inner.kind
        self.factor_nnz = self.inner.factor_nnz if self.inner is not None else 0
        self.reduced = A  # for the cost model's report (`verification.bench.solvers`)
        self._parts: KernelParts | None = None

    def _auto(self, A, steps: int, band, form, permc_spec) -> str:
        """The method of "auto": banded when A is banded, SuperLU below `SMALL`, otherwise
        the cost model's pick, settled by a trial when it is a close call (the trial's
        prepared solve is kept as `inner`)."""
        if band is not None:
            return "banded"
        if A.shape[0] < SMALL:
            return "superlu"
        totals = predicted_totals(A, steps, self.symmetric, form is not None,
                                  len(form.shape) if form is not None else None)
        method, self.inner, self.trial = settle(
            totals, steps, A.shape[0], lambda k: _inner(A, k, permc_spec, band, form))
        return method

    @property
    def lu(self):
        """The SuperLU object of a direct solve (None otherwise)."""
        return getattr(self.inner, "lu", None)

    def _solve(self, r: np.ndarray) -> np.ndarray:
        return self.inner(r) if self.inner is not None else r

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        if not self.condensed:
            return self._solve(r)
        r_p, r_q = r[self.p_view], r[self.q_view]
        x = np.empty_like(r)
        x_p = self._solve(r_p - self.B @ r_q)
        x[self.p_view] = x_p
        y = self.dq * r_q if self.dq is not None else self.Aqq_inv @ r_q
        x[self.q_view] = y - self.C @ x_p
        return x

    def kernel_parts(self) -> KernelParts | None:
        """The pieces the fused step needs, built once (None without an inner solver)."""
        if self.inner is None:
            return None
        if self._parts is None:
            nr = self.reduced_n
            perm = self.inner.perm
            perm = indices(np.arange(nr) if perm is None else perm)
            if self.condensed:
                B, Q, C = csr_parts(self.B), csr_parts(self.Aqq_inv), csr_parts(self.C)
                p, q = indices(self.p), indices(self.q)
            else:  # p = 0 .. n - 1, in range as perm is (checked): 18 -> 4 us at 50 unknowns
                B, Q, C = _empty_csr(nr), _empty_csr(0), _empty_csr(0)
                p, q = np.arange(self.n, dtype=INDEX), _NO_INDEX
            self._parts = KernelParts(p, q, B, Q, C, perm, self.inner.solve_permuted)
        return self._parts


def _structure(A: sp.csr_matrix, method: str, symmetric: bool):
    """(band, lattice form) of A where `method` may use them, else None each.

    A lattice Kronecker sum in 2D or 3D goes to the cost model as the `lattice` candidate
    and skips the band search (its RCM took ~1 s at 1e6 to find a band of 1000); a narrow
    band (1D, lattices too) is factorised as a band: cheaper than any candidate to set up
    and to apply, and compiled into the time loop (`cfcore.step_loop`)."""
    n = A.shape[0]
    form = None
    if method in ("auto", "lattice") and symmetric and n >= (
            LATTICE_MIN if method == "auto" else 1):
        form = lattice_form(A)
        if form is not None and len(form.shape) < 2 and method == "auto":
            form = None
    band = (banded_order(A) if form is None and method in ("auto", "banded") and n
            else None)
    return band, form


def _reusable(like: FactorisedSolve, A: sp.csr_matrix) -> bool:
    """True when `like` (banded or SuperLU) factorised a reduced matrix of A's pattern."""
    if like.inner is None or like.method not in ("banded", "superlu"):
        return False
    A.sum_duplicates()  # canonical (sorted) indices, as the earlier one has by now
    B = like.reduced
    return B.shape == A.shape and B.nnz == A.nnz and np.array_equal(B.indptr, A.indptr) \
        and np.array_equal(B.indices, A.indices)


def _inner(A: sp.csr_matrix, method: str, permc_spec: str | None,
           band: tuple[np.ndarray, int, int] | None = None, form: LatticeForm | None = None,
           order: np.ndarray | None = None):
    """The inner solver for `method`; CHOLMOD falls back to SuperLU when absent or not SPD,
    a banded LU when the band is too wide, numba absent or a pivot vanishes, the lattice
    solve when A is not a lattice Kronecker sum (`form` None)."""
    if method == "lattice" and form is not None:
        return LatticeSolve(form)
    if method == "banded" and band is not None:
        try:
            return BandedSolve(A, band)
        except np.linalg.LinAlgError:
            pass
    if method == "amg":
        return AMGSolve(A)
    if method == "cg":
        return JacobiCGSolve(A)
    if method == "cholmod":
        try:
            return CholmodSolve(A)
        except Exception:  # noqa: BLE001 - ImportError or CholmodNotPositiveDefiniteError
            pass
    return DirectSolve(A, permc_spec, order)


_CACHE: OrderedDict = OrderedDict()


def matrix_key(A: sp.spmatrix, local: np.ndarray | None, method: str) -> tuple:
    """Content hash of (A, local dofs, method): equal operators, dt and scheme give equal A."""
    A = csr.as_csr(A)
    h = hashlib.blake2b(digest_size=16)
    for arr in (A.indptr, A.indices, A.data):  # the buffers themselves, not bytes copies
        h.update(np.ascontiguousarray(arr).data.cast("B"))
    if local is not None:
        h.update(np.ascontiguousarray(local, dtype=np.int64).data.cast("B"))
    return (A.shape, A.nnz, h.hexdigest(), method)


def factorise(A: sp.spmatrix, local: np.ndarray | None = None, method: str = "auto",
              cache: bool = True, steps: int = 1000,
              like: FactorisedSolve | None = None) -> FactorisedSolve:
    """A prepared FactorisedSolve, reused across runs with the same (operator, dt, scheme);
    like: a solve of the same pattern to take the ordering from (`FactorisedSolve`)."""
    if not cache:
        return FactorisedSolve(A, local, method=method, steps=steps, like=like)
    key = matrix_key(A, local, method)
    hit = _CACHE.get(key)
    if hit is not None:
        _CACHE.move_to_end(key)
        return hit
    solver = FactorisedSolve(A, local, method=method, steps=steps, like=like)
    _CACHE[key] = solver
    while len(_CACHE) > 1 and (len(_CACHE) > CACHE_SIZE or sum(
            v.factor_nnz for v in _CACHE.values()) > CACHE_MAX_NNZ):
        _CACHE.popitem(last=False)
    return solver


def clear_cache() -> None:
    """Forget every prepared solve."""
    _CACHE.clear()
