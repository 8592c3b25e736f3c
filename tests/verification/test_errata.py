"""Errata E11-E13 and the variant columns: the measured effects the errata table reports."""

import pytest

from verification.diagnostics.errata_gs4 import e11_eq25, e12_ca_formula, e13_eq36
from verification.diagnostics.errata_variants import variant_columns


def test_e11_printed_eq25_is_first_order():
    o = e11_eq25()["orders"]
    assert all(abs(p - 2.0) < 0.02 for p in o["ours"]), o
    assert all(abs(p - 1.0) < 0.05 for p in o["printed"]), o


def test_e12_printed_ca_formula():
    r = e12_ca_formula()
    assert abs(r["rho_s"]["printed"] - 0.36 / 2.24) < 1e-15
    assert abs(r["rho_s"]["corrected"] - 0.125) < 1e-15
    assert r["gap_to_hht"] > 0.01, r


def test_e13_printed_eq36_drops_an_order():
    o = e13_eq36()["orders"]
    assert abs(o["ours"] - 2.0) < 0.02 and abs(o["printed"] - 1.0) < 0.05, o


@pytest.mark.parametrize("key", ["E4", "raw"])
def test_variant_columns_thesis_further_from_exact(key):
    """Same scene and point: the thesis's variant is further from the exact solution."""
    c = variant_columns(key)
    ours, thesis, exact = c["ours_value"], c["thesis_value"], c["exact_value"]
    assert abs(thesis - exact) > 2.0 * abs(ours - exact), c
