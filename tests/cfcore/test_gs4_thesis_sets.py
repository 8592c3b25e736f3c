"""GS4-2 as the thesis prints it: eqs. (38), (40), Tables 2-3 by name, damped overshoot.

The expected coefficients are transcribed here from the thesis (eqs. (38) and (40)), written
out symbol by symbol and independently of cfcore.gs4_second.
"""

import itertools

import numpy as np
import pytest

from cfcore.gs4_second import GS4SecondOrder, ca_spurious_root
from cfcore.presets import get_preset

KEYS = ("W1", "L1W1", "L2W2", "L3W3", "L4W1", "L5W2", "L6W1",
        "lam1", "lam2", "lam3", "lam4", "lam5")


def eq38(M, m, s):
    """Thesis eq. (38), the U0 family, (rho_max, rho_min, rho_s) = (M, m, s)."""
    p = 3 + m + M - m * M
    return {"W1": 1 / (1 + s), "L1W1": 1 / (1 + s), "L2W2": 1 / (2 * (1 + s)),
            "L3W3": 1 / ((1 + m) * (1 + M) * (1 + s)), "L4W1": 1 / (1 + s),
            "L5W2": p / (2 * (1 + m) * (1 + M) * (1 + s)),
            "L6W1": (2 + m + M + s - m * M * s) / ((1 + m) * (1 + M) * (1 + s)),
            "lam1": 1.0, "lam2": 0.5, "lam3": 1 / ((1 + m) * (1 + M)), "lam4": 1.0,
            "lam5": p / (2 * (1 + m) * (1 + M))}


def eq40(M, m, s):
    """Thesis eq. (40), the V0 family, as printed."""
    w = (3 + m + M - m * M) / (2 * (1 + m) * (1 + M))
    return {"W1": w, "L1W1": w, "L2W2": 1 / ((1 + m) * (1 + M)),
            "L3W3": 1 / ((1 + m) * (1 + M) * (1 + s)), "L4W1": w,
            "L5W2": 2 / ((1 + m) * (1 + M) * (1 + s)),
            "L6W1": (2 + m + M + s - m * M * s) / ((1 + m) * (1 + M) * (1 + s)),
            "lam1": 1.0, "lam2": 0.5, "lam3": 1 / (2 * (1 + s)), "lam4": 1.0, "lam5": 1 / (1 + s)}


def coeffs(scheme):
    return {k: getattr(scheme, k) for k in KEYS}


def max_diff(a, b):
    return max(abs(a[k] - b[k]) for k in KEYS)


GRID = [t for t in itertools.product(np.linspace(0, 1, 6), repeat=3) if t[2] <= t[1] <= t[0]]


def test_families_match_eqs_38_and_40_on_a_grid():
    """(rho_max, rho_min, rho_s) on a 6^3 grid with (39)/(41): every coefficient to 1e-15."""
    worst_u = max(max_diff(coeffs(GS4SecondOrder.u0(*t)), eq38(*t)) for t in GRID)
    worst_v = max(max_diff(coeffs(GS4SecondOrder.v0(*t)), eq40(*t)) for t in GRID)
    assert len(GRID) == 56
    assert worst_u <= 1e-15 and worst_v <= 1e-15, (worst_u, worst_v)


def test_derived_set_differs_from_eq_40_only_in_L5W2_and_only_below_rho_max_one():
    for t in GRID:
        d, ref = coeffs(GS4SecondOrder.u0v0_derived(*t)), eq40(*t)
        assert max(abs(d[k] - ref[k]) for k in KEYS if k != "L5W2") <= 1e-15
        gap = abs(d["L5W2"] - ref["L5W2"])
        if (1 - t[0]) * (1 - t[1]) == 0.0:
            assert gap <= 1e-15, (t, gap)
        else:
            assert gap > 1e-3, (t, gap)


# preset -> (thesis row, family transcription, (rho_max, rho_min, rho_s)); r = 0.6
R = 0.6
TABLE_ROWS = [
    ("midpoint", "Table 2 mid-point rule", eq38, (1, 1, 1)),
    ("newmark", "Table 2 Newmark method", eq38, (1, 1, 0)),
    ("velocity-based", "Table 3 velocity based scheme", eq40, (1, 1, 0)),
    (f"u0v0-optimal({R})", "Table 2 U0-V0 optimal", eq38, (1, R, R)),
    (f"u0v0-optimal({R})", "Table 3 U0-V0 optimal", eq40, (1, R, R)),
    (f"u0v0-da({R})", "Table 2 U0-V0 DA", eq38, (1, R, 0)),
    (f"v0-da({R})", "Table 3 U0-V0 DA", eq40, (1, R, 0)),
    (f"u0v0-ca({R})", "Table 2 U0-V0 CA (corrected)", eq38, (1, R, (1 - R) / (1 + 3 * R))),
    (f"v0-ca({R})", "Table 3 U0-V0 CA (corrected)", eq40, (1, R, (1 - R) / (1 + 3 * R))),
    (f"u0v1-optimal({R})", "Table 2 U0-V1 optimal", eq38, (R, R, R)),
    (f"chung-hulbert({R})", "Table 2 U0-V1 optimal", eq38, (R, R, R)),
    (f"u0v1-da({R})", "Table 2 U0-V1 DA", eq38, (R, R, 0)),
    (f"wbz({R})", "Table 2 U0-V1 DA", eq38, (R, R, 0)),
    (f"u0v1-ca({R})", "Table 2 U0-V1 CA (HHT)", eq38, (R, R, (1 - R) / (2 * R))),
    (f"hht-alpha({R})", "Table 2 U0-V1 CA (HHT)", eq38, (R, R, (1 - R) / (2 * R))),
]


