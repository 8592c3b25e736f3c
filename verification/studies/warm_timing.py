"""A run's wall time without numba's one-off compilation: a run that paid it is run again.

numba compiles a kernel (or loads it from the disk cache) at its first call in a process,
under its global compiler lock, so the first run of each kernel family in a worker carried
it: in a fresh clone's `make report` (2026-12-16, 224c9c6) erf-bar MPS collocated took
41.6 s and 41.9 s at 50 and 100 divisions (the first run in each worker) against 0.12 s at
200, 350x its warm cost, which the tables and work-precision figures showed as the method's
cost. The time spent holding that lock is measured over the run; when it is more than
`JIT_SHARE` of the run's wall time, the run is made again (kernels now in memory) and the
second run's numbers are kept, with the first one's wall time and lock time beside them
(fresh clone, quick erf-bar studies: collocated 50 and 100 kept 0.038 s and 0.042 s, their
first runs 59.5 s and 59.1 s, 59.4 s and 59.0 s of it compiling).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import contextmanager

from cfcore.jit import AVAILABLE as NUMBA

JIT_SHARE = 0.01  # a compile/load time above 1 % of the run's wall time: run it again


@contextmanager
def _compiler_lock_time():
    """Yields a callable returning the seconds spent in numba's compiler lock so far."""
    if not NUMBA:
        yield lambda: 0.0
        return
    from numba.core import event  # lazy: numba is optional

    listener = event.TimingListener()
    with event.install_listener("numba:compiler_lock", listener):
        yield lambda: listener.duration if listener.done else 0.0


def timed_warm(run: Callable[[], tuple[dict, dict]]) -> tuple[dict, dict]:
    """run() -> (numbers with 'wall_time', fields); made again when its first call spent over
    JIT_SHARE of its wall time compiling, the warm numbers then carrying 'cold_wall_time'
    and 'compile_time' of the first."""
    with _compiler_lock_time() as compiled:
        numbers, fields = run()
        spent = compiled()
    cold = numbers.get("wall_time")
    if cold is None or spent <= JIT_SHARE * cold:
        return numbers, fields
    numbers, fields = run()
    return numbers | {"cold_wall_time": cold, "compile_time": spent}, fields
