"""3D, beyond the thesis: Goldak weld passes and Gaussians in an insulated steel block.

The thesis stops at 2D plates; its motivating problems (welding, laser processing) are 3D.
The block is 20 x 10 x 4 mm of the chapter-7 steel, insulated on every face, the source on
its top face (z = 4 mm) travelling 10 mm/s along x for 1 s. The double ellipsoid is Goldak,
Chakravarti & Bibby (1984), `cfcore.goldak`; the symmetric one (c_f = c_r, f = 1) is a
product of Gaussians with the exact image solution `verification.exact.box3d`.

The thin plate (20 x 10 x 1 mm) carries a Gaussian in plan, uniform through its thickness
(`gaussian-column`): with insulated faces its field is uniform in z and equal to the 2D plate
scene of thickness d = 1 mm, the 2D/3D consistency check. The laser film (2 x 1 x 0.1 mm)
carries a surface Gaussian with Beer-Lambert absorption (`laser`, `cfcore.profiles`) moving
at half the thermal wave speed: tau = 2 ms, v = 25 mm/s, c_T = sqrt(alpha / tau) = 50 mm/s,
thermal Mach v / c_T = 0.5. Below Mach 1 no thermal shock forms, but the heat ahead of the
beam spreads at a finite speed of the order of the beam's, so the Cattaneo field's peak is
higher than Fourier's (197 K against 183 K at 32 ms, MPS at 40; relative L2 difference 7.5 %,
nine times the MPS-FEM difference): the lag matters without a discontinuity to resolve.
The run lasts 16 tau (32 ms; diffusion length sqrt(alpha t) = 0.4 mm = 2 w) and the beam
crosses its own 1/e^2 radius in w / v = 4 tau.

MPS runs pairwise on these lattices: conservative (stored energy = P t to round-off), a
seven-point stencil whose 3D factorisation stays affordable (the collocated D G couples
every particle within 2.1 h).
"""

from __future__ import annotations

from cfcore.catalogue.common import STEEL_PLATE, scene
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Leg, Scene, Source

CHAPTER = 8  # "3D, beyond the thesis"
BLOCK = Domain("box", size=(0.02, 0.01, 0.004))
P_WELD = 200.0
A, B, C = 0.0015, 0.001, 0.0015  # width, depth, front = rear [m]
START = (0.005, 0.005, 0.004)
# the weld's 3 mm rear tail: from x = 7 mm its share beyond the left face is 2e-8 (from 5 mm,
# 3.3e-5: cfcore.goldak.box_share)
WELD_START = (0.007, 0.005, 0.004)
V = 0.01  # m/s
# Cattaneo lag chosen for a thermal Mach number v / c_T = v sqrt(tau / alpha) of 0.45: the
# wave speed is then of the order of the weld speed, without the supersonic shock of Mach > 1
TAU = 0.01
FCJ = (("fourier", 0.0, 1.0), ("cattaneo", TAU, 0.0), ("jeffreys", TAU, 0.5))
# default runs (measured on the loaded 2-core machine, see the notes): resolution 40,
# h = 0.5 mm, 41 x 21 x 9 lattice, dt = 0.02 s
RES, DT = 40, 0.02
INSULATED = (Boundary("all", "insulated"),)
WELD_NOTE = ("Goldak double ellipsoid on the top face (power = what the body receives: the "
             "half ellipsoid below the face carries all of it)")
RUN_NOTE = (f"default resolution {RES} (h = 0.5 mm) and dt = {DT} s keep one run under a "
            "minute here; the image-sum check runs at resolution 80 (tests, slow)")


def goldak_source(front=C, rear=C, fractions=(), start=START) -> Source:
    """The 200 W Goldak source travelling 10 mm/s along +x for 1 s from `start`."""
    return Source("goldak", P_WELD, start, path=(Leg(1.0, (V, 0.0, 0.0)),), width=A, depth=B,
                  front=front, rear=rear, fractions=fractions)


def _block(sid, title, material, source, refs, notes, formulation="pairwise") -> Scene:
    return scene(sid, title, CHAPTER, "beyond the thesis (3D)", material, BLOCK,
                 boundaries=INSULATED, sources=[source], end=1.0, dt=DT,
                 outputs=[0.5], resolution=RES, notes=[*notes, RUN_NOTE],
                 references=refs, formulation=formulation)


PLATE = (0.02, 0.01, 0.001)  # thin plate [m]: d = 1 mm, h = 0.5 mm at resolution 40
# the thin plates' source: 100 W [W], plan centre [m], radius r_s [m], one 1 s leg at V
PLATE_POWER, PLATE_CENTRE, PLATE_RADIUS = 100.0, (0.005, 0.005), 0.0015
FILM = Domain("box", size=(0.002, 0.001, 0.0001))  # thin film [m]
LASER_W, LASER_ALPHA, LASER_P = 0.0002, 2.0e4, 2.0  # 1/e^2 radius, 1/m (1/alpha = 50 um), W
LASER_V, LASER_TAU, LASER_END, LASER_DT = 0.025, 0.002, 0.032, 2e-4  # dt = tau / 10
# from x = 0.6 to 1.4 mm: 4.2 r_s = 0.6 mm from either end, so the in-film share is constant
# to 1e-9 (from 0.5 mm, its variation made the injected energy's time error 1.4e-10)
LASER_START = (0.0006, 0.0005, FILM.size[2])


