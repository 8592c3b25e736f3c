"""Stability table: every preset's spectral radius at Omega = 1e8 and observed order 2."""

import time

import pytest

from cfcore.presets import get_preset, list_presets
from verification.diagnostics.stability import (
    STUDY_PRESETS,
    StabilityRow,
    stability_row,
    stability_table,
)


@pytest.fixture(scope="module")
def table():
    t0 = time.perf_counter()
    rows = stability_table()
    return rows, time.perf_counter() - t0


def test_table_is_fast_and_covers_every_preset(table):
    rows, seconds = table
    assert seconds < 5.0, f"stability_table took {seconds:.2f} s"
    assert all(isinstance(r, StabilityRow) for r in rows)
    bases = {r.preset.split("(")[0] for r in rows}
    assert bases == {p.name.split("(")[0].split(" ")[0] for p in list_presets()}, bases
    assert len(rows) == len(STUDY_PRESETS)


@pytest.mark.parametrize("name", STUDY_PRESETS)
def test_row_radius_and_order(table, name):
    rows, _ = table
    row = next(r for r in rows if r.preset == get_preset(name).name)
    p = get_preset(name)
    assert row.system_order == p.system_order
    # radius at 1e8 is rho_inf: exact for simple roots, ~Omega^(-1/m) off for an m-fold root
    assert abs(row.spectral_radius_inf - p.rho_inf) < 1e-4, row
    assert abs(row.observed_order - 2.0) < 0.05, f"observed order {row.observed_order:.4f}"
    if p.system_order == 1:
        assert (row.rho_inf, row.rho_s) == (p.scheme.rho_inf, p.scheme.rho_s)
    else:
        assert row.rho_s is None and row.rho_inf == p.rho_inf


@pytest.mark.parametrize("name,rho", [("gear", 0.0), ("crank-nicolson", 1.0),
                                      ("hht-alpha(0.9)", 0.9), ("wbz(0.3)", 0.3)])
def test_single_rows(name, rho):
    row = stability_row(name)
    assert abs(row.spectral_radius_inf - rho) < 1e-4, row
    assert abs(row.observed_order - 2.0) < 0.05, row
