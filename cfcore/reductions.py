"""Reductions of the compiled step that vectorise: max |x| (inf if not finite) and sum w |x|.

A reduction written as a plain loop is a chain of dependent operations, one per entry: the
running maximum with its finiteness branch took 59 us over the 29 800 unknowns of the 2D
Cattaneo plate against 13 us for the update it rode on, and the rate sum 19 us (measured).
max |x| is taken on the bit patterns instead: for IEEE doubles with the sign bit cleared,
the integer order is the order of |x|, and inf and NaN are the patterns from 0x7FF0...0 up,
so one integer maximum (vectorised, no flags needed) gives both the maximum and whether x
is finite (3.6 us). The sum may reassociate ('reassoc': partial sums in vector lanes, 5.3
us), which changes it by round-off only; NaN and inf still propagate (no 'nnan', 'ninf').
"""

from __future__ import annotations

import numpy as np

from cfcore.jit import njit

_MAGNITUDE = np.int64(0x7FFFFFFFFFFFFFFF)  # every bit but the sign
_INF_BITS = np.int64(0x7FF0000000000000)


@njit(cache=True, nogil=True)
def max_abs(x):  # pragma: no cover
    """max_i |x_i|, inf when an entry is not finite (0 when empty)."""
    bits = np.ascontiguousarray(x).view(np.int64)  # a copy only when x is strided
    m = np.int64(0)
    for i in range(bits.shape[0]):
        m = max(m, bits[i] & _MAGNITUDE)
    if m >= _INF_BITS:
        return np.inf
    out = np.empty(1, np.int64)
    out[0] = m
    return out.view(np.float64)[0]


@njit(cache=True, nogil=True, fastmath={"reassoc", "nsz"})
def weighted_abs(w, x):  # pragma: no cover
    """sum_i w_i |x_i| (NaN when an entry is NaN)."""
    s = 0.0
    for i in range(x.shape[0]):
        s += w[i] * abs(x[i])
    return s
