"""Time-dependent data against exact references: a ramped wall temperature on a Fourier bar
(Duhamel, `verification.exact.duhamel`) and a source whose power varies in time against
the energy int_0^t P dt of the scene."""

import math

import numpy as np
import pytest

from cfcore.timefunc import TimeFunction
from verification.driver.api import SceneBuilder, Simulation
from verification.exact.duhamel import bar_wall_history, bar_wall_history_quad
from verification.exact.erf import bar_step

RAMP_TABLE = {"t": [0.0, 0.05], "values": [0.0, 100.0]}
RAMP_TEXT = "100*min(t/0.05, 1)"
END = 0.2


def ramp_bar(value, n: int, far: str = "insulated"):
    right = {"kind": "insulated"} if far == "insulated" else {"kind": "temperature", "value": 0.0}
    return (SceneBuilder("ramp-bar", references=["duhamel-images"])
            .material(k=1.0, rho=1.0, c=1.0).interval(1.0)
            .boundary("left", "temperature", value=value).boundary("right", **right)
            .time(end=END, dt=END / n, outputs=[0.05, 0.1]).build())


@pytest.mark.parametrize("far", ["insulated", "cold"])
@pytest.mark.parametrize("t", [0.03, 0.05, 0.2])
def test_duhamel_closed_form_against_quadrature_of_the_step_response(far, t):
    """The i2erfc closed form against int f'(s) U(x, t - s) ds over `bar_step` (erfc)."""
    x = np.linspace(0.0, 1.0, 41)
    ramp = TimeFunction.parse(RAMP_TEXT, "k")
    closed = bar_wall_history(x, t, 1.0, 1.0, 0.0, RAMP_TABLE["t"], RAMP_TABLE["values"], far)
    quad = bar_wall_history_quad(x, t, 1.0, 1.0, 0.0, 0.0, ramp.rate, far)
    assert np.max(np.abs(closed - quad)) < 1e-9, np.max(np.abs(closed - quad))
    # a step table (one knot at t = 0) is the erfc step response itself
    step = bar_wall_history(x, t, 1.0, 1.0, 0.0, [0.0], [100.0], far)
    assert np.max(np.abs(step - bar_step(x, t, 1.0, 1.0, 0.0, 100.0, far))) < 1e-12


@pytest.mark.parametrize("solver, formulation", [("mps", None), ("mps", "pairwise"),
                                                 ("fem", None)])
def test_ramped_wall_converges_at_second_order(solver, formulation):
    ns = [20, 40, 80]
    errors = []
    for n in ns:
        r = Simulation(ramp_bar(RAMP_TABLE, n), solver, resolution=n,
                       formulation=formulation).run()
        errors.append(r.errors["max"])
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    # measured: MPS collocated and pairwise 2.04, FEM P1 2.02 (h and dt halved together)
    assert slope >= 1.9, (solver, formulation, errors, slope)
    assert errors[-1] < 2e-2 * 100.0 / 8, errors


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_expression_and_table_give_the_same_run(solver):
    """The expression and the table describe one history (with the same kink rates)."""
    a = Simulation(ramp_bar(RAMP_TABLE, 20), solver, resolution=20).run()
    b = Simulation(ramp_bar(RAMP_TEXT, 20), solver, resolution=20).run()
    diff = np.max(np.abs(a.field() - b.field()))
    assert diff < 1e-10, diff
    assert b.errors["max"] == pytest.approx(a.errors["max"], rel=1e-6), (a.errors, b.errors)


POWER = "50*(1 - cos(2*pi*t/0.02))"
P_END = 0.045
P_INTEGRAL = 50 * P_END - 50 * 0.02 / (2 * math.pi) * math.sin(2 * math.pi * P_END / 0.02)


def pulsed_bar(power, steps: int):
    return (SceneBuilder("pulsed-bar").material(k=1.0, rho=1.0, c=1.0).interval(1.0)
            .boundary("all", "insulated")
            .source("gaussian", power=power, position=[0.5], radius=0.1)
            .time(end=P_END, dt=P_END / steps).build())


@pytest.mark.parametrize("solver, formulation", [("mps", "pairwise"), ("fem", None)])
def test_varying_source_power_injects_its_time_integral(solver, formulation):
    ns = [72, 144, 288]
    errors = []
    for n in ns:
        r = Simulation(pulsed_bar(POWER, n), solver, resolution=50,
                       formulation=formulation).run()
        e = r.energy
        # the discrete balance: stored = the GS4 recursion of P_n, to round-off
        assert e["conservation_error"] < 1e-12, e
        assert e["nominal"] == pytest.approx(P_INTEGRAL, rel=1e-10), e  # the scene's int P dt
        errors.append(abs(e["stored"] - P_INTEGRAL) / P_INTEGRAL)
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    # measured 9.5e-4, 2.4e-4, 6.1e-5 (order 1.98; 1.5e-5 at 576 steps), both solvers
    assert slope >= 1.9, (solver, errors, slope)
    assert errors[-1] < 1e-4, errors


