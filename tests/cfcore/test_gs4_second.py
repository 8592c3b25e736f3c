"""GS4-2: eigenvalue limits, order 2, overshoot, adapting formula, explicit variant, caveat."""

import math

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder, IntegratorError
from cfcore.gs4_second import GS4SecondOrder, adapted_first_order, critical_omega
from cfcore.march import LinearSystem, integrate
from cfcore.march_second import (
    SecondOrderSystem,
    critical_time_step,
    integrate_second,
    largest_frequency,
)
from cfcore.presets import get_preset
from cfcore.system import Constraint

TRIPLES = [(1.0, 1.0, 1.0), (0.8, 0.5, 0.2), (1.0, 0.5, 0.0), (0.6, 0.6, 0.6), (0.9, 0.0, 0.4),
           (0.5, 0.3, 0.9), (0.0, 0.0, 0.0)]
FAMILIES = [GS4SecondOrder.u0v0_derived, GS4SecondOrder.u0, GS4SecondOrder.v0]


@pytest.mark.parametrize("family", FAMILIES, ids=["u0v0-derived", "u0", "v0"])
@pytest.mark.parametrize("triple", TRIPLES)
def test_eigenvalues_at_infinity(family, triple):
    """Characteristic polynomial at Omega = 1e8 has the roots -rho_max, -rho_min, -rho_s."""
    s = family(*triple)
    A = s.amplification(1e8)
    char = np.poly(A)  # lambda^3 + c1 lambda^2 + c2 lambda + c3
    want = np.poly([-x for x in triple])
    assert np.max(np.abs(char - want)) < 1e-7, (char, want)
    if len(set(triple)) == 3 and min(abs(a - b) for a in triple for b in triple if a != b) > 0.2:
        ev = np.sort(np.linalg.eigvals(A).real)
        assert np.allclose(ev, sorted(-x for x in triple), atol=1e-6), ev


@pytest.mark.parametrize("family", FAMILIES, ids=["u0v0-derived", "u0", "v0"])
@pytest.mark.parametrize("triple", TRIPLES)
def test_unconditionally_stable(family, triple):
    """Spectral radius <= 1 over Omega in [1e-3, 1e6], damping ratio 0, 0.1, 2."""
    s = family(*triple)
    worst = max(s.spectral_radius(O, xi) for O in np.logspace(-3, 6, 200) for xi in (0, .1, 2))
    assert worst <= 1.0 + 1e-6, worst


def _spring_errors(scheme, xi, steps=(40, 80, 160, 320)):
    """u'' + 2 xi w u' + w^2 u = f, w = 2, u = sin t + cos(2.5 t)/2 on [0, 2]: max errors."""
    w = 2.0

    def ex(t):
        return np.sin(t) + 0.5 * np.cos(2.5 * t)

    def exd(t):
        return np.cos(t) - 1.25 * np.sin(2.5 * t)

    def load(t):
        acc = -np.sin(t) - 3.125 * np.cos(2.5 * t)
        return np.array([acc + 2 * xi * w * exd(t) + w * w * ex(t)])

    system = SecondOrderSystem(sp.identity(1, format="csr"), sp.csr_matrix([[w * w]]), load,
                               C=sp.csr_matrix([[2 * xi * w]]))
    dts, errs = [], []
    for n in steps:
        tr = integrate_second(system, scheme, 2.0 / n, n, np.array([ex(0.0)]),
                              np.array([exd(0.0)]))
        dts.append(2.0 / n)
        errs.append(max(np.max(np.abs(tr.u[:, 0] - ex(tr.times))),
                        0.5 * np.max(np.abs(tr.v[:, 0] - exd(tr.times)))))
    return np.array(dts), np.array(errs)


@pytest.mark.parametrize("family", FAMILIES, ids=["u0v0-derived", "u0", "v0"])
@pytest.mark.parametrize("triple", [(1, 1, 1), (0.8, 0.5, 0.2), (0.5, 0.5, 0.5), (1, 0.3, 0.6)])
@pytest.mark.parametrize("xi", [0.0, 0.3])
def test_order_two_forced_spring(family, triple, xi):
    dts, errs = _spring_errors(family(*triple), xi)
    p = float(np.polyfit(np.log(dts), np.log(errs), 1)[0])
    assert abs(p - 2.0) < 0.05, f"observed order {p:.4f}, errors {errs}"


