"""The inner solvers of S y = b (the condensed GS4 effective matrix) and the cost model.

The candidates, each prepared once and applied every step:

- `superlu`: scipy's SuperLU after reverse Cuthill-McKee, order MMD_AT_PLUS_A on symmetric
  patterns (~1.7x faster to factor than COLAMD on Laplacians, `verification.bench.scaling`).
- `cholmod`: CHOLMOD's supernodal Cholesky (scikit-sparse) for symmetric positive definite S
  (Fourier pairwise/FEM, condensed pairwise Cattaneo); SuperLU when the import or the
  factorisation fails.
- `cg`: diagonal-preconditioned CG, warm-started, where S is strongly diagonally dominant
  (compiled without BLAS, `cfcore.cg_kernel`).
- `lattice`: the spectral solve of `cfcore.lattice_solve` when S is a rectangle or box
  lattice's Kronecker sum (pairwise Laplacian, trapezoid volumes, insulated or flux walls):
  no factor, one cosine transform pair and a tridiagonal sweep a step, exact to rounding.
- `amg`: pyamg smoothed-aggregation CG (GMRES when S is not symmetric), set up once and
  warm-started from the predictor dv_n of dv_{n+1}. It stops at ||b - S y|| <= AMG_RTOL ||b||:
  b is the right-hand side of the increment dv, so the solver error in u_{n+1} is
  lam5 dt AMG_RTOL |dv|, a 1e-8 fraction of the step's own change, far below its truncation
  error. A solve that does not reach it raises `SolverError`.

`predicted_totals` predicts set-up + steps x per-solve cost of each from (unknowns, dimension,
nonzeros per row, steps) with constants fitted to `verification.bench.solvers`;
`choose_method` picks the cheapest, and `cfcore.linsolve` settles the close calls between
the factor-free candidates by a trial (`cfcore.solver_trial`). The bench prints each
candidate's measured set-up and per-step cost.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla
from threadpoolctl import ThreadpoolController  # type: ignore[import-untyped]

from cfcore import csr, step_kernels
from cfcore.cg_kernel import asymmetry, jacobi_cg

AMG_RTOL = 1e-8
AMG_MAXITER = 300


_CONTROLLER: list[ThreadpoolController] = []


def _blas() -> ThreadpoolController:
    """The process's thread-pool controller, built once (a bare `threadpool_limits` call
    scanned the loaded libraries each time: 0.3 ms, against 3 us; measured)."""
    if not _CONTROLLER:
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


class SolverError(RuntimeError):
    """An iterative solve did not reach its tolerance."""


def structurally_symmetric(A: sp.spmatrix) -> bool:
    """True when A and A^T have the same pattern."""
    P = sp.csr_matrix(A, copy=True)
    P.data[:] = 1.0
    return (P - P.T).count_nonzero() == 0


def is_symmetric(A: sp.spmatrix, rtol: float = 1e-12) -> bool:
    """True when |A - A^T| <= rtol max|A| entry by entry."""
    A = csr.as_csr(A)
    if not A.nnz:
        return True
    scale = float(np.abs(A.data).max())
    if step_kernels.AVAILABLE:  # no transpose: 0.02 s against 0.3-0.57 s at 1e6 (measured)
        if not A.has_canonical_format:
            A = A.copy()
            A.sum_duplicates()
        return bool(asymmetry(A.indptr, A.indices, A.data) <= rtol * scale)
    A = A.sorted_indices()
    T = A.T.tocsr().sorted_indices()
    if np.array_equal(A.indptr, T.indptr) and np.array_equal(A.indices, T.indices):
        # same pattern: compare the values entry by entry (no sparse subtraction)
        return bool(np.abs(A.data - T.data).max() <= rtol * scale)
    return bool(abs(A - T).max() <= rtol * scale)


def cholmod_available() -> bool:
    """True when scikit-sparse's CHOLMOD imports."""
    try:
        import sksparse.cholmod  # noqa: F401
    except ImportError:
        return False
    return True


