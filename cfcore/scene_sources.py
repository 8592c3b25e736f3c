"""Scene-file sources: the [[source]] tables -> `Source`, velocity legs and polyline paths.

Part of `cfcore.scene_file` (the same one-line `SceneError`s naming the key). A path is
either velocity legs, `path = [[until, vx, vy(, vz)], ...]`, or a polyline,
`path = { points = [[x, y(, z)], ...], speed = v or [v_1, ...], start = t_0 }`, stored as the
equivalent legs, so every solver, reference and check reads one form.
"""

from __future__ import annotations

import math

from cfcore.scene import SOURCE_SHAPES, Domain, Leg, SceneError, Source, TimeSettings
from cfcore.scene_reader import Reader, fmt


def _inside(domain: Domain, x: tuple[float, ...], key: str) -> None:
    if not domain.contains(x):
        raise SceneError(f"{key} = {list(x)} lies outside the {domain.shape} domain")


def _centre(domain: Domain) -> tuple[float, ...]:
    if domain.shape in ("interval", "rectangle", "box"):
        return tuple(0.5 * s for s in domain.size)
    return (0.0,) * domain.dim


SOURCE_KEYS = {"gaussian": ("radius", "path", "on"),
               "truncated-gaussian": ("radius", "path", "on"),
               "uniform": ("radius", "path", "on"), "plane-pulse": ("on",),
               "goldak": ("width", "depth", "front", "rear", "fractions", "path", "on"),
               "gaussian-column": ("radius", "path", "on"),
               "laser": ("radius", "absorption", "path", "on"),
               "expression": ("profile", "radius", "path", "on")}


def _source(r: Reader, domain: Domain, time: TimeSettings) -> Source:
    shape = r.choice("shape", SOURCE_SHAPES)
    r.expect(("shape", "power", "position") + SOURCE_KEYS[shape], f"shape '{shape}'")
    power = r.number("power") if shape == "plane-pulse" else r.time_value("power")
    needs_radius = shape in ("gaussian", "truncated-gaussian", "gaussian-column", "laser")
    radius = r.number("radius", positive=True) if needs_radius else r.number(
        "radius", 0.0, minimum=0.0)
    polyline = isinstance(r.data.get("path"), dict)
    if polyline:
        position, legs = _polyline(r, domain)
    else:
        if shape == "uniform" and radius == 0.0 and not r.has("position"):
            position = _centre(domain)
        else:
            position = r.vector("position", domain.dim)
        legs = _legs(r, domain)
    on = r.vector("on", 2, default=(0.0, 1e30), minimum=0.0)
    if on[1] < on[0]:
        raise SceneError(f"{r.key('on')} must be [start, stop] with start <= stop, got {list(on)}")
    if shape == "plane-pulse" and on[0] != 0.0:
        raise SceneError(f"{r.key('on')}: a plane-pulse is released at t = 0, got {fmt(on[0])}")
    source = Source(shape, power, position, radius, tuple(legs), (on[0], on[1]))
    if shape == "goldak":
        source = _goldak(r, source, domain)
    if shape in ("gaussian-column", "laser", "expression"):
        source = _profiled(r, source, domain)
    _inside(domain, position, r.key("position"))
    for t in [min(leg.until, time.end) for leg in legs] + [time.end]:
        x = tuple(float(v) for v in source.position_at(t))
        if not domain.contains(x):
            raise SceneError(f"{r.key('path')} takes the source outside the domain "
                             f"(at t = {fmt(t)}, x = [{', '.join(fmt(v) for v in x)}])")
    return source


