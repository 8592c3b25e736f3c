"""Scene-file reading of T-dependent material properties (issue 16; `cfcore.properties`).

    [material]
    k = "1 + 0.01*T"                          # an expression of T
    c = { T = [300, 800], values = [450, 600] }   # a table, linear between the knots
    tau = "1e-3*(1 + 0.002*T)"                # relaxation time of qC (Cattaneo, Jeffreys)
    rho = 7800
    F_T = 0.5

rho and F_T stay numbers (so do tau_q, tau_T: tau = tau_q, F_T = tau_T / tau_q). k, c and
tau are checked (finite, > 0) at the initial temperature.
"""

from __future__ import annotations

from cfcore.material import Material, MaterialError
from cfcore.properties import Property, make_material
from cfcore.scene import SceneError
from cfcore.scene_reader import Reader


def _property(r: Reader, key: str, default=None) -> Property:
    value = r.data.get(key, default)
    if value is None:
        raise SceneError(f"{r.key(key)} is required")
    p = Property.parse(value, r.key(key))
    x = p.constant
    if x is not None and (x < 0.0 or (x == 0.0 and key != "tau")):
        raise SceneError(f"{r.key(key)} must be {'>= 0' if key == 'tau' else '> 0'}, got "
                         f"{x:g}")
    return p


def _relaxation(r: Reader) -> tuple[Property, float]:
    """(tau, F_T) from tau and F_T, or from the lags tau_q, tau_T (numbers)."""
    if not (r.has("tau_q") or r.has("tau_T")):
        return _property(r, "tau", 0.0), r.number("F_T", 1.0, minimum=0.0, maximum=1.0)
    for key in ("tau", "F_T"):
        if r.has(key):
            raise SceneError(f"material.{key} cannot be combined with tau_q/tau_T")
    tau_q, tau_T = r.number("tau_q", minimum=0.0), r.number("tau_T", minimum=0.0)
    if tau_T > tau_q:
        raise SceneError(f"material.tau_T = {tau_T:g} > tau_q = {tau_q:g}: that is the "
                         "dual-phase-lag regime beyond the C/F model (F_T = tau_T/tau_q > 1)")
    return Property(constant=tau_q), (tau_T / tau_q if tau_q > 0.0 else 1.0)


def variable_material(r: Reader, T_ref: float) -> Material:
    """The [material] table with k, c and/or tau given as an expression of T or a table."""
    k, c = _property(r, "k"), _property(r, "c")
    rho = r.number("rho", positive=True)
    tau, F_T = _relaxation(r)
    try:
        return make_material(k, c, rho, tau, F_T, T_ref)
    except MaterialError as err:
        raise SceneError(str(err)) from None