class DirectSolve:
    """SuperLU factor of A; permc_spec None picks the order by the pattern (see module doc).

    Solves in the RCM-permuted space: solve_permuted(b) with b = r[perm] returns y, x[perm] = y.
    """

    kind = "superlu"

    def __init__(self, A: sp.spmatrix, permc_spec: str | None = None,
                 perm: np.ndarray | None = None):
        """Prepare from the arguments (see the class docstring); perm: an RCM order of A's
        pattern already found (another dt of one operator), else computed here."""
        A = sp.csr_matrix(A)
        if permc_spec is None:
            permc_spec = "MMD_AT_PLUS_A" if structurally_symmetric(A) else "COLAMD"
        self.permc_spec = permc_spec
        # Reverse Cuthill-McKee first: SuperLU's MMD_AT_PLUS_A on gmsh node numbering took
        # 2.5 s (9k unknowns) and 141 s (36k) to factor, 0.08 s and 0.35 s after RCM; on
        # lattices RCM changes little (0.35 s either way at 90k, solve 9.3 -> 11 ms).
        self.perm = perm if perm is not None else csgraph.reverse_cuthill_mckee(
            A, symmetric_mode=permc_spec != "COLAMD").astype(np.int64)
        A = A[self.perm][:, self.perm].tocsc()
        # a small pivot threshold keeps the fill-reducing order (full partial pivoting
        # destroyed it on the dual mixed saddle-point matrix: 12 s vs 0.02 s at 8k unknowns)
        self.lu = spla.splu(A, permc_spec=permc_spec, diag_pivot_thresh=0.01)
        self.factor_nnz = int(self.lu.L.nnz + self.lu.U.nnz)
        self.solve_permuted = self.lu.solve

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        x = np.empty_like(r)
        x[self.perm] = self.lu.solve(r[self.perm])
        return x


class CholmodSolve:
    """CHOLMOD Cholesky of a symmetric positive definite A (its own fill-reducing order)."""

    kind = "cholmod"
    perm = None

    def __init__(self, A: sp.spmatrix):
        """Prepare from the arguments (see the class docstring)."""
        from sksparse.cholmod import cholesky

        self.factor = cholesky(sp.csc_matrix(A))  # raises CholmodNotPositiveDefiniteError
        L = self.factor.L()
        self.factor_nnz = int(L.nnz)
        self.solve_permuted = self.factor.solve_A

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        return self.factor.solve_A(r)


class AMGSolve:
    """pyamg smoothed-aggregation preconditioned CG (symmetric A) or GMRES, warm-started."""

    kind = "amg"
    perm = None

    def __init__(self, A: sp.spmatrix, rtol: float = AMG_RTOL):
        """Prepare from the arguments (see the class docstring)."""
        import pyamg

        self.A = sp.csr_matrix(A)
        self.symmetric = is_symmetric(self.A)
        self.ml = pyamg.smoothed_aggregation_solver(
            self.A, symmetry="symmetric" if self.symmetric else "nonsymmetric", max_coarse=500)
        self.accel = "cg" if self.symmetric else "gmres"
        self.rtol = rtol
        self.factor_nnz = int(sum(level.A.nnz for level in self.ml.levels))
        self.last: np.ndarray | None = None
        self.iterations: list[int] = []
        self.solve_permuted = self.__call__

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        residuals: list[float] = []
        norm_b = float(np.linalg.norm(r))
        if norm_b == 0.0:
            self.last = np.zeros_like(r)
            return self.last.copy()
        # its Krylov loop's dot products on one BLAS thread: threaded OpenBLAS made a solve
        # of 3e4 unknowns 4.8x slower on the two shared cores (88 vs 18.6 ms, measured)
        with _blas().limit(limits=1, user_api="blas"):
            x = self.ml.solve(r, x0=self.last, tol=self.rtol, accel=self.accel,
                              maxiter=AMG_MAXITER, residuals=residuals)
        self.iterations.append(max(len(residuals) - 1, 0))
        achieved = float(np.linalg.norm(r - self.A @ x)) / norm_b
        if not achieved <= 10.0 * self.rtol:  # pyamg's stopping test is on its own norm
            raise SolverError(f"AMG-{self.accel.upper()} reached relative residual "
                              f"{achieved:.3g} > {self.rtol:.3g} in {self.iterations[-1]} "
                              "iterations")
        self.last = x
        return x.copy()


