"""The nonlinear GS4-1 step: second order in time, the linear step when linear, clear errors."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import LinearSystem, integrate
from cfcore.newton import NewtonError, integrate_nonlinear
from cfcore.nonlinear import NonlinearSystem, Radiation
from cfcore.system import Constraint


def _scalar(c, k, f) -> NonlinearSystem:
    """c(u) u' + k(u) u = f(t) as a one-unknown system."""
    return NonlinearSystem(
        n_T=1, capacity=lambda u: sp.csr_matrix([[c(u[0])]]),
        conduction=lambda u: sp.csr_matrix([[k(u[0])]]), load=lambda t: np.array([f(t)]),
        constraint=Constraint.none(), enthalpy=lambda u: 0.0, material=None)


def _exact(t):
    return 1.0 + 0.5 * np.sin(3.0 * t)


def _ode():
    def c(u):
        return 1.0 + 0.5 * u * u

    def k(u):
        return 2.0 + u

    def f(t):  # c(u) u' + k(u) u with u = _exact, derived by hand: u' = 1.5 cos(3t)
        u = _exact(t)
        return c(u) * 1.5 * np.cos(3.0 * t) + k(u) * u

    return _scalar(c, k, f)


@pytest.mark.parametrize("rho", [(0.0, 0.0), (0.5, 0.5), (1.0, 1.0), (1.0, 0.0)])
def test_second_order_in_time_on_a_nonlinear_ode(rho):
    scheme = GS4FirstOrder.from_spectral_radii(*rho)
    dts = np.array([0.04, 0.02, 0.01, 0.005])
    errors = []
    for dt in dts:
        steps = int(round(2.0 / dt))
        tr = integrate_nonlinear(_ode(), scheme, dt, steps, np.array([_exact(0.0)]),
                                 output_steps=[steps])
        errors.append(abs(tr.states[-1, 0] - _exact(2.0)))
    slope = np.polyfit(np.log(dts), np.log(errors), 1)[0]
    assert slope >= 1.9, f"time order {slope:.3f} (errors {errors})"


def test_linear_system_gives_the_linear_step():
    n = 30
    K = sp.diags([-np.ones(n - 1), 2.0 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tocsr() * 50
    M = sp.diags(np.linspace(1.0, 2.0, n)).tocsr()
    x = np.linspace(0, 1, n)

    def load(t):
        return np.sin(np.pi * x) * np.cos(t)

    lin = LinearSystem(M, K, load)
    non = NonlinearSystem(n, lambda u: M, lambda u: K, load, Constraint.none(),
                          lambda u: float(np.sum(M @ u)), None)
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.2)
    u0 = x * (1 - x)
    a = integrate(lin, scheme, 0.01, 50, u0, output_steps=[50]).states[-1]
    tr = integrate_nonlinear(non, scheme, 0.01, 50, u0, output_steps=[50])
    b = tr.states[-1]
    assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max(), np.abs(a - b).max()
    assert tr.max_iterations <= 2 and tr.factorisations == 1, (tr.max_iterations,
                                                                tr.factorisations)


def test_non_convergence_is_a_one_line_error():
    # a radiating node at 1e4 K stepped with dt far beyond its time scale: the
    # frozen-tangent iteration oscillates
    rad = Radiation(np.array([0]), np.array([1.0]), np.array([0.0]))
    sysm = NonlinearSystem(1, lambda u: sp.csr_matrix([[1.0]]),
                           lambda u: sp.csr_matrix((1, 1)), lambda t: np.zeros(1),
                           Constraint.none(), lambda u: 0.0, None, radiation=rad)
    with pytest.raises(NewtonError) as err:
        integrate_nonlinear(sysm, GS4FirstOrder.from_spectral_radii(1.0, 1.0), 1.0, 5,
                            np.array([1e4]))
    text = str(err.value)
    assert "did not converge" in text and "reduce dt" in text and "\n" not in text, text


def _two_field(rad=None, tau=1.0) -> NonlinearSystem:
    """One temperature and one flux unknown: [[1, 0], [0, tau]] u' + [[0, 1], [1, 1]] u."""
    return NonlinearSystem(
        n_T=1, n_q=1, capacity=lambda u: sp.diags([1.0, tau]).tocsr(),
        conduction=lambda u: sp.csr_matrix([[0.0, 1.0], [1.0, 1.0]]),
        load=lambda t: np.array([np.cos(t), 0.0]), constraint=Constraint.none(),
        enthalpy=lambda u: float(u[0]), material=None, radiation=rad,
        flux_dofs=np.array([1]))


def test_two_field_non_convergence_is_a_one_line_error():
    rad = Radiation(np.array([0]), np.array([1.0]), np.array([0.0]))
    with pytest.raises(NewtonError) as err:
        integrate_nonlinear(_two_field(rad), GS4FirstOrder.from_spectral_radii(1.0, 1.0), 1.0,
                            5, np.array([1e4]))
    text = str(err.value)
    assert "did not converge" in text and "reduce dt" in text and "\n" not in text, text


def test_a_flux_starting_at_zero_converges_on_its_own_tolerance():
    """T = qC = 0 and qC' = 0 at the start: the first iterate's qC is zero, so a tolerance
    taken there would be 1e-311 (an infinite update/tolerance ratio read as NaN/Inf failed
    step 1 before the tolerance came from the updated iterate); it converges, to the linear
    step."""
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    tr = integrate_nonlinear(_two_field(), scheme, 0.1, 20, np.array([0.0]),
                             output_steps=[20])
    lin = integrate(LinearSystem(sp.diags([1.0, 1.0]).tocsr(),
                                 sp.csr_matrix([[0.0, 1.0], [1.0, 1.0]]),
                                 lambda t: np.array([np.cos(t), 0.0])),
                    scheme, 0.1, 20, np.array([0.0, 0.0]), output_steps=[20])
    assert tr.states.shape == (1, 2) and abs(tr.states[-1, 1]) > 0.1, tr.states
    assert np.abs(tr.states[-1] - lin.states[-1]).max() < 1e-12, (tr.states, lin.states)


def test_a_property_failing_during_the_run_is_a_one_line_error():
    """k = log(T) is fine at T0 = 1 (the scene check) but not below T = 0, which the cooling
    load drives the state to: a FloatingPointError traceback before (review of issue 16)."""
    from cfcore.properties import Property

    k = Property.parse("log(T)", "material.k")
    sysm = _scalar(lambda u: 1.0, lambda u: float(k(np.array([u]))[0]), lambda t: -5.0)
    with pytest.raises(NewtonError) as err:
        integrate_nonlinear(sysm, GS4FirstOrder.from_spectral_radii(0.0, 0.0), 0.1, 20,
                            np.array([1.0]))
    text = str(err.value)
    assert "cannot be evaluated" in text and "log" in text and "\n" not in text, text


def test_arguments_a_newton_march_cannot_honour_are_refused():
    """`integrate_nonlinear` swallowed unknown keywords (**_ignored): a linear `stepper=` or a
    `growth_limit=` was dropped without a word."""
    scheme = GS4FirstOrder.from_spectral_radii(1.0, 1.0)
    with pytest.raises(TypeError, match="growth_limit"):
        integrate_nonlinear(_ode(), scheme, 0.1, 2, np.array([_exact(0.0)]), growth_limit=1.0)
