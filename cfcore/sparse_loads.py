"""A chunk's loads as a fixed vector plus one moving source's entries: F(t_j) = F_0 + S_j.

The dense loads of `cfcore.load_batch` cost four passes over every unknown a step besides the
source itself: setting F_0, the power's row sum, and reading R_n and R_{n+1} in the
right-hand side (and its guard rate), though a moving source touches a few hundred points
(the 1e5 square path: ~700 of 99856). Where the load is `TimedLoad` with no timed terms
(or the C/F systems' `JoinedLoad` of one and a fixed flux load), every unknown free and one
volumetric source evaluated by `cfcore.source_kernels`, the chunk holds S_j as padded rows
of (index, value) pairs instead, and

    P_j = P(F_0) + sum_{i in S_j, i < n_T} S_ji        (the power, linear in F)

(`cfcore.lattice_step.rhs_sparse`, `cfcore.condensed_step.rhs_folded_sparse` and
`cfcore.lattice_flux.rhs` add the entries to the right-hand side: the lattice Fourier step,
the folded condensed step around any solve; at 3e4 Cattaneo unknowns the dense rows were
~75 us a step, measured). The entries are those the dense rows hold, summed in another
order: round-off (tests/cfcore/test_sparse_loads.py, test_lattice_flux.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from cfcore import source_batch
from cfcore import step_kernels as kern
from cfcore.load_batch import TimedLoad
from cfcore.system import JoinedLoad

if TYPE_CHECKING:
    from cfcore.march import GS4Stepper
    from cfcore.protocols import FirstOrderSystem
    from cfcore.sources import SourceEvaluator


@dataclass
class SparseLoads:
    """F_0, its power and guard rate, and the evaluator of the one source."""

    base: np.ndarray
    base_power: float
    ev: SourceEvaluator
    n_T: int

    def __post_init__(self) -> None:
        """Whether F_0 has nonzero T and flux entries; the kept products (`base_rate`)."""
        self.base_T = bool(np.any(self.base[:self.n_T] != 0.0))
        self.base_q = bool(np.any(self.base[self.n_T:] != 0.0))
        self._rate: tuple = (None, 0.0)
        self._over_M: tuple = (None, None)

    def base_rate(self, rate_w: np.ndarray) -> float:
        """sum rate_w |F_0| (kept while the guard's weights are the same array)."""
        if self._rate[0] is not rate_w:
            self._rate = (rate_w, kern.weighted_abs_sum(rate_w, self.base))
        return float(self._rate[1])

    def base_over_M(self, M_d: np.ndarray) -> np.ndarray:
        """F_0 / M for a diagonal M (the rate of a start at rest, `cfcore.march_start`),
        kept while M is the same array."""
        if self._over_M[0] is not M_d:
            self._over_M = (M_d, self.base / M_d)
        return self._over_M[1]

    def rows(self, times: np.ndarray):
        """(E_idx, E_val, E_cnt, P): the source's entries at each time and the powers."""
        E_idx, E_val, E_cnt = source_batch.sparse_rows(self.ev, times)
        used = (np.arange(E_idx.shape[1]) < E_cnt[:, None]) & (E_idx < self.n_T)
        P = self.base_power + np.where(used, E_val, 0.0).sum(axis=1)
        return E_idx, E_val, E_cnt, P

    def chunk(self, t0: float, dt: float, k: int, end: int, power: np.ndarray,
              first: bool = False):
        """(E_idx, E_val, E_cnt) at t_{k-1} .. t_end, the powers of steps k..end into
        power[k:end + 1] (first: of steps k-1..end, the march's step 0 included)."""
        times = t0 + (k - 1 + np.arange(end - k + 2)) * dt  # the dense rows' time values
        E_idx, E_val, E_cnt, P = self.rows(times)
        power[k - first:end + 1] = P[1 - first:]
        return E_idx, E_val, E_cnt

    def dense(self, E_idx: np.ndarray, E_val: np.ndarray, E_cnt: np.ndarray,
              j: int) -> np.ndarray:
        """F(t_j) as a full vector (for the guard's checks and `last_load`)."""
        out = self.base.copy()
        np.add.at(out, E_idx[j, :E_cnt[j]], E_val[j, :E_cnt[j]])
        return out


def prepare(stepper: GS4Stepper, system: FirstOrderSystem) -> SparseLoads | None:
    """The sparse loads of the system, or None where the dense ones serve (module doc); kept
    on the stepper for the system and its load (F_0's power, rate and nonzero tests were
    ~0.4 ms a run at 1e5 unknowns, measured; a `with_dt` copy shares them: they do not
    depend on dt)."""
    if not stepper.all_free:
        return None
    kept = getattr(stepper, "_sparse_loads", None)
    if kept is not None and kept[0] is system and kept[1] is system.load:
        return kept[2]
    sl = _prepare(stepper, system)
    stepper._sparse_loads = (system, system.load, sl)  # type: ignore[attr-defined]
    return sl


def _prepare(stepper: GS4Stepper, system: FirstOrderSystem) -> SparseLoads | None:
    parts = _parts(system.load)
    if parts is None:
        return None
    from cfcore.sources import SourceEvaluator

    ev, base = parts
    if not isinstance(ev, SourceEvaluator) or not source_batch.sparse_applies(ev):
        return None
    many = getattr(system, "power_of_loads", None)
    if many is None:
        return None
    base = np.ascontiguousarray(base, dtype=float)
    return SparseLoads(base, float(np.asarray(many(base[None, :]))[0]), ev, int(system.n_T))


def _parts(load) -> tuple[object, np.ndarray] | None:
    """(the source, F_0) of a `TimedLoad` without timed terms, or of a `JoinedLoad` of one
    and a fixed flux load (none, or a `TimedLoad` without source and terms: the C/F
    systems), else None."""
    if type(load) is TimedLoad:
        return None if load.terms else (load.source, load.base)
    if type(load) is not JoinedLoad or type(load.load_T) is not TimedLoad \
            or load.load_T.terms:
        return None
    flux = load.load_q
    if flux is None:
        base_q = load.zeros_q
    elif type(flux) is TimedLoad and flux.source is None and not flux.terms:
        base_q = flux.base
    else:
        return None
    return load.load_T.source, np.concatenate([load.load_T.base, base_q])