class JacobiCGSolve:
    """Conjugate gradients preconditioned by the diagonal, warm-started, for symmetric S whose
    rows are strongly diagonally dominant (small alpha dt / h^2): kappa(D^-1 S) <= (1 + r) /
    (1 - r) with r the largest off-diagonal row sum over the diagonal (Gershgorin), so a few
    iterations reach AMG_RTOL without the multigrid set-up or its smoothers (3D, 1e6).

    The warm start `y` is the last solution, in place; `solve_permuted` returns that buffer
    (valid until the next solve: the fused step reads it at once), `__call__` a copy. With
    numba the product S y of the last check is kept for the next r_0 (`cfcore.cg_kernel`);
    assigning `last` (a warm start from elsewhere) marks it unknown."""

    kind = "cg"
    perm = None

    def __init__(self, A: sp.spmatrix, rtol: float = AMG_RTOL):
        """Prepare from the arguments (see the class docstring)."""
        # an own canonical copy: the compiled loop holds A's data array, and scipy sorts a
        # matrix with unsorted indices in place on abs() or sum_duplicates(), which left the
        # kernel with permuted values under its copied indices (CG diverged, 9e17; measured)
        self.A = sp.csr_matrix(A, copy=True)
        self.A.sum_duplicates()
        self.inv_diag = 1.0 / self.A.diagonal()
        self.rtol = rtol
        self.factor_nnz = int(self.A.shape[0])
        self.iterations: list[int] = []
        n = self.A.shape[0]
        self.y = np.zeros(n)
        self.solved = False
        # the compiled loop of `cfcore.cg_kernel` when numba is present (scipy's cg otherwise);
        # work[3] = S y, known for y = 0
        self.compiled = step_kernels.AVAILABLE
        self.parts = step_kernels.csr_parts(self.A) if self.compiled else None
        self.work = np.zeros((4, n))
        self.known = True
        self.precond = spla.LinearOperator((n, n), matvec=lambda x: self.inv_diag * x,
                                           dtype=float)

    @property
    def last(self) -> np.ndarray | None:
        """The last solution (the next warm start), None before the first solve."""
        return self.y if self.solved else None

    @last.setter
    def last(self, x: np.ndarray | None) -> None:
        self.y[:] = 0.0 if x is None else x
        self.solved, self.known = x is not None, False

    def _scipy(self, r: np.ndarray, norm_b: float) -> tuple[np.ndarray, int, float]:
        count = [0]

        def tick(_):
            count[0] += 1

        x, _ = spla.cg(self.A, r, x0=self.y, rtol=self.rtol, atol=0.0, M=self.precond,
                       maxiter=AMG_MAXITER, callback=tick)
        return x, count[0], float(np.linalg.norm(r - self.A @ x)) / norm_b

    def solve_permuted(self, r: np.ndarray) -> np.ndarray:
        """y <- S^-1 r from the last y; returns the buffer y itself (class docstring)."""
        if self.compiled:
            assert self.parts is not None
            ptr, idx, val = self.parts
            its, achieved = jacobi_cg(ptr, idx, val, self.inv_diag, np.ascontiguousarray(r),
                                      self.y, self.rtol, AMG_MAXITER, self.work, self.known)
            self.known = True
        else:
            norm_b = float(np.linalg.norm(r))
            if norm_b == 0.0:
                x, its, achieved = np.zeros_like(r), 0, 0.0
            else:
                x, its, achieved = self._scipy(r, norm_b)
            self.y[:] = x
        self.check(int(its), float(achieved))
        return self.y

    def check(self, its: int, achieved: float) -> None:
        """Record a solve of `its` iterations; raise `SolverError` unless its true relative
        residual reached 10 rtol (the compiled loop's own test is on its recurrence)."""
        self.iterations.append(its)
        self.solved = True
        if not achieved <= 10.0 * self.rtol:
            self.last = None  # no warm start from a failed (perhaps NaN) solution
            raise SolverError(f"Jacobi-CG reached relative residual {achieved:.3g} > "
                              f"{self.rtol:.3g} in {its} iterations")

    def __call__(self, r: np.ndarray) -> np.ndarray:
        """Apply to the argument (see the class docstring)."""
        return self.solve_permuted(r).copy()


