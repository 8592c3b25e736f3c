"""Material regions: axis-aligned boxes or gmsh physical groups with their own C/F properties.

A scene's base material fills the domain; each `[[regions]]` entry overrides some of k, rho,
c, tau, F_T on its part Omega_r (docs/model.md#regions). Across an interface the exact
conditions are continuity of T and of the normal flux q.n (the heat equation in divergence
form, thesis eq. (49), with piecewise-constant coefficients):

    [T] = 0,   [(qF + qC) . n] = 0   on  Omega_r boundary inside the domain.

Discretisations read the coefficients through `RegionMap`: the region of a point (cell
centroid, element centroid), the part of a segment inside each region (an MPS edge's
series conductance) and the part of an axis-aligned cell inside each region (a lattice
particle's heat capacity). Regions may touch but not overlap; a box must lie in the domain.
A region's k and c may depend on T like the base material's (`cfcore.properties`: an
expression of T or a table; Fourier only): `RegionMap.property_of` gives each material's p(T).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from cfcore.material import Material, MaterialError
from cfcore.properties import Property, VariableMaterial, make_material, variable
from cfcore.scene import Domain, SceneError

PROPERTIES = ("k", "rho", "c", "tau", "F_T")
REGION_KEYS = ("name", "box", "group") + PROPERTIES


@dataclass(frozen=True)
class Region:
    """A named part of the domain (box [lo, hi] or gmsh physical group) and its overrides."""

    name: str
    box: tuple[tuple[float, ...], tuple[float, ...]] | tuple = ()
    group: str = ""
    k: float | None = None
    rho: float | None = None
    c: float | None = None
    tau: float | None = None
    F_T: float | None = None
    k_of_T: Property | None = None  # k(T) (then k is its value at T_ref)
    c_of_T: Property | None = None  # c(T) (then c is its value at T_ref)
    T_ref: float = 0.0  # the initial temperature, where k(T), c(T) were checked

    def material(self, base: Material) -> Material:
        """The base material with this region's overrides (a `VariableMaterial` when k or c
        depends on T here or in the base and this region does not override it)."""
        over = {p: getattr(self, p) for p in PROPERTIES if getattr(self, p) is not None}
        if not (self.k_of_T or self.c_of_T or variable(base)):
            return replace(base, **over)
        T_ref = base.T_ref if isinstance(base, VariableMaterial) else self.T_ref
        props = []
        for name, own in (("k", self.k_of_T), ("c", self.c_of_T)):
            inherited = getattr(base, "conductivity" if name == "k" else "capacity")() \
                if isinstance(base, VariableMaterial) else Property(constant=getattr(base, name))
            props.append(own or (Property(constant=over[name]) if name in over else inherited))
        return make_material(props[0], props[1], over.get("rho", base.rho),
                             over.get("tau", base.tau), over.get("F_T", base.F_T), T_ref)

    def overrides(self) -> dict:
        """The properties this region sets (for the scene file; k(T), c(T) as given)."""
        out = {p: getattr(self, p) for p in PROPERTIES if getattr(self, p) is not None}
        for name, prop in (("k", self.k_of_T), ("c", self.c_of_T)):
            if prop is not None:
                out[name] = prop.to_data()
        return out

    def box_contains(self, points: np.ndarray, tol: float = 0.0) -> np.ndarray:
        """Mask of points (N, d) in the closed box grown by tol (False for a group)."""
        if not self.box:
            return np.zeros(len(points), dtype=bool)
        lo, hi = (np.asarray(b, dtype=float) for b in self.box)
        p = np.atleast_2d(points)[:, : lo.size]
        return np.all((p >= lo - tol) & (p <= hi + tol), axis=1)


def region_to_dict(r: Region) -> dict:
    """Scene-file table of a region (inverse of `parse_regions`)."""
    out: dict = {"name": r.name}
    if r.box:
        out["box"] = [list(r.box[0]), list(r.box[1])]
    else:
        out["group"] = r.group
    return out | r.overrides()


def _box(r, domain: Domain) -> tuple[tuple[float, ...], tuple[float, ...]]:
    rows = r.list("box")
    d = domain.dim
    if len(rows) != 2 or not all(isinstance(x, list) and len(x) == d for x in rows):
        raise SceneError(f"{r.key('box')} must be [[lower corner], [upper corner]] with {d} "
                         f"coordinate(s) each, got {rows!r}")
    lo, hi = (tuple(r.coerce(v, f"{r.key('box')}[{i}][{j}]") for j, v in enumerate(x))
              for i, x in enumerate(rows))
    if not all(a < b for a, b in zip(lo, hi)):
        raise SceneError(f"{r.key('box')}: the lower corner {list(lo)} must lie below the "
                         f"upper corner {list(hi)} in every coordinate")
    if domain.shape in ("interval", "rectangle", "box"):
        size = domain.size
        tol = 1e-12 * max(size)
        if any(a < -tol for a in lo) or any(b > s + tol for b, s in zip(hi, size)):
            raise SceneError(f"{r.key('box')} = [{list(lo)}, {list(hi)}] reaches outside the "
                             f"{domain.shape} [0, {list(size)}]")
    elif domain.shape in ("disc", "annulus"):
        R = domain.radius
        if any(a < -R for a in lo) or any(b > R for b in hi):
            raise SceneError(f"{r.key('box')} reaches outside the {domain.shape} of radius "
                             f"{R:g}")
    return lo, hi


def _overlap(a: Region, b: Region) -> bool:
    """True when two boxes share a part of positive measure (touching is allowed)."""
    return all(min(ha, hb) > max(la, lb)
               for la, ha, lb, hb in zip(a.box[0], a.box[1], b.box[0], b.box[1]))


def _variable(r, T_ref: float) -> dict:
    """k(T), c(T) of a region (expression strings or tables) and their values at T_ref."""
    out: dict = {}
    for name in ("k", "c"):
        value = r.data.get(name)
        if isinstance(value, str | dict):
            prop = Property.parse(value, r.key(name))
            prop.check(np.array([T_ref]), r.key(name))
            out[name], out[f"{name}_of_T"] = float(prop(T_ref)[()]), prop
    return out | ({"T_ref": float(T_ref)} if out else {})


def parse_regions(rows, domain: Domain, base: Material,
                  T_ref: float = 0.0) -> tuple[Region, ...]:
    """`[[regions]]` readers (`cfcore.scene_reader.Reader`) -> validated regions (T_ref: the
    initial temperature, where a region's k(T), c(T) are checked)."""
    out: list[Region] = []
    for r in rows:
        name = r.string("name")
        if not name or name in (x.name for x in out):
            raise SceneError(f"{r.key('name')} must be a unique non-empty name, got {name!r}")
        if r.has("box") == r.has("group"):
            raise SceneError(f"{r.where} needs exactly one of 'box' and 'group'")
        box, group = (_box(r, domain), "") if r.has("box") else ((), r.string("group"))
        if group and domain.shape != "gmsh":
            raise SceneError(f"{r.key('group')}: physical groups need a gmsh domain, got "
                             f"{domain.shape!r} (use box)")
        var = _variable(r, T_ref)
        over = {p: r.number(p) for p in PROPERTIES if r.has(p) and p not in var}
        region = Region(name, box, group, **over, **var)
        try:
            region.material(base)
        except (MaterialError, SceneError) as err:
            raise SceneError(f"{r.where}: {err}".replace("material.", "")) from None
        for other in out:
            if box and other.box and _overlap(region, other):
                raise SceneError(f"{r.where} ({name!r}) overlaps region {other.name!r}")
            if group and group == other.group:
                raise SceneError(f"{r.key('group')}: group {group!r} is already region "
                                 f"{other.name!r}")
        out.append(region)
    return tuple(out)


class RegionMap:
    """Materials by index: 0 the base, 1 + i region i; lookups of points, segments, cells."""

    def __init__(self, base: Material, regions: tuple[Region, ...]):
        """Materials of the base and of each region (regions as parsed, in order)."""
        self.regions = regions
        self.materials = (base,) + tuple(r.material(base) for r in regions)

    @property
    def variable(self) -> bool:
        """True when some material's k or c depends on T."""
        return any(variable(m) for m in self.materials)

    def property_of(self, name: str) -> tuple[Property, ...]:
        """k(T) or c(T) of each material (constant properties where they do not vary)."""
        def one(m: Material) -> Property:
            if isinstance(m, VariableMaterial):
                return m.conductivity() if name == "k" else m.capacity()
            return Property(constant=getattr(m, name))

        return tuple(one(m) for m in self.materials)

    def values(self, name: str) -> np.ndarray:
        """Array over material indices of one property (k, rho, c, tau, F_T or rc)."""
        if name == "rc":
            return np.array([m.rho * m.c for m in self.materials])
        return np.array([getattr(m, name) for m in self.materials])

    def index_of(self, points: np.ndarray, group_of=None) -> np.ndarray:
        """Material index of each point (N, d); group_of(name) -> mask over the points for
        gmsh groups (an unknown name raises there). A point on a face shared by two
        touching boxes goes to the later region."""
        points = np.atleast_2d(points)
        out = np.zeros(len(points), dtype=np.int64)
        for i, r in enumerate(self.regions):
            mask = r.box_contains(points) if r.box else group_of(r.group)
            if not np.any(mask):
                raise SceneError(f"region {r.name!r} contains no cell of the discretisation")
            out[mask] = i + 1
        return out

    def segment_fractions(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """(n_segments, n_materials) fraction of each segment a -> b inside each material
        (box regions by slab clipping; the rest is the base)."""
        frac = np.zeros((len(a), len(self.materials)))
        dx = b - a
        for i, r in enumerate(self.regions):
            lo, hi = (np.asarray(x, dtype=float) for x in r.box)
            t0, t1 = np.zeros(len(a)), np.ones(len(a))
            for k in range(lo.size):
                with np.errstate(divide="ignore", invalid="ignore"):
                    s0 = (lo[k] - a[:, k]) / dx[:, k]
                    s1 = (hi[k] - a[:, k]) / dx[:, k]
                flat = dx[:, k] == 0.0
                inside = (a[:, k] >= lo[k]) & (a[:, k] <= hi[k])
                s_lo = np.where(flat, np.where(inside, 0.0, 1.0), np.minimum(s0, s1))
                s_hi = np.where(flat, np.where(inside, 1.0, 0.0), np.maximum(s0, s1))
                t0, t1 = np.maximum(t0, s_lo), np.minimum(t1, s_hi)
            frac[:, i + 1] = np.maximum(t1 - t0, 0.0)
        frac[:, 0] = np.maximum(1.0 - frac[:, 1:].sum(axis=1), 0.0)
        return frac

    def cell_fractions(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """(n_cells, n_materials) volume fraction of axis-aligned cells [lo, hi] (N, d)."""
        frac = np.zeros((len(lo), len(self.materials)))
        vol = np.prod(hi - lo, axis=1)
        for i, r in enumerate(self.regions):
            blo, bhi = (np.asarray(x, dtype=float) for x in r.box)
            side = np.clip(np.minimum(hi, bhi) - np.maximum(lo, blo), 0.0, None)
            frac[:, i + 1] = np.prod(side, axis=1) / vol
        frac[:, 0] = np.maximum(1.0 - frac[:, 1:].sum(axis=1), 0.0)
        return frac

    @property
    def has_boxes_only(self) -> bool:
        """True when no region is a gmsh group."""
        return all(r.box for r in self.regions)
