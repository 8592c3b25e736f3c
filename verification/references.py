"""Which analytic solution a scene has, as ref(points, t) -> T (DESIGN section 6)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cfcore.scene import Scene

Reference = Callable[[np.ndarray, float], np.ndarray]


def _bar_step(scene: Scene) -> Reference | None:
    """Step wall temperature at x = 0 of a 1D bar, far end insulated or held at T_i."""
    from verification.exact.cf_series import cf_slab_step
    from verification.exact.erf import bar_step
    from verification.exact.hyperbolic import cattaneo_step_bar

    left, right = scene.boundary_on("left"), scene.boundary_on("right")
    m, L, T_i = scene.material, scene.domain.size[0], scene.initial.T
    if left.kind != "temperature" or scene.sources:
        return None
    if right.kind == "insulated":
        far = "insulated"
    elif right.kind == "temperature" and right.value == T_i:
        far = "cold"
    else:
        return None
    T_s = left.value
    if m.model == "fourier":
        return lambda p, t: bar_step(p[:, 0], t, m.alpha, L, T_i, T_s, far)
    if m.model == "cattaneo":
        return lambda p, t: cattaneo_step_bar(p[:, 0], t, m.k, m.rho, m.c, m.tau, L, T_i, T_s,
                                              far).T
    return lambda p, t: cf_slab_step(p[:, 0], t, m.k, m.rho, m.c, m.tau, m.F_T, L, T_i, T_s,
                                     far).T


def _glass_tamma(scene: Scene) -> Reference | None:
    from verification.exact.flux_bar import cattaneo_flux_bar

    left = scene.boundary_on("left")
    m, L = scene.material, scene.domain.size[0]
    if m.model != "cattaneo":
        return None
    if left.kind == "flux" and not scene.sources:
        q = left.value
    elif left.kind == "insulated" and _boundary_source(scene.sources, L):
        q = scene.sources[0].power  # thesis eqs. (134)-(135): the flux as q_BC/dx at x = 0
    else:
        return None
    return lambda p, t: cattaneo_flux_bar(p[:, 0], t, m.k, m.rho, m.c, m.tau, q,
                                          scene.initial.T, L, "insulated").T


def _boundary_source(sources, L: float) -> bool:
    """One uniform source at x = 0 narrower than 1e-3 L: a surface flux put in as a source."""
    return (len(sources) == 1 and sources[0].shape == "uniform" and sources[0].position[0] == 0.0
            and 0.0 < sources[0].radius <= 1e-3 * L and sources[0].on[0] == 0.0)


def _pulse(scene: Scene) -> Reference | None:
    from verification.exact.pulse import plane_pulse

    src = [s for s in scene.sources if s.shape == "plane-pulse"]
    if len(src) != 1 or scene.material.model != "fourier":
        return None
    s, m, L = src[0], scene.material, scene.domain.size[0]
    return lambda p, t: scene.initial.T + plane_pulse(p[:, 0], t, m.alpha, s.power, L,
                                                      "insulated", s.position[0])


def _steady_generation(scene: Scene) -> Reference | None:
    from verification.exact.steady import steady_generation

    src = scene.sources
    if len(src) != 1 or src[0].shape != "uniform" or src[0].radius:
        return None
    L = scene.domain.size[0]
    T0, TL = scene.boundary_on("left").value, scene.boundary_on("right").value
    return lambda p, t: steady_generation(p[:, 0], scene.material.k, src[0].power, L, T0, TL)


def _laplace(scene: Scene) -> Reference | None:
    from verification.exact.laplace import laplace_square

    return lambda p, t: laplace_square(p)


def _moving_gaussian(scene: Scene) -> Reference | None:
    from verification.exact.moving import PiecewiseLinearPath, moving_gaussian

    if scene.material.model != "fourier" or scene.dim != 2 or len(scene.sources) == 0:
        return None
    if any(s.shape != "gaussian" for s in scene.sources):
        return None
    if not all(scene.boundary_on(side).kind == "insulated" for side in scene.domain.sides):
        if scene.domain.shape != "disc":
            return None
    m, d = scene.material, scene.domain.thickness
    plate = tuple(scene.domain.size) if scene.domain.shape == "rectangle" else None

    def ref(p, t):
        T = np.full(len(p), scene.initial.T)
        for s in scene.sources:
            path = PiecewiseLinearPath.from_legs(s.position, s.path)
            T += moving_gaussian(p, t, m.k, m.rho, m.c, d, s.power, s.radius, path, s.on,
                                 plate=plate)
        return T

    return ref


BUILDERS: dict[str, Callable[[Scene], Reference | None]] = {
    "erf-images": _bar_step,
    "bh-images": _bar_step,
    "cf-series": _bar_step,
    "glass-tamma": _glass_tamma,
    "pulse-images": _pulse,
    "steady-generation": _steady_generation,
    "laplace-square": _laplace,
    "moving-gaussian": _moving_gaussian,
}


def reference_for(scene: Scene) -> Reference | None:
    """The first analytic reference of the scene's list that applies to its settings."""
    order = ["glass-tamma", "erf-images", "bh-images", "cf-series", "pulse-images",
             "steady-generation", "laplace-square", "moving-gaussian"]
    for name in order:
        if name in scene.references:
            ref = BUILDERS[name](scene)
            if ref is not None:
                return ref
    return None