@pytest.mark.parametrize("triple", [(0.8, 0.5, 0.2), (1.0, 0.3, 0.6), (0.4, 0.4, 0.4)])
@pytest.mark.parametrize("xi", [0.0, 0.3])
def test_families_share_characteristic_polynomial(triple, xi):
    """Same (rho_max, rho_min, rho_s): identical spectra, U0-V0 vs U0-V1 differ in overshoot."""
    a, b = GS4SecondOrder.u0v0_derived(*triple), GS4SecondOrder.u0(*triple)
    diff = max(np.max(np.abs(np.poly(a.amplification(O, xi)) - np.poly(b.amplification(O, xi))))
               for O in np.logspace(-2, 4, 25))
    assert diff < 1e-12, diff
    assert abs(a.L3W3 - b.L3W3) > 1e-3 or abs(a.W1 - b.W1) > 1e-3  # yet different schemes


@pytest.mark.parametrize("triple", [(0.8, 0.5, 0.2), (0.5, 0.5, 0.5), (0.0, 0.0, 0.0)])
def test_overshoot_u0v0_versus_u0v1(triple):
    """u_1 bounded for both (U0); v_1/(omega u_0) bounded for U0-V0, grows like Omega for U0-V1."""
    a, b = GS4SecondOrder.u0v0_derived(*triple), GS4SecondOrder.u0(*triple)
    for O in (1e3, 1e5):
        assert a.overshoot(O)[0] < 1.0 and b.overshoot(O)[0] < 1.0
        assert a.overshoot(O)[1] < 1.0 / O * 10
    growth = b.overshoot(1e5)[1] / b.overshoot(1e3)[1]
    assert 90.0 < growth < 110.0, growth


def test_bad_radii_raise():
    with pytest.raises(IntegratorError, match="rho_min <= rho_max"):
        GS4SecondOrder.u0v0_derived(0.3, 0.5, 0.1)
    with pytest.raises(IntegratorError, match=r"\[0, 1\]"):
        GS4SecondOrder.u0(1.2, 0.5, 0.1)
    with pytest.raises(IntegratorError, match="rho_s <= rho_inf"):
        adapted_first_order(0.2, 0.5)


# ---------------------------------------------------------------- adapting formula

M3 = sp.diags([1.0, 2.0, 0.5]).tocsr()
K3 = sp.csr_matrix(np.array([[1.0, -0.5, 0.0], [-0.5, 300.0, -10.0], [0.0, -10.0, 5000.0]]))


def _f3(t):
    return np.array([np.sin(2 * t), 1.0, t * np.exp(-t)])


@pytest.mark.parametrize("rho_inf,rho_s", [(1, 1), (1, 0), (0.5, 0.5), (0.5, 0.2), (0, 0),
                                           (0.8, 0.3)])
def test_adapting_formula_reproduces_gs4_first(rho_inf, rho_s):
    """C := K, K := 0, a := u', v := u, (1, rho_inf, rho_s): v_n equals GS4-1 u_n to 1e-12."""
    dt, n, u0 = 0.02, 100, np.array([1.0, -0.3, 0.2])
    first = integrate(LinearSystem(M3, K3, _f3, constraint=Constraint.none()),
                      GS4FirstOrder.from_spectral_radii(rho_inf, rho_s), dt, n, u0).states
    second = integrate_second(SecondOrderSystem.from_first_order(M3, K3, _f3),
                              adapted_first_order(rho_inf, rho_s), dt, n,
                              u0=np.zeros(3), v0=u0)
    err = np.max(np.abs(second.v - first)) / np.max(np.abs(first))
    assert err < 1e-12, err


# ---------------------------------------------------------------- explicit variant


def _chain(n, k=50.0, m=2.0):
    K = sp.diags([2 * k * np.ones(n), -k * np.ones(n - 1), -k * np.ones(n - 1)], [0, 1, -1])
    return sp.identity(n, format="csr") * m, K.tocsr()


@pytest.mark.parametrize("n", [1, 2, 6, 40])
def test_largest_frequency_of_spring_chain(n):
    M, K = _chain(n)
    exact = math.sqrt(50.0 / 2.0 * (2 - 2 * math.cos(n * math.pi / (n + 1))))
    assert abs(largest_frequency(M, K) - exact) < 1e-9 * exact


def test_central_difference_critical_step_is_two_over_omega():
    cd = get_preset("newmark").scheme.explicit(0.0, 0.0, 0.0)
    assert cd.is_explicit
    assert abs(critical_omega(cd) - 2.0) < 1e-9
    M, K = _chain(6)
    assert abs(critical_time_step(cd, M, K) * largest_frequency(M, K) - 2.0) < 1e-9
    assert math.isinf(critical_time_step(get_preset("newmark").scheme, M, K))


