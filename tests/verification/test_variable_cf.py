"""Issue 16 item 1 for Cattaneo and Jeffreys: k(T), c(T), tau(T) in the block system [T, qC]
(gates: verification.studies.matrix_materials)."""

from __future__ import annotations

import numpy as np
import pytest

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.newton import integrate_nonlinear
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    Initial,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.system import build_cf_system
from verification.driver.run import discretise
from verification.studies import variable_cf_study as cs
from verification.studies.matrix_materials import VARIABLE_BOUNDS

SOLVERS = ["mps", "fem"]
MODELS = ["cattaneo", "jeffreys"]


def _slope(x, e) -> float:
    return float(np.polyfit(np.log(x), np.log(e), 1)[0])


def _nonlinear_of(scene, d, solver):
    """The nonlinear system of a constant-property scene (what k(T) etc. would build)."""
    if solver == "mps":
        from mps.variable import variable_system

        return variable_system(scene, d.operators, None, "pairwise")
    from fem_reference.variable import variable_system

    return variable_system(scene, d.operators, d.basis_T, d.scale, "P1", None,
                           basis_q=d.basis_q)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("tau, F_T", [(0.0, 1.0), (0.02, 0.0), (0.02, 0.5)])
def test_constant_properties_give_the_linear_gs4_step(solver, tau, F_T):
    mat = Material(2.0, 1.5, 1.2, tau, F_T)
    scene = Scene("lin", "lin", mat, Domain("rectangle", size=(1.0, 0.5)), Initial(1.0),
                  (Boundary("left", "temperature", 2.0),
                   Boundary("right", "convection", h=3.0, T_inf=0.5)),
                  (Source("gaussian", 5.0, (0.5, 0.25), radius=0.1),), TimeSettings(0.2, 0.01),
                  discretization=DiscretizationChoice(resolution=10, formulation="pairwise"))
    d = discretise(scene, solver)
    linear = d.system or build_cf_system(d.operators, mat)
    nonlinear = _nonlinear_of(scene, d, solver)
    assert nonlinear.n == linear.n and nonlinear.n_q == linear.n_q, (nonlinear.n, linear.n)
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.2)
    a = integrate(linear, scheme, 0.01, 20, d.initial_T, output_steps=[20]).states[-1]
    tr = integrate_nonlinear(nonlinear, scheme, 0.01, 20, d.initial_T, output_steps=[20])
    b = tr.states[-1]
    assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max(), (mat.model, np.abs(a - b).max())
    assert tr.factorisations == 1 and tr.max_iterations <= 2, (tr.factorisations,
                                                                tr.max_iterations)


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("model", MODELS)
def test_mms_space_order(solver, model):
    runs = [cs.cf_mms_error(solver, model, "space", n, cs.CF_SPACE_DT)
            for n in cs.CF_SPACE_RES]
    h, e = [r["h"] for r in runs], [r["relative_l2"] for r in runs]
    slope = _slope(h, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver} {model}: space order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("model", MODELS)
def test_mms_square_space_order(solver, model):
    runs = [cs.cf_mms_error(solver, model, "square", n, cs.CF_SQUARE_DT)
            for n in cs.CF_SQUARE_RES]
    h, e = [r["h"] for r in runs], [r["relative_l2"] for r in runs]
    slope = _slope(h, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver} {model}: 2D order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", SOLVERS)
@pytest.mark.parametrize("model", MODELS)
def test_mms_time_order(solver, model):
    runs = [cs.cf_mms_error(solver, model, "time", cs.CF_TIME_RES, dt)
            for dt in cs.CF_TIME_DTS]
    e = [r["relative_l2"] for r in runs]
    slope = _slope(cs.CF_TIME_DTS, e)
    assert slope >= VARIABLE_BOUNDS["order"], f"{solver} {model}: time order {slope:.3f}, {e}"


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_doubled_forcing_fails_the_space_gate(solver):
    """The gate can fail: with both forcings doubled the error stops falling with h."""
    runs = [cs.cf_mms_error(solver, "jeffreys", "space", n, cs.CF_SPACE_DT, forcing=2.0)
            for n in cs.CF_SPACE_RES[:3]]
    e = [r["relative_l2"] for r in runs]
    slope = _slope([r["h"] for r in runs], e)
    assert slope < VARIABLE_BOUNDS["order"] and min(e) > 1e-3, (slope, e)


@pytest.mark.parametrize("solver", SOLVERS)
def test_a_frozen_tau_fails_the_space_gate(solver):
    """The runs see tau(T): with tau held at tau(1) = 0.075 against the forcing of
    tau(T) the error levels off (measured 8.47e-4 MPS, 8.55e-4 FEM at 160 divisions)."""
    runs = [cs.cf_mms_error(solver, "cattaneo", "space", n, cs.CF_SPACE_DT, tau="0.075")
            for n in cs.CF_SPACE_RES]
    e = [r["relative_l2"] for r in runs]
    slope = _slope([r["h"] for r in runs], e)
    assert slope < VARIABLE_BOUNDS["order"] and e[-1] > 1e-4, (slope, e)


@pytest.mark.parametrize("solver", SOLVERS)
def test_energy_balance_with_tau_of_T(solver):
    r = cs.cf_energy(solver, cs.CF_ENERGY_RES, 1.0)
    assert r["defect"] <= VARIABLE_BOUNDS["radiation_conservation"], r
    assert r["trapezoid_error"] <= VARIABLE_BOUNDS["radiation_trapezoid"], r
    assert r["stored_change"] < 0.0, r


@pytest.mark.slow  # 27-34 s wall under load (9-12 s CPU); the matrix gate runs it too
@pytest.mark.parametrize("solver", SOLVERS)
def test_enthalpy_defect_with_c_and_tau_of_T_falls_at_second_order(solver):
    e = [cs.cf_energy(solver, cs.CF_ENERGY_RES, dt, c_of_T=True)["defect"]
         for dt in cs.CF_ENERGY_DTS]
    slope = _slope(cs.CF_ENERGY_DTS, e)
    assert slope >= VARIABLE_BOUNDS["enthalpy_order"] and e[-1] < 1e-6, (slope, e)
