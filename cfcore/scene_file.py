"""Scene files: TOML (docs/output-contract.md) -> validated `Scene`, and `Scene` -> dict / TOML.

Data only, never executed. Every rejection is a `SceneError` with a one-line message that
names the offending key, e.g. "material.k must be > 0, got -1" or
"unknown key 'boundary[1].sid'" (array entries are counted from 0). Validation follows the
model's limits: tau_T <= tau_q (beyond it is the dual-phase-lag regime, not C/F), GS4-1
needs 0 <= rho_s <= rho_inf <= 1, and the moving frame is for one straight subsonic leg
(thermal Mach v / c_T < 1, docs/model.md#moving-frame).
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from cfcore.gs4 import IntegratorError
from cfcore.material import Material, MaterialError
from cfcore.presets import get_preset
from cfcore.regions import REGION_KEYS, parse_regions
from cfcore.scene import (
    BOUNDARY_KINDS,
    FORMULATIONS,
    FRAMES,
    SHAPES,
    WEIGHTS,
    Boundary,
    DiscretizationChoice,
    Domain,
    Initial,
    IntegratorChoice,
    Scene,
    SceneError,
    TimeSettings,
)
from cfcore.scene_reader import Reader, fmt
from cfcore.scene_sources import _source
from cfcore.scene_writer import DOMAIN_KEYS, scene_to_dict, scene_to_toml

__all__ = ["REFERENCES", "KEYS", "load_scene", "scene_from_toml", "scene_from_dict",
           "validate_scene", "scene_to_dict", "scene_to_toml"]

REFERENCES = (
    "erf-images", "erf-surface-flux", "bh-images", "cf-series", "dpl-laplace",
    "pulse-images", "steady-generation", "laplace-square", "moving-gaussian", "rosenthal",
    "energy-balance", "glass-tamma", "mps-vs-fem", "box-images", "duhamel-images",
    "layered-slab",
)
ID_RE = re.compile(r"[a-z0-9-]+")
TOP_KEYS = ("id", "title", "chapter", "thesis_ref", "notes", "references", "material",
            "domain", "initial", "boundary", "source", "time", "integrator", "discretization",
            "regions")
SIZE_LEN = {"interval": 1, "rectangle": 2, "box": 3}
KEYS = {
    "material": ("k", "rho", "c", "tau", "F_T", "tau_q", "tau_T"),
    "domain": ("shape", "size", "radius", "inner_radius", "file", "thickness"),
    "initial": ("T", "bump_amplitude", "bump_center", "bump_width"),
    "boundary": ("side", "kind", "value", "gradient", "h", "T_inf", "emissivity"),
    "source": ("shape", "power", "position", "radius", "path", "on", "width", "depth", "front",
               "rear", "fractions", "absorption", "profile"),
    "time": ("end", "dt", "outputs", "probes", "steady"),
    "integrator": ("preset", "rho_inf", "rho_s"),
    "discretization": ("resolution", "kernel_radius", "formulation", "frame", "weight",
                       "variant"),
}
def load_scene(path: str | Path) -> Scene:
    """Read and validate a TOML scene file; relative gmsh paths resolve against its folder."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise SceneError(f"cannot read scene file {str(path)!r}: {err.strerror}") from None
    return scene_from_toml(text, base_dir=path.parent, name=str(path))


