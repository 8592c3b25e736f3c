"""What a march keeps: the states at the output steps, the probes at every step, `observe`.

Probes are P u with P split once into its free and constrained columns, P u = P_f u_f +
P_c g(t), so no full state is scattered per step; the full state (free values and the
essential values g) is assembled only at output steps and for `observe`.
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp

from cfcore import step_kernels as kern

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper


def split_columns(P: sp.spmatrix, f: np.ndarray, c: np.ndarray
                  ) -> tuple[kern.FastCSR, kern.FastCSR]:
    """(P_f, P_c): P's columns at the free dofs inside P (f < P's width, in f's order) and
    at the constrained ones, P_c's columns being positions in c (P_f u_f + P_c g = P u).
    The entries keep P's order (canonical: summed duplicates, sorted columns); by numpy
    rather than scipy's column indexing and COO round trip (~0.2 ms a run, 0.2 us a step
    of a 1000-step 1D march, measured)."""
    P = P if type(P) is sp.csr_matrix else sp.csr_matrix(P)  # no re-wrap: 8 us
    if not P.has_canonical_format:
        P = P.copy()
        P.sum_duplicates()
    n = P.shape[1]
    f_in, c_in = f[f < n], np.flatnonzero(c < n)
    parts = []
    for cols, at, width in ((f_in, np.arange(len(f_in)), len(f_in)),
                            (c[c_in], c_in, len(c))):
        pos = np.full(n, -1, dtype=np.int64)
        pos[cols] = at
        col = pos[P.indices]
        keep = col >= 0
        ptr = np.concatenate(([0], np.cumsum(keep)))[P.indptr]
        parts.append(kern.FastCSR(sp.csr_matrix((P.data[keep], col[keep], ptr),
                                                shape=(P.shape[0], width))))
    return parts[0], parts[1]


def probe_split(stepper: GS4Stepper, P: sp.spmatrix) -> tuple[kern.FastCSR, kern.FastCSR]:
    """`split_columns` of P at the stepper's free and constrained dofs, kept on the stepper
    while P holds the same entries: its index maps cost O(N) a run (0.5-0.6 ms at 1e5
    unknowns, ~3 % of a 10-step march; measured), the key O(nnz of P)."""
    P = P if type(P) is sp.csr_matrix else sp.csr_matrix(P)
    key = (P.shape, P.indptr.tobytes(), P.indices.tobytes(), P.data.tobytes())
    kept = stepper._probe_split
    if kept is None or kept[0] != key:
        kept = stepper._probe_split = (key, split_columns(P, stepper.f, stepper.c))
    return kept[1]


def output_set(steps: int, output_steps: Sequence[int] | None) -> set[int]:
    """The steps whose state is kept (None: all), checked against the last step."""
    keep = set(range(steps + 1)) if output_steps is None else {int(k) for k in output_steps}
    if keep and max(keep) > steps:
        raise ValueError(f"output step {max(keep)} beyond the last step {steps}")
    return keep


class Recorder:
    """The states at `keep`, the probe rows P u_k, and the `observe(k, t, u)` hook.

    The states go straight into their rows (one pass each; the full-state buffer, its copy
    and the list's stacking were three at 1e5 unknowns, measured); where every dof is free
    the last step's state is the march's own array, handed over (nothing steps it after).
    """

    def __init__(self, stepper: GS4Stepper, steps: int, keep: set[int],
                 u_full: np.ndarray | None = None, probe_matrix: sp.spmatrix | None = None,
                 observe: Callable[[int, float, np.ndarray], None] | None = None):
        """Prepare from the arguments (see the class docstring); u_full: a buffer for the
        full state (made when needed where None)."""
        self.f, self.c = stepper.f, stepper.c
        self.steps, self.n = steps, stepper.n
        # every dof free: a slice (the scatter by index was 0.45 of a 0.6 ms output step at
        # 3e5 unknowns, the slice copy 0.16, measured)
        self._f_at: slice | np.ndarray = slice(0, len(self.f)) if not len(self.c) else self.f
        self.keep, self.u_full, self.observe = keep, u_full, observe
        self._sorted = sorted(keep)
        self.n_probe = 0 if probe_matrix is None else probe_matrix.shape[0]
        self.probes = np.zeros((steps + 1, self.n_probe))
        self.out_t: list[float] = []
        self.out_u: list[np.ndarray] = []  # one state, or the rows of `_rows`
        self._rows = np.empty((len(keep), self.n)) if len(keep) > 1 else None
        self.probe_c = False
        if self.n_probe:  # probes of the free dofs plus the constrained values
            self.P_f, self.P_c = probe_split(stepper, probe_matrix)
            self.n_fp = self.P_f.shape[1]
            self.probe_c = self.P_c.A.nnz > 0
        # the compiled loop's probe rows (`cfcore.step_chunks.finish`): P_f's, then P_c's
        self.parts = self.P_f.parts + self.P_c.parts if self.n_probe else None

    def record(self, k: int, t: float, u_f: np.ndarray, g: np.ndarray) -> None:
        """Probe row k from (u_f, g); the full state kept / observed where asked."""
        if self.n_probe:
            self.P_f(u_f[: self.n_fp], out=self.probes[k])
            if self.probe_c:
                self.probes[k] += self.P_c(g)
        self.record_state(k, t, u_f, g)

    def record_state(self, k: int, t: float, u_f: np.ndarray, g: np.ndarray) -> None:
        """The full state at step k, kept if k is an output step and passed to `observe`."""
        kept = k in self.keep
        if not kept and self.observe is None:
            return
        if self.observe is not None or not kept:
            if self.u_full is None:
                self.u_full = np.empty(self.n)
            full = self._assemble(self.u_full, u_f, g)
            if kept:
                self._keep(t, full, copy=True)
            self.observe(k, t, full)  # type: ignore[misc]
            return
        if self._rows is not None:  # several outputs: into the next row
            self._keep(t, self._assemble(self._rows[len(self.out_u)], u_f, g), copy=False)
        elif k == self.steps and not len(self.c):  # the last step: the march's own array
            self._keep(t, u_f, copy=False)
        else:
            self._keep(t, self._assemble(np.empty(self.n), u_f, g), copy=False)

    def _assemble(self, out: np.ndarray, u_f: np.ndarray, g: np.ndarray) -> np.ndarray:
        out[self._f_at] = u_f
        if len(self.c):
            out[self.c] = g
        return out

    def _keep(self, t: float, full: np.ndarray, copy: bool) -> None:
        if copy and self._rows is not None:
            self._rows[len(self.out_u)] = full
            full = self._rows[len(self.out_u)]
        elif copy:
            full = full.copy()
        self.out_t.append(t)
        self.out_u.append(full)

    def next_output(self, k: int, steps: int) -> int:
        """The first output step at or after k (steps if none)."""
        i = bisect.bisect_left(self._sorted, k)
        return self._sorted[i] if i < len(self._sorted) else steps

    def times(self) -> np.ndarray:
        """The output times."""
        return np.array(self.out_t)

    def states(self) -> np.ndarray:
        """The kept states, one row per output time (no copy: the rows or the one state)."""
        if self._rows is not None:
            return self._rows[:len(self.out_u)]
        if self.out_u:
            return self.out_u[0].reshape(1, self.n)
        return np.empty((0, self.n))
