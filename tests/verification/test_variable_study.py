"""Issue 16's checks for T-dependent k, c and radiation (gates: verification.studies.matrix)."""

from __future__ import annotations

import numpy as np
import pytest

from verification.studies import variable_study as vs
from verification.studies.matrix_materials import VARIABLE_BOUNDS


def _slope(x, e) -> float:
    return float(np.polyfit(np.log(x), np.log(e), 1)[0])


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_kirchhoff_bar_max_error_order(solver):
    runs = [vs.kirchhoff_error(solver, n) for n in vs.KIRCHHOFF_RES]
    h, e = [r["h"] for r in runs], [r["max"] for r in runs]
    slope = _slope(h, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver}: max-error order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_mms_space_order(solver):
    runs = [vs.mms_error(solver, 2, n, vs.MMS_SPACE_DT, 0.1) for n in vs.MMS_SPACE_RES]
    h, e = [r["h"] for r in runs], [r["relative_l2"] for r in runs]
    slope = _slope(h, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver}: space order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_mms_time_order(solver):
    runs = [vs.mms_error(solver, 1, vs.MMS_TIME_RES, dt, 0.4) for dt in vs.MMS_TIME_DTS]
    e = [r["relative_l2"] for r in runs]
    slope = _slope(vs.MMS_TIME_DTS, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver}: time order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_radiation_energy_balance(solver):
    r = vs.radiation_energy(solver, vs.RADIATION_RES, vs.RADIATION_DT)
    assert r["conservation_error"] <= VARIABLE_BOUNDS["radiation_conservation"], r
    assert r["trapezoid_error"] <= VARIABLE_BOUNDS["radiation_trapezoid"], r
    assert r["stored_change"] < 0.0 and r["radiated"] > 0.0, r


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_radiation_against_a_fine_dt_reference(solver):
    dts = (8.0, 4.0, 2.0)
    e = vs.radiation_time_errors(solver, 20, dts, ref_factor=16)
    slope = _slope(dts, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver}: time order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_enthalpy_energy_defect_falls_at_second_order(solver):
    """With c(T) the GS4 capacity term C(u_W) v_W is not an exact enthalpy difference: the
    stored enthalpy misses the injected energy by O(dt^2) (measured, not round-off: 1.38e-6,
    3.71e-7, 9.67e-8 at dt 1, 0.5, 0.25 (MPS); pairwise orders 1.76 ... 1.94 from dt 4
    down; FEM 2.02e-6, 5.79e-7, 1.58e-7)."""
    dts = vs.ENTHALPY_DTS
    e = [vs.enthalpy_defect(solver, vs.ENTHALPY_RES, dt) for dt in dts]
    slope = _slope(dts, e)
    assert slope >= VARIABLE_BOUNDS["enthalpy_order"] and e[-1] < 1e-6, f"order {slope:.3f}, {e}"


def test_matrix_rows_are_gated():
    from verification.studies.matrix import study_matrix

    rows = [s for s in study_matrix(quick=True) if s.scene.startswith("var-")]
    names = {s.name for s in rows}
    assert len(rows) == 12, names
    assert all(s.min_order or s.max_error for s in rows), names
