"""Time-dependent boundary values in the dual mixed FEM (RT0 x P0): a ramped wall
temperature against Duhamel's solution, a wall flux f(t) against int f dt, and the
superposition giving a constant expression exactly the number."""

import math

import numpy as np
import pytest

from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from fem_reference import discretise
from verification.driver.api import SceneBuilder, Simulation
from verification.exact.duhamel import bar_wall_history

RAMP = {"t": [0.0, 0.05], "values": [0.0, 100.0]}
END = 0.2


def plate(value, steps: int, model: str = "fourier"):
    tau, F_T = (0.0, 1.0) if model == "fourier" else (0.01, 0.5)
    return (SceneBuilder("ramp-plate").material(k=1.0, rho=1.0, c=1.0, tau=tau, F_T=F_T)
            .rectangle(1.0, 0.25).boundary("left", "temperature", value=value)
            .boundary("all", "insulated").time(end=END, dt=END / steps).build())


def centroid_error(n: int) -> float:
    """max |T - T_exact| over the P0 cells (values at the centroids) at t = END."""
    scene = plate(RAMP, 2 * n)
    d = discretise(scene, n, formulation="dual")
    system = d.system
    steps = 2 * n
    tr = integrate(system, first_order_scheme(scene.integrator), END / steps, steps,
                   d.initial_T, output_steps=[steps])
    x = np.asarray(d.basis_T.doflocs)[0]
    exact = bar_wall_history(x, END, 1.0, 1.0, 0.0, RAMP["t"], RAMP["values"], "insulated")
    return float(np.abs(system.temperature(tr.states[-1]) - exact).max())


def test_ramped_wall_converges_at_second_order_at_the_centroids():
    """h and dt halved together: measured max errors 0.170, 0.0421, 0.0105 at 8, 16, 32
    spacings across (order 2.01; the vertex-averaged output `field()` is first order,
    1.00, for a constant wall as well)."""
    ns = [8, 16, 32]
    errors = [centroid_error(n) for n in ns]
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert slope >= 1.9, (errors, slope)


@pytest.mark.parametrize("model", ["fourier", "jeffreys"])
def test_constant_expression_is_the_number(model):
    a = Simulation(plate(100.0, 16, model), "fem", resolution=8, formulation="dual").run()
    b = Simulation(plate("100 + 0*t", 16, model), "fem", resolution=8,
                   formulation="dual").run()
    diff = float(np.max(np.abs(a.field() - b.field())))
    assert diff < 1e-12, diff


POWER = "50*(1 - cos(2*pi*t/0.02))"
P_END = 0.045
P_INTEGRAL = 50 * P_END - 50 * 0.02 / (2 * math.pi) * math.sin(2 * math.pi * P_END / 0.02)


@pytest.mark.parametrize("model", ["fourier", "jeffreys"])
def test_wall_flux_of_time_injects_its_integral(model):
    """q(t) into the left side (essential total normal flux, its rate exact for the qC
    boundary ODE): the discrete balance at round-off and the stored energy against
    int q dt times the side (0.25 m) at second order (measured 9.5e-4, 2.4e-4, 6.1e-5 for
    Fourier)."""
    tau, F_T = (0.0, 1.0) if model == "fourier" else (0.01, 0.5)
    errors, ns = [], [72, 144, 288]
    for n in ns:
        scene = (SceneBuilder("flux-plate").material(k=1.0, rho=1.0, c=1.0, tau=tau, F_T=F_T)
                 .rectangle(1.0, 0.25).boundary("left", "flux", value=POWER)
                 .boundary("all", "insulated").time(end=P_END, dt=P_END / n).build())
        e = Simulation(scene, "fem", resolution=8, formulation="dual").run().energy
        assert e["conservation_error"] < 1e-12, e
        assert e["nominal"] == pytest.approx(P_INTEGRAL * 0.25, rel=1e-10), e
        errors.append(abs(e["stored"] - P_INTEGRAL * 0.25) / (P_INTEGRAL * 0.25))
    slope = -np.polyfit(np.log(ns), np.log(errors), 1)[0]
    assert slope >= 1.9, (errors, slope)
