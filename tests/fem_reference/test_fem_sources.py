"""Source loads at quadrature points: exact power, locality, plane-pulse energy, energy balance."""

import numpy as np
import pytest
from scipy.special import erf

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.scene import Domain, Leg, Scene, Source
from fem_reference import build_system, discretise

MOVING = Source("gaussian", 100.0, (0.0375, 0.0125), radius=0.002,
                path=(Leg(1.0, (-0.025, 0.0)), Leg(2.0, (0.0, 0.025)), Leg(3.0, (0.0, 0.5))))
PLATE = Domain("rectangle", (0.05, 0.05), thickness=0.01)
FORMS = [("P1", "primal"), ("P2", "primal"), ("P1", "dual")]


@pytest.mark.parametrize("element,formulation", FORMS)
def test_moving_gaussian_load_sums_to_power(element, formulation):
    """sum F_i(t) = P times the profile's share inside the plate to 1e-12 along the path,
    including where it leaves through the top (share from erf, the gaussian is separable)."""
    scene = Scene("m", "m", Material(25.0, 7600.0, 658.0), PLATE, sources=(MOVING,))
    disc = discretise(scene, 40, element=element, formulation=formulation)
    times = np.linspace(0.0, 2.1, 43)

    def inside(t):
        c, r = MOVING.position_at(t), MOVING.radius
        return 100.0 * np.prod([0.5 * (erf((L - ck) / r) + erf(ck / r))
                                for ck, L in zip(c, PLATE.size)])

    expected = [inside(t) for t in times]
    assert min(expected) < 1e-6 and max(expected) > 99.99  # the path leaves the plate
    worst = max(abs(disc.operators.load_T(t).sum() - e) for t, e in zip(times, expected))
    assert worst < 1e-12 * 100.0, f"max |sum F - P share| = {worst:.3e}"
    # only dofs of elements within 4 radii are loaded
    load = disc.operators.load_T(0.5)
    assert 0 < np.count_nonzero(load) < 0.1 * len(load)


@pytest.mark.parametrize("element,formulation", FORMS)
def test_plane_pulse_energy_exact(element, formulation):
    dom = Domain("rectangle", (0.5, 0.5), thickness=0.1)
    pulse = Source("plane-pulse", 2.5, (0.13, 0.21))
    disc = discretise(Scene("p", "p", Material(1.0, 3.0, 2.0), dom, sources=(pulse,)), 20,
                      element=element, formulation=formulation)
    energy = np.sum(disc.operators.mass_T @ disc.initial_T)
    assert abs(energy - 2.5) < 1e-13, f"deposited {energy!r}, expected 2.5"


@pytest.mark.parametrize("element,formulation", FORMS)
@pytest.mark.parametrize("tau,F_T", [(0.0, 1.0), (5.0, 0.0), (5.0, 0.5)])
def test_adiabatic_energy_balance(element, formulation, tau, F_T):
    """Insulated plate with a moving source: stored energy = GS4-injected energy, round-off."""
    mat = Material(25.0, 7600.0, 658.0, tau=tau, F_T=F_T)
    scene = Scene("e", "e", mat, PLATE, sources=(MOVING,))
    disc = discretise(scene, 12, element=element, formulation=formulation)
    system = build_system(disc, mat)
    steps, dt = 40, 0.05
    tr = integrate(system, GS4FirstOrder.from_spectral_radii(0.5, 0.5), dt, steps,
                   disc.initial_T, output_steps=[steps])
    stored = system.stored_energy(tr.states[-1])
    injected = tr.injected_energy[-1]
    assert abs(injected - 100.0 * steps * dt) < 1e-9 * injected
    assert abs(stored - injected) < 1e-12 * injected, f"stored {stored}, injected {injected}"
