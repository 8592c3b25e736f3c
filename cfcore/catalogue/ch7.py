"""Chapter 7 scenes: the Resendiz-Flores plate, the square paths, the edge approach (C and F).

Values as the thesis body states them (Tables 24-28, eqs. (155)-(176)); the chapter-7 code
(the edge approach) fixes the units Table 27 leaves out. Sources use the eq. (156) profile,
truncated at r_s; Q_max is the peak density of eq. (155) (see `common.PEAK_READING`).
"""

from __future__ import annotations

from cfcore.catalogue.common import (
    MM_PLATE,
    PEAK_READING,
    RE_DEFAULT,
    STEEL_PLATE,
    TRUNC,
    TRUNCATED,
    reading_note,
    scene,
    truncated_power,
)
from cfcore.catalogue.readings import Reading
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Leg, Scene, Source

D = 0.001  # plate thickness [m], chapter-7 code
FCJ = (("fourier", 0.0, 1.0), ("cattaneo", 5.0, 0.0), ("jeffreys", 5.0, 0.5))
PATH_REFS = {"fourier": ("Table 25, eqs. (161)-(163), Fig. 46", "Table 25, eq. (164), Fig. 47"),
             "cattaneo": ("Table 26, eqs. (165)-(167), Fig. 48", "Table 26, eq. (168), Fig. 49"),
             "jeffreys": ("Table 28, eqs. (173)-(175), Fig. 51", "Table 28, eq. (176), Fig. 52")}
Q_PATH = 5e10  # Tables 25, 26, 28: "50" read in the tables' mm units, 50 W/mm^3
R_PATH = 0.002  # not stated for the square path: Table 24's 2 mm
# edge approach: Table 27 in the SI units of the chapter-7 code's comments
EDGE = dict(k=100.0, rho=100.0, c=100.0, tau=10.0)
R_EDGE, Q_EDGE, V_EDGE = 0.003, 1.0, 0.01  # code rHeat; Table 27 Q_max; eq. (172) -10 mm/s
CODE_EDGE = dict(k=1.0, dt=0.002, v=0.15, q=1e6)  # chapter-7 code


def _edge_readings(sid: str) -> tuple[Reading, ...]:
    code = Reading(sid, "code",
                   "chapter-7 code: k = 1 W/m/K, dt = 0.002 s, v = 15 (-0.01) m/s, QHeat = 1e6 "
                   "W/m^3 (it also runs GS4-2 explicit, eta1 = eta2 = 0, and adds v.grad terms: "
                   "those are variants of the method, not of the data)",
                   {"material": {"k": CODE_EDGE["k"]}, "time": {"dt": CODE_EDGE["dt"]},
                    "source": [{"power": truncated_power(CODE_EDGE["q"], R_EDGE, D),
                                "path": [[0.1, -CODE_EDGE["v"], 0.0]]}]})
    mm = Reading(sid, "mm-units",
                 "Table 27 in the mm units of Tables 24-26: k = 100 W/mm/K, rho = 100 kg/mm^3, "
                 "Q_max = 1 W/mm^3 (alpha = 1e-8 m^2/s)",
                 {"material": {"k": 1e5, "rho": 1e11},
                  "source": [{"power": truncated_power(1e9, R_EDGE, D)}]})
    four = Reading(sid, "four-seconds", "the prose's four second period (Fig. 50 is at 0.1 s)",
                   {"time": {"end": 4.0}})
    return code, mm, four


READINGS = (
    *(Reading(f"{kind}-{m}", "printed-unit", "Tables 25, 26, 28 as printed: 50 W/m^3",
              {"source": [{"power": truncated_power(50.0, R_PATH, D)}] * n})
      for m, _, _ in FCJ for kind, n in (("square-path", 1), ("two-sources", 2))),
    *(Reading(f"two-sources-{m}", "printed-start",
              "eqs. (164), (168), (176): second source from (0.0125, 0.0275) m (erratum E8)",
              {"source": [{}, {"position": [0.0125, 0.0275]}]}) for m, _, _ in FCJ),
    *_edge_readings("cattaneo-edge-approach"), *_edge_readings("fourier-edge-approach"),
)


