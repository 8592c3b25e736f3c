"""The 3D block of the study matrix (issue 15): cube MMS orders, Goldak against the image sum,
energy against the nominal P t. Gates at the claims; the measured values are in comments.

Resolutions are small because a 3D direct factorisation grows fast (loaded 2-core machine:
FEM P1 MMS at 24^3 took 27 s, the Goldak check at 80 took MPS 69 s, FEM 337 s).
"""

from __future__ import annotations

from verification.studies.mms_study import mms_id
from verification.studies.study import Study

GEAR = "gear"
ROUND_OFF = 1e-9  # stored - injected: measured 1e-16 - 2e-14 on every 3D scene
# cube MMS relative L2 at 8, 16, 24 (F_T = 1): MPS pairwise 5.78e-3, 1.46e-3, 6.52e-4
# (fit 1.99), collocated 1.34e-1, 3.10e-2, 1.36e-2 (fit 2.09), FEM P1 3.13e-2, 8.34e-3,
# 3.75e-3 (fit 1.93); F_T = 0 at 8, 16: MPS pairwise 7.82e-3, 1.96e-3 (1.99), FEM P1
# 3.61e-2, 1.07e-2 (1.76, pre-asymptotic; 24 not measured: 260k mixed unknowns)
CUBE = (8, 16, 24)
# goldak-check relative L2 at t = 1 s at 20, 40, 80: MPS pairwise 1.24e-1, 2.02e-2, 5.85e-3;
# FEM P1 7.34e-2, 2.05e-2, 5.46e-3 (dt 0.02 s Gear)
GOLDAK_BOUND = {True: 2.5e-2, False: 2.0e-2}  # quick (finest 40) / full (finest 80, issue)


def _cube(name, F_T, solver, formulation, resolutions, min_order=1.9, note="", quick=True):
    return Study(name=name, scene=mms_id("box", F_T), solver=solver, kind="space",
                 expected_order=2.0, resolutions=tuple(resolutions), dts=(0.005,),
                 formulation=formulation, integrator=GEAR, min_order=min_order, note=note,
                 quick=quick, runner="mms")


def studies_3d(quick: bool) -> list[Study]:
    """The 3D studies; `quick` keeps the CI-sized subset."""
    goldak_res = (20, 40) if quick else (20, 40, 80)
    out = [
        _cube("MMS cube F_T=1, MPS pairwise", 1.0, "mps", "pairwise", CUBE),
        _cube("MMS cube F_T=1, MPS collocated", 1.0, "mps", "collocated",
              CUBE[:2] if quick else CUBE),  # 24: 78 s (the wide 3D stencil factorised)
        _cube("MMS cube F_T=1, FEM P1", 1.0, "fem", None, CUBE),
        _cube("MMS cube F_T=0, MPS pairwise", 0.0, "mps", "pairwise", CUBE[:2] if quick
              else CUBE),
        _cube("MMS cube F_T=0, FEM P1", 0.0, "fem", None, CUBE, quick=False,
              note="measured 1.76 over 8-16 (pre-asymptotic); 24 costs 260k mixed unknowns"),
    ]
    for solver in ("mps", "fem"):
        out.append(Study(
            name=f"goldak-check {solver.upper()} vs the image sum, space", scene="goldak-check",
            solver=solver, kind="space", expected_order=2.0, resolutions=goldak_res,
            formulation="pairwise" if solver == "mps" else None, min_order=1.8,
            max_error=GOLDAK_BOUND[quick],
            note="symmetric Goldak on the top face, 10 mm/s: verification.exact.box3d"))
    for model in ("fourier", "cattaneo", "jeffreys"):
        for solver in ("mps", "fem"):
            out.append(Study(
                name=f"goldak-weld-{model} energy balance, {solver.upper()}",
                scene=f"goldak-weld-{model}", solver=solver, kind="energy", norm="energy",
                resolutions=(20,), formulation="pairwise" if solver == "mps" else None,
                # the solvers renormalise Goldak to P; its in-box share (erf products)
                # misses the tail beyond the block: source_error 1.66e-10 measured (MPS, 20)
                max_error=ROUND_OFF, max_source_error=1e-9))
    return [s for s in out if s.quick or not quick]