def _thin_plates(steel: Material) -> list[Scene]:
    flat = Source("gaussian", PLATE_POWER, PLATE_CENTRE, PLATE_RADIUS,
                  (Leg(1.0, (V, 0.0)),))
    column = Source("gaussian-column", PLATE_POWER, (*PLATE_CENTRE, 0.5 * PLATE[2]),
                    PLATE_RADIUS, (Leg(1.0, (V, 0.0, 0.0)),))
    common = dict(boundaries=INSULATED, end=1.0, dt=DT, outputs=[0.5], resolution=RES,
                  formulation="pairwise")
    note = ("r_s = 1.5 mm, 100 W through the thickness, 10 mm/s along the centreline for 1 s; "
            "the 2D/3D pair of the thin-plate consistency study")
    return [
        scene("thin-plate-2d", "thin steel plate, moving Gaussian (2D, d = 1 mm)", CHAPTER,
              "beyond the thesis (3D)", steel, Domain("rectangle", size=PLATE[:2],
                                                      thickness=PLATE[2]),
              sources=[flat], references=("moving-gaussian", "energy-balance", "mps-vs-fem"),
              notes=[note], **common),
        scene("thin-plate-3d", "thin steel plate, through-thickness Gaussian (3D box)",
              CHAPTER, "beyond the thesis (3D)", steel, Domain("box", size=PLATE),
              sources=[column], references=("box-images", "energy-balance", "mps-vs-fem"),
              notes=[note, "gaussian-column: uniform in z, so T is the 2D plate's (exact: the "
                     "2D image sum)"], **common),
    ]


def _laser_films() -> list[Scene]:
    out = []
    for name, tau, F_T in (("fourier", 0.0, 1.0), ("cattaneo", LASER_TAU, 0.0)):
        mat = Material(**STEEL_PLATE, tau=tau, F_T=F_T)
        beam = Source("laser", LASER_P, LASER_START, LASER_W,
                      (Leg(LASER_END, (LASER_V, 0.0, 0.0)),), absorption=LASER_ALPHA)
        mach = f"; thermal Mach {mat.mach(LASER_V):.3g}" if tau else ""
        out.append(scene(
            f"laser-film-{name}", f"laser spot crossing a thin film ({name})", CHAPTER,
            "beyond the thesis (3D)", mat, FILM, boundaries=INSULATED, sources=[beam],
            end=LASER_END, dt=LASER_DT, outputs=[0.5 * LASER_END], resolution=RES,
            formulation="pairwise", references=("energy-balance", "mps-vs-fem"),
            notes=[f"laser: w = {LASER_W * 1e3:g} mm, alpha = {LASER_ALPHA:g} 1/m on a "
                   f"{FILM.size[2] * 1e3:g} mm film: the body absorbs 1 - e^-2 = 0.865 of "
                   f"{LASER_P:g} W", f"tau = {tau:g} s, v = {LASER_V:g} m/s{mach}",
                   "dt = tau / 10; 40 divisions: h = 50 um, 3 layers through the film"]))
    return out


def scenes() -> list[Scene]:
    """The chapter's scenes: blocks, weld passes, thin plates, laser films."""
    steel = Material(**STEEL_PLATE)
    out = [
        _block("goldak-check", "symmetric Goldak on a steel block, exact by images", steel,
               goldak_source(), ("box-images", "energy-balance", "mps-vs-fem"),
               [WELD_NOTE, "c_f = c_r = a = 1.5 mm, b = 1 mm, f = 1: a product of Gaussians"]),
        _block("gaussian-block", "stationary 3D Gaussian inside a steel block", steel,
               Source("gaussian", P_WELD, (0.01, 0.005, 0.002), 0.0005),
               ("box-images", "energy-balance", "mps-vs-fem"),
               ["r_s = 0.5 mm at the block centre: its share outside the block is below 1e-7"]),
    ]
    for name, tau, F_T in FCJ:
        out.append(_block(
            f"goldak-weld-{name}", f"Goldak weld pass on a steel block ({name})",
            Material(**STEEL_PLATE, tau=tau, F_T=F_T),
            goldak_source(front=0.001, rear=0.003, start=WELD_START),
            ("energy-balance", "mps-vs-fem"),
            [WELD_NOTE, "c_f = 1 mm, c_r = 3 mm (a short front, a long tail), a = 1.5 mm, "
             "b = 1 mm; default fractions f = 2 c / (c_f + c_r): continuous at xi = 0",
             f"tau = {tau:g} s, F_T = {F_T:g}"]))
    return out + _thin_plates(steel) + _laser_films()
