"""Chapter 5 scenes: the steady square, the bars, the steel disc and annulus, the unit square.

Values as the thesis body states them (Tables 5-14, eqs. (88)-(123)); where it contradicts
itself the scene notes the choice and `READINGS` keeps the other reading.
"""

from __future__ import annotations

from cfcore.catalogue.common import (
    DT_CHOSEN,
    N_UNSTATED,
    RE_DEFAULT,
    STEEL_DISC,
    bar,
    reading_note,
    scene,
)
from cfcore.catalogue.readings import Reading
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Scene

E7 = "erratum E7"
READINGS = (
    Reading("erf-bar", "table-5-length", "Table 5: a bar 100 mm long",
            {"domain": {"size": [0.1]}, "discretization": {"resolution": 40},
             "time": {"probes": [[0.02], [0.04], [0.06]]}}),
    Reading("erf-bar", "code-dt", "chapter-5 code: dt = 2.5e-4 s", {"time": {"dt": 2.5e-4}}),
    Reading("jeffreys-bar-ft02", "table-8-tau-T",
            "Table 8's tau_T = 0.001 s with tau_q = 0.05 s: F_T = 0.02 by eq. (107)",
            {"material": {"F_T": 0.02}}),
    Reading("disc-jeffreys", "table-13-annulus",
            "Table 13's inner radius 0.05 m: the annulus, inner side insulated",
            {"domain": {"shape": "annulus", "radius": 0.1, "inner_radius": 0.05},
             "time": {"probes": [[0.06, 0.0], [0.075, 0.0], [0.09, 0.0]]}}),
    Reading("annulus-jeffreys", "table-14-tau-q",
            "Table 14's tau_q = 0.1 s with tau_T = 0.005 s: F_T = 0.05 by eq. (107)",
            {"material": {"tau": 0.1, "F_T": 0.05}}),
    Reading("square-case-b", "top-insulated",
            "eq. (114)'s dT/dy = 0: the top y = 1 insulated, the other three sides at 1",
            {"boundary": [{"side": "top", "kind": "insulated"},
                          {"side": "all", "kind": "temperature", "value": 1.0}]}),
)


def _steady() -> list[Scene]:
    out = []
    for sid, mat, name, ref, res, extra in (
            ("steady-square", Material(1.0, 1.0, 1.0), "Fourier", "eqs. (88)-(90), Figs. 4-9",
             32, "thesis study: 32, 50 and 66 divisions at r_e = 1.05 h (1089, 2601, 4489 "
                 "particles); default 32, the others by --resolution"),
            ("steady-square-cattaneo", Material(1.0, 1.0, 1.0, 1.0, 0.0), "Cattaneo",
             "eqs. (98)-(100), Figs. 16-17", 66,
             "66 divisions (4489 particles) at r_e = 1.05 h as the thesis; F_T = 0 as stated, "
             "tau = 1 ours (not stated; the steady field does not depend on it)")):
        out.append(scene(
            sid, f"Steady Laplace square, T(x, 0) = x ({name})", 5, ref, mat,
            Domain("rectangle", size=(1.0, 1.0)),
            boundaries=[Boundary("bottom", "temperature", 0.0, gradient=(1.0, 0.0)),
                        Boundary("all", "temperature", 0.0)],
            end=2.0, dt=0.01, steady=True, resolution=res, kernel_radius=1.05,
            probes=[(0.25, 0.5), (0.5, 0.5), (0.75, 0.5), (0.5, 0.25), (0.5, 0.75)],
            notes=[extra,
                   "probes on the lines x = 0.5 and y = 0.5 and the centre, which the thesis "
                   "compares (Figs. 5-6, 9); exact centre value 1/8 by symmetry",
                   "unit k, rho, c (not stated; the steady field does not depend on them); end "
                   "and dt only for marching to the steady state",
                   "steady: solved directly; T(x, 0) = x as a linear boundary profile"],
            references=["laplace-square", "mps-vs-fem"]))
    return out


