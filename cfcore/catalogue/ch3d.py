"""3D, beyond the thesis: Goldak weld passes and Gaussians in an insulated steel block.

The thesis stops at 2D plates; its motivating problems (welding, laser processing) are 3D.
The block is 20 x 10 x 4 mm of the chapter-7 steel, insulated on every face, the source on
its top face (z = 4 mm) travelling 10 mm/s along x for 1 s. The double ellipsoid is Goldak,
Chakravarti & Bibby (1984), `cfcore.goldak`; the symmetric one (c_f = c_r, f = 1) is a
product of Gaussians with the exact image solution `verification.exact.box3d`.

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
    return Source("goldak", P_WELD, start, path=(Leg(1.0, (V, 0.0, 0.0)),), width=A, depth=B,
                  front=front, rear=rear, fractions=fractions)


def _block(sid, title, material, source, refs, notes, formulation="pairwise") -> Scene:
    return scene(sid, title, CHAPTER, "beyond the thesis (3D)", material, BLOCK,
                 boundaries=INSULATED, sources=[source], end=1.0, dt=DT,
                 outputs=[0.5], resolution=RES, notes=[*notes, RUN_NOTE],
                 references=refs, formulation=formulation)


def scenes() -> list[Scene]:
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
    return out
