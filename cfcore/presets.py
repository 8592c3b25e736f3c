"""Named GS4 presets: the classical schemes and the thesis's parameter sets, as coefficient data.

First order (GS4-1, `cfcore.gs4`; thesis Table 1):
    crank-nicolson         rho_inf = rho_s = 1
    gear (alias bdf2)      rho_inf = rho_s = 0 (BDF2 from step 2, L-stable)
    generalized-alpha(r)   rho_inf = rho_s = r (Jansen, Whiting & Hulbert 2000)
Second order (GS4-2, `cfcore.gs4_second`), classical, in generalized-alpha form with the
old-level weights (alpha_m, alpha_f) of Chung & Hulbert 1993 and Newmark's (beta, gamma):
    midpoint               alpha_m = alpha_f = 1/2, beta = 1/4, gamma = 1/2
    newmark                average acceleration: alpha_m = alpha_f = 0, beta = 1/4, gamma = 1/2
    chung-hulbert(r)       alpha_m = (2r-1)/(r+1), alpha_f = r/(r+1),
                           gamma = 1/2 - alpha_m + alpha_f, beta = (1 - alpha_m + alpha_f)^2/4
    wbz(r)                 alpha_m = (r-1)/(r+1), alpha_f = 0, gamma = 1/2 - alpha_m,
                           beta = (1 - alpha_m)^2/4 (Wood, Bossak & Zienkiewicz 1980)
    hht-alpha(r)           U0 family at (r, r, (1-r)/(2r)): the corrected CA formula (E12);
                           equals alpha_m = 0, alpha_f = (1-r)/(1+r), r in [1/2, 1]
The thesis's sets by name, (rho_max, rho_min, rho_s) of Table 2 (U0 family, eq. (38)) and
Table 3 (V0 family, eq. (40)); CA: rho_s = `ca_spurious_root` (L6W1 = 1):
    u0v0-optimal(r)   (1, r, r)       both tables (the two families coincide there);
                                      spectral radius 1 at infinity
    u0v0-da(r)        U0 (1, r, 0)    v0-da(r)   V0 (1, r, 0)
    u0v0-ca(r)        U0 (1, r, CA)   v0-ca(r)   V0 (1, r, CA), r in [1/3, 1] (rho_s <= r)
    velocity-based    V0 (1, 1, 0)
    u0v1-optimal(r)   U0 (r, r, r)    = chung-hulbert(r)
    u0v1-da(r)        U0 (r, r, 0)    = wbz(r)
    u0v1-ca(r)        U0 (r, r, CA)   = hht-alpha(r), r in [1/2, 1]
    u0v0-derived(r)   eq. (40) with L5W2 = W1 lam5 at (r, r, r): zero-order u and v
                      overshoot with damping, radius r (`cfcore.gs4_second`)
Every scheme loads with (1 - W1) F_n + W1 F_{n+1} (W1 = 1 - alpha_f), not F(t_{n+1-alpha_f}).
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass

from cfcore.gs4 import GS4FirstOrder, IntegratorError, check_spectral_radii
from cfcore.gs4_second import GS4SecondOrder, ca_spurious_root


@dataclass(frozen=True)
class Preset:
    """A named scheme: `system_order` 1 (GS4FirstOrder) or 2 (GS4SecondOrder)."""

    name: str
    system_order: int
    scheme: GS4FirstOrder | GS4SecondOrder
    rho_inf: float
    rho_s: float | None
    description: str


@dataclass(frozen=True)
class PresetInfo:
    """One catalogue line for the CLI: name pattern, order, parameter range, description.

    `example` is a concrete name `get_preset` accepts (r = 0.8 for parametrised presets).
    """

    name: str
    system_order: int
    parameter: str
    description: str
    example: str


def _ga(am: float, af: float, beta: float, gamma: float, name: str) -> GS4SecondOrder:
    return GS4SecondOrder.generalized_alpha(am, af, beta, gamma, name=name)


def _chung_hulbert(r: float, name: str) -> GS4SecondOrder:
    am, af = (2.0 * r - 1.0) / (r + 1.0), r / (r + 1.0)
    return _ga(am, af, 0.25 * (1.0 - am + af) ** 2, 0.5 - am + af, name)


def _hht(r: float, name: str) -> GS4SecondOrder:
    return GS4SecondOrder.u0(r, r, ca_spurious_root(r, r), name=name)


def _ca(rho_max: float, rho_min: float) -> float:
    return ca_spurious_root(rho_max, rho_min)


def _wbz(r: float, name: str) -> GS4SecondOrder:
    am = (r - 1.0) / (r + 1.0)
    return _ga(am, 0.0, 0.25 * (1.0 - am) ** 2, 0.5 - am, name)


# base name -> (system order, range of r or None, builder(r, name), description)
_Builder = Callable[[float, str], GS4FirstOrder | GS4SecondOrder]
_TABLE: dict[str, tuple[int, tuple[float, float] | None, _Builder, str]] = {
    "crank-nicolson": (1, None, lambda r, n: GS4FirstOrder.from_spectral_radii(1, 1, n),
                       "trapezoidal rule, rho_inf = rho_s = 1"),
    "gear": (1, None, lambda r, n: GS4FirstOrder.from_spectral_radii(0, 0, n),
             "BDF2 from step 2, L-stable, rho_inf = rho_s = 0"),
    "generalized-alpha": (1, (0.0, 1.0),
                          lambda r, n: GS4FirstOrder.from_spectral_radii(r, r, n),
                          "Jansen-Whiting-Hulbert, rho_inf = rho_s = r"),
    "midpoint": (2, None, lambda r, n: _ga(0.5, 0.5, 0.25, 0.5, n),
                 "equilibrium at t_{n+1/2}, non-dissipative"),
    "newmark": (2, None, lambda r, n: _ga(0.0, 0.0, 0.25, 0.5, n),
                "average acceleration, beta = 1/4, gamma = 1/2"),
    "chung-hulbert": (2, (0.0, 1.0), _chung_hulbert, "generalized-alpha, rho_inf = r"),
    "hht-alpha": (2, (0.5, 1.0), _hht, "Hilber-Hughes-Taylor, rho_inf = r"),
    "wbz": (2, (0.0, 1.0), _wbz, "Wood-Bossak-Zienkiewicz, rho_inf = r"),
    "u0v0-optimal": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.u0(1.0, r, r, n),
                     "Tables 2-3 U0-V0 optimal, (rho_max, rho_min, rho_s) = (1, r, r)"),
    "u0v0-da": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.u0(1.0, r, 0.0, n),
                "Table 2 U0-V0 DA, U0 family (1, r, 0)"),
    "u0v0-ca": (2, (1 / 3, 1.0), lambda r, n: GS4SecondOrder.u0(1.0, r, _ca(1.0, r), n),
                "Table 2 U0-V0 CA, U0 family (1, r, CA)"),
    "v0-da": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.v0(1.0, r, 0.0, n),
              "Table 3 U0-V0 DA, V0 family (1, r, 0)"),
    "v0-ca": (2, (1 / 3, 1.0), lambda r, n: GS4SecondOrder.v0(1.0, r, _ca(1.0, r), n),
              "Table 3 U0-V0 CA, V0 family (1, r, CA)"),
    "velocity-based": (2, None, lambda r, n: GS4SecondOrder.v0(1.0, 1.0, 0.0, n),
                       "Table 3 velocity based scheme, V0 family (1, 1, 0)"),
    "u0v1-optimal": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.u0(r, r, r, n),
                     "Table 2 U0-V1 optimal, U0 family (r, r, r)"),
    "u0v1-da": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.u0(r, r, 0.0, n),
                "Table 2 U0-V1 DA, U0 family (r, r, 0)"),
    "u0v1-ca": (2, (0.5, 1.0), _hht, "Table 2 U0-V1 CA, U0 family (r, r, CA) = HHT"),
    "u0v0-derived": (2, (0.0, 1.0), lambda r, n: GS4SecondOrder.u0v0_derived(r, r, r, n),
                     "eq. (40) with L5W2 = W1 lam5 at (r, r, r): zero-order overshoot"),
}
_ALIASES = {"bdf2": "gear"}
_RHO_INF = {"crank-nicolson": 1.0, "gear": 0.0, "midpoint": 1.0, "newmark": 1.0,
            "velocity-based": 1.0}
# radius at infinity of a parametrised second-order preset: rho_max (1 for the U0-V0 rows)
_RHO_MAX_ONE = {"u0v0-optimal", "u0v0-da", "u0v0-ca", "v0-da", "v0-ca"}


def _pattern(base: str) -> str:
    if base == "gear":
        return "gear (bdf2)"
    return f"{base}(r)" if _TABLE[base][1] else base


def valid_names(order: int | None = None) -> str:
    """Comma-separated preset names (of one system order, or all)."""
    names = [_pattern(b) for b, row in _TABLE.items() if order in (None, row[0])]
    return ", ".join(names)


def list_presets() -> list[PresetInfo]:
    """Every preset with its order, parameter range and description (for the CLI)."""
    out = []
    for base, (order, rng, _, desc) in _TABLE.items():
        par = "" if rng is None else f"r in [{rng[0]:g}, {rng[1]:g}]"
        example = base if rng is None else f"{base}(0.8)"
        out.append(PresetInfo(_pattern(base), order, par, desc, example))
    return out


_NAME_RE = re.compile(r"^([a-z0-9-]+)\s*(?:\(\s*([^()]*?)\s*\))?$")


def get_preset(name: str) -> Preset:
    """Preset by name, e.g. 'gear', 'bdf2', 'generalized-alpha(0.5)', 'hht-alpha(0.8)'."""
    if not isinstance(name, str):
        raise IntegratorError(f"preset name must be a string, got {name!r}; "
                              f"valid names: {valid_names()}")
    text = name.strip().lower().replace("_", "-")
    m = _NAME_RE.match(text)
    base = _ALIASES.get(m.group(1), m.group(1)) if m else None
    if base not in _TABLE:
        raise IntegratorError(f"unknown integrator preset {name!r}; valid names: {valid_names()}")
    assert m is not None  # base is in _TABLE only when the name matched
    order, rng, build, desc = _TABLE[base]
    arg = m.group(2)
    if rng is None:
        if arg is not None:
            raise IntegratorError(f"preset {base!r} takes no parameter, got {name!r}; "
                                  f"valid names: {valid_names()}")
        return Preset(base, order, build(0.0, base), _RHO_INF[base],
                      _RHO_INF[base] if order == 1 else None, desc)
    if arg is None or arg == "":
        raise IntegratorError(f"preset {base}(r) needs r in [{rng[0]:g}, {rng[1]:g}], got "
                              f"{name!r}; valid names: {valid_names()}")
    try:
        r = float(arg)
    except ValueError:
        r = math.nan
    if not (math.isfinite(r) and rng[0] <= r <= rng[1]):
        raise IntegratorError(f"preset {base}(r) needs r in [{rng[0]:g}, {rng[1]:g}], got "
                              f"r = {arg!r}; valid names: {valid_names()}")
    full = f"{base}({r:g})"
    radius = 1.0 if base in _RHO_MAX_ONE else r
    return Preset(full, order, build(r, full), radius, r if order == 1 else None, desc)


def first_order_scheme(choice) -> GS4FirstOrder:
    """GS4-1 scheme of a `cfcore.scene.IntegratorChoice`: rho_inf/rho_s by hand, else the preset.

    By hand, rho_s defaults to rho_inf (generalized-alpha); rho_s alone is an error.
    """
    rho_inf, rho_s = getattr(choice, "rho_inf", None), getattr(choice, "rho_s", None)
    if rho_inf is None and rho_s is not None:
        raise IntegratorError(f"rho_s = {rho_s!r} given without rho_inf; give both, or a "
                              f"preset name: {valid_names(1)}")
    if rho_inf is not None:
        s = rho_inf if rho_s is None else rho_s
        try:
            r, s = check_spectral_radii(rho_inf, s)
        except IntegratorError as err:
            raise IntegratorError(f"{err}; or use a preset: {valid_names(1)}") from None
        return GS4FirstOrder.from_spectral_radii(r, s, name=f"gs4-1({r:g},{s:g})")
    preset = get_preset(choice.preset)
    if preset.system_order != 1:
        raise IntegratorError(
            f"preset {preset.name!r} is for second-order systems (M a + C v + K u = F); this "
            f"system is first order: use one of {valid_names(1)}")
    assert isinstance(preset.scheme, GS4FirstOrder)
    return preset.scheme