def _bars() -> list[Scene]:
    out = [scene(
        "erf-bar", "Semi-infinite-bar erf test, step surface temperature (Fourier)", 5,
        "Table 5, eqs. (91)-(97), Figs. 10-15", Material(10.0, 1.0, 1.0), bar(1.0),
        boundaries=[Boundary("left", "temperature", 100.0), Boundary("right", "insulated")],
        end=0.005, dt=1e-4, outputs=[0.0005, 0.001, 0.005],
        probes=[(0.2005,), (0.4010,), (0.6015,)], resolution=400, kernel_radius=1.05,
        notes=["dt = 1e-4 as eq. (96), which Figs. 12-13's outputs at steps n = 5, 10, 50 "
               "also need; " + reading_note("code-dt", "the chapter-5 code's 2.5e-4"),
               "L = 1 m as the chapter-5 code: Table 5's 100 mm bar would not be semi-infinite "
               "(sqrt(alpha t) = 0.22 m at t = 0.005 s) and Fig. 11's probes at 0.2-0.6 m lie "
               f"beyond it ({E7}); " + reading_note("table-5-length", "L = 0.1 m"),
               "probes at Fig. 11's x = 0.2005, 0.4010, 0.6015 m",
               "dx = 0.0025 (resolution 400) and r_e = 1.05 h as the code (three-point stencil)",
               "the thesis's step count round(end/dt) - 1 puts its last field one step early "
               "(erratum E9)",
               "far end insulated: exact finite bar by erfc images; plain erf has a 9e-4 floor",
               "consistent start (the thesis starts from v0 = 0: erratum E4)"],
        references=["erf-images", "erf-surface-flux", "mps-vs-fem"])]
    out.append(scene(
        "carey-tsai", "Carey-Tsai hyperbolic bar, step wall temperature (Cattaneo)", 5,
        "Table 6, eqs. (101)-(106), Figs. 18-19", Material(0.5, 1.0, 1.0, 0.5, 0.0), bar(1.0),
        boundaries=[Boundary("left", "temperature", 1.0), Boundary("right", "insulated")],
        end=0.5, dt=1e-3, outputs=[0.1, 0.2, 0.5], probes=[(0.1,), (0.25,), (0.4,)],
        resolution=200, kernel_radius=1.05,
        notes=["c_T = sqrt(k/(rho c tau)) = 1 (eq. 104): fronts at x = 0.1, 0.2, 0.5 m",
               "the thesis runs Crank-Nicolson (eq. 105, Figs. 18 a, c, e) and Gear (eq. 106, "
               "Figs. 18 b, d, f); Gear here, the CN run is the matrix study 'carey-tsai "
               "Crank-Nicolson (Figs. 18 a, c, e)' or --integrator crank-nicolson",
               N_UNSTATED + " (h = 0.005; the 0.002 m strip of Table 6 is not a spacing)",
               "far end insulated (not stated; finite-slab images)"],
        references=["bh-images", "cf-series", "dpl-laplace", "mps-vs-fem"]))
    for sid, F_T, refs in (("jeffreys-bar-ft0", 0.0, ["bh-images", "cf-series", "dpl-laplace"]),
                           ("jeffreys-bar-ft02", 0.2, ["cf-series", "dpl-laplace"]),
                           ("jeffreys-bar-ft1", 1.0, ["erf-images", "cf-series",
                                                      "dpl-laplace"])):
        notes = ["Table 7: L = 1 m, k = 0.5, rho = c = 1, tau_q = 0.05 s; eq. (108): T_i = 0, "
                 "T = 1 at x = 0; eq. (110): dt = 1e-3; eq. (111): Gear",
                 "not stated: far end insulated, outputs 0.05, 0.1, 0.2 s (Fig. 20 gives no "
                 "time)", N_UNSTATED + " (h = 0.005)"]
        if F_T == 0.2:
            notes.insert(1, f"F_T = 0.2 as Table 8 and Fig. 20; its tau_T = 0.001 gives 0.02 "
                            f"({E7}): F_T kept, tau_T = F_T tau_q = 0.01; "
                            + reading_note("table-8-tau-T", "F_T = 0.02"))
        if F_T == 1.0:
            notes.append("F_T = 1 with tau > 0 is plain Fourier")
        out.append(scene(
            sid, f"Jeffreys-type bar, tau_q = 0.05, F_T = {F_T:g}", 5,
            "Tables 7-8, eqs. (107)-(111), Fig. 20", Material(0.5, 1.0, 1.0, 0.05, F_T), bar(1.0),
            boundaries=[Boundary("left", "temperature", 1.0), Boundary("right", "insulated")],
            end=0.2, dt=1e-3, outputs=[0.05, 0.1, 0.2], probes=[(0.1,), (0.25,), (0.5,)],
            resolution=200, kernel_radius=1.05, notes=notes, references=refs + ["mps-vs-fem"]))
    return out


