"""The Carey-Tsai Crank-Nicolson studies: the space study's dt is below its space error."""

import pytest

from verification.studies.executor import RunSpec, execute
from verification.studies.matrix_thesis import CN_DT, THESIS_DT, THESIS_DT_BOUND, thesis_runs

TIME_SHARE = 0.02  # the time error's share of the finest run's L1 that a space study allows


def _l1(resolution: int, dt: float) -> float:
    numbers, _ = execute(RunSpec(scene="carey-tsai", solver="mps", formulation="collocated",
                                 integrator="crank-nicolson", resolution=resolution, dt=dt))
    return numbers["errors"]["l1"]


@pytest.mark.parametrize("quick", [True, False])
def test_the_order_is_claimed_only_below_the_time_error(quick):
    """The study holding an order runs at CN_DT; the thesis's dt holds an error bound only,
    on the same ladder (to 1600 in the full report, where its pairwise order is 0.19)."""
    by_dt = {s.dts[0]: s for s in thesis_runs(quick)}
    assert by_dt[CN_DT].min_order == 0.4 and by_dt[CN_DT].expected_order == 0.5, by_dt[CN_DT]
    thesis = by_dt[THESIS_DT]
    assert thesis.min_order is None and thesis.max_error == THESIS_DT_BOUND[quick], thesis
    assert thesis.resolutions == by_dt[CN_DT].resolutions, thesis.resolutions


@pytest.mark.parametrize("dt,below", [(CN_DT, True), (THESIS_DT, False)])
def test_time_error_share_at_the_finest_quick_rung(dt, below):
    """At 400 divisions the L1 at CN_DT is within TIME_SHARE of the L1 at CN_DT / 2
    (measured 0.09 %: 1.8675e-2, 1.8658e-2), at the thesis's 1e-3 it is not (3.7 %:
    1.9344e-2): that dt cannot hold a space order (at 1600: 1.363e-2 against 1.013e-2).
    A 2 % share moves a pairwise order (~0.45, 1.37x a halving) by about 0.03."""
    fine = max(thesis_runs(True)[0].resolutions)
    e, reference = _l1(fine, dt), _l1(fine, CN_DT / 2)
    share = abs(e - reference) / reference
    assert (share < TIME_SHARE) == below, f"dt {dt:g}: L1 {e:.4e} against {reference:.4e}"
