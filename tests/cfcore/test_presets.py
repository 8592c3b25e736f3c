"""Named presets: lookup, errors, and step-for-step agreement with hand-coded schemes.

Hand-coded schemes are written here independently of cfcore (in u_{n+1} form, dense 2x2
algebra) and load with GS4's (1 - W1) F_n + W1 F_{n+1}, W1 = 1 - alpha_f.
"""

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.gs4 import GS4FirstOrder, IntegratorError
from cfcore.gs4_second import GS4SecondOrder
from cfcore.march import LinearSystem, integrate
from cfcore.march_second import SecondOrderSystem, integrate_second
from cfcore.presets import first_order_scheme, get_preset, list_presets
from cfcore.scene import IntegratorChoice
from cfcore.system import Constraint

# ---------------------------------------------------------------- lookup and errors


@pytest.mark.parametrize("name,order,rho", [
    ("crank-nicolson", 1, 1.0), ("gear", 1, 0.0), ("bdf2", 1, 0.0), ("BDF2", 1, 0.0),
    ("generalized-alpha(0.3)", 1, 0.3), ("midpoint", 2, 1.0), ("newmark", 2, 1.0),
    ("chung-hulbert(0.6)", 2, 0.6), ("hht-alpha(0.7)", 2, 0.7), ("wbz(0.2)", 2, 0.2),
    ("u0v0-optimal(0.4)", 2, 1.0), ("u0v0-derived(0.4)", 2, 0.4), ("v0-ca(0.5)", 2, 1.0),
    ("u0v1-ca(0.7)", 2, 0.7), ("velocity-based", 2, 1.0),
])
def test_get_preset_order_and_radius(name, order, rho):
    p = get_preset(name)
    assert p.system_order == order
    assert p.rho_inf == rho
    cls = GS4FirstOrder if order == 1 else GS4SecondOrder
    assert isinstance(p.scheme, cls)
    # the preset's spectral radius at Omega -> oo is its rho_inf (double/triple roots: 1e-4)
    assert abs(p.scheme.spectral_radius(1e8) - rho) < 1e-4
    if order == 1:
        assert (p.rho_s, p.scheme.rho_inf, p.scheme.rho_s) == (rho, rho, rho)
    else:
        assert p.rho_s is None


def test_gear_alias_is_the_same_scheme():
    assert get_preset("bdf2").scheme == get_preset("gear").scheme


def test_list_presets_names_every_preset():
    names = [p.name for p in list_presets()]
    assert len(names) == 18
    for info in list_presets():
        p = get_preset(info.example)
        assert p.system_order == info.system_order
        assert p.name.split("(")[0] == info.name.split("(")[0].split(" ")[0]
    assert {p.system_order for p in list_presets()} == {1, 2}


@pytest.mark.parametrize("name,needle", [
    ("euler", "unknown"), ("hht-alpha(0.3)", "[0.5, 1]"), ("generalized-alpha(1.5)", "[0, 1]"),
    ("chung-hulbert(-0.1)", "[0, 1]"), ("wbz(abc)", "r = 'abc'"), ("generalized-alpha", "needs r"),
    ("gear(0.5)", "no parameter"), ("u0v0-optimal(nan)", "[0, 1]"), ("", "unknown"),
])
def test_bad_names_raise_one_line_with_valid_names(name, needle):
    with pytest.raises(IntegratorError) as err:
        get_preset(name)
    msg = str(err.value)
    assert needle in msg and "\n" not in msg
    assert "crank-nicolson" in msg and "u0v0-optimal(r)" in msg


@pytest.mark.parametrize("choice,needle", [
    (IntegratorChoice("newmark"), "second-order"),
    (IntegratorChoice("chung-hulbert(0.5)"), "second-order"),
    (IntegratorChoice("nope"), "unknown"),
    (IntegratorChoice(rho_inf=0.2, rho_s=0.5), "rho_s <= rho_inf"),
    (IntegratorChoice(rho_inf=1.2), "[0, 1]"),
    (IntegratorChoice(rho_inf=-0.1, rho_s=0.0), "[0, 1]"),
    (IntegratorChoice(rho_inf=0.5, rho_s=1.5), "[0, 1]"),
    (IntegratorChoice(rho_s=0.5), "without rho_inf"),
])
def test_first_order_scheme_errors(choice, needle):
    with pytest.raises(IntegratorError) as err:
        first_order_scheme(choice)
    msg = str(err.value)
    assert needle in msg and "\n" not in msg and "gear" in msg