@pytest.mark.parametrize("name,row,family,triple", TABLE_ROWS,
                         ids=[f"{r[0]}-{r[1]}" for r in TABLE_ROWS])
def test_named_set_is_the_thesis_table_row(name, row, family, triple):
    got = coeffs(get_preset(name).scheme)
    diff = max_diff(got, family(*triple))
    assert diff < 1e-15, f"{name} vs {row} {triple}: max coefficient difference {diff:.2e}"


@pytest.mark.parametrize("r", [0.5, 0.6, 0.8, 0.95, 1.0])
def test_hht_through_the_corrected_ca_formula_is_textbook_hht(r):
    """alpha_m = 0, alpha_f = (1-r)/(1+r), gamma = 1/2 + af, beta = (1 + af)^2 / 4."""
    af = (1 - r) / (1 + r)
    textbook = GS4SecondOrder.generalized_alpha(0.0, af, 0.25 * (1 + af) ** 2, 0.5 + af)
    diff = max_diff(coeffs(get_preset(f"hht-alpha({r})").scheme), coeffs(textbook))
    assert diff < 2e-16 * 4, diff
    assert abs(ca_spurious_root(r, r) - (1 - r) / (2 * r)) < 1e-15


def test_printed_ca_formula_misses_hht():
    """Erratum E12: Table 2's denominator m + M + m M gives 0.1607 (HHT: 0.125) at r = 0.8."""
    printed = ca_spurious_root(0.8, 0.8, printed=True)
    assert abs(printed - 0.36 / 2.24) < 1e-15 and abs(printed - 0.125) > 0.035, printed
    assert ca_spurious_root(0.5, 0.5, printed=True) > 0.5  # violates rho_s <= rho_min (39)
    assert abs(ca_spurious_root(0.8, 0.8) - 0.125) < 1e-15
    # CA means L6W1 = 1 (alpha_m = 0): the corrected root gives it, the printed one does not
    assert abs(GS4SecondOrder.u0(0.8, 0.8, ca_spurious_root(0.8, 0.8)).L6W1 - 1.0) < 1e-15
    assert abs(GS4SecondOrder.u0(0.8, 0.8, printed).L6W1 - 1.0) > 0.01


@pytest.mark.parametrize("r", [0.0, 0.3, 0.6, 1.0])
def test_u0v0_optimal_has_radius_one_at_infinity(r):
    s = get_preset(f"u0v0-optimal({r})").scheme
    ev = s.eigenvalues(1e8)
    assert np.min(np.abs(ev + 1.0)) < 1e-6 and abs(s.spectral_radius(1e8) - 1.0) < 1e-6, ev


# ---------------------------------------------------------------- spectra and overshoot

BELOW_ONE = [(0.8, 0.5, 0.2), (0.5, 0.3, 0.0), (0.6, 0.6, 0.6)]
OMEGAS = (0.1, 1.0, 10.0, 1e3)


@pytest.mark.parametrize("triple", BELOW_ONE)
def test_characteristic_polynomials(triple):
    """Undamped: eqs. (38), (40) and the derived set share one polynomial. Damped (xi = 0.5):
    the derived set keeps eq. (38)'s, eq. (40) does not."""
    u, v, d = (f(*triple) for f in (GS4SecondOrder.u0, GS4SecondOrder.v0,
                                     GS4SecondOrder.u0v0_derived))

    def gap(a, b, xi):
        return max(np.max(np.abs(a.characteristic_polynomial(O, xi)
                                 - b.characteristic_polynomial(O, xi))) for O in OMEGAS)

    assert gap(u, v, 0.0) < 1e-13 and gap(u, d, 0.0) < 1e-13
    assert gap(u, d, 0.5) < 1e-13, gap(u, d, 0.5)
    assert gap(u, v, 0.5) > 1e-2, gap(u, v, 0.5)


@pytest.mark.parametrize("triple", BELOW_ONE)
def test_damped_overshoot(triple):
    """xi = 0.5: eq. (40) with rho_max < 1 overshoots in displacement to first order (u_1/u_0
    grows like Omega); the derived set stays zero order in u and v; undamped both are U0-V0."""
    v, d = GS4SecondOrder.v0(*triple), GS4SecondOrder.u0v0_derived(*triple)
    growth = v.overshoot(1e6, 0.5)[0] / v.overshoot(1e4, 0.5)[0]
    assert 90.0 < growth < 110.0 and v.overshoot(1e6, 0.5)[0] > 1e3, growth
    for xi in (0.0, 0.5):
        u1, v1 = d.overshoot(1e6, xi)
        assert u1 < 1.0 and v1 < 1e-4, (xi, u1, v1)
    assert v.overshoot(1e6, 0.0)[0] < 1.0 and v.overshoot(1e6, 0.0)[1] < 1e-4
    # eq. (38) (U0) with rho_max < 1: first-order velocity overshoot, and damped, displacement too
    u = GS4SecondOrder.u0(*triple)
    assert u.overshoot(1e6, 0.0)[0] < 1.0 and u.overshoot(1e6, 0.0)[1] > 1e3
    assert u.overshoot(1e6, 0.5)[0] / u.overshoot(1e4, 0.5)[0] > 90.0
