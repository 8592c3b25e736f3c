"""Every value the thesis states, held against the catalogue (issue 11, item 1).

Each row: scene, the reading it is under (None: the catalogue's choice), the quantity, the
thesis's number typed from the thesis, and where the thesis states it. Numbers are the thesis
body's (its list of tables numbers the tables differently: erratum E14). Where the thesis
contradicts itself, the row for the value not taken is held under its other reading.
"""

from __future__ import annotations

import math
import re

import pytest

from cfcore.catalogue import READINGS, SceneCatalogue, readings
from cfcore.scene_file import validate_scene

CAT = SceneCatalogue()
THESIS_IDS = tuple(s.id for s in CAT if s.chapter <= 7)  # ch3d: beyond the thesis
TRUNC = 1.0 - math.exp(-1.0)  # eq. (156) profile integral over pi r_s^2


def observe(scene, path):
    """The scene's value of `path`: dotted attributes or one of the derived names below."""
    name, _, arg = path.partition(":")
    if name == "side":  # the condition on one side: (kind, value)
        b = scene.boundary_on(arg)
        return (b.kind, b.value) if b.kind in ("temperature", "flux") else (b.kind,)
    if name == "q_max":  # peak density of source arg from its stored power (eq. 156 profile)
        s = scene.sources[int(arg)]
        d = scene.domain.thickness if scene.dim == 2 else 1.0
        integral = {"truncated-gaussian": math.pi * s.radius**2 * TRUNC,
                    "gaussian": math.pi * s.radius**2}[s.shape]
        return s.power / (integral * d)
    if name == "legs":  # velocities of source arg's legs
        return tuple(leg.velocity for leg in scene.sources[int(arg)].path)
    if name == "h":
        return scene.domain.extent / scene.discretization.resolution
    value = scene
    for part in path.split("."):
        value = value[int(part)] if part.isdigit() else getattr(value, part)
    return value


