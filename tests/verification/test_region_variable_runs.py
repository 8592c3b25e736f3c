"""Several materials with k(T), c(T) (mps.variable_regions, fem_reference.variable_regions):
the steady two-layer slab with linear k_m(T) against its Kirchhoff solution (nodally exact
for both solvers: the arithmetic edge mean and the P1 element integral of a linear k are
the Kirchhoff face value), constant-valued expressions reproduce the linear region system,
and the material-jump MMS gate fails on a wrong region k (it can fail)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.optimize import brentq

from cfcore.newton import solve_steady_nonlinear
from cfcore.properties import Property
from cfcore.scene_file import scene_from_toml
from verification.driver.run import discretise, solve_steady
from verification.studies import mms_regions_variable as mrv
from verification.studies.executor import RunSpec, execute
from verification.studies.layered_study import SLAB_TOML
from verification.studies.matrix_materials import region_enthalpy_studies
from verification.studies.study import run_error

A = 0.4
LAYERS = ((1.0, 0.5), (5.0, -0.1))  # k_m(T) = k0 (1 + b T)


def kirchhoff_two_layers(x):
    """T(x) of the steady slab T(0) = 1, T(1) = 0 with k_m = k0 (1 + b T) on each layer:
    phi_m(T) = k0 (T + b T^2 / 2) falls linearly with the same flux q in both layers."""
    (k1, b1), (k2, b2) = LAYERS
    phi1 = lambda T: k1 * (T + 0.5 * b1 * T**2)  # noqa: E731
    phi2 = lambda T: k2 * (T + 0.5 * b2 * T**2)  # noqa: E731
    Ta = brentq(lambda T: (phi1(1.0) - phi1(T)) / A - (phi2(T) - phi2(0.0)) / (1 - A),
                0.0, 1.0, xtol=1e-15)
    q = (phi2(Ta) - phi2(0.0)) / (1 - A)

    def invert(k0, b, value):  # k0 (T + b T^2 / 2) = value, the root in [0, 1]
        with np.errstate(invalid="ignore"):  # np.where evaluates the other layer's branch
            return (-1.0 + np.sqrt(1.0 + 2.0 * b * value / k0)) / b

    return np.where(x <= A, invert(k1, b1, phi1(1.0) - q * x),
                    invert(k2, b2, phi2(0.0) + q * (1.0 - x)))


def slab_scene(k1: str, k2: str):
    text = SLAB_TOML.format(sid="slab-var", a=A).replace("k = 1.0", f'k = "{k1}"') \
        .replace("k = 5.0", f'k = "{k2}"')
    scene = scene_from_toml(text, name="slab-var")
    return replace(scene, time=replace(scene.time, steady=True))


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_steady_two_layers_with_k_of_T_are_nodally_exact(solver):
    (k1, b1), (k2, b2) = LAYERS
    scene = slab_scene(f"{k1}*(1 + {b1}*T)", f"{k2}*(1 + {b2}*T)")
    for n in (10, 20):
        d = discretise(replace(scene, discretization=replace(scene.discretization,
                                                             resolution=n)), solver)
        T = solve_steady_nonlinear(d.system, d.initial_T)
        err = np.abs(T - kirchhoff_two_layers(d.points[:, 0])).max()
        assert err < 1e-10, f"{solver} at {n}: max error {err:.3e}"
    linear = np.abs(T - (1.0 - d.points[:, 0])).max()  # not trivially a straight line
    assert linear > 0.05, linear


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_constant_expressions_reproduce_the_linear_region_system(solver):
    nonlinear = discretise(slab_scene("1 + 0*T", "5 + 0*T"), solver)
    text = SLAB_TOML.format(sid="slab", a=A)
    scene = scene_from_toml(text, name="slab")
    linear = discretise(replace(scene, time=replace(scene.time, steady=True)), solver)
    T = solve_steady_nonlinear(nonlinear.system, nonlinear.initial_T)
    ref = linear.system.temperature(solve_steady(linear.system))
    assert np.abs(T - ref).max() < 1e-12
    E = nonlinear.system.stored_energy(np.ones(len(T))) - \
        nonlinear.system.stored_energy(np.zeros(len(T)))
    assert E == pytest.approx(0.4 * 1.0 + 0.6 * 0.25, rel=1e-12)  # sum rho c V per layer


def test_the_jump_mms_gate_fails_on_a_wrong_region_k(monkeypatch):
    """The discretised region gets k = 4 + 0.5 T while the forcing is for 4 + T: the
    errors stall and the order falls far below the gate's 1.8."""
    right = mrv.variable_mms_scene

    def wrong(sid):
        scene = right(sid)
        r = replace(scene.regions[0], k_of_T=Property.parse("4 + 0.5*T", "k"))
        return replace(scene, regions=(r,))

    monkeypatch.setattr(mrv, "variable_mms_scene", wrong)
    res = (20, 40, 80)
    err = [mrv.execute_region_mms_variable(RunSpec("regions-mms-var-interval", "mps", n,
                                                   0.005))[0]["errors"]["relative_l2"]
           for n in res]
    slope = -np.polyfit(np.log(res), np.log(err), 1)[0]
    assert slope < 1.0 and err[-1] > 1e-3, f"order {slope:.2f}, errors {err}"


@pytest.mark.slow
@pytest.mark.parametrize("study", region_enthalpy_studies(), ids=lambda s: s.name)
def test_bead_with_c_of_T_enthalpy_defect_order(study):
    """The bead with c(T): the enthalpy defect is O(dt^2) (gate 1.8 on the finest dts)."""
    runs = [execute(spec)[0] for spec in study.specs()]
    dt = np.array([r["dt"] for r in runs])
    err = np.array([run_error(r, study.norm) for r in runs])
    slope = np.polyfit(np.log(dt), np.log(err), 1)[0]
    assert slope >= study.min_order, f"{study.name}: order {slope:.3f}, defects {err}"


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_gmsh_groups_with_constant_expressions_reproduce_the_linear_system(solver, tmp_path):
    """A cloud (MPS) or gmsh mesh (FEM) with physical groups: the coating's k = "0.2 + 0*T"
    runs the nonlinear path (cells' vertex means of k_m(T) on the cloud) and must give the
    linear region system's steady field; k = "0.2 + 0.1*T" must not."""
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate

    def steady(k):
        d = coated_plate(tmp_path)
        d["regions"][0]["k"] = k
        disc = discretise(scene_from_dict(d, base_dir=tmp_path), solver)
        if isinstance(k, str):
            return solve_steady_nonlinear(disc.system, disc.initial_T)
        return disc.system.temperature(solve_steady(disc.system))

    ref = steady(0.2)
    assert np.abs(steady("0.2 + 0*T") - ref).max() < 1e-12
    assert np.abs(steady("0.2 + 0.1*T") - ref).max() > 1e-3
