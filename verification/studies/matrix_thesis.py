"""Thesis runs that are not the scene defaults (issue 11): Carey-Tsai undamped (Figs. 18 a,
c, e; eq. (105): Crank-Nicolson; collocated, as the thesis).

A space study holds its order only where its dt puts the time error below the space error
(docs/reading-the-report.md). At the thesis's dt = 1e-3 (eq. (103)) the CN error stops
falling with h; at dt = 1.25e-4 the ladder measures the space order of the undamped front.
"""

from __future__ import annotations

from verification.studies.study import Study
from verification.studies.study import space_study as _space

# carey-tsai CN L1 at t = 0.5 at 100 .. 1600 (2026-12-16): dt 1e-3 (eq. 103) 3.488e-2,
# 2.516e-2, 1.934e-2, 1.549e-2, 1.363e-2 (pairwise 0.47, 0.38, 0.32, 0.19: the error tends to
# CN's time error at that dt); dt 1.25e-4 3.487e-2, 2.531e-2, 1.868e-2, 1.394e-2, 1.018e-2
# (0.46, 0.44, 0.42, 0.45), 6.25e-5 ... 1.013e-2: its time error is 0.55 % of the finest
CN_DT = 1.25e-4
CN_FRONT_BOUND = {True: 2.0e-2, False: 1.1e-2}  # finest 400 (quick) / 1600 (full)
THESIS_DT = 1e-3  # eq. (103)
# the run at THESIS_DT on the same ladder, to 1600 in the full report (the pairwise 0.19 of
# 800-1600 is then the report's own figure, not only this comment): 1.934e-2 at 400 (quick),
# 1.363e-2 at 1600 (full; the bound was 2e-2 at 800, 1.29x its 1.549e-2)
THESIS_DT_BOUND = {True: 2.0e-2, False: 1.6e-2}


def thesis_runs(quick: bool) -> list[Study]:
    """Thesis runs that are not the scene defaults (issue 11): Carey-Tsai undamped, Figs. 18 a,
    c, e (eq. 105: Crank-Nicolson, collocated as the thesis): its space order at a dt below
    the space error, and the run at the thesis's dt (eq. 103)."""
    res = (100, 200, 400) if quick else (100, 200, 400, 800, 1600)
    return [
        _space("carey-tsai Crank-Nicolson, L1", "carey-tsai", "mps", res,
               formulation="collocated", dt=CN_DT, norm="l1", expected=0.5, min_order=0.4,
               max_error=CN_FRONT_BOUND[quick], integrator="crank-nicolson",
               note="the thesis's undamped run, dt 1.25e-4: time error below the space "
                    "error at every rung; L1 of an undamped front converges at order ~1/2"),
        _space("carey-tsai Crank-Nicolson (Figs. 18 a, c, e), L1", "carey-tsai", "mps",
               res, formulation="collocated", dt=THESIS_DT, norm="l1", expected=None,
               max_error=THESIS_DT_BOUND[quick], integrator="crank-nicolson",
               note="the thesis's run at its dt = 1e-3: no space order is claimed, the "
                    "error tends to CN's time error at that dt (pairwise orders 0.47, 0.38, "
                    "0.32, 0.19 over 100-1600; at 1600 1.363e-2 against 1.018e-2 at dt "
                    "1.25e-4: see 'carey-tsai Crank-Nicolson, L1')"),
    ]