def _discs() -> list[Scene]:
    out = []
    disc = Domain("disc", radius=0.1)
    for model, tau, F_T, ref, outputs, probes in (
            ("fourier", 0.0, 1.0, "Table 9, eq. (112), Figs. 21-22", [0.5, 5.0, 50.0],
             [(0.05, 0.0), (0.06, 0.0), (0.08, 0.0)]),
            ("cattaneo", 5.0, 0.0, "Table 11, eqs. (116)-(117), Fig. 26", [5.0, 10.0, 50.0],
             [(0.0, 0.0), (0.05, 0.0), (0.09, 0.0)]),
            ("jeffreys", 0.025, 0.2, "Table 13, eqs. (120)-(121), Fig. 28", [5.0, 10.0, 50.0],
             [(0.0, 0.0), (0.05, 0.0), (0.09, 0.0)])):
        notes = [f"outputs {', '.join(f'{t:g}' for t in outputs)} s as the figure",
                 DT_CHOSEN, N_UNSTATED + " (h = 2 mm on the 0.2 m diameter)", RE_DEFAULT,
                 "T_i = 0; T = 100 on the outer side from t = 0 (step)"]
        notes.append("probes at Fig. 22's r = 0.05, 0.06, 0.08 m" if model == "fourier" else
                     "probes not stated: the centre, mid-radius and near the rim")
        if model == "jeffreys":
            notes.append(f"tau_q = 0.025 from Table 13's tau_T = 0.005 and F_T = 0.2 ({E7}); "
                         "dt > tau_q: use an L-stable preset (gear)")
            notes.append("Table 13 lists an inner radius 0.05 m for what its text calls the "
                         "same disc: the disc kept; "
                         + reading_note("table-13-annulus", "the 0.05-0.1 m annulus"))
        out.append(scene(
            f"disc-{model}", f"Steel disc r = 0.1 m, outer T = 100 ({model})", 5, ref,
            Material(**STEEL_DISC, tau=tau, F_T=F_T), disc,
            boundaries=[Boundary("outer", "temperature", 100.0)], end=50.0, dt=0.05,
            outputs=outputs, probes=probes, notes=notes, references=["mps-vs-fem"]))
    annulus = Domain("annulus", radius=0.1, inner_radius=0.05)
    for model, tau, F_T, ref in (("cattaneo", 1.0, 0.0, "Table 12, eqs. (118)-(119), Fig. 27"),
                                 ("jeffreys", 0.025, 0.2,
                                  "Table 14, eqs. (122)-(123), Fig. 29")):
        notes = ["outputs 5, 10, 50 s as the figure", DT_CHOSEN, N_UNSTATED, RE_DEFAULT,
                 "inner side insulated (not stated), outer T = 100 from t = 0, T_i = 0"]
        if model == "jeffreys":
            notes.append("tau_q = 0.025 from tau_T = 0.005 and F_T = 0.2 as the text and Fig. "
                         f"29 state it; Table 14's tau_q = 0.1 contradicts F_T = 0.2 ({E7}); "
                         + reading_note("table-14-tau-q", "tau_q = 0.1, F_T = 0.05"))
        out.append(scene(
            f"annulus-{model}", f"Steel annulus 0.05-0.1 m, outer T = 100 ({model})", 5, ref,
            Material(**STEEL_DISC, tau=tau, F_T=F_T), annulus,
            boundaries=[Boundary("outer", "temperature", 100.0), Boundary("inner", "insulated")],
            end=50.0, dt=0.05, outputs=[5.0, 10.0, 50.0],
            probes=[(0.06, 0.0), (0.075, 0.0), (0.09, 0.0)], notes=notes,
            references=["mps-vs-fem"]))
    return out


def _squares() -> list[Scene]:
    out = []
    for case, title, ref, bcs, probes, note in (
            ("a", "all four sides T = 1", "Table 10, eqs. (113), (115), Figs. 23, 25",
             [Boundary("all", "temperature", 1.0)], [(0.5, 0.5), (0.5, 0.25), (0.5, 0.75)],
             "all four sides T = 1 (eq. 113)"),
            ("b", "one side insulated, three at T = 1",
             "Table 10, eqs. (114)-(115), Figs. 24-25",
             [Boundary("right", "insulated"), Boundary("all", "temperature", 1.0)],
             [(0.25, 0.5), (0.5, 0.5), (0.75, 0.5)],
             "right side x = 1 insulated, the others T = 1: eq. (114) holds T(x, 0), T(x, L) "
             "and T(0, y) at 1, so the side it leaves is x = L; its dT/dy = 0 is read as the "
             "normal derivative there; "
             + reading_note("top-insulated", "the top insulated (dT/dy = 0 as printed)"))):
        out.append(scene(
            f"square-case-{case}", f"Unit square case {case.upper()}: {title}", 5, ref,
            Material(1.0, 1.0, 1.0), Domain("rectangle", size=(1.0, 1.0)),
            boundaries=bcs, end=0.1, dt=1e-3, outputs=[0.01, 0.05, 0.1], probes=probes,
            resolution=50,
            notes=[note, "Table 10: k = rho = c = 1; eq. (115): dt = 1e-3, 100 steps; outputs "
                   "0.01, 0.05, 0.1 s as Fig. 25",
                   "T_i = 0 (not stated: eq. (115)'s t_i = 0 is the start time)",
                   N_UNSTATED, RE_DEFAULT],
            references=["mps-vs-fem"]))
    return out


def scenes() -> list[Scene]:
    """The chapter-5 scenes in thesis order."""
    return _steady() + _bars() + _discs() + _squares()
