"""Scene-file reading of T-dependent material properties (issue 16; `cfcore.properties`).

    [material]
    k = "1 + 0.01*T"                          # an expression of T
    c = { T = [300, 800], values = [450, 600] }   # a table, linear between the knots
    rho = 7800

rho, tau and F_T stay numbers. The properties are checked (finite, > 0) at the initial
temperature; the relaxing flux (tau > 0 with F_T < 1) is refused with T-dependent k or c.
"""

from __future__ import annotations

from cfcore.material import Material, MaterialError
from cfcore.properties import Property, make_material
from cfcore.scene import SceneError
from cfcore.scene_reader import Reader


def variable_material(r: Reader, T_ref: float) -> Material:
    """The [material] table with k and/or c given as an expression of T or a table."""
    if r.has("tau_q") or r.has("tau_T"):
        raise SceneError("material.tau_q/tau_T: T-dependent k or c is available for the "
                         "Fourier model only (give tau = 0 or F_T = 1)")
    props = {}
    for key in ("k", "c"):
        value = r.data.get(key)
        if value is None:
            raise SceneError(f"{r.key(key)} is required")
        props[key] = Property.parse(value, r.key(key))
        if props[key].is_constant and props[key].constant <= 0.0:
            raise SceneError(f"{r.key(key)} must be > 0, got {props[key].constant:g}")
    rho = r.number("rho", positive=True)
    tau = r.number("tau", 0.0, minimum=0.0)
    F_T = r.number("F_T", 1.0, minimum=0.0, maximum=1.0)
    try:
        return make_material(props["k"], props["c"], rho, tau, F_T, T_ref)
    except MaterialError as err:
        raise SceneError(str(err)) from None
