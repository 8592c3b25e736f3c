"""Energy checked against the scene: stored, injected and nominal energy and their errors.

    stored             E(t_end) - E0, E = rho c 1^T V T (the discrete thermal energy)
    injected           I_N, the GS4 recursion of P_n, the heat input the discrete load
                       carries (sources + prescribed wall loads sum g A)
    nominal            the scene alone: int_0^t_end sum_s P_s share_s(c_s(t)) dt over each
                       source's on-window (share = the profile's part inside the body,
                       `cfcore.source_support`), + q |D| d per uniform generation density,
                       + (g + grad g . x_side) |side| d per flux side
    conservation_error |stored - injected| / |injected|  (discrete conservation)
    source_error       |injected - nominal| / |nominal| (the load against the scene)

Both are relative to the energy change, not to the absolute content, which depends on the
temperature datum. stored = injected holds for any conservative scheme whatever the load
(a doubled source passes it to round-off); only `source_error` sees a wrong load.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import quad

from cfcore import goldak, profiles
from cfcore.scene import Scene
from cfcore.source_support import inside_share
from cfcore.timefunc import integral

PULSE = "plane-pulse"


def side_measure(scene: Scene, side: str) -> tuple[float, np.ndarray] | None:
    """(|side| [m^(d-1)], centroid) of a named side; None for geometry files."""
    dom = scene.domain
    if dom.shape == "interval":
        return 1.0, np.array([0.0 if side == "left" else dom.size[0]])
    if dom.shape == "rectangle":
        Lx, Ly = dom.size
        geo = {"left": (Ly, (0.0, Ly / 2)), "right": (Ly, (Lx, Ly / 2)),
               "bottom": (Lx, (Lx / 2, 0.0)), "top": (Lx, (Lx / 2, Ly))}
        length, mid = geo[side]
        return length, np.array(mid)
    if dom.shape in ("disc", "annulus"):
        r = dom.radius if side == "outer" else dom.inner_radius
        return 2.0 * math.pi * r, np.zeros(2)
    return None


def _share_at(s, dom, t: float) -> float | None:
    """The in-body share of a source at t (Goldak in a box by its erf products)."""
    if s.shape == goldak.GOLDAK and dom.shape == "box":
        return goldak.box_share(s, s.position_at(t), dom.size, t)
    if s.shape in profiles.CYLINDRICAL:  # column, laser: erf products and the absorption
        return profiles.box_share(s, s.position_at(t), dom)
    if s.shape == profiles.EXPRESSION:  # a user's profile: the body receives `power`
        return 1.0
    return inside_share(s.shape, s.radius, s.position_at(t)[: dom.dim], dom)


def _source_energy(scene: Scene, s, t_end: float) -> float | None:
    a, b = max(0.0, s.on[0]), min(t_end, s.on[1])
    if b <= a:
        return 0.0
    dom = scene.domain
    if s.shape == "uniform" and s.radius == 0.0:
        volume = dom.measure * (dom.thickness if dom.dim == 2 else 1.0)
        return integral(s.power, a, b) * volume if volume > 0.0 else None
    if not s.moving:  # `power` is the body's W: the thickness is in it already
        share = _share_at(s, dom, a)
        return None if share is None else integral(s.power, a, b) * share
    if _share_at(s, dom, a) is None:
        return None
    legs = sorted({leg.until for leg in s.path if a < leg.until < b})

    f = s.history  # a power varying in time goes inside the integral

    def share(t: float) -> float:
        w = _share_at(s, dom, t)
        assert w is not None  # the share exists at a, so on the whole path
        return w if f is None else w * f.at(t)

    value, _ = quad(share, a, b, points=legs or None, limit=400, epsabs=1e-13 * (b - a),
                    epsrel=1e-11)
    return float(s.power) * value if f is None else value


def nominal_energy(scene: Scene, t_end: float) -> tuple[float | None, str]:
    """The heat the scene prescribes over [0, t_end] [J] and how it was found."""
    total, parts = 0.0, []
    for s in scene.sources:
        if s.shape == PULSE:  # deposited at t = 0: part of E0, not of the input
            continue
        e = _source_energy(scene, s, t_end)
        if e is None:
            return None, f"{s.shape} source: no analytic outline of the domain for its share"
        total += e
        parts.append("sources")
    thick = scene.domain.thickness if scene.dim == 2 else 1.0
    for side in scene.domain.sides:
        b = scene.boundary_on(side)
        if b.kind == "convection":
            return None, "convection sides: their heat flow depends on T"
        if b.kind != "flux":
            continue
        geo = side_measure(scene, side)
        if geo is None:
            return None, f"flux side {side}: no analytic outline"
        length, mid = geo
        g = float(b.value_at(mid[None, :])[0])  # linear in x: exact at the centroid
        if b.history is not None:  # f(t) + gradient . x: the x part, then int f dt
            g_x = g - b.history.at(0.0)
            total += (g_x * t_end + b.history.integral(0.0, t_end)) * length * thick
        else:
            total += g * length * thick * t_end
        parts.append(f"flux {side}")
    return total, ", ".join(dict.fromkeys(parts)) or "no input"


def energy_block(stored: float, injected: float, nominal: float | None, closed: bool,
                 content: float) -> dict:
    """result.json `energy`: the three energies and the two relative errors.

    `content` (sum rho c V |T|) scales the conservation error only when nothing is injected.
    """
    out = {"stored": stored, "injected": injected, "nominal": nominal}
    if closed:
        scale = abs(injected) if abs(injected) > 1e-12 * content else max(content, 1e-300)
        out["conservation_error"] = abs(stored - injected) / scale
        if scale != abs(injected):
            out["conservation_scale"] = "thermal content (nothing injected)"
    else:
        out["conservation_error"] = None
        out["note"] = "temperature sides: their heat flow is not in P_n"
    out["source_error"] = (abs(injected - nominal) / abs(nominal)
                           if nominal is not None and nominal != 0.0 else None)
    return out