def test_first_order_scheme_by_hand_and_by_name():
    s = first_order_scheme(IntegratorChoice(rho_inf=0.6, rho_s=0.2))
    assert (s.rho_inf, s.rho_s) == (0.6, 0.2)
    assert abs(s.W1 - 1 / 1.6) < 1e-15 and abs(s.lam5 - 1 / 1.2) < 1e-15
    s = first_order_scheme(IntegratorChoice(rho_inf=0.4))
    assert (s.rho_inf, s.rho_s) == (0.4, 0.4)
    assert first_order_scheme(IntegratorChoice()) == get_preset("gear").scheme
    s = first_order_scheme(IntegratorChoice("generalized-alpha(0.25)"))
    assert (s.rho_inf, s.rho_s) == (0.25, 0.25)


# ---------------------------------------------------------------- first order, hand-coded

M2 = np.array([[2.0, 0.3], [0.3, 1.0]])
K2 = np.array([[4.0, -1.0], [-1.0, 30.0]])


def _f1(t):
    return np.array([np.sin(3 * t) + 1.0, np.cos(t) * t])


def _gs4_first(name, dt, steps, u0):
    system = LinearSystem(sp.csr_matrix(M2), sp.csr_matrix(K2), _f1, constraint=Constraint.none())
    return integrate(system, get_preset(name).scheme, dt, steps, u0).states


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_crank_nicolson_matches_trapezoidal_rule():
    dt, n, u0 = 0.05, 60, np.array([1.0, -0.5])
    ref = [u0]
    A = M2 / dt + 0.5 * K2
    B = M2 / dt - 0.5 * K2
    for k in range(n):
        ref.append(np.linalg.solve(A, B @ ref[-1] + 0.5 * (_f1(k * dt) + _f1((k + 1) * dt))))
    got = _gs4_first("crank-nicolson", dt, n, u0)
    assert _rel(got, np.array(ref)) < 1e-12, _rel(got, np.array(ref))


def test_gear_equals_bdf2_from_step_two():
    dt, n, u0 = 0.05, 60, np.array([1.0, -0.5])
    got = _gs4_first("gear", dt, n, u0)
    ref = [got[0], got[1]]  # BDF2 run from the GS4 state after its first step
    A = 1.5 * M2 / dt + K2
    for k in range(1, n):
        rhs = _f1((k + 1) * dt) + M2 @ (2.0 * ref[k] - 0.5 * ref[k - 1]) / dt
        ref.append(np.linalg.solve(A, rhs))
    assert _rel(got[2:], np.array(ref[2:])) < 1e-12, _rel(got[2:], np.array(ref[2:]))


@pytest.mark.parametrize("r", [0.0, 0.3, 0.5, 0.8, 1.0])
def test_generalized_alpha_matches_jansen_whiting_hulbert(r):
    """M v_{n+am} + K u_{n+af} = (1-af) F_n + af F_{n+1}, u_{n+1} = u_n + dt v_{n+g}.

    alpha_m = (3 - r)/(2(1 + r)), alpha_f = gamma = 1/(1 + r) (JWH 2000, new-level weights).
    """
    am, af = (3.0 - r) / (2.0 * (1.0 + r)), 1.0 / (1.0 + r)
    g = 0.5 + am - af
    dt, n, u0 = 0.04, 50, np.array([0.2, 1.0])
    u = u0.copy()
    v = np.linalg.solve(M2, _f1(0.0) - K2 @ u)
    ref = [u]
    # unknown u_{n+1}: v_{n+1} = (u_{n+1} - u_n - dt (1-g) v_n) / (g dt)
    A = am / (g * dt) * M2 + af * K2
    for k in range(n):
        F = (1 - af) * _f1(k * dt) + af * _f1((k + 1) * dt)
        rhs = F - M2 @ ((1 - am) * v - am * (u + dt * (1 - g) * v) / (g * dt))
        rhs -= K2 @ ((1 - af) * u)
        u_new = np.linalg.solve(A, rhs)
        v = (u_new - u - dt * (1 - g) * v) / (g * dt)
        u = u_new
        ref.append(u)
    got = _gs4_first(f"generalized-alpha({r})", dt, n, u0)
    assert _rel(got, np.array(ref)) < 1e-12, _rel(got, np.array(ref))