EXPLICIT = [
    get_preset("newmark").scheme.explicit(0.0, 0.0, 0.0),
    GS4SecondOrder.u0v0_derived(0.5, 0.5, 0.5).explicit(0.0, 0.0, 1.0),
    GS4SecondOrder.u0v0_derived(0.8, 0.5, 0.2).explicit(0.0, 0.0, 1.0),
]


@pytest.mark.parametrize("scheme", EXPLICIT, ids=["central-difference", "u0v0-a", "u0v0-b"])
@pytest.mark.parametrize("xi", [0.0, 0.3])
def test_explicit_variant_keeps_order_two(scheme, xi):
    """eta1 = eta2 = 0: effective matrix L6W1 M only, still second order (Omega <= 0.1 here)."""
    assert scheme.is_explicit and critical_omega(scheme) > 1.0
    dts, errs = _spring_errors(scheme, xi)
    p = float(np.polyfit(np.log(dts), np.log(errs), 1)[0])
    assert abs(p - 2.0) < 0.05, f"observed order {p:.4f}, errors {errs}"


@pytest.mark.parametrize("scheme", [
    get_preset("newmark").scheme.explicit(0.0, 0.0, 0.0),
    GS4SecondOrder.u0v0_derived(0.5, 0.5, 0.5).explicit(0.0, 0.0, 1.0),
    get_preset("chung-hulbert(0.5)").scheme.explicit(0.0, 0.0, 1.0),
], ids=["central-difference", "u0v0(0.5)-eta3=1", "ch(0.5)-eta3=1"])
def test_explicit_stable_below_unstable_above_critical_step(scheme):
    """Free vibration of a 6-mass chain: 3000 steps at 0.98 dt_crit, 400 at 1.02 dt_crit."""
    M, K = _chain(6)
    dt_c = critical_time_step(scheme, M, K)
    assert 0.0 < dt_c < math.inf
    system = SecondOrderSystem(M, K, lambda t: np.zeros(6))
    u0 = np.linspace(-1.0, 1.0, 6)
    amp = {}
    for f, n in ((0.98, 3000), (1.02, 400)):
        tr = integrate_second(system, scheme, f * dt_c, n, u0, output_steps=[n], force=f > 1.0)
        amp[f] = np.max(np.abs(tr.u[-1]))
    assert amp[0.98] < 2.0 * np.max(np.abs(u0)), amp
    assert amp[1.02] > 1e3, amp


# ---------------------------------------------------------------- the caveat of docs/gs4.md


@pytest.mark.parametrize("triple", [(1.0, 0.5, 0.2), (1.0, 0.0, 0.0), (1.0, 1.0, 1.0)])
def test_caveat_minus_one_with_rho_max_one(triple):
    """Every U0-V0 set with rho_max = 1 (the adapting formula's sets too) keeps -1 at oo."""
    ev = GS4SecondOrder.u0v0_derived(*triple).eigenvalues(1e8)
    assert np.min(np.abs(ev + 1.0)) < 1e-6, ev


@pytest.mark.parametrize("triple,radius", [((0.8, 0.5, 0.2), 0.8), ((0.5, 0.5, 0.5), 0.5),
                                           ((0.9, 0.0, 0.4), 0.9), ((0.0, 0.0, 0.0), 0.0)])
def test_caveat_does_not_hold_for_u0v0_with_rho_max_below_one(triple, radius):
    """The U0-V0 family with rho_max < 1 has no eigenvalue near -1 at Omega = 1e8."""
    s = GS4SecondOrder.u0v0_derived(*triple)
    ev = s.eigenvalues(1e8)
    assert np.min(np.abs(ev + 1.0)) > 0.09, ev
    assert abs(s.spectral_radius(1e8) - radius) < 1e-4  # triple roots: ~1e-5 scatter
    # and it is still V0: v_1 / (omega u_0) -> 0
    assert s.overshoot(1e6)[1] < 1e-4


@pytest.mark.parametrize("rho", [0.0, 0.3, 0.7])
def test_caveat_holds_inside_generalized_alpha_structure(rho):
    """With L2W2 = W1/2, L3W3 = W1 lam3 (U0), V0 needs lam5 = 2 lam3: only rho_max = 1 does it."""
    for M in (rho, 1.0):
        s = GS4SecondOrder.u0(M, rho, rho)
        v_over = s.overshoot(1e6)[1]
        if M == 1.0:
            assert abs(s.lam5 - 2 * s.lam3) < 1e-15 and v_over < 1e-4, v_over
            assert np.min(np.abs(s.eigenvalues(1e8) + 1.0)) < 1e-6
        else:
            assert abs(s.lam5 - 2 * s.lam3) > 0.01 and v_over > 1e3, v_over
