"""Thesis errata of the GS4 chapter (E11-E14) with their measured effect.

E11 eq. (25) prints L6W1 = (3 + rho_inf + rho_s - rho_inf rho_s) / (2 (1 + rho_inf)),
without the (1 + rho_s) of the denominator: measured order on u' + 2 u = f through
`cfcore.march.integrate`. E12 Table 2's CA formula. E13 eq. (36) prints lam5 dda dt^2:
measured order on the forced spring of `verification.diagnostics.stability` with lam5 -> lam5 dt.
E14 table numbering and the unit slips of Tables 25-28 (described; see the scenes' notes).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from cfcore.gs4 import GS4FirstOrder
from cfcore.gs4_second import GS4SecondOrder, ca_spurious_root
from cfcore.presets import get_preset
from verification.diagnostics.stability import (
    STEPS,
    first_order_errors,
    second_order_errors,
    slope,
)


def printed_eq25(rho_inf: float, rho_s: float) -> GS4FirstOrder:
    """GS4-1 with eq. (25)'s L6W1 as printed (erratum E11)."""
    s = GS4FirstOrder.from_spectral_radii(rho_inf, rho_s)
    L6 = (3.0 + rho_inf + rho_s - rho_inf * rho_s) / (2.0 * (1.0 + rho_inf))
    return replace(s, L6W1=L6, name=f"eq. (25) as printed ({rho_inf:g},{rho_s:g})")


def e11_eq25() -> dict:
    pairs = ((1.0, 1.0), (0.5, 0.2), (0.8, 0.5))
    ours = {p: slope(*first_order_errors(GS4FirstOrder.from_spectral_radii(*p))) for p in pairs}
    printed = {p: slope(*first_order_errors(printed_eq25(*p))) for p in pairs}
    txt = "; ".join(f"({a:g}, {b:g}): {ours[(a, b)]:.3f} vs {printed[(a, b)]:.3f}"
                    for a, b in pairs)
    return {"id": "E11", "what": "eq. (25) prints L6W1 without the (1 + rho_s) factor",
            "ours": "(3 + r + s - r s) / (2 (1 + r)(1 + s))", "thesis": "(3 + r + s - r s) / "
            "(2 (1 + r))", "effect": f"observed order on u' + 2u = f, ours vs as printed: {txt}"
            " (at (1, 1) the printed set is not Crank-Nicolson)",
            "orders": {"pairs": [list(p) for p in pairs], "ours": [ours[p] for p in pairs],
                       "printed": [printed[p] for p in pairs]}}


def e12_ca_formula() -> dict:
    r = 0.8
    printed, fixed = ca_spurious_root(r, r, printed=True), ca_spurious_root(r, r)
    hht = get_preset(f"hht-alpha({r})").scheme
    bad = GS4SecondOrder.u0(r, r, printed)
    gap = max(abs(getattr(bad, k) - getattr(hht, k)) for k in ("L3W3", "L5W2", "L6W1", "W1"))
    return {"id": "E12", "what": "Table 2 CA formula rho_s = (1 - m M) / (m + M + m M)",
            "ours": "denominator m + M + 2 m M (L6W1 = 1, recovers HHT)",
            "thesis": "denominator m + M + m M",
            "effect": f"r = 0.8: rho_s = {printed:.4f} as printed, {fixed:.4f} corrected "
                      f"(HHT: (1-r)/(2r) = {(1 - r) / (2 * r):.4f}); the printed set is not HHT "
                      f"(max coefficient gap {gap:.3f}); at r = 0.5 it gives "
                      f"{ca_spurious_root(0.5, 0.5, printed=True):.2f} > rho_min, against (39)",
            "rho_s": {"printed": printed, "corrected": fixed}, "gap_to_hht": gap}


def _printed_eq36_errors(scheme: GS4SecondOrder, T: float = 2.0):
    dts, errs = [], []
    for n in STEPS:
        dt = T / n
        d, e = second_order_errors(replace(scheme, lam5=scheme.lam5 * dt), steps=(n,), T=T)
        dts.append(d[0])
        errs.append(e[0])
    return np.array(dts), np.array(errs)


def e13_eq36() -> dict:
    s = get_preset("newmark").scheme
    ours = slope(*second_order_errors(s))
    dts, errs = _printed_eq36_errors(s)
    printed = slope(dts, errs)
    return {"id": "E13", "what": "eq. (36) prints lam5 dda dt^2 (should be dt)",
            "ours": "v_{n+1} = v_n + lam4 dt a_n + lam5 dt dda", "thesis": "... lam5 dt^2 dda",
            "effect": f"newmark on the forced spring u'' + 4u = f: observed order {ours:.3f}; "
                      f"as printed {printed:.3f}, max error {errs[-1]:.2e} at "
                      f"dt = {dts[-1]:.4g} (dimensionally inconsistent)",
            "orders": {"ours": ours, "printed": printed}}


DESCRIBED = [
    {"id": "E14", "what": "body table numbers differ from the list of tables; unit slips of "
     "Tables 25-28",
     "ours": "scenes cite the body numbers (e.g. Table 27 edge approach)",
     "thesis": "list: Table 23 moving source validation ... two 'Table 25'; body: 24-28",
     "effect": "body Table 24 (Resendiz plate) is list Table 23; Table 25 Q_max 50 W/m^3 beside "
               "mm units (1e9 apart from 50 W/mm^3); Table 27 has no units (k = 100 vs code "
               "k = 1); choices in each scene's notes"},
]


def gs4_errata() -> list[dict]:
    return [e11_eq25(), e12_ca_formula(), e13_eq36()] + DESCRIBED
