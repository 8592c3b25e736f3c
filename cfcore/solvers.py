"""The inner solvers of S y = b (the condensed GS4 effective matrix) and the cost model.

Three candidates, each prepared once and applied every step:

- `superlu`: scipy's SuperLU after reverse Cuthill-McKee, order MMD_AT_PLUS_A on symmetric
  patterns (~1.7x faster to factor than COLAMD on Laplacians, `verification.bench_scaling`).
- `cholmod`: CHOLMOD's supernodal Cholesky (scikit-sparse) for symmetric positive definite S
  (Fourier pairwise/FEM, condensed pairwise Cattaneo); SuperLU when the import or the
  factorisation fails.
- `amg`: pyamg smoothed-aggregation CG (GMRES when S is not symmetric), set up once and
  warm-started from the predictor dv_n of dv_{n+1}. It stops at ||b - S y|| <= AMG_RTOL ||b||:
  b is the right-hand side of the increment dv, so the solver error in u_{n+1} is
  lam5 dt AMG_RTOL |dv|, a 1e-8 fraction of the step's own change, far below its truncation
  error. A solve that does not reach it raises `SolverError`.

`choose_method` predicts set-up + steps x per-solve cost of each from (unknowns, dimension,
nonzeros per row, steps) with constants fitted to `verification.bench_solvers`, and picks
the cheapest; the bench prints each candidate's measured set-up and per-step cost.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

AMG_RTOL = 1e-8
AMG_MAXITER = 300


class SolverError(RuntimeError):
    """An iterative solve did not reach its tolerance."""


def structurally_symmetric(A: sp.spmatrix) -> bool:
    P = sp.csr_matrix(A, copy=True)
    P.data[:] = 1.0
    return (P - P.T).count_nonzero() == 0


def is_symmetric(A: sp.spmatrix, rtol: float = 1e-12) -> bool:
    A = sp.csr_matrix(A)
    scale = abs(A).max() if A.nnz else 1.0
    return bool(abs(A - A.T).max() <= rtol * scale) if A.nnz else True


def cholmod_available() -> bool:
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

    def __init__(self, A: sp.spmatrix, permc_spec: str | None = None):
        A = sp.csr_matrix(A)
        if permc_spec is None:
            permc_spec = "MMD_AT_PLUS_A" if structurally_symmetric(A) else "COLAMD"
        self.permc_spec = permc_spec
        # Reverse Cuthill-McKee first: SuperLU's MMD_AT_PLUS_A on gmsh node numbering took
        # 2.5 s (9k unknowns) and 141 s (36k) to factor, 0.08 s and 0.35 s after RCM; on
        # lattices RCM changes little (0.35 s either way at 90k, solve 9.3 -> 11 ms).
        self.perm = csgraph.reverse_cuthill_mckee(A, symmetric_mode=permc_spec != "COLAMD")
        self.perm = self.perm.astype(np.int64)
        A = A[self.perm][:, self.perm].tocsc()
        # a small pivot threshold keeps the fill-reducing order (full partial pivoting
        # destroyed it on the dual mixed saddle-point matrix: 12 s vs 0.02 s at 8k unknowns)
        self.lu = spla.splu(A, permc_spec=permc_spec, diag_pivot_thresh=0.01)
        self.factor_nnz = int(self.lu.L.nnz + self.lu.U.nnz)
        self.solve_permuted = self.lu.solve

    def __call__(self, r: np.ndarray) -> np.ndarray:
        x = np.empty_like(r)
        x[self.perm] = self.lu.solve(r[self.perm])
        return x


class CholmodSolve:
    """CHOLMOD Cholesky of a symmetric positive definite A (its own fill-reducing order)."""

    kind = "cholmod"
    perm = None

    def __init__(self, A: sp.spmatrix):
        from sksparse.cholmod import cholesky

        self.factor = cholesky(sp.csc_matrix(A))  # raises CholmodNotPositiveDefiniteError
        L = self.factor.L()
        self.factor_nnz = int(L.nnz)
        self.solve_permuted = self.factor.solve_A

    def __call__(self, r: np.ndarray) -> np.ndarray:
        return self.factor.solve_A(r)


class AMGSolve:
    """pyamg smoothed-aggregation preconditioned CG (symmetric A) or GMRES, warm-started."""

    kind = "amg"
    perm = None

    def __init__(self, A: sp.spmatrix, rtol: float = AMG_RTOL):
        import pyamg

        self.A = sp.csr_matrix(A)
        self.symmetric = is_symmetric(self.A)
        self.ml = pyamg.smoothed_aggregation_solver(
            self.A, symmetry="symmetric" if self.symmetric else "nonsymmetric", max_coarse=500)
        self.accel = "cg" if self.symmetric else "gmres"
        self.rtol = rtol
        self.factor_nnz = int(sum(level.A.nnz for level in self.ml.levels))
        self.last = None
        self.iterations: list[int] = []
        self.solve_permuted = self.__call__

    def __call__(self, r: np.ndarray) -> np.ndarray:
        residuals: list[float] = []
        norm_b = float(np.linalg.norm(r))
        if norm_b == 0.0:
            self.last = np.zeros_like(r)
            return self.last.copy()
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


# Cost model, seconds (single core, SuperLU/CHOLMOD/pyamg on pairwise lattice Laplacians,
# fitted to `verification.bench_solvers`): factor ~ a n^p, solve ~ b n^s, AMG set-up ~ c n and
# a solve ~ d n per iteration for ITS iterations warm-started.
_DIRECT = {  # dim: (factor a, p, solve b, s)
    1: (2e-7, 1.0, 5e-8, 1.0),
    2: (6e-8, 1.45, 6e-8, 1.12),
    3: (3e-9, 2.0, 4e-9, 1.45),
}
_CHOLMOD_SPEEDUP = 3.0  # CHOLMOD factor over SuperLU's (solve ~1x), measured at 2D 1e5
_AMG = (2.5e-6, 6e-8, 12)  # set-up per unknown-nnz-row, per unknown and iteration, its


def predicted_costs(n: int, dim: int, nnz_per_row: float, steps: int,
                    symmetric: bool) -> dict[str, tuple[float, float]]:
    """{method: (set-up s, per-step s)} predicted for each candidate that applies."""
    dim = min(max(int(dim), 1), 3)
    a, p, b, s = _DIRECT[dim]
    width = max(nnz_per_row / (2 * dim + 1), 1.0)  # wider stencils: more fill
    factor = a * n**p * width**1.5
    solve = b * n**s * width
    out = {"superlu": (factor, solve)}
    if symmetric and cholmod_available():
        out["cholmod"] = (factor / _CHOLMOD_SPEEDUP, solve)
    c, d, its = _AMG
    out["amg"] = (c * n * width, d * n * width * its)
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


def choose_method(A: sp.spmatrix, steps: int, symmetric: bool) -> str:
    """The candidate with the least predicted set-up + steps x per-step cost."""
    n = A.shape[0]
    if n < 5000:  # small systems: a factor is always cheap and exact
        return "superlu"
    dim, nnz_per_row = effective_dimension(A), A.nnz / n
    costs = predicted_costs(n, dim, nnz_per_row, steps, symmetric)
    return min(costs, key=lambda k: costs[k][0] + steps * costs[k][1] if math.isfinite(
        costs[k][0]) else math.inf)
