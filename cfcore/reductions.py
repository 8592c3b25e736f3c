"""max |x| of the compiled step as a reduction that vectorises (inf when x is not finite).

A reduction written as a plain loop is a chain of dependent operations, one per entry: the
running maximum with its finiteness branch took 59 us over the 29 800 unknowns of the 2D
Cattaneo plate against 13 us for the update it rode on (measured). The maximum is taken on
the bit patterns instead: for IEEE doubles with the sign bit cleared the integer order is
the order of |x|, and inf and NaN are the patterns from 0x7FF0...0 up, so one integer
maximum (vectorised, no fast-math flags needed) gives both the maximum and whether x is
finite (3.6 us). The kernels' sums (the growth guard's rate) ride in their row loops, where
the chain's latency hides behind the row's gathers, or reassociate (`cfcore.condensed_step`).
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