def _legs(r: Reader, domain: Domain) -> list[Leg]:
    """path = [[until, vx, vy(, vz)], ...]: velocity legs with increasing until-times."""
    legs, t_prev = [], 0.0
    for j, row in enumerate(r.list("path", ())):
        key = f"{r.key('path')}[{j}]"
        if not isinstance(row, list) or len(row) != 1 + domain.dim:
            names = ", ".join(("until", "vx", "vy", "vz")[: 1 + domain.dim])
            got = len(row) if isinstance(row, list) else type(row).__name__
            raise SceneError(f"{key} must be [{names}] ({1 + domain.dim} numbers), got {got}")
        until, *velocity = (r.coerce(v, f"{key}[{i}]") for i, v in enumerate(row))
        if until <= t_prev:
            raise SceneError(f"{key}: until-times must increase, got {fmt(until)} after "
                             f"{fmt(t_prev)}")
        legs.append(Leg(until, tuple(velocity)))
        t_prev = until
    return legs


def _polyline(r: Reader, domain: Domain) -> tuple[tuple[float, ...], list[Leg]]:
    """path = {points = [[x, y(, z)], ...], speed = v or [v_1, ...], start = t_0}: the
    centre sets off from points[0] at t_0 (default 0) and runs along each segment at its
    speed; stored as the equivalent velocity legs (segment i lasts |p_i+1 - p_i| / v_i)."""
    p = r.table("path", ("points", "speed", "start"))
    rows = p.list("points")
    if len(rows) < 2:
        raise SceneError(f"{p.key('points')} needs at least 2 points, got {len(rows)}")
    points = []
    for j, row in enumerate(rows):
        key = f"{p.key('points')}[{j}]"
        if not isinstance(row, list) or len(row) != domain.dim:
            raise SceneError(f"{key} must be a point with {domain.dim} coordinates, got {row!r}")
        points.append(tuple(p.coerce(v, f"{key}[{i}]") for i, v in enumerate(row)))
    n = len(points) - 1
    raw = p.data.get("speed")
    speeds = (p.numbers("speed", positive=True) if isinstance(raw, list)
              else (p.number("speed", positive=True),) * n)
    if len(speeds) != n:
        raise SceneError(f"{p.key('speed')} must be one speed or {n} (one per segment), got "
                         f"{len(speeds)}")
    t = p.number("start", 0.0, minimum=0.0)
    legs = [Leg(t, (0.0,) * domain.dim)] if t > 0.0 else []
    for j, (a, b, v) in enumerate(zip(points[:-1], points[1:], speeds, strict=True)):
        length = math.dist(a, b)
        if length == 0.0:
            raise SceneError(f"{p.key('points')}[{j + 1}] repeats the point before it")
        t += length / v
        legs.append(Leg(t, tuple((bj - aj) / length * v for aj, bj in zip(a, b, strict=True))))
    if r.has("position") and tuple(r.vector("position", domain.dim)) != points[0]:
        raise SceneError(f"{r.key('position')} must be the path's first point "
                         f"{list(points[0])} (or be left out)")
    return points[0], legs


def _profiled(r: Reader, source: Source, domain: Domain) -> Source:
    """The keys of `cfcore.profiles`: a laser's absorption, an expression's profile."""
    from dataclasses import replace

    from cfcore.profiles import check

    if source.shape != "expression" and domain.dim != 3:
        raise SceneError(f"{r.key('shape')} = {source.shape!r} needs a box domain, got "
                         f"{domain.shape!r}")
    if source.shape == "laser":
        source = replace(source, absorption=r.number("absorption", positive=True))
    if source.shape == "expression":
        source = replace(source, profile=r.string("profile"))
    check(source, r.where)
    return source


def _goldak(r: Reader, source: Source, domain: Domain) -> Source:
    """The double-ellipsoid keys (`cfcore.goldak`): semi-axes > 0, fractions summing to 2."""
    from dataclasses import replace

    from cfcore.goldak import check

    if domain.dim != 3:
        raise SceneError(f"{r.key('shape')} = 'goldak' needs a box domain, got "
                         f"{domain.shape!r}")
    a, b, c_f, c_r = (r.number(k, positive=True) for k in ("width", "depth", "front", "rear"))
    fractions = r.vector("fractions", 2, default=(), minimum=0.0)
    source = replace(source, fractions=fractions, width=a, depth=b, front=c_f, rear=c_r)
    check(source, r.where)
    return source