def _resendiz() -> Scene:
    P = truncated_power(5e9, 0.002, D)
    return scene(
        "resendiz-plate", "Resendiz-Flores & Saucedo-Zendejo plate, moving Gaussian source", 7,
        "Table 24, eqs. (157)-(160), Figs. 43-45", Material(**STEEL_PLATE),
        Domain("rectangle", size=(0.1, 0.05), thickness=D),
        boundaries=[Boundary("all", "flux", -1000.0)],
        sources=[Source(TRUNC, P, (0.01, 0.025), 0.002, (Leg(45.0, (0.002, 0.0)),))],
        end=45.0, dt=0.1, outputs=[5.0, 15.0, 25.0], T0=20.0,
        probes=[(0.01 * i, 0.025) for i in range(11)],
        notes=[f"Table 24: Q_max = 5 W/mm^3 = 5e9 W/m^3 peak, r_s = 2 mm, 2 mm/s: P = {P:.6g} W",
               PEAK_READING, TRUNCATED, MM_PLATE,
               "eq. (159): dt = 0.1 s; eq. (160): Gear; 45 s as the paper; outputs 5, 15, 25 s",
               "start not given: 10 mm from the left edge on the centreline; at 2 mm/s the "
               "source reaches the right edge at t = 45 s",
               "eq. (157) as stated: T0 = 20 C read as the initial value, q0 = 1000 W/m^2 as "
               "the outward normal flux -k dT/dn = q0 (heat loss) on every side",
               "probes: 11 centreline samples (the thesis plots the centreline, Fig. 45)",
               "resolution 100: h = 1 mm = r_s / 2", RE_DEFAULT],
        references=["rosenthal", "mps-vs-fem"])


def _square_path_sources(two: bool) -> tuple[list[Source], float]:
    P = truncated_power(Q_PATH, R_PATH, D)
    v = 0.025
    first = Source(TRUNC, P, (0.0375, 0.0125), R_PATH,
                   (Leg(1.0, (-v, 0.0)), Leg(2.0, (0.0, v)))
                   + (() if two else (Leg(3.0, (v, 0.0)), Leg(4.0, (0.0, -v)))))
    if not two:
        return [first], P
    second = Source(TRUNC, P, (0.0125, 0.0375), R_PATH,
                    (Leg(1.0, (v, 0.0)), Leg(2.0, (0.0, -v))))
    return [first, second], P


def _square_paths() -> list[Scene]:
    out = []
    for two in (False, True):
        sources, Ps = _square_path_sources(two)
        for model, tau, F_T in FCJ:
            mat = Material(**STEEL_PLATE, tau=tau, F_T=F_T)
            notes = [f"Q_max = 50 read as 50 W/mm^3 = 5e10 W/m^3 peak (the tables give the "
                     f"material in mm units and Table 24 its source in W/mm^3; erratum E7): P = "
                     f"{Ps:.6g} W per source; "
                     + reading_note("printed-unit", "50 W/m^3 as printed"),
                     PEAK_READING, TRUNCATED, MM_PLATE,
                     "radius not given: r_s = 2 mm as Table 24",
                     "material: the Table 24 steel (k = 25, rho = 7600, c = 658)"
                     + (f"; thermal Mach {mat.mach(0.025):.3g} at 0.025 m/s" if tau else ""),
                     "T_i = 0, sides insulated, dt = 0.005 s as stated: stored energy must "
                     "equal the injected energy to round-off",
                     "lab frame only (the thesis code also adds frame advection: erratum E3)",
                     "resolution 100: the 101^2 lattice, h = 0.5 mm = r_s / 4", RE_DEFAULT]
            if two:
                notes.insert(0, "second source starts at (0.0125, 0.0375); the thesis prints "
                             "0.0275, which would not close the square (erratum E8); "
                             + reading_note("printed-start", "0.0275"))
                notes.insert(1, "end 2 s: the legs of eq. (164) end there (the text's 'same "
                             "simulation parameters' would mean 4 s)")
            out.append(scene(
                f"{'two-sources' if two else 'square-path'}-{model}",
                f"{'Two sources splitting' if two else 'Source on'} a clockwise square path "
                f"({model})", 7, PATH_REFS[model][two], mat,
                Domain("rectangle", size=(0.05, 0.05), thickness=D),
                boundaries=[Boundary("all", "insulated")], sources=sources,
                end=2.0 if two else 4.0, dt=0.005,
                outputs=[0.5, 1.0, 1.5, 2.0] if two else [0.25, 1.0, 1.5, 2.5, 3.5, 4.0],
                probes=[(0.025, 0.025), (0.0125, 0.0125), (0.0375, 0.0375)], notes=notes,
                references=["energy-balance", "mps-vs-fem"]))
    return out