# ---------------------------------------------------------------- second order, hand-coded

C2 = np.array([[0.2, 0.0], [0.0, 0.5]])
KS = np.array([[40.0, -10.0], [-10.0, 100.0]])


def _f2(t):
    return np.array([np.cos(2 * t), 1.0 - np.exp(-t)])


def _hand_generalized_alpha(am, af, beta, gamma, dt, n, u0, v0):
    """CH 1993 displacement form, old-level weights am, af, solved for u_{n+1}."""
    a = np.linalg.solve(M2, _f2(0.0) - C2 @ v0 - KS @ u0)
    u, v, out = u0.copy(), v0.copy(), [u0.copy()]
    A = (1 - am) / (beta * dt**2) * M2 + (1 - af) * gamma / (beta * dt) * C2 + (1 - af) * KS
    for k in range(n):
        F = af * _f2(k * dt) + (1 - af) * _f2((k + 1) * dt)
        # a_{n+1} = (u_{n+1} - u_n - dt v_n - dt^2 (1/2 - beta) a_n) / (beta dt^2) = c1 u_{n+1} + p
        p = -(u + dt * v + dt**2 * (0.5 - beta) * a) / (beta * dt**2)
        q = v + dt * (1 - gamma) * a + gamma * dt * p  # v_{n+1} = gamma/(beta dt) u_{n+1} + q
        rhs = (F - M2 @ ((1 - am) * p + am * a) - C2 @ ((1 - af) * q + af * v)
               - KS @ (af * u))
        u_new = np.linalg.solve(A, rhs)
        a_new = u_new / (beta * dt**2) + p
        v = v + dt * ((1 - gamma) * a + gamma * a_new)
        u, a = u_new, a_new
        out.append(u.copy())
    return np.array(out)


def _hand_params(name):
    """(am, af, beta, gamma) from the published formulas, old-level weights."""
    base, _, r = name.partition("(")
    r = float(r.rstrip(")")) if r else None
    if base == "newmark":
        return 0.0, 0.0, 0.25, 0.5
    if base == "midpoint":
        return 0.5, 0.5, 0.25, 0.5
    if base == "chung-hulbert":
        am, af = (2 * r - 1) / (r + 1), r / (r + 1)
        return am, af, 0.25 * (1 - am + af) ** 2, 0.5 - am + af
    if base == "hht-alpha":  # HHT alpha = -af in [-1/3, 0]
        alpha = -(1 - r) / (1 + r)
        return 0.0, -alpha, (1 - alpha) ** 2 / 4, 0.5 - alpha
    if base == "wbz":  # Bossak alpha_B = am in [-1, 0]
        ab = (r - 1) / (r + 1)
        return ab, 0.0, (1 - ab) ** 2 / 4, 0.5 - ab
    raise AssertionError(name)


@pytest.mark.parametrize("name", [
    "newmark", "midpoint", "chung-hulbert(0)", "chung-hulbert(0.5)", "chung-hulbert(0.9)",
    "hht-alpha(0.5)", "hht-alpha(0.8)", "wbz(0)", "wbz(0.7)",
])
def test_second_order_presets_match_hand_coded(name):
    dt, n = 0.03, 80
    u0, v0 = np.array([0.1, -0.2]), np.array([0.5, 0.0])
    ref = _hand_generalized_alpha(*_hand_params(name), dt, n, u0, v0)
    system = SecondOrderSystem(sp.csr_matrix(M2), sp.csr_matrix(KS), _f2, C=sp.csr_matrix(C2))
    got = integrate_second(system, get_preset(name).scheme, dt, n, u0, v0).u
    assert _rel(got, ref) < 1e-12, _rel(got, ref)