def same(a, b) -> bool:
    if isinstance(a, tuple | list) and isinstance(b, tuple | list):
        return len(a) == len(b) and all(same(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, float | int) and isinstance(b, float | int):
        return abs(a - b) <= 1e-12 * max(abs(a), abs(b), 1e-300)
    return a == b


def _rows():
    R = []

    def add(sid, path, value, ref, reading=None):
        R.append(pytest.param(sid, reading, path, value, ref,
                              id=f"{sid}{'@' + reading if reading else ''}:{path}"))

    # chapter 5
    for sid, res in (("steady-square", 32), ("steady-square-cattaneo", 66)):
        add(sid, "domain.size", (1.0, 1.0), "eq. (89): unit square")
        add(sid, "side:bottom", ("temperature", 0.0), "eq. (89): T(x, 0) = x")
        add(sid, "boundaries.0.gradient", (1.0, 0.0), "eq. (89): T(x, 0) = x")
        add(sid, "side:top", ("temperature", 0.0), "eq. (89)")
        add(sid, "discretization.kernel_radius", 1.05, "r_e = 1.05 L/divisions (ch. 5 text)")
        add(sid, "discretization.resolution", res, "32/50/66 divisions; Cattaneo at 66")
    add("steady-square", "material.F_T", 1.0, "F_t = 1 (ch. 5 steady text)")
    add("steady-square-cattaneo", "material.F_T", 0.0, "F_t = 0, eqs. (98)-(100)")
    s = "erf-bar"
    for path, v, ref in (("material.k", 10.0, "Table 5"), ("material.rho", 1.0, "Table 5"),
                         ("material.c", 1.0, "Table 5"), ("side:left", ("temperature", 100.0),
                                                          "eq. (94)"),
                         ("time.dt", 1e-4, "eq. (96)"), ("integrator.preset", "gear", "eq. (97)"),
                         ("time.outputs", (0.0005, 0.001, 0.005), "Fig. 10"),
                         ("time.probes", ((0.2005,), (0.4010,), (0.6015,)), "Fig. 11"),
                         ("h", 0.0025, "ch-5 code dx"),
                         ("discretization.kernel_radius", 1.05, "ch-5 code Rd")):
        add(s, path, v, ref)
    add(s, "domain.size", (0.1,), "Table 5: 100 mm", "table-5-length")
    add(s, "time.dt", 2.5e-4, "ch-5 code dt", "code-dt")
    s = "carey-tsai"
    for path, v, ref in (("material.k", 0.5, "Table 6"), ("material.rho", 1.0, "Table 6"),
                         ("material.c", 1.0, "Table 6"), ("material.tau", 0.5, "Table 6"),
                         ("material.F_T", 0.0, "Cattaneo"), ("domain.size", (1.0,), "Table 6"),
                         ("initial.T", 0.0, "eq. (101)"),
                         ("side:left", ("temperature", 1.0), "eq. (101)"),
                         ("time.dt", 1e-3, "eq. (103)"), ("material.wave_speed", 1.0,
                                                           "eq. (104): 1 m/s"),
                         ("integrator.preset", "gear", "eq. (106)"),
                         ("time.outputs", (0.1, 0.2, 0.5), "Fig. 18")):
        add(s, path, v, ref)
    for s, F_T in (("jeffreys-bar-ft0", 0.0), ("jeffreys-bar-ft02", 0.2),
                   ("jeffreys-bar-ft1", 1.0)):
        for path, v, ref in (("material.k", 0.5, "Table 7"), ("material.rho", 1.0, "Table 7"),
                             ("material.c", 1.0, "Table 7"), ("domain.size", (1.0,), "Table 7"),
                             ("material.tau", 0.05, "Table 7: tau_q"),
                             ("material.F_T", F_T, "Table 8"),
                             ("side:left", ("temperature", 1.0), "eq. (108)"),
                             ("initial.T", 0.0, "eq. (108)"), ("time.dt", 1e-3, "eq. (110)"),
                             ("integrator.preset", "gear", "eq. (111)")):
            add(s, path, v, ref)
    add("jeffreys-bar-ft02", "material.tau_T", 0.001, "Table 8: tau_T", "table-8-tau-T")
    steel = (("material.k", 51.9), ("material.rho", 7870.0), ("material.c", 486.0))
    for s, table, eqs, fig, outs in (
            ("disc-fourier", "Table 9", ("eq. (112)", None), "Fig. 21", (0.5, 5.0, 50.0)),
            ("disc-cattaneo", "Table 11", ("eq. (116)", "eq. (117)"), "Fig. 26",
             (5.0, 10.0, 50.0)),
            ("disc-jeffreys", "Table 13", ("eq. (120)", "eq. (121)"), "Fig. 28",
             (5.0, 10.0, 50.0)),
            ("annulus-cattaneo", "Table 12", ("eq. (118)", "eq. (119)"), "Fig. 27",
             (5.0, 10.0, 50.0)),
            ("annulus-jeffreys", "Table 14", ("eq. (122)", "eq. (123)"), "Fig. 29",
             (5.0, 10.0, 50.0))):
        for path, v in steel + (("domain.radius", 0.1),):
            add(s, path, v, table)
        add(s, "side:outer", ("temperature", 100.0), eqs[0])
        add(s, "initial.T", 0.0, eqs[0])
        add(s, "time.outputs", outs, fig)
        if eqs[1]:
            add(s, "integrator.preset", "gear", eqs[1])
    add("disc-fourier", "time.probes", ((0.05, 0.0), (0.06, 0.0), (0.08, 0.0)), "Fig. 22")
    add("disc-cattaneo", "material.tau", 5.0, "Table 11")
    add("annulus-cattaneo", "material.tau", 1.0, "Table 12")
    for s in ("annulus-cattaneo", "annulus-jeffreys"):
        add(s, "domain.inner_radius", 0.05, "Tables 12, 14")
    for s, ref in (("disc-jeffreys", "Table 13"), ("annulus-jeffreys", "Table 14")):
        add(s, "material.tau_T", 0.005, ref)
        add(s, "material.F_T", 0.2, "eq. (107) text; Figs. 28-29")
    add("annulus-jeffreys", "material.tau", 0.1, "Table 14: tau_q", "table-14-tau-q")
    add("disc-jeffreys", "domain.inner_radius", 0.05, "Table 13", "table-13-annulus")
    for s, eq in (("square-case-a", "eq. (113)"), ("square-case-b", "eq. (114)")):
        for path, v in (("material.k", 1.0), ("material.rho", 1.0), ("material.c", 1.0),
                        ("domain.size", (1.0, 1.0))):
            add(s, path, v, "Table 10")
        for side in ("left", "bottom", "top"):
            add(s, f"side:{side}", ("temperature", 1.0), eq)
        add(s, "time.dt", 1e-3, "eq. (115)")
        add(s, "time.steps", 100, "eq. (115)")
        add(s, "time.outputs", (0.01, 0.05, 0.1), "Fig. 25")
    add("square-case-a", "side:right", ("temperature", 1.0), "eq. (113)")
    add("square-case-b", "side:right", ("insulated",), "eq. (114): the side it leaves")
    add("square-case-b", "side:top", ("insulated",), "eq. (114): dT/dy = 0", "top-insulated")
    # chapter 6
    s = "steady-generation"
    for path, v, ref in (("domain.size", (1.0,), "Table 15"), ("material.k", 1.0, "Table 15"),
                         ("sources.0.power", 1.0, "Table 15: generation 1"),
                         ("side:left", ("temperature", 1.0), "eq. (127)"),
                         ("side:right", ("temperature", 0.0), "eq. (127)")):
        add(s, path, v, ref)
    s = "plane-pulse"
    for path, v, ref in (("domain.size", (0.5,), "Table 16"), ("material.k", 1.0, "Table 16"),
                         ("material.rho", 1.0, "Table 16"), ("material.c", 1.0, "Table 16"),
                         ("sources.0.power", 1.0, "Table 16: Q"), ("initial.T", 0.0, "eq. (129)"),
                         ("time.dt", 1e-5, "eq. (132)"), ("integrator.preset", "gear",
                                                          "eq. (133)"),
                         ("time.outputs", (0.001, 0.005, 0.01), "Fig. 33"),
                         ("h", 0.001, "ch-6 code dx"),
                         ("discretization.kernel_radius", 1.01, "ch-6 code Rd")):
        add(s, path, v, ref)
    for path, v in (("domain.size", (0.25,)), ("time.dt", 5e-5), ("time.end", 0.005)):
        add(s, path, v, "ch-6 code", "code")
    for s in ("glass-flux-bar", "glass-source-bar"):
        for path, v in (("domain.size", (1.0,)), ("material.k", 1.0), ("material.c", 1.0),
                        ("material.rho", 1.0), ("material.tau", 1.0)):
            add(s, path, v, "Table 17")
        add(s, "time.dt", 1e-5, "eq. (137)")
        add(s, "integrator.preset", "gear", "eq. (138)")
        add(s, "time.outputs", (0.02, 0.06, 1.0), "Fig. 35")
    add("glass-flux-bar", "side:left", ("flux", 1.0), "q_BC = 1 (ch. 6 text)")
    add("glass-source-bar", "side:left", ("insulated",), "eqs. (134)-(135)")
    add("glass-source-bar", "sources.0.power", 1.0, "eq. (135): q_BC/dx times dx")
    # eq. (135) puts it at the boundary; centred one radius (1e-6 m) inside, the whole support
    # lies in the bar, so the body receives all of q_BC (a source delivers its inside part)
    add("glass-source-bar", "sources.0.position", (1e-6,), "eq. (135): at the boundary")
    for m, (dt_, sq_), eqs in (("fourier", ("Table 18", "Table 19"), ("139", "141")),
                               ("cattaneo", ("Table 20", "Table 21"), ("143", "146")),
                               ("jeffreys", ("Table 22", "Table 23"), ("149", "152"))):
        d, q = f"disc-source-{m}", f"square-pulsed-{m}"
        for path, v in steel:
            add(d, path, v, dt_)
            add(q, path, v, sq_)
        add(d, "domain.radius", 0.1, dt_)
        add(q, "domain.size", (0.2, 0.2), sq_)
        for sid, r_s, eq in ((d, 0.01, eqs[0]), (q, 0.02, eqs[1])):
            add(sid, "q_max:0", 10.0, f"eq. ({eq}): Q_max = 10, the peak of eq. (155)")
            add(sid, "sources.0.radius", r_s, f"eq. ({eq})")
            add(sid, "sources.0.shape", "truncated-gaussian", "eq. (156)")
            add(sid, "initial.T", 0.0, f"eq. ({int(eq) + 1})")
            add(sid, "sources.0.power", 10.0, f"eq. ({eq}): 10 [W]", "total-power")
        add(d, "side:outer", ("temperature", 0.0), f"eq. ({int(eqs[0]) + 1})")
        add(q, "side:left", ("temperature", 0.0), f"eq. ({int(eqs[1]) + 1})")
        add(q, "side:top", ("temperature", 0.0), f"eq. ({int(eqs[1]) + 1})")
        add(d, "time.outputs", (1.0, 5.0, 15.0), "Figs. 36, 38, 40")
        add(q, "time.outputs", (1.0, 3.0, 5.0, 7.5, 10.0, 15.0), "Figs. 37, 39, 41")
        add(q, "sources.0.on", (0.0, 5.0), "on for the first 5 s (ch. 6 text)")
        add(q, "sources.0.position", (0.05, 0.05), "the point (0.05, 0.05) (ch. 6 text)")
        if m != "fourier":
            for sid in (d, q):
                add(sid, "material.tau", 5.0, f"{dt_}, {sq_}")
                add(sid, "integrator.preset", "gear", "eqs. (145), (148), (151), (154)")
        if m == "jeffreys":
            add(d, "material.F_T", 0.5, dt_)
            add(q, "material.F_T", 0.5, sq_)
    # chapter 7
    s = "resendiz-plate"
    for path, v, ref in (("domain.size", (0.1, 0.05), "Table 24: 100 x 50 mm"),
                         ("material.c", 658.0, "Table 24"),
                         ("material.rho", 7600.0, "Table 24: 7.6e-6 kg/mm^3"),
                         ("material.k", 25.0, "Table 24: 0.025 W/mm/C"),
                         ("q_max:0", 5e9, "Table 24: 5 W/mm^3"),
                         ("sources.0.radius", 0.002, "Table 24"),
                         ("legs:0", ((0.002, 0.0),), "Table 24: 2 mm/s"),
                         ("initial.T", 20.0, "eq. (157)"),
                         ("side:left", ("flux", -1000.0), "eq. (157): 0.001 W/mm^2 lost"),
                         ("time.end", 45.0, "45 s (ch. 7 text)"), ("time.dt", 0.1, "eq. (159)"),
                         ("integrator.preset", "gear", "eq. (160)"),
                         ("time.outputs", (5.0, 15.0, 25.0), "Figs. 44-45")):
        add(s, path, v, ref)
    v = 0.025
    legs = ((-v, 0.0), (0.0, v), (v, 0.0), (0.0, -v))
    for m, table, eqs, F_T in (("fourier", "Table 25", ("161", "162", "163", "164"), 1.0),
                               ("cattaneo", "Table 26", ("165", "166", "167", "168"), 0.0),
                               ("jeffreys", "Table 28", ("173", "174", "175", "176"), 0.5)):
        for sid in (f"square-path-{m}", f"two-sources-{m}"):
            for path, val in (("domain.size", (0.05, 0.05)), ("material.c", 658.0),
                              ("material.rho", 7600.0), ("material.k", 25.0),
                              ("material.F_T", F_T), ("q_max:0", 5e10)):
                add(sid, path, val, f"{table}" + (": 50 read as W/mm^3" if "q" in path else ""))
            add(sid, "q_max:0", 50.0, f"{table}: 50 W/m^3 as printed", "printed-unit")
            add(sid, "initial.T", 0.0, f"eq. ({eqs[0]})")
            add(sid, "side:left", ("insulated",), f"eq. ({eqs[0]})")
            add(sid, "time.dt", 0.005, f"eq. ({eqs[1]})")
            add(sid, "sources.0.position", (0.0375, 0.0125), f"eqs. ({eqs[2]}), ({eqs[3]})")
            if m != "fourier":
                add(sid, "material.tau", 5.0, table)
        add(f"square-path-{m}", "legs:0", legs, f"eq. ({eqs[2]})")
        add(f"square-path-{m}", "time.end", 4.0, "four second period (ch. 7 text)")
        add(f"square-path-{m}", "time.outputs", (0.25, 1.0, 1.5, 2.5, 3.5, 4.0), "Figs. 46-51")
        add(f"two-sources-{m}", "legs:0", legs[:2], f"eq. ({eqs[3]})")
        add(f"two-sources-{m}", "legs:1", ((v, 0.0), (0.0, -v)), f"eq. ({eqs[3]})")
        add(f"two-sources-{m}", "time.outputs", (0.5, 1.0, 1.5, 2.0), "Figs. 47-52")
        add(f"two-sources-{m}", "sources.1.position", (0.0125, 0.0275), f"eq. ({eqs[3]})",
            "printed-start")
    for m, F_T in (("cattaneo", 0.0), ("fourier", 1.0)):
        sid = f"{m}-edge-approach"
        for path, val, ref in (("domain.size", (0.05, 0.025), "Table 27: 50 x 25 mm"),
                               ("material.c", 100.0, "Table 27 (J/kg/K: ch-7 code)"),
                               ("material.rho", 100.0, "Table 27 (kg/m^3: ch-7 code)"),
                               ("material.k", 100.0, "Table 27 (W/m/K: ch-7 code)"),
                               ("material.F_T", F_T, "Fig. 50: hyperbolic and parabolic"),
                               ("q_max:0", 1.0, "Table 27 (W/m^3 peak)"),
                               ("initial.T", 0.0, "eq. (169)"),
                               ("side:left", ("temperature", 0.0), "eq. (169)"),
                               ("side:top", ("temperature", 0.0), "eq. (169)"),
                               ("time.dt", 5e-4, "eq. (170)"),
                               ("integrator.preset", "gear", "eq. (171)"),
                               ("sources.0.position", (0.025, 0.0125), "eq. (172): (25, 12.5) mm"),
                               ("legs:0", ((-0.01, 0.0),), "eq. (172): -10 mm/s"),
                               ("time.end", 0.1, "Fig. 50: t = 0.1 s; ch-7 code totTime"),
                               ("sources.0.radius", 0.003, "ch-7 code rHeat"),
                               ("h", 0.001, "ch-7 code dx"),
                               ("discretization.kernel_radius", 1.015, "ch-7 code Rd"),
                               ("domain.thickness", 0.001, "ch-7 code thick")):
            add(sid, path, val, ref)
        if F_T == 0.0:
            add(sid, "material.tau", 10.0, "Table 27")
        for path, val in (("material.k", 1.0), ("time.dt", 0.002), ("q_max:0", 1e6),
                          ("legs:0", ((-0.15, 0.0),))):
            add(sid, path, val, "ch-7 code", "code")
        for path, val in (("material.k", 1e5), ("material.rho", 1e11), ("q_max:0", 1e9)):
            add(sid, path, val, "Table 27's 100, 100, 1 in W/mm/K, kg/mm^3, W/mm^3", "mm-units")
        add(sid, "time.end", 4.0, "four second period (ch. 7 text)", "four-seconds")
    return R


@pytest.mark.parametrize("sid, reading, path, value, ref", _rows())
def test_thesis_value(sid, reading, path, value, ref):
    scene = CAT.reading(sid, reading) if reading else CAT.get(sid)
    got = observe(scene, path)
    assert same(got, value), f"{sid} {path}: catalogue {got!r}, thesis {value!r} ({ref})"


def test_every_scene_and_reading_has_rows():
    rows = _rows()
    scenes = {p.values[0] for p in rows}
    assert scenes == set(THESIS_IDS), set(THESIS_IDS) ^ scenes
    held = {(p.values[0], p.values[1]) for p in rows if p.values[1]}
    assert held == {(r.scene, r.name) for r in READINGS}


BODY = {5: ((5, 14), (88, 123), (4, 29)), 6: ((15, 23), (124, 154), (30, 41)),
        7: ((24, 28), (155, 176), (42, 52))}
KIND = r"(Tables?|eqs?\.|Figs?\.)"
PART = re.compile(KIND + r" ([\d()]+(?:(?:-|, )[\d()]+)*)")


@pytest.mark.parametrize("sid", THESIS_IDS)
def test_thesis_ref_names_body_numbers(sid):
    """thesis_ref is a list of body Table/eq./Fig. numbers within the scene's chapter."""
    s = CAT.get(sid)
    parts = re.split(r", (?=" + KIND + " )", s.thesis_ref)
    kinds = {"Table": 0, "Tables": 0, "eq.": 1, "eqs.": 1, "Fig.": 2, "Figs.": 2}
    for part in (p for p in parts if p not in kinds):
        m = PART.fullmatch(part)
        assert m, f"{sid}: {part!r} of {s.thesis_ref!r} is not a body reference"
        lo, hi = BODY[s.chapter][kinds[m.group(1)]]
        for n in map(int, re.findall(r"\d+", m.group(2))):
            assert lo <= n <= hi, f"{sid}: {part} outside chapter {s.chapter}'s {lo}-{hi}"


@pytest.mark.parametrize("sid, must, must_not", [
    ("square-case-a", "eqs. (113), (115)", "(114)"), ("square-case-b", "eqs. (114)", "(113)"),
    ("square-path-cattaneo", "Table 26", "Table 24"), ("square-path-jeffreys", "Table 28", "25"),
    ("two-sources-cattaneo", "eq. (168)", "Table 24"), ("disc-fourier", "Table 9", "ch."),
    ("cattaneo-edge-approach", "Table 27", "ch."), ("fourier-edge-approach", "Fig. 50", "ch."),
])
def test_thesis_ref_exact_rows(sid, must, must_not):
    ref = CAT.get(sid).thesis_ref
    assert must in ref and must_not not in ref, ref


@pytest.mark.parametrize("reading", READINGS, ids=lambda r: f"{r.scene}@{r.name}")
def test_reading_is_valid_and_noted(reading):
    """Each other reading builds a valid scene that differs, and its scene's notes name it."""
    base, other = CAT.get(reading.scene), CAT.reading(reading.scene, reading.name)
    assert validate_scene(other) == other and other != base
    assert any(f"'{reading.name}'" in n for n in base.notes), base.notes
    assert reading in readings(reading.scene)


def test_unknown_reading_names_the_known_ones():
    from cfcore.scene import SceneError

    with pytest.raises(SceneError, match="table-5-length"):
        CAT.reading("erf-bar", "nope")
