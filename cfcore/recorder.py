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


def output_set(steps: int, output_steps: Sequence[int] | None) -> set[int]:
    """The steps whose state is kept (None: all), checked against the last step."""
    keep = set(range(steps + 1)) if output_steps is None else {int(k) for k in output_steps}
    if keep and max(keep) > steps:
        raise ValueError(f"output step {max(keep)} beyond the last step {steps}")
    return keep


class Recorder:
    """The states at `keep`, the probe rows P u_k, and the `observe(k, t, u)` hook."""

    def __init__(self, stepper: GS4Stepper, steps: int, keep: set[int], u_full: np.ndarray,
                 probe_matrix: sp.spmatrix | None = None,
                 observe: Callable[[int, float, np.ndarray], None] | None = None):
        """Prepare from the arguments (see the class docstring)."""
        self.f, self.c = stepper.f, stepper.c
        # every dof free: a slice (the scatter by index was 0.45 of a 0.6 ms output step at
        # 3e5 unknowns, the slice copy 0.16, measured)
        self._f_at: slice | np.ndarray = slice(0, len(self.f)) if not len(self.c) else self.f
        self.keep, self.u_full, self.observe = keep, u_full, observe
        self._sorted = sorted(keep)
        self.n_probe = 0 if probe_matrix is None else probe_matrix.shape[0]
        self.probes = np.zeros((steps + 1, self.n_probe))
        self.out_t: list[float] = []
        self.out_u: list[np.ndarray] = []
        self.probe_c = False
        if self.n_probe:  # probes of the free dofs plus the constrained values
            P = sp.csr_matrix(probe_matrix)
            f, c = self.f, self.c
            self.c_in = c < P.shape[1]
            if len(c):
                self.P_f = kern.FastCSR(P[:, f[f < P.shape[1]]])
            else:  # f is every column in order: P itself (the column gather was 0.4 ms
                P_f = P.copy()  # of a 1e5-unknown march's set-up, measured)
                P_f.sum_duplicates()
                self.P_f = kern.FastCSR(P_f)
            self.P_c = kern.FastCSR(P[:, c[self.c_in]])
            self.n_fp = int(np.count_nonzero(f < P.shape[1]))
            self.probe_c = self.P_c.A.nnz > 0

    def record(self, k: int, t: float, u_f: np.ndarray, g: np.ndarray) -> None:
        """Probe row k from (u_f, g); the full state kept / observed where asked."""
        if self.n_probe:
            self.P_f(u_f[: self.n_fp], out=self.probes[k])
            if self.probe_c:
                self.probes[k] += self.P_c(g[self.c_in])
        self.record_state(k, t, u_f, g)

    def record_state(self, k: int, t: float, u_f: np.ndarray, g: np.ndarray) -> None:
        """The full state at step k, kept if k is an output step and passed to `observe`."""
        if k not in self.keep and self.observe is None:
            return
        self.u_full[self._f_at] = u_f
        if len(self.c):
            self.u_full[self.c] = g
        if k in self.keep:
            self.out_t.append(t)
            self.out_u.append(self.u_full.copy())
        if self.observe is not None:
            self.observe(k, t, self.u_full)

    def next_output(self, k: int, steps: int) -> int:
        """The first output step at or after k (steps if none)."""
        i = bisect.bisect_left(self._sorted, k)
        return self._sorted[i] if i < len(self._sorted) else steps

    def times(self) -> np.ndarray:
        """The output times."""
        return np.array(self.out_t)

    def states(self) -> np.ndarray:
        """The kept states, one row per output time."""
        return np.array(self.out_u).reshape(len(self.out_u), len(self.u_full))
