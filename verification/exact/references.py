"""Which analytic solution a scene has, as ref(points, t) -> T (docs/references.md).

A reference may also carry `history(points, times)` (many times at once) and
`max_history` (an evaluation budget for metrics taken every step,
`verification.driver.oscillation`). Besides the scene's listed references, the IMPLIED ones are
tried: they apply only when the scene's settings are exactly their problem.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from cfcore.scene import Scene
from verification.exact.box3d import gaussian_box
from verification.exact.cf_series import cf_slab_history, cf_slab_step
from verification.exact.duhamel import bar_wall_history, bar_wall_history_quad
from verification.exact.edge_flux import rectangle_all_sides
from verification.exact.erf import bar_step, bar_step_flux
from verification.exact.flux_bar import cattaneo_flux_bar
from verification.exact.hyperbolic import cattaneo_step_bar
from verification.exact.laplace import laplace_square
from verification.exact.moving import PiecewiseLinearPath, moving_gaussian
from verification.exact.pulse import plane_pulse
from verification.exact.square_transient import square_step
from verification.exact.steady import steady_generation
from verification.exact.truncated import disc_centred, truncated_gaussian
from verification.studies.layered_study import layered_reference

Reference = Callable[[np.ndarray, float], np.ndarray]
QUADRATURE_BUDGET = 500  # Baumeister-Hamill integrals: ~2 ms per time at 401 points
CF_SERIES_BUDGET = 500  # 20000 modes: ~0.4 s per time at 401 points, ~30 ms batched
IMAGE_LIMIT = 64  # truncated source: image discs per time node (resendiz-plate ~44)
MOVING_BUDGET = 200  # the path quadrature grows with t: ~15-40 ms per time on 101 points


def _with(ref: Reference, **attrs) -> Reference:
    for name, value in attrs.items():
        setattr(ref, name, value)
    return ref


def _bar_step(scene: Scene) -> Reference | None:
    """Step wall temperature at x = 0 of a 1D bar, far end insulated or held at T_i."""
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
        return _with(lambda p, t: cattaneo_step_bar(p[:, 0], t, m.k, m.rho, m.c, m.tau, L, T_i,
                                                    T_s, far, flux=False).T,
                     max_history=QUADRATURE_BUDGET)

    args = (m.k, m.rho, m.c, m.tau, m.F_T, L, T_i, T_s, far)
    return _with(lambda p, t: cf_slab_step(p[:, 0], t, *args).T,
                 history=lambda p, times: cf_slab_history(p[:, 0], times, *args),
                 max_history=CF_SERIES_BUDGET)


def _glass_tamma(scene: Scene) -> Reference | None:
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
    return _with(lambda p, t: cattaneo_flux_bar(p[:, 0], t, m.k, m.rho, m.c, m.tau, q,
                                                scene.initial.T, L, "insulated").T,
                 max_history=QUADRATURE_BUDGET)


def _boundary_source(sources, L: float) -> bool:
    """One uniform source at x = 0 narrower than 1e-3 L: a surface flux put in as a source."""
    s = sources[0] if len(sources) == 1 else None
    return (s is not None and s.shape == "uniform" and 0.0 < s.radius <= 1e-3 * L
            and 0.0 <= s.position[0] <= s.radius and s.on[0] == 0.0)


def _pulse(scene: Scene) -> Reference | None:
    src = [s for s in scene.sources if s.shape == "plane-pulse"]
    if len(src) != 1 or scene.material.model != "fourier":
        return None
    s, m, L = src[0], scene.material, scene.domain.size[0]
    return lambda p, t: scene.initial.T + plane_pulse(p[:, 0], t, m.alpha, s.power, L,
                                                      "insulated", s.position[0])


def _steady_generation(scene: Scene) -> Reference | None:
    src = scene.sources
    if len(src) != 1 or src[0].shape != "uniform" or src[0].radius:
        return None
    L = scene.domain.size[0]
    T0, TL = scene.boundary_on("left").value, scene.boundary_on("right").value
    return lambda p, t: steady_generation(p[:, 0], scene.material.k, src[0].power, L, T0, TL)


def _laplace(scene: Scene) -> Reference | None:
    return lambda p, t: laplace_square(p)


def _uniform_sides(scene: Scene, kind: str) -> float | None:
    """The common value when every side has `kind` with one constant value, else None."""
    sides = [scene.boundary_on(side) for side in scene.domain.sides]
    values = {b.value for b in sides if b.kind == kind}
    if len(values) != 1 or any(b.kind != kind or b.gradient for b in sides):
        return None
    value = values.pop()
    return float(value) if isinstance(value, (int, float)) else None


def _moving_gaussian(scene: Scene) -> Reference | None:
    """Gaussians on a Fourier plate: images in an adiabatic rectangle (the part of a
    Gaussian outside the plate folded back in), free space on a disc (sources far from its
    rim), plus the uniform-side-flux slabs when every side of a rectangle carries one flux."""
    if scene.material.model != "fourier" or scene.dim != 2 or len(scene.sources) == 0:
        return None
    if any(s.shape != "gaussian" for s in scene.sources) or scene.initial.bump_amplitude:
        return None
    rect = scene.domain.shape == "rectangle"
    side_flux = _uniform_sides(scene, "flux") if rect else None
    insulated = all(scene.boundary_on(side).kind == "insulated" for side in scene.domain.sides)
    disc = scene.domain.shape == "disc" and "moving-gaussian" in scene.references
    if not (insulated or side_flux is not None or disc):
        return None
    m, d = scene.material, scene.domain.thickness
    plate = tuple(scene.domain.size) if rect else None

    def ref(p, t):
        T = np.full(len(p), scene.initial.T)
        for s in scene.sources:
            path = PiecewiseLinearPath.from_legs(s.position, s.path)
            T += moving_gaussian(p, t, m.k, m.rho, m.c, d, s.power, s.radius, path, s.on,
                                 plate=plate)
        if side_flux:
            T += rectangle_all_sides(p, t, m.k, m.rho, m.c, side_flux, plate)
        return T

    return _with(ref, max_history=MOVING_BUDGET)


def _truncated_source(scene: Scene) -> Reference | None:
    """Truncated Gaussians (eq. (156)) on a Fourier plate, every source inside the body up
    to the last output time before the end (then the body receives the whole power P under
    any reading and the image sum is exact; `valid_until` says until when: beyond it, as in
    resendiz-plate after 44 s, the images fold the outside part back in): a rectangle with
    insulated sides (+ uniform side-flux slabs) or sides held at the initial temperature
    (odd images), or one source fixed at the centre of a disc with its rim held at the
    initial temperature (Fourier-Bessel)."""
    if scene.material.model != "fourier" or scene.dim != 2 or not scene.sources:
        return None
    if any(s.shape != "truncated-gaussian" for s in scene.sources) or scene.initial.bump_amplitude:
        return None
    m, d, dom, T_i = scene.material, scene.domain.thickness, scene.domain, scene.initial.T
    if dom.shape == "disc":
        s = scene.sources[0]
        rim = scene.boundary_on(dom.sides[0])
        if (len(scene.sources) != 1 or s.moving or rim.kind != "temperature"
                or rim.value != T_i or rim.gradient
                or dom.inner_radius or np.linalg.norm(s.position) > 1e-12 * dom.radius):
            return None
        return _with(lambda p, t: disc_centred(p, t, m.k, m.rho, m.c, d, s.power, s.radius,
                                               dom.radius, s.on, T0=T_i),
                     max_history=CF_SERIES_BUDGET)
    if dom.shape != "rectangle":
        return None
    inside, end = _inside_until(scene), scene.time.end
    if inside < max([t for t in scene.time.output_times if t < end], default=end):
        return None  # the end time alone may see the source leave (resendiz-plate's 45 s)
    side_flux = _uniform_sides(scene, "flux")
    cold = _uniform_sides(scene, "temperature")
    insulated = all(scene.boundary_on(side).kind == "insulated" for side in dom.sides)
    if not (insulated or side_flux is not None or (cold is not None and cold == T_i)):
        return None
    plate = tuple(dom.size)
    reach = np.sqrt(30.0 * 4.0 * m.alpha * scene.time.end)  # images down to e^-30
    if 4.0 * (1.0 + reach / plate[0]) * (1.0 + reach / plate[1]) > IMAGE_LIMIT:
        return None  # fourier-edge-approach: ~500 images per node, ~100 s per time
    paths = [PiecewiseLinearPath.from_legs(s.position, s.path) for s in scene.sources]

    def ref(p, t):
        T = np.full(len(p), T_i)
        for s, path in zip(scene.sources, paths, strict=True):
            T += truncated_gaussian(p, t, m.k, m.rho, m.c, d, s.power, s.radius, path, s.on,
                                    plate=plate, cold=cold is not None)
        if side_flux:
            T += rectangle_all_sides(p, t, m.k, m.rho, m.c, side_flux, plate)
        return T

    return _with(ref, max_history=MOVING_BUDGET, valid_until=inside)


def _inside_until(scene: Scene, samples: int = 20001) -> float:
    """The last time (on a grid of end/20000) up to which every source's disc of radius r_s
    lies within the rectangle; the end time when it never leaves."""
    size = np.asarray(scene.domain.size, dtype=float)
    times = np.linspace(0.0, scene.time.end, samples)
    last = scene.time.end
    for s in scene.sources:
        c = np.array([s.position_at(t)[:2] for t in times])
        out = np.flatnonzero(np.any((c - s.radius < 0.0) | (c + s.radius > size), axis=1))
        if out.size:
            last = min(last, times[max(out[0] - 1, 0)] if out[0] else -1.0)
    return float(last)


def _square_transient(scene: Scene) -> Reference | None:
    """square-case-a/b: a C/F rectangle from rest at T_i with T_b on every side, or on three
    with the fourth insulated (double series, `verification.exact.square_transient`)."""
    dom, m = scene.domain, scene.material
    if (dom.shape != "rectangle" or scene.sources or scene.initial.bump_amplitude
            or scene.time.steady):
        return None
    sides = {side: scene.boundary_on(side) for side in dom.sides}
    held = {side: b for side, b in sides.items() if b.kind == "temperature"}
    rest = [side for side, b in sides.items() if b.kind != "temperature"]
    values = {b.value for b in held.values()}
    if len(values) != 1 or any(b.gradient for b in held.values()) or len(rest) > 1:
        return None
    if rest and sides[rest[0]].kind != "insulated":
        return None
    T_b = values.pop()
    if not isinstance(T_b, (int, float)):
        return None
    args = dict(k=m.k, rho=m.rho, c=m.c, tau=m.tau, F_T=m.F_T, size=tuple(dom.size),
                T_i=scene.initial.T, T_b=float(T_b), insulated=rest[0] if rest else None)
    return lambda p, t: square_step(p, t, **args).T


def _wall_history(scene: Scene) -> Reference | None:
    """A Fourier bar from rest whose wall temperature at x = 0 is a table of t (Duhamel's
    superposition of ramp responses, `verification.exact.duhamel`), far end insulated/cold."""
    left, right = scene.boundary_on("left"), scene.boundary_on("right")
    m = scene.material
    f = left.history
    if (scene.domain.shape != "interval" or m.model != "fourier" or scene.sources
            or left.kind != "temperature" or f is None or left.gradient
            or scene.initial.bump_amplitude):
        return None
    T_i = scene.initial.T
    if right.kind == "insulated":
        far = "insulated"
    elif right.kind == "temperature" and right.history is None and right.value == T_i:
        far = "cold"
    else:
        return None
    L = scene.domain.size[0]
    if f.text:  # an expression: the Duhamel integral by quadrature
        return _with(lambda p, t: bar_wall_history_quad(p[:, 0], t, m.alpha, L, T_i,
                                                        f.at(0.0), f.rate, far),
                     max_history=20)  # ~0.1-0.7 s a time at 161 points
    return lambda p, t: bar_wall_history(p[:, 0], t, m.alpha, L, T_i, f.times, f.values, far)
def _box_images(scene: Scene) -> Reference | None:
    """Gaussians and symmetric Goldak sources on the top face of an insulated Fourier box:
    the per-axis image sums of `verification.exact.box3d`."""
    dom, m = scene.domain, scene.material
    if (dom.shape != "box" or m.model != "fourier" or not scene.sources
            or scene.initial.bump_amplitude or not scene.adiabatic):
        return None
    if all(s.shape == "gaussian-column" for s in scene.sources):
        return _columns(scene)
    radii = [_box_radii(s, dom.size[2]) for s in scene.sources]
    if any(r is None for r in radii):
        return None
    paths = [PiecewiseLinearPath.from_legs(s.position, s.path) for s in scene.sources]

    def ref(p, t):
        T = np.full(len(p), scene.initial.T)
        for s, r, path in zip(scene.sources, radii, paths):
            T += gaussian_box(p, t, m.k, m.rho, m.c, s.power, r, path, dom.size, s.on)
        return T

    return _with(ref, max_history=MOVING_BUDGET)


def _columns(scene: Scene) -> Reference:
    """Through-thickness Gaussians in an insulated box: uniform in z, so the 2D plate's image
    sum in plan with thickness d = L_z (`verification.exact.moving.moving_gaussian`)."""
    m, size = scene.material, scene.domain.size

    def ref(p, t):
        T = np.full(len(p), scene.initial.T)
        for s in scene.sources:
            path = PiecewiseLinearPath.from_legs(s.position[:2], s.path)
            T += moving_gaussian(p[:, :2], t, m.k, m.rho, m.c, size[2], s.power, s.radius,
                                 path, s.on, plate=tuple(size[:2]))
        return T

    return _with(ref, max_history=MOVING_BUDGET)


def _box_radii(s, top: float):
    """Per-axis Gaussian radii of a source the box images solve exactly, else None."""
    if s.shape == "gaussian":
        return (s.radius,) * 3
    if s.shape != "goldak" or s.front != s.rear or s.fractions not in ((), (1.0, 1.0)):
        return None
    # on the top face, travelling along x (or round in plan, a = c), never vertically
    along_x = all(leg.velocity[1] == 0.0 for leg in s.path) or s.width == s.front
    if s.position[2] != top or not along_x or any(leg.velocity[2] for leg in s.path):
        return None
    return tuple(v / 3.0**0.5 for v in (s.front, s.width, s.depth))


BUILDERS: dict[str, Callable[[Scene], Reference | None]] = {
    "box-images": _box_images,
    "erf-images": _bar_step,
    "bh-images": _bar_step,
    "cf-series": _bar_step,
    "glass-tamma": _glass_tamma,
    "pulse-images": _pulse,
    "steady-generation": _steady_generation,
    "laplace-square": _laplace,
    "moving-gaussian": _moving_gaussian,
    "square-transient": _square_transient,
    "truncated-gaussian": _truncated_source,
    "duhamel-images": _wall_history,
}
# the builders that read boundary values and source powers as functions of t
TIME_DEPENDENT = ("duhamel-images",)
# tried after the listed ones (the catalogue cannot list them yet): they check every setting
IMPLIED = ("square-transient", "moving-gaussian", "truncated-gaussian", "box-images")


def surface_flux_for(scene: Scene) -> Callable[[float], float] | None:
    """'erf-surface-flux': the exact heat flux into the bar at x = 0, q(0, t) (eq. (96)'s
    k (T_s - T_i)/sqrt(pi alpha t) with the far-end images), or None."""
    left, right = scene.boundary_on("left"), scene.boundary_on("right")
    m = scene.material
    if ("erf-surface-flux" not in scene.references or m.model != "fourier" or scene.sources
            or scene.time_dependent
            or left.kind != "temperature" or right.kind != "insulated"):
        return None
    L, T_i, T_s = scene.domain.size[0], scene.initial.T, left.value
    return lambda t: float(bar_step_flux(0.0, t, m.k, m.alpha, L, T_i, T_s)[()])


def reference_for(scene: Scene) -> Reference | None:
    """The first analytic reference of the scene's list that applies to its settings."""
    if scene.regions:  # several materials: only the references that read the regions

        return layered_reference(scene) if "layered-slab" in scene.references else None
    order = ["glass-tamma", "erf-images", "bh-images", "cf-series", "pulse-images",
             "steady-generation", "laplace-square", "moving-gaussian", "truncated-gaussian",
             "box-images"]
    if scene.time_dependent:  # the others read boundary values and powers as numbers
        order, implied = list(TIME_DEPENDENT), ()
    else:
        implied = IMPLIED
    listed = [name for name in order if name in scene.references]
    for name in listed + [name for name in implied if name not in listed]:
        ref = BUILDERS[name](scene)
        if ref is not None:
            return ref
    return None
