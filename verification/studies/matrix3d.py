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
# (fit 1.99), collocated 5.78e-3, 1.46e-3, 6.52e-4 (fit 1.99; the wide Fourier part gave
# 1.34e-1, 3.10e-2, 1.36e-2 before the compact one became the lattice default), FEM P1
# 3.13e-2, 8.34e-3, 3.75e-3 (fit 1.93); F_T = 0 at 8, 16: MPS pairwise 7.82e-3, 1.96e-3
# (1.99), FEM P1 3.61e-2, 1.07e-2 (1.76, pre-asymptotic). FEM P1 F_T = 0 full: 3.61e-2,
# 1.07e-2, 4.89e-3, 2.78e-3 at 8, 16, 24, 32 (pairwise 1.76, 1.93, 1.97; fit 1.81 over
# 8-24, 1.94 over 16-32; 32: 626k mixed unknowns, 45 s); dt halved at 24 moves the error
# by 1.1 % (4.89e-3 -> 4.83e-3), so the low 8-16 slope is the space error's pre-asymptotic
# range, not time error
CUBE = (8, 16, 24)
CUBE_FT0_FEM = (16, 24, 32)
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
              CUBE[:2] if quick else CUBE),  # 24: 117 s CPU, 100 s of it the SBP pairs'
        # CHOLMOD factor (mps.sbp), which F_T = 1 never uses: they are built on first use
        # now (mps.deferred; the study 160.5 -> 41.9 s CPU); on a lattice at F_T = 1 the
        # run is the pairwise Laplacian's: 5.78e-3, 1.46e-3, 6.52e-4 (fit 1.99)
        _cube("MMS cube F_T=1, FEM P1", 1.0, "fem", None, CUBE),
        _cube("MMS cube F_T=0, MPS pairwise", 0.0, "mps", "pairwise", CUBE[:2] if quick
              else CUBE),
        _cube("MMS cube F_T=0, FEM P1", 0.0, "fem", None, CUBE_FT0_FEM, quick=False,
              note="16-24-32: 8 is pre-asymptotic (8-16 pairwise 1.76)"),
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
    out += thin_plate(quick) + weld_agreement(quick) + laser_film(quick)
    return [s for s in out if s.quick or not quick]


# goldak-weld-* MPS pairwise vs FEM P1, relative L2 difference at t = 1 s, at 20, 24, 32, 40:
# fourier 1.54e-1, 9.85e-2, 5.62e-2, 3.07e-2 (fit 2.27); cattaneo 1.59e-1, 1.04e-1, 5.95e-2,
# 3.28e-2 (2.23); jeffreys 1.56e-1, 1.01e-1, 5.77e-2, 3.17e-2 (2.25); wall at 40: MPS < 2 s,
# FEM 8-15 s (30k / 123k unknowns, Cattaneo)
WELD_AGREEMENT = {"fourier": 3.7e-2, "cattaneo": 3.9e-2, "jeffreys": 3.8e-2}  # at 40


def weld_agreement(quick: bool) -> list[Study]:
    """MPS vs FEM on the Goldak weld pass (the field carried by `cfcore.transfer`)."""
    res = (20, 40) if quick else (20, 24, 32, 40)
    return [Study(name=f"goldak-weld-{m} MPS vs FEM, space", scene=f"goldak-weld-{m}",
                  solver="mps", kind="agreement", resolutions=res, formulation="pairwise",
                  min_order=1.8, max_error=bound,
                  note="the MPS-FEM difference converges at second order (both do)")
            for m, bound in WELD_AGREEMENT.items()]


# laser-film-*: stored - injected 1e-16 - 7e-13, injected - nominal 6.8e-13 (20-80, MPS and
# FEM). MPS vs FEM at 20, 40: fourier 2.68e-2, 6.88e-3 (1.96); cattaneo 3.32e-2, 8.44e-3
# (1.98). Successive differences at 20-40-80 (cattaneo): MPS 1.68e-2, 4.76e-3 (1.82), FEM
# 1.01e-2, 2.75e-3 (1.88); 80 costs MPS 48 s, FEM 93 s. Fourier vs Cattaneo at 40: relative
# L2 7.5e-2, peak 183 K vs 197 K (MPS): the lag's effect is 10x the discretisation error
LASER_AGREEMENT = {"fourier": 8.3e-3, "cattaneo": 1.0e-2}
LASER_FINEST = {"mps": 5.7e-3, "fem": 3.3e-3}


def laser_film(quick: bool) -> list[Study]:
    """Laser on a thin film: energy to 1e-10, MPS vs FEM, the Cattaneo run under refinement."""
    out = [Study(name=f"laser-film-{m} energy balance, {solver.upper()}",
                 scene=f"laser-film-{m}", solver=solver, kind="energy", norm="energy",
                 resolutions=(20,), formulation="pairwise" if solver == "mps" else None,
                 max_error=1e-10, max_source_error=1e-10)
           for m in LASER_AGREEMENT for solver in ("mps", "fem")]
    out += [Study(name=f"laser-film-{m} MPS vs FEM, space", scene=f"laser-film-{m}",
                  solver="mps", kind="agreement", resolutions=(20, 40), formulation="pairwise",
                  min_order=1.8, max_error=bound)
            for m, bound in LASER_AGREEMENT.items()]
    out += [Study(name=f"laser-film-cattaneo {solver.upper()} successive refinements",
                  scene="laser-film-cattaneo", solver=solver, kind="space",
                  reference="finest", expected_order=2.0, resolutions=(20, 40, 80),
                  formulation="pairwise" if solver == "mps" else None, min_order=1.7,
                  max_error=bound, quick=False)
            for solver, bound in LASER_FINEST.items()]
    return out


# thin plate, d_23 = mid-plane of the 3D run minus the 2D run (relative L2) at 20, 40, 80:
# MPS pairwise 1.38e-15, 5.40e-15, 2.45e-10 (the 7-point lattice stencil on a z-uniform
# field is the 2D 5-point one; at 80 the 16.6k-unknown system goes to the cost model's
# Jacobi CG: its tolerance; forced SuperLU gives 2.13e-14); FEM P1
# 1.40e-3, 1.37e-4, 9.47e-6 (pairwise 3.36, 3.85). The same runs against the exact image
# sum: MPS 2D = 3D 1.72e-2, 4.38e-3, 1.85e-3; FEM 2D 1.80e-2, 3.91e-3, 1.14e-3, FEM 3D
# 2.00e-2, 4.43e-3, 1.25e-3
THIN_PLATE = {("mps", True): 1e-12, ("mps", False): 1e-9,
              ("fem", True): 1.7e-4, ("fem", False): 1.2e-5}


def thin_plate(quick: bool) -> list[Study]:
    """The 2D/3D thin-plate consistency studies (`verification.studies.consistency`)."""
    res = (20, 40) if quick else (20, 40, 80)
    return [Study(
        name=f"thin plate 2D vs 3D mid-plane, {solver.upper()}", scene="thin-plate-3d",
        partner="thin-plate-2d", solver=solver, kind="consistency", resolutions=res,
        formulation="pairwise" if solver == "mps" else None,
        min_order=1.9 if solver == "fem" else None, max_error=THIN_PLATE[solver, quick],
        note="through-thickness Gaussian in a 1 mm box against the 2D plate; d_23 must stay "
             "within the runs' own errors against the exact image sum")
        for solver in ("mps", "fem")]