def _edge_approach() -> list[Scene]:
    P = truncated_power(Q_EDGE, R_EDGE, D)
    out = []
    for model, mat in (("cattaneo", Material(**EDGE, F_T=0.0)),
                       ("fourier", Material(EDGE["k"], EDGE["rho"], EDGE["c"]))):
        mach = (f"thermal Mach v / c_T = {mat.mach(V_EDGE):.3g} (subsonic; the code's "
                f"0.15 m/s with k = 1 gives 47.4)" if model == "cattaneo" else
                "Fig. 50's parabolic curve: Table 27 with F_T = 1 (tau drops out)")
        out.append(scene(
            f"{model}-edge-approach", f"{model.capitalize()} source moving toward an edge "
            "(Table 27)", 7, "Table 27, eqs. (169)-(172), Fig. 50", mat,
            Domain("rectangle", size=(0.05, 0.025), thickness=D),
            boundaries=[Boundary("all", "temperature", 0.0)],
            sources=[Source(TRUNC, P, (0.025, 0.0125), R_EDGE, (Leg(0.1, (-V_EDGE, 0.0)),))],
            end=0.1, dt=5e-4, outputs=[0.1], probes=[(0.005 * i, 0.0125) for i in range(11)],
            resolution=50, kernel_radius=1.015,
            notes=["Table 27 gives no units; they are the chapter-7 code's: k = 100 W/m/K, "
                   "rho = 100 kg/m^3, c = 100 J/kg/K, tau = 10 s (alpha = 0.01 m^2/s), lengths "
                   "in mm as the table (50 x 25 mm), start (25, 12.5) mm (eq. 172), v = -10 "
                   "mm/s = -0.01 m/s (eq. 172; the code's 15 (-0.01) m/s scales the same "
                   "base speed), Q_max = 1 W/m^3 peak",
                   "k = 100 as Table 27: the code's k = 1 contradicts it (erratum E7); "
                   + reading_note("code", "k = 1, dt = 0.002, v = -0.15 m/s, Q = 1e6"),
                   reading_note("mm-units", "k = 100 W/mm/K, rho = 100 kg/mm^3, 1 W/mm^3: "
                                "alpha = 1e-8 m^2/s, thermal Mach 316"), mach,
                   P_NOTE.format(P=P), PEAK_READING, TRUNCATED, MM_PLATE,
                   "eq. (169): T = 0 on all four sides (the sentence before it says zero flux; "
                   "the equation and the code hold T); T_i = 0",
                   "eq. (170): dt = 5e-4 s; eq. (171): Gear; end 0.1 s as Fig. 50 and the code "
                   "(the prose's 'four second period' contradicts both); "
                   + reading_note("four-seconds", "end 4 s"),
                   "h = 1 mm (resolution 50) and r_e = 1.015 h as the code",
                   "probes: 11 samples of the centreline y = 12.5 mm (Fig. 50)"],
            references=["mps-vs-fem"]))
    return out


P_NOTE = "r_s = 3 mm as the code (the prose gives none): P = {P:.6g} W"


def scenes() -> list[Scene]:
    """The chapter-7 scenes in thesis order (the Fourier edge approach after the Cattaneo)."""
    return [_resendiz()] + _square_paths() + _edge_approach()
