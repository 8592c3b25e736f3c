"""`Scene` -> plain dict and TOML text, the inverse of `cfcore.scene_file.scene_from_dict`."""

from __future__ import annotations

import math
from dataclasses import fields

from cfcore.scene import Boundary, DiscretizationChoice, Scene, SceneError, Source

DOMAIN_KEYS = {"interval": ("size",), "rectangle": ("size", "thickness"), "box": ("size",),
               "disc": ("radius", "thickness"), "annulus": ("radius", "inner_radius", "thickness"),
               "gmsh": ("file", "thickness")}


def scene_to_dict(scene: Scene) -> dict:
    """Plain dict (TOML-ready: no None) that `scene_from_dict` turns back into `scene`."""
    m, dom = scene.material, scene.domain
    d: dict = {"id": scene.id, "title": scene.title, "chapter": scene.chapter,
               "thesis_ref": scene.thesis_ref, "notes": list(scene.notes),
               "references": list(scene.references),
               "material": {"k": _property(m, "k"), "rho": m.rho, "c": _property(m, "c"),
                            "tau": _property(m, "tau"), "F_T": m.F_T}}
    keys = DOMAIN_KEYS.get(dom.shape, ())
    d["domain"] = {"shape": dom.shape} | {
        k: (list(getattr(dom, k)) if k == "size" else getattr(dom, k)) for k in keys}
    ini = scene.initial
    d["initial"] = {"T": ini.T}
    if ini.bump_amplitude != 0.0:
        d["initial"] |= {"bump_amplitude": ini.bump_amplitude,
                         "bump_center": list(ini.bump_center), "bump_width": ini.bump_width}
    d["boundary"] = [_boundary_dict(b) for b in scene.boundaries]
    d["source"] = [_source_dict(s) for s in scene.sources]
    t = scene.time
    d["time"] = {"end": t.end, "dt": t.dt, "outputs": list(t.outputs),
                 "probes": [list(p) for p in t.probes], "steady": t.steady}
    ig = scene.integrator
    d["integrator"] = ({"preset": ig.preset} if ig.rho_inf is None
                       else {"rho_inf": ig.rho_inf, "rho_s": ig.rho_s})
    d["discretization"] = {f.name: getattr(scene.discretization, f.name)
                           for f in fields(DiscretizationChoice)}
    if scene.regions:  # several materials (cfcore.regions)
        from cfcore.regions import region_to_dict

        d["regions"] = [region_to_dict(r) for r in scene.regions]
    return d


def _boundary_dict(b: Boundary) -> dict:
    out: dict = {"side": b.side, "kind": b.kind}
    if b.kind in ("temperature", "flux"):
        out["value"] = _scalar(b.value)
        if b.gradient:
            out["gradient"] = list(b.gradient)
    elif b.kind == "convection":
        out |= {"h": b.h, "T_inf": b.T_inf}
    elif b.kind == "radiation":
        out |= {"emissivity": b.emissivity, "T_inf": b.T_inf}
    return out


def _property(m, key: str):
    """k, c or tau: the number, or a T-dependent property's scene form (`cfcore.properties`)."""
    p = getattr(m, f"{key}_of_T", None)
    return getattr(m, key) if p is None else p.to_data()


def _source_dict(s: Source) -> dict:
    out: dict = {"shape": s.shape, "power": _scalar(s.power), "position": list(s.position)}
    if s.shape == "goldak":
        out |= {"width": s.width, "depth": s.depth, "front": s.front, "rear": s.rear}
        if s.fractions:
            out["fractions"] = list(s.fractions)
    elif s.shape != "plane-pulse":
        out["radius"] = s.radius
    if s.shape == "laser":
        out["absorption"] = s.absorption
    if s.shape == "expression":
        out["profile"] = s.profile
    if s.shape != "plane-pulse":
        if s.path:
            out["path"] = [[leg.until, *leg.velocity] for leg in s.path]
    out["on"] = list(s.on)
    return out


def _scalar(x):
    """A number, or a `TimeFunction`'s scene-file form (its text or its table)."""
    return x if isinstance(x, int | float) else x.to_data()


def scene_to_toml(scene: Scene) -> str:
    """The scene as TOML text (`scene_from_toml` reads it back to an equal Scene)."""
    d = scene_to_dict(scene)
    lines = []
    for k, v in d.items():
        if isinstance(v, list) and len(v) > 1 and all(isinstance(x, str) for x in v):
            lines += [f"{k} = ["] + [f"    {_toml_value(x)}," for x in v] + ["]"]
        elif not isinstance(v, dict) and not (isinstance(v, list) and k in ("boundary",
                                                                             "source",
                                                                             "regions")):
            lines.append(f"{k} = {_toml_value(v)}")
    for k, v in d.items():
        if isinstance(v, dict):
            lines += ["", f"[{k}]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in v.items()]
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for row in v:
                lines += ["", f"[[{k}]]"] + [f"{kk} = {_toml_value(vv)}" for kk, vv in row.items()]
    return "\n".join(lines) + "\n"


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise SceneError(f"cannot write non-finite number {v!r} as a scene value")
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):  # an inline table (a time table {t = [...], values = [...]})
        return "{" + ", ".join(f"{k} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise SceneError(f"cannot write {type(v).__name__} as a scene value")