def scene_from_toml(text: str, base_dir: str | Path | None = None, name: str = "<toml>") -> Scene:
    """Parse TOML text (malformed TOML becomes a SceneError that keeps tomllib's line info)."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"{name}: invalid TOML: {' '.join(str(err).split())}") from None
    return scene_from_dict(data, base_dir=base_dir)


def validate_scene(scene: Scene) -> Scene:
    """Check a Scene built in code (catalogue, CLI overrides) by the file rules."""
    return scene_from_dict(scene_to_dict(scene))


def scene_from_dict(d: dict, base_dir: str | Path | None = None) -> Scene:
    """Validate a parsed scene table and build the Scene (see the module docstring)."""
    top = Reader(d, "", TOP_KEYS)
    sid = top.string("id")
    if not ID_RE.fullmatch(sid):
        raise SceneError(f"id must match [a-z0-9-]+, got {sid!r}")
    references = top.strings("references", ())
    for i, ref in enumerate(references):
        if ref not in REFERENCES:
            raise SceneError(f"references[{i}] = {ref!r} is not one of {', '.join(REFERENCES)}")
    material = _material(top.table("material", KEYS["material"]), _initial_T(d))
    domain = _domain(top.table("domain", KEYS["domain"]), base_dir)
    # several materials: [[regions]] overriding the base material (cfcore.regions)
    regions = parse_regions(top.array("regions", REGION_KEYS), domain, material, _initial_T(d))
    time = _time(top.table("time", KEYS["time"]), domain)
    sources = tuple(_source(r, domain, time) for r in top.array("source", KEYS["source"]))
    discretization = _discretization(
        top.table("discretization", KEYS["discretization"], {}), material, sources, time)
    return Scene(
        id=sid, title=top.string("title", ""), material=material, domain=domain,
        initial=_initial(top.table("initial", KEYS["initial"], {}), domain),
        boundaries=_boundaries(top.array("boundary", KEYS["boundary"]), domain),
        sources=sources, time=time,
        integrator=_integrator(top.table("integrator", KEYS["integrator"], {})),
        discretization=discretization,
        chapter=top.integer("chapter", 0, minimum=0), thesis_ref=top.string("thesis_ref", ""),
        notes=top.strings("notes", ()), references=references, regions=regions,
    )


def _initial_T(d: dict) -> float:
    """initial.T when it is a number (the reference temperature of k(T), c(T)), else 0."""
    T = d.get("initial", {}).get("T", 0.0) if isinstance(d.get("initial", {}), dict) else 0.0
    return float(T) if isinstance(T, int | float) and not isinstance(T, bool) else 0.0


def _material(r: Reader, T_ref: float = 0.0) -> Material:
    # issue 16: k, c or tau as an expression of T or a table -> cfcore.scene_variable
    if any(isinstance(r.data.get(key), str | dict) for key in ("k", "c", "tau")):
        from cfcore.scene_variable import variable_material

        return variable_material(r, T_ref)
    k, rho, c = (r.number(key, positive=True) for key in ("k", "rho", "c"))
    try:
        if r.has("tau_q") or r.has("tau_T"):
            for key in ("tau", "F_T"):
                if r.has(key):
                    raise SceneError(f"material.{key} cannot be combined with tau_q/tau_T")
            tau_q, tau_T = r.number("tau_q", minimum=0.0), r.number("tau_T", minimum=0.0)
            if tau_T > tau_q:
                raise SceneError(
                    f"material.tau_T = {fmt(tau_T)} > tau_q = {fmt(tau_q)}: that is the "
                    "dual-phase-lag regime beyond the C/F model (F_T = tau_T/tau_q > 1)")
            return Material.from_lags(k, rho, c, tau_q, tau_T)
        tau = r.number("tau", 0.0, minimum=0.0)
        F_T = r.number("F_T", 1.0, minimum=0.0, maximum=1.0)
        return Material(k, rho, c, tau, F_T)
    except MaterialError as err:
        raise SceneError(str(err)) from None


def _domain(r: Reader, base_dir: str | Path | None) -> Domain:
    shape = r.choice("shape", SHAPES)
    r.expect(("shape",) + DOMAIN_KEYS[shape], f"shape '{shape}'")
    thickness = r.number("thickness", 1.0, positive=True)
    if shape in SIZE_LEN:
        size = r.vector("size", SIZE_LEN[shape], positive=True)
        return Domain(shape, size=size, thickness=thickness)
    if shape == "gmsh":
        name = r.string("file")
        file = Path(name) if base_dir is None else Path(base_dir) / name
        if not file.is_file():
            raise SceneError(f"domain.file: no such file {name!r} (looked for {str(file)!r})")
        return Domain(shape, file=str(file.resolve()), thickness=thickness)
    radius = r.number("radius", positive=True)
    inner = 0.0
    if shape == "annulus":
        inner = r.number("inner_radius", positive=True)
        if inner >= radius:
            raise SceneError(f"domain.inner_radius must be < radius = {fmt(radius)}, "
                             f"got {fmt(inner)}")
    return Domain(shape, radius=radius, inner_radius=inner, thickness=thickness)


def _inside(domain: Domain, x: tuple[float, ...], key: str) -> None:
    if not domain.contains(x):
        raise SceneError(f"{key} = {list(x)} lies outside the {domain.shape} domain")


def _initial(r: Reader, domain: Domain) -> Initial:
    T = r.number("T", 0.0)
    amplitude = r.number("bump_amplitude", 0.0)
    if amplitude == 0.0:
        for key in ("bump_center", "bump_width"):
            if r.has(key):
                raise SceneError(f"initial.{key} needs a nonzero initial.bump_amplitude")
        return Initial(T)
    center = r.vector("bump_center", domain.dim)
    _inside(domain, center, "initial.bump_center")
    return Initial(T, amplitude, center, r.number("bump_width", positive=True))


def _boundaries(rows: list[Reader], domain: Domain) -> tuple[Boundary, ...]:
    out, seen = [], set()
    extra = {"temperature": ("value", "gradient"), "flux": ("value", "gradient"),
             "insulated": ("value",), "convection": ("h", "T_inf"),
             "radiation": ("emissivity", "T_inf")}
    for r in rows:
        kind = r.choice("kind", BOUNDARY_KINDS)
        if kind == "insulated" and r.number("value", 0.0) != 0.0:  # the documented example has 0
            raise SceneError(f"{r.key('value')} must be 0 for kind 'insulated' (zero flux), "
                             f"got {fmt(r.number('value', 0.0))}; use kind = 'flux'")
        r.expect(("side", "kind") + extra[kind], f"kind '{kind}'")
        side = r.string("side")
        allowed = domain.sides + ("all",)
        if domain.shape != "gmsh" and side not in allowed:
            raise SceneError(f"{r.key('side')} must be one of {', '.join(allowed)} for a "
                             f"{domain.shape}, got {side!r}")
        if side in seen:
            raise SceneError(f"{r.key('side')}: side {side!r} is given twice")
        seen.add(side)
        gradient = r.vector("gradient", domain.dim, default=())
        h = r.number("h", positive=True) if kind == "convection" else 0.0
        value = r.time_value("value", 0.0, rate=kind == "temperature") if kind != "insulated" \
            else 0.0
        emissivity = r.number("emissivity", minimum=0.0, maximum=1.0) \
            if kind == "radiation" else 0.0  # issue 16: radiating side
        if kind == "radiation" and emissivity == 0.0:
            raise SceneError(f"{r.key('emissivity')} must be > 0 for kind 'radiation'")
        T_inf = r.number("T_inf", 0.0, minimum=0.0 if kind == "radiation" else None)
        out.append(Boundary(side, kind, value, h, T_inf, gradient, emissivity))
    return tuple(out)


def _time(r: Reader, domain: Domain) -> TimeSettings:
    end = r.number("end", positive=True)
    dt = r.number("dt", positive=True)
    if dt > end:
        raise SceneError(f"time.dt = {fmt(dt)} must be <= time.end = {fmt(end)}")

    def on_grid(t: float, key: str) -> None:
        n = round(t / dt)
        if abs(n * dt - t) > 1e-9 * max(abs(t), dt):
            raise SceneError(f"{key} = {fmt(t)} is not a multiple of dt = {fmt(dt)}")

    on_grid(end, "time.end")
    outputs = r.numbers("outputs", ())
    for i, t in enumerate(outputs):
        if t < 0.0 or t > end * (1 + 1e-12):
            raise SceneError(f"time.outputs[{i}] = {fmt(t)} lies outside [0, end = {fmt(end)}]")
        on_grid(t, f"time.outputs[{i}]")
    probes = []
    for i, row in enumerate(r.list("probes", ())):
        key = f"time.probes[{i}]"
        if not isinstance(row, list) or len(row) != domain.dim:
            raise SceneError(f"{key} must be a point with {domain.dim} coordinates, got {row!r}")
        x = tuple(r.coerce(v, f"{key}[{j}]") for j, v in enumerate(row))
        _inside(domain, x, key)
        probes.append(x)
    return TimeSettings(end, dt, outputs, tuple(probes), r.boolean("steady", False))


def _integrator(r: Reader) -> IntegratorChoice:
    if r.has("rho_inf"):
        if r.has("preset"):
            raise SceneError("integrator.preset and integrator.rho_inf are both given: "
                             "choose one")
        rho_inf = r.number("rho_inf", minimum=0.0, maximum=1.0)
        rho_s = r.number("rho_s", rho_inf, minimum=0.0, maximum=1.0)
        if rho_s > rho_inf:
            raise SceneError(f"integrator.rho_s = {fmt(rho_s)} must be <= rho_inf = "
                             f"{fmt(rho_inf)}")
        return IntegratorChoice("", rho_inf, rho_s)
    if r.has("rho_s"):
        raise SceneError("integrator.rho_s needs integrator.rho_inf")
    preset = r.string("preset", "gear")
    try:
        get_preset(preset)
    except IntegratorError as err:
        raise SceneError(f"integrator.preset: {err}") from None
    return IntegratorChoice(preset)


def _discretization(r: Reader, material: Material, sources, time) -> DiscretizationChoice:
    resolution = r.integer("resolution", 100, minimum=2)
    kernel_radius = r.number("kernel_radius", 2.1, minimum=1.0)
    formulation = r.choice("formulation", FORMULATIONS, "collocated")
    frame = r.choice("frame", FRAMES, "lab")
    weight = r.choice("weight", WEIGHTS, "thesis")
    variant = r.string("variant", "ours")
    from cfcore.variant import Variant

    try:
        Variant.parse(variant)
    except SceneError as err:
        raise SceneError(f"discretization.{err}") from None
    moving = [s for s in sources if s.moving]
    if frame == "source":
        if len(moving) > 1:
            raise SceneError("discretization.frame = 'source' follows one moving source, "
                             f"got {len(moving)}")
        for s in moving:
            if len(s.path) > 1 or s.path[0].until < time.end:
                raise SceneError("discretization.frame = 'source' needs one straight leg "
                                 f"lasting to time.end; the source has {len(s.path)} leg(s)")
            v = s.path[0].velocity
            if s.shape == "goldak" and (v[0] <= 0.0 or any(v[1:])):
                raise SceneError("discretization.frame = 'source' holds a goldak source still, "
                                 "facing +x: its leg must run along +x")
            mach = material.mach(s.max_speed)
            if mach >= 1.0:
                raise SceneError(
                    f"discretization.frame = 'source' refused: thermal Mach {mach:.3g} >= 1 "
                    "(a supersonic source needs inflow data and upwinding; use frame = 'lab')")
    return DiscretizationChoice(resolution, kernel_radius, formulation, frame, weight,
                                variant)