def test_duty_cycle_table_power():
    """A trapezoid pulse with its knots on the step grid: int P dt = 2 J. GS4's recursion of
    a piecewise-linear P with knots on the grid is exact once the kinks' transients have
    decayed: measured 8.7e-11 at 45 steps, ~5e-15 at 90, 180, 360."""
    table = {"t": [0.0, 0.01, 0.02, 0.03], "values": [0.0, 100.0, 100.0, 0.0]}
    for n in (90, 180):
        e = Simulation(pulsed_bar(table, n), "fem", resolution=50).run().energy
        # nominal: the table's exact integral times the profile's share inside the bar,
        # erf(0.5 / 0.1) = 1 - 1.5e-12 (the body receives that part, verification.driver.energy)
        assert e["nominal"] == pytest.approx(2.0 * math.erf(5.0), rel=1e-13), e
        assert abs(e["stored"] - e["nominal"]) / e["nominal"] < 1e-12, (n, e)


def flux_bar(value, steps: int, dim: int):
    b = SceneBuilder("flux-bar").material(k=1.0, rho=1.0, c=1.0)
    b = b.interval(1.0) if dim == 1 else b.rectangle(1.0, 0.5)
    return (b.boundary("left", "flux", value=value).boundary("all", "insulated")
            .time(end=P_END, dt=P_END / steps).build())


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("solver, formulation", [("mps", None), ("mps", "pairwise"),
                                                 ("fem", None)])
def test_varying_wall_flux_injects_its_time_integral(solver, formulation, dim):
    """q(t) = POWER W/m^2 into the left side: stored energy against int q dt times its area
    (1 in 1D, 0.5 m in 2D). Measured 9.5e-4, 2.4e-4, 6.1e-5 in both dimensions (order 1.98);
    the discrete balance at round-off (2e-16 to 1.5e-15)."""
    ns, errors = [72, 144, 288], []
    area = 1.0 if dim == 1 else 0.5
    for n in ns:
        e = Simulation(flux_bar(POWER, n, dim), solver, resolution=20,
                       formulation=formulation).run().energy
        assert e["conservation_error"] < 1e-12, e
        assert e["nominal"] == pytest.approx(P_INTEGRAL * area, rel=1e-10), e
        errors.append(abs(e["stored"] - P_INTEGRAL * area) / (P_INTEGRAL * area))
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert slope >= 1.9, (errors, slope)
    assert errors[-1] < 1e-4, errors


@pytest.mark.parametrize("dim", [1, 2])
@pytest.mark.parametrize("solver, formulation", [("mps", None), ("mps", "pairwise"),
                                                 ("fem", None)])
def test_constant_expression_flux_is_the_number(solver, formulation, dim):
    """The unit-load superposition puts a flux f(t) where the number puts it."""
    a = Simulation(flux_bar(5.0, 20, dim), solver, resolution=20, formulation=formulation).run()
    b = Simulation(flux_bar("5 + 0*t", 20, dim), solver, resolution=20,
                   formulation=formulation).run()
    diff = np.max(np.abs(a.field() - b.field()))
    assert diff < 1e-12, diff


@pytest.mark.parametrize("solver, bound", [("mps", 1.4e-3), ("fem", 5.6e-3)])
def test_ramp_example_file_runs_from_the_command_line(solver, bound, tmp_path):
    """examples/ramp-bar.toml (expression data) through `run`: max error measured 1.29e-3
    (MPS collocated) and 5.54e-3 (FEM P1) at 80 spacings, dt = 2.5e-3."""
    import json
    from pathlib import Path

    from verification.driver.cli import main

    path = Path(__file__).resolve().parents[2] / "examples" / "ramp-bar.toml"
    assert main(["run", str(path), "--solver", solver, "--out", str(tmp_path)]) == 0
    errors = json.loads((tmp_path / "result.json").read_text())["errors"]
    assert errors["max"] < bound, errors["max"]


def variant_plate(flux, power, variant: str, steps: int = 40):
    """A Cattaneo plate with a left-side flux and a Gaussian source, under a variant."""
    b = (SceneBuilder("flux-plate").material(k=1.0, rho=1.0, c=1.0, tau=0.01, F_T=0.5)
         .rectangle(1.0, 0.5).boundary("left", "flux", value=flux).boundary("all", "insulated"))
    if power is not None:
        b = b.source("gaussian", power=power, position=[0.5, 0.25], radius=0.1)
    return b.time(end=P_END, dt=P_END / steps).discretization(variant=variant).build()


@pytest.mark.parametrize("variant", ["raw", "thesis"])
def test_thesis_variant_takes_time_dependent_flux_and_power(variant):
    """The unit wall load is built with the run's own (raw) gradient: a constant expression
    is the number (measured difference 4.4e-16 raw, 6.7e-16 thesis)."""
    a = Simulation(variant_plate(5.0, 2.0, variant), "mps", resolution=20).run()
    b = Simulation(variant_plate("5 + 0*t", "2 + 0*t", variant), "mps", resolution=20).run()
    diff = float(np.max(np.abs(a.field() - b.field())))
    assert diff < 1e-12, diff


def test_e1_differentiates_the_source_only():
    """E1 is eq. (85)'s (1 - F_T) tau dS/dt of the source S: a wall flux varying in time
    gets no rate term (raw,E1 equals raw without a source)."""
    a = Simulation(variant_plate(POWER, None, "raw"), "mps", resolution=20).run()
    b = Simulation(variant_plate(POWER, None, "raw,E1"), "mps", resolution=20).run()
    diff = float(np.max(np.abs(a.field() - b.field())))
    assert diff < 1e-12, diff
