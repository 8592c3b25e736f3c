"""cfcore.norms: weighted norms against hand-computed values, the zero guard, observed orders."""

import math

import numpy as np
import pytest

from cfcore.norms import (
    errors,
    l1,
    max_error,
    observed_order,
    observed_orders,
    relative_l1,
    relative_l2,
)

U = np.array([1.0, 2.0, 4.0])
REF = np.array([1.0, 1.0, 2.0])
W = np.array([0.5, 1.0, 0.25])


def test_weighted_norms_by_hand():
    # e = (0, 1, 2): sum w e^2 = 1 + 1 = 2; sum w ref^2 = 0.5 + 1 + 1 = 2.5
    assert relative_l2(U, REF, W) == pytest.approx(math.sqrt(2.0 / 2.5), rel=1e-15)
    # sum w |e| = 1 + 0.5 = 1.5; sum w = 1.75
    assert l1(U, REF, W) == pytest.approx(1.5 / 1.75, rel=1e-15)
    assert max_error(U, REF) == 2.0
    assert errors(U, REF, W) == {"relative_l2": relative_l2(U, REF, W),
                                 "l1": l1(U, REF, W), "max": 2.0}


def test_relative_l1_by_hand():
    # sum w |e| = 1 + 0.5 = 1.5; sum w |ref| = 0.5 + 1 + 0.5 = 2
    assert relative_l1(U, REF, W) == pytest.approx(1.5 / 2.0, rel=1e-15)
    # the sign of the reference does not enter its norm: sum w |-ref| is the same 2
    assert relative_l1(-U, -REF, W) == pytest.approx(0.75, rel=1e-15)
    # zero guard: sum w |e| / 1 = 0.5 + 2 + 1
    assert relative_l1(U, np.zeros(3), W) == pytest.approx(3.5, rel=1e-15)


def test_unit_weights_by_default():
    assert relative_l2(U, REF) == pytest.approx(math.sqrt(5.0 / 6.0), rel=1e-15)


def test_zero_reference_gives_the_absolute_error():
    """The one zero guard: sqrt(sum w e^2) / 1, finite, not inf or nan."""
    value = relative_l2(U, np.zeros(3), W)
    assert value == pytest.approx(math.sqrt(0.5 + 4.0 + 4.0), rel=1e-15), value


@pytest.mark.parametrize("p", [1.0, 2.0, 3.5])
def test_observed_order_recovers_a_power_law(p):
    h = np.array([0.1, 0.05, 0.025, 0.0125])
    e = 3.0 * h**p
    assert observed_order(h, e) == pytest.approx(p, abs=1e-12)
    slope, pairs = observed_orders(h, e)
    assert slope == pytest.approx(p, abs=1e-12)
    assert pairs == pytest.approx([p] * 3, abs=1e-12)


def test_orders_skip_unusable_runs():
    """Zero or non-finite errors drop out of the pairwise fit; the plain slope gives NaN."""
    h = np.array([0.1, 0.05, 0.025])
    e = np.array([4e-2, np.nan, 2.5e-3])
    slope, pairs = observed_orders(h, e)
    assert slope == pytest.approx(2.0, abs=1e-12) and len(pairs) == 1
    assert math.isnan(observed_order(h, e))
    assert observed_orders(h[:1], e[:1]) == (None, [])


def test_order_fixture_is_the_norms_fit(order):
    h = [0.2, 0.1]
    assert order(h, [0.04, 0.01]) == pytest.approx(2.0, abs=1e-12)