def dominance(A: sp.spmatrix) -> float:
    """max_i sum_{j != i} |A_ij| / A_ii (inf if a diagonal entry is not positive)."""
    A = sp.csr_matrix(A)
    d = A.diagonal()
    if A.shape[0] == 0 or np.any(d <= 0.0):
        return math.inf
    off = np.asarray(abs(A).sum(axis=1)).ravel() - d
    return float(np.max(off / d))


# Cost model, CPU seconds on one core with BLAS on one thread, fitted to the quick run of
# `verification.bench.solvers` (2D Fourier 1e4 / 2D Cattaneo 3e4 condensed / 3D 27k, each
# candidate warm): SuperLU factor 0.034 / 0.22 / 2.6 s and solve 0.65 / 4.5 / 18 ms; CHOLMOD
# factor 1.3x / 2.5x faster in 2D / 3D (solve ~1x); SA-AMG CG set-up 0.019 / 0.081 / 0.059 s
# and a warm solve 6.1 / 10.5 / 16 ms (1-2 cycles): factor ~ a n^p, solve ~ b n^s. An earlier
# fit to wall times on the loaded cores put every constant 2-5x higher and picked a CG whose
# scipy dot products ran on two OpenBLAS threads (0.125 s a step against CHOLMOD's 0.029 s on
# the 89k-unknown Cattaneo plate; measured).
_DIRECT = {  # dim: (factor a, p, solve b, s)
    1: (2e-7, 1.0, 5e-8, 1.0),
    2: (1e-6, 1.2, 3e-8, 1.15),
    3: (3.6e-9, 2.0, 7e-9, 1.45),
}
_CHOLMOD_SPEEDUP = {1: 1.0, 2: 1.3, 3: 2.5}  # factor time SuperLU / CHOLMOD (solve ~1x)
_AMG = (2.2e-6, 5e-7)  # set-up and warm-started solve per unknown (x stencil width)
# one Jacobi-CG pass per unknown (matvec + vector updates): the compiled loop of
# `cfcore.cg_kernel` 5.5-7.4 ns (solves of 0.55 / 0.96 / 1.2 ms at 8.1 / 3 / 4.1 iterations
# above, each plus two residual passes; scipy's cg ~28 ns with one BLAS thread), 11-13 ns
# from 1e5 unknowns on, its vectors out of cache (2D 1e5 / 1e6, 3D 125k: 6.5 / 849 /
# 10.8 ms at 3 / 68 / 6 iterations)
_CG_PASS = 6.5e-9 if step_kernels.AVAILABLE else 2.8e-8
_CG_PASS_LARGE, _CG_CACHED = 1.2e-8 if step_kernels.AVAILABLE else 2.8e-8, 5e4
# Iterations of the warm-started CG against the Gershgorin estimate from zero,
# log(rtol / 2) / log((sqrt(kappa) - 1) / (sqrt(kappa) + 1)), kappa = (1 + r) / (1 - r):
# 2D Fourier 1e4 / 3e4 / 1e5 / 3e5 (r = 0.21 / 0.44 / 0.73 / 0.89): 8.0 / 13 / 22 / 38
# measured against 8.5 / 13.1 / 22.6 / 38.6; 2D Cattaneo 1e5 3.0 vs 2.8; 3D Fourier 8e3 /
# 6.4e4 3.6 / 5.0 vs 3.9 / 5.4; 3D Cattaneo 27k 2.0 vs 2.8. The predictor's warm start saves
# nothing measurable (the estimate of an earlier fit, 0.3x from zero, was 3x too low).
CG_WARM = 1.0
# the lattice solve: its set-up (recognising S, the Thomas coefficients) and one solve per
# unknown (x log2 n): 0.26 / 2.75 / 1.2 ms in the cases above, 1.8 / 27 ms at 2D 1e5 / 1e6
# (1.1-3e-9 n log2 n; 6e-9 on the 173^2 lattice, whose prime length slows the DCT): the
# upper value, so an iterative candidate is not passed over where the two are close
_LATTICE = (1e-6, 3e-9)


