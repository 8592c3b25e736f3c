"""The GS4-1 local error estimates and the adaptive ladder (cfcore.step_error, cfcore.adaptive).

Problem with an exact solution: u' = -lam u + lam sin(w t), u(0) = 0,
u = lam (lam sin(w t) - w cos(w t) + w e^{-lam t}) / (lam^2 + w^2).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore import step_error as se
from cfcore.adaptive import StepSizeError, integrate_adaptive
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import LinearSystem

LAM, W = 2.0, 3.0


def exact(t):
    return LAM * (LAM * np.sin(W * t) - W * np.cos(W * t) + W * np.exp(-LAM * t)) / (
        LAM**2 + W**2)


def system():
    return LinearSystem(sp.identity(1, format="csr"), sp.csr_matrix([[LAM]]),
                        lambda t: np.array([LAM * math.sin(W * t)]))


GEAR = GS4FirstOrder.from_spectral_radii(0.0, 0.0)
TRAP = GS4FirstOrder.from_spectral_radii(1.0, 1.0)


@pytest.mark.parametrize(("scheme", "C"), [(TRAP, 1 / 12), (GEAR, 1 / 3)])
def test_error_constant(scheme, C):
    """Principal-root error constants: 1/12 (trapezoidal), 2/9 / (2/3) = 1/3 (BDF2)."""
    assert se.error_constant(scheme) == pytest.approx(C, rel=1e-3)


def test_doubling_estimate_matches_the_true_local_error_trapezoidal():
    """One step from the exact state: est / true -> 1, both of order 3 (slopes)."""
    t0, hs, est, true = 0.4, [0.04, 0.02, 0.01, 0.005], [], []
    for h in hs:
        lad = se.Ladder(system(), TRAP, h, levels=3)
        big, half = lad.at(0), lad.at(1)
        u0 = np.array([exact(t0)])
        R0, Rm, R1 = (big.reduced_load(t) for t in (t0, t0 + h / 2, t0 + h))
        v0 = big.initial_rate(u0, R0, R0)
        u1, _, (u2, _), _ = se.doubled_step(big, half, u0, v0, R0, Rm, R1, np.ones(1))
        est.append(se.RICHARDSON * abs(u2[0] - u1[0]))
        true.append(abs(exact(t0 + h) - u2[0]))
    ratio = np.array(est) / np.array(true)
    slope_e = np.polyfit(np.log(hs), np.log(est), 1)[0]
    slope_t = np.polyfit(np.log(hs), np.log(true), 1)[0]
    assert abs(ratio[-1] - 1.0) < 0.01, f"est/true {ratio}"
    assert slope_e > 2.9 and slope_t > 2.9, f"slopes est {slope_e:.3f}, true {slope_t:.3f}"


@pytest.mark.parametrize("scheme", [GEAR, TRAP])
def test_history_estimate_propagates_to_the_global_error(scheme):
    """e(T) ~ sum_n exp(-lam (T - t_n)) C h^3 u'''_n with u''' from the computed states'
    third divided differences: within 5% of the true global error at h = 0.005 (measured
    1.012, 0.992, 0.982 for gear and 1.097, 1.048, 1.024 for trapezoidal at h = 0.02, 0.01,
    0.005; the first three steps, before the history, are left out)."""
    T, ratios = 2.0, []
    for h in (0.02, 0.01, 0.005):
        lad = se.Ladder(system(), scheme, h, levels=2)
        st = lad.at(0)
        n = round(T / h)
        ts = h * np.arange(n + 1)
        u, R = np.zeros(1), st.reduced_load(0.0)
        v, us = st.initial_rate(u, R, R), [0.0]
        for k in range(1, n + 1):
            R1 = st.reduced_load(ts[k])
            u, v = st.step(u, v, R, R1)
            R = R1
            us.append(float(u[0]))
        C = se.error_constant(scheme)
        lte = [C * h**3 * se.third_derivative(ts[k - 3:k + 1], us[k - 3:k + 1])
               for k in range(3, n + 1)]
        predicted = sum(math.exp(-LAM * (T - ts[k])) * lte[k - 3] for k in range(3, n + 1))
        ratios.append(predicted / (us[-1] - exact(T)))
    assert abs(ratios[-1] - 1.0) < 0.05, f"predicted / true global error {ratios}"


@pytest.mark.parametrize("dense", [True, False])
@pytest.mark.parametrize("estimator", ["history", "doubling"])
def test_adaptive_run_meets_tolerance_and_hits_outputs(estimator, dense):
    """Output times off any ladder multiple are hit exactly (landed on, or by the dense
    output); the global error falls with rtol."""
    outs = (0.3, 1.0 / 3.0, 1.77)
    errs = []
    for rtol in (1e-3, 1e-5):
        tr = integrate_adaptive(system(), GEAR, 2.0, np.zeros(1), rtol=rtol, dt0=0.01,
                                output_times=outs, estimator=estimator, dense=dense)
        assert list(tr.times) == [*outs, 2.0]
        assert math.isclose(float(np.sum(tr.dt_history)), 2.0, rel_tol=1e-12)
        errs.append(max(abs(tr.states[i, 0] - exact(t)) for i, t in enumerate(tr.times)))
    assert errs[1] < errs[0] / 10, f"max errors at rtol 1e-3, 1e-5: {errs}"


def test_ladder_factorises_each_level_once():
    """Levels are factorised on first use and reused; one-off factors only for landings."""
    tr = integrate_adaptive(system(), GEAR, 2.0, np.zeros(1), rtol=1e-4, dt0=0.01)
    assert tr.factorisations <= len(tr.levels) + 2, (tr.factorisations, tr.levels)
    assert len(tr.dt_history) > 3 * tr.factorisations


def test_step_below_the_ladder_is_an_error():
    with pytest.raises(StepSizeError, match="loosen rtol"):
        integrate_adaptive(system(), GEAR, 2.0, np.zeros(1), rtol=1e-30, dt0=0.1, levels=4)
