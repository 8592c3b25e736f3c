"""Observed orders of a study: a slope through errors at round-off is "not applicable"."""

import numpy as np
import pytest

from verification.studies.executor import RunSpec
from verification.studies.runner import analyse
from verification.studies.study import (
    ORDER_ROUND_OFF,
    Study,
    fitted_orders,
    gate,
    observed_orders,
)

H = np.array([1 / 20, 1 / 40, 1 / 80])
THIN_PLATE_MPS = [1.38e-15, 5.40e-15]  # d_23 at 20, 40 (quick matrix): fitted order -1.96


@pytest.mark.parametrize("p", [1.0, 2.0, 3.5])
def test_orders_above_round_off_are_the_fit(p):
    e = 3e-3 * (H / H[0]) ** p
    slope, pairs, note = fitted_orders(H, e)
    assert note == "" and slope == pytest.approx(p, abs=1e-12), (slope, note)
    assert pairs == pytest.approx([p, p], abs=1e-12)


@pytest.mark.parametrize("e", [THIN_PLATE_MPS, [1.38e-15, 5.40e-15, 2.45e-10],
                               [4.4e-16, 4.4e-16, 1.3e-15], [1e-6, 1e-9, 1e-12], [1e-6, 0.0]])
def test_an_error_at_round_off_makes_the_order_not_applicable(e):
    h = H[:len(e)]
    slope, pairs, note = fitted_orders(h, e)
    assert slope is None and pairs == [], f"order {slope} from {e}"
    assert note.startswith("not applicable: differences at round-off"), note
    assert f"<= {ORDER_ROUND_OFF:.0e}" in note, note


def test_the_plain_fit_printed_a_number_on_round_off():
    """What the report showed before: a slope through noise."""
    slope, _ = observed_orders(H[:2], THIN_PLATE_MPS)
    assert slope == pytest.approx(-1.968, abs=1e-3), slope


def test_just_above_the_threshold_is_still_fitted():
    slope, _, note = fitted_orders(H[:2], [4e-10, 1.1 * ORDER_ROUND_OFF])
    assert note == "" and slope > 8.0, (slope, note)


def _numbers(study: Study, errors) -> dict[RunSpec, dict]:
    return {spec: {"resolution": r, "h": 1.0 / r, "dt": 1e-3, "wall_time": 0.1,
                   "unknowns": r * r, "steps": 10, "errors": {"relative_l2": e}}
            for spec, r, e in zip(study.specs(), study.resolutions, errors, strict=True)}


@pytest.mark.parametrize("min_order, max_error, verdict", [
    (1.9, None, "fail"),  # an order gate cannot hold on noise
    (None, 1e-12, "pass"),  # the thin-plate MPS gate: the size of the differences
    (None, 1e-16, "fail"),
])
def test_analyse_shows_the_order_not_applicable(tmp_path, min_order, max_error, verdict):
    st = Study(name="s", scene="x", solver="mps", kind="space", resolutions=(20, 40),
               min_order=min_order, max_error=max_error)
    out = analyse(st, _numbers(st, THIN_PLATE_MPS), tmp_path)
    assert out["observed_order"] is None and out["pairwise_orders"] == [], out
    assert out["order_note"].startswith("not applicable"), out["order_note"]
    assert out["verdict"] == verdict, out["gate"]
    if min_order is not None:
        assert "order n/a (round-off) < 1.9" in out["gate"], out["gate"]


def test_analyse_keeps_a_real_order(tmp_path):
    st = Study(name="s", scene="x", solver="mps", kind="space", resolutions=(20, 40, 80),
               min_order=1.9)
    out = analyse(st, _numbers(st, 2e-3 * (H / H[0]) ** 2), tmp_path)
    assert out["order_note"] == "" and out["verdict"] == "pass", out["gate"]
    assert out["observed_order"] == pytest.approx(2.0, abs=1e-12)


def test_gate_without_a_note_still_says_none():
    st = Study(name="s", scene="x", solver="mps", kind="space", min_order=1.9)
    verdict, text = gate(st, None, [])
    assert verdict == "fail" and text.startswith("order None < 1.9"), text