def predicted_costs(n: int, dim: int, nnz_per_row: float, steps: int, symmetric: bool,
                    dominance_ratio: float = math.inf, lattice: bool = False
                    ) -> dict[str, tuple[float, float]]:
    """{method: (set-up s, per-step s)} predicted for each candidate that applies
    (`lattice`: S is a lattice Kronecker sum, `cfcore.lattice_solve.lattice_form`)."""
    dim = min(max(int(dim), 1), 3)
    a, p, b, s = _DIRECT[dim]
    width = max(nnz_per_row / (2 * dim + 1), 1.0)  # wider stencils: more fill
    factor = a * n**p * width**1.5
    solve = b * n**s * width
    out = {"superlu": (factor, solve)}
    if symmetric and cholmod_available():
        out["cholmod"] = (factor / _CHOLMOD_SPEEDUP[dim], solve)
    c, d = _AMG
    if symmetric and math.isfinite(dominance_ratio):  # SPD-like: iterative methods apply
        out["amg"] = (c * n * width, d * n * width)
    if symmetric and dominance_ratio < 0.9:
        kappa = (1.0 + dominance_ratio) / (1.0 - dominance_ratio)
        rate = (math.sqrt(kappa) - 1.0) / (math.sqrt(kappa) + 1.0)
        its = CG_WARM * math.log(AMG_RTOL / 2.0) / math.log(max(rate, 1e-3))
        per_pass = _CG_PASS if n <= _CG_CACHED else _CG_PASS_LARGE
        out["cg"] = (1e-8 * n, (its + 2.0) * per_pass * n * width)
    if lattice:
        out["lattice"] = (_LATTICE[0] * n, _LATTICE[1] * n * math.log2(max(n, 2)))
    return out


def effective_dimension(A: sp.spmatrix) -> int:
    """1, 2 or 3 from the bandwidth b after reverse Cuthill-McKee: b ~ n^(1 - 1/d) on a
    d-dimensional grid or mesh (a long strip counts as 1D, as its factor cost does)."""
    A = sp.csr_matrix(A)
    n = A.shape[0]
    if n < 64:
        return 1
    perm = csgraph.reverse_cuthill_mckee(A, symmetric_mode=True)
    inv = np.empty(n, dtype=np.int64)
    inv[perm] = np.arange(n)
    rows = np.repeat(np.arange(n), np.diff(A.indptr))
    band = int(np.abs(inv[rows] - inv[A.indices]).max(initial=1))
    frac = math.log(max(band, 1)) / math.log(n)
    return min(max(int(round(1.0 / max(1.0 - frac, 1e-9))), 1), 3)


SMALL = 5000  # below this many unknowns a factor is always cheap and exact: SuperLU


def predicted_totals(A: sp.spmatrix, steps: int, symmetric: bool, lattice: bool = False,
                     dim: int | None = None) -> dict[str, float]:
    """{method: predicted set-up + steps x per-step cost} of each candidate for S = A (`dim`
    when known, e.g. a lattice's: its bandwidth estimate took 0.2 s at 1e6)."""
    n = A.shape[0]
    dim = effective_dimension(A) if dim is None else dim
    # iterative candidates need a symmetric matrix with a positive diagonal: SA-AMG GMRES on
    # the dual mixed FEM's saddle point stalled at residual 1e-2 (measured)
    costs = predicted_costs(n, dim, A.nnz / n, steps, symmetric,
                            dominance(A) if symmetric else math.inf, lattice)
    return {k: c[0] + steps * c[1] for k, c in costs.items() if math.isfinite(c[0])}


def choose_method(A: sp.spmatrix, steps: int, symmetric: bool, lattice: bool = False,
                  dim: int | None = None) -> str:
    """The candidate with the least predicted set-up + steps x per-step cost."""
    if A.shape[0] < SMALL:
        return "superlu"
    totals = predicted_totals(A, steps, symmetric, lattice, dim)
    return min(totals, key=lambda k: totals[k])
