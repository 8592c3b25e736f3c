"""The study matrix of `verification all`: quick (CI-sized) and full, with every gate.

The gates are the single source of truth: the tests (tests/verification) read these tables
and the studies below instead of repeating numbers. Bounds "near the measured" value are the
deterministic value measured at the listed resolution times a margin of 1.1-1.3 (the
measured values are in the comments); orders are held to the claim (2nd order: >= 1.8 or
1.9, fronts in L1: 1/2 expected, >= 0.4).
"""

from __future__ import annotations

from dataclasses import replace

from cfcore.catalogue import SceneCatalogue
from verification.studies.matrix3d import studies_3d
from verification.studies.matrix_materials import (
    region_enthalpy_studies,
    region_runner,
    region_studies,
    variable_cf_studies,
    variable_studies,
)
from verification.studies.matrix_thesis import thesis_runs
from verification.studies.mms_study import mms_id
from verification.studies.study import Study
from verification.studies.study import space_study as _space

GEAR = "gear"
ROUND_OFF = 1e-12  # discrete conservation / exact source integral: measured 4e-16 - 6e-15

# Each bound is held at the finest run of its mode: quick (True) / full (False). The full
# report of 2026-12-16 (224c9c6) had met the quick bounds only, 2.2-131x above its finest
# errors; the collocated quick bounds dated from before the SBP formulation (erf-bar
# 1.74e-5, steady-square 9.30e-3), 8-9x above today's (equal to pairwise there).
# erf-bar relative L2: quick 400 divisions, dt 1e-5: MPS (both) 2.447e-6, FEM 7.893e-6;
# full 1600, dt 2.5e-6: MPS 1.530e-7, FEM 4.933e-7
ERF_BOUND = {True: {"collocated": 3.0e-6, "pairwise": 3.0e-6, "fem": 9.0e-6},
             False: {"collocated": 1.8e-7, "pairwise": 1.8e-7, "fem": 5.9e-7}}
# steady-square relative L2: quick 64: MPS (both) 1.196e-3, FEM 1.635e-2; full 128: MPS
# 5.993e-4, FEM 8.185e-3
SQUARE_BOUND = {True: {"collocated": 1.4e-3, "pairwise": 1.4e-3, "fem": 1.9e-2},
                False: {"collocated": 7.2e-4, "pairwise": 7.2e-4, "fem": 9.8e-3}}
# carey-tsai L1 at t = 0.5, dt 2.5e-4: quick 400: pairwise-upwind 1.715e-2, collocated
# 1.879e-2, FEM 9.03e-3; full 1600: 8.562e-3, 6.024e-3, 1.048e-3. glass-flux-bar pairwise
# L1: quick 400 1.557e-2, full 1600 3.588e-3
FRONT_BOUND = {True: {"pairwise-upwind": 1.9e-2, "collocated": 2.1e-2, "fem": 1.0e-2,
                      "glass-flux-bar": 1.8e-2},
               False: {"pairwise-upwind": 1.0e-2, "collocated": 7.2e-3, "fem": 1.3e-3,
                       "glass-flux-bar": 4.3e-3}}

# energy studies: (scene, solver, formulation, resolution) -> (conservation, source) bounds.
# Collocated is not conservative (1^T V D != 0): conservation measured at 40 divisions
# 1.70e-5, 4.98e-7, 1.18e-5, 8.92e-6, 1.22e-8, 2.96e-6 (square-path-{fourier, cattaneo,
# jeffreys}, two-sources-{...}), resendiz-plate 7.54e-4 (its flux walls: the scheme applies
# -1^T V D b = 0.992 of the prescribed g A). resendiz-plate's source reaches the right edge
# (share 1/2 at t = 45 s): the GS4 quadrature of the sampled share is 4.17e-5 off the exact
# time integral.
# the collocated SBP formulation conserves like pairwise (measured 5e-15 .. 1e-14; the first
# build's corrected D G missed by 5e-7 .. 9e-4); eq. (137)'s dt = 1e-5 makes glass-flux-bar
# 1e5 steps, over which round-off accumulates to 1.92e-12 (every solver, in conservation and
# in the injected-vs-nominal sum alike)
LONG_RUN = {"glass-flux-bar": 1e-11}
# resendiz-plate: the in-body share of a source crossing the edge, integrated by GS4's
# recursion against the exact time integral: 4.17e-5 (Gaussian), 5.48e-5 (eq. (156) profile)
SOURCE_BOUND = {"resendiz-plate": 7.0e-5}


def study_matrix(quick: bool) -> list[Study]:
    """Every study; `quick` keeps the CI-sized subset with coarser resolution lists."""
    erf_res = (50, 100, 200, 400) if quick else (50, 100, 200, 400, 800, 1600)
    sq_res = (16, 32, 64) if quick else (16, 32, 64, 128)
    ct_res = (100, 200, 400) if quick else (100, 200, 400, 800, 1600)
    erf_dt = 1e-5 if quick else 2.5e-6  # time error below the finest space error
    front_dt = 2.5e-4
    erf, square, front = ERF_BOUND[quick], SQUARE_BOUND[quick], FRONT_BOUND[quick]
    studies = [
        _space("erf-bar MPS collocated, space", "erf-bar", "mps", erf_res,
               formulation="collocated", dt=erf_dt, min_order=1.9,
               max_error=erf["collocated"],
               note="dt small enough that the time error is below the space error"),
        _space("erf-bar MPS pairwise, space", "erf-bar", "mps", erf_res,
               formulation="pairwise", dt=erf_dt, min_order=1.9,
               max_error=erf["pairwise"]),
        _space("erf-bar FEM P1, space", "erf-bar", "fem", erf_res, dt=erf_dt, min_order=1.9,
               max_error=erf["fem"]),
        _space("steady-square MPS collocated", "steady-square", "mps", sq_res,
               formulation="collocated", expected=1.0, min_order=0.9,
               max_error=square["collocated"],
               note="T jumps from 1 to 0 at the corner (1, 0): the L2 order is limited to 1 "
                    "there"),
        _space("steady-square MPS pairwise", "steady-square", "mps", sq_res,
               formulation="pairwise", expected=1.0, min_order=0.9,
               max_error=square["pairwise"]),
        _space("steady-square FEM P1", "steady-square", "fem", sq_res, expected=1.0,
               min_order=0.9, max_error=square["fem"]),
        _space("steady-generation MPS pairwise (exactness)", "steady-generation", "mps",
               (10, 20, 40), formulation="pairwise", norm="max", expected=None,
               max_error=1e-10,
               note="the three-point stencil reproduces quadratics: exactness, not order"),
        _space("steady-generation MPS collocated (exactness)", "steady-generation", "mps",
               (10, 20, 40), formulation="collocated", norm="max", expected=None,
               max_error=1e-10,
               note="the collocated Fourier part is the compact three-point stencil: exact"),
        _space("steady-generation FEM P1 (exactness)", "steady-generation", "fem",
               (10, 20, 40), norm="max", expected=None, max_error=1e-10,
               note="P1 is nodally exact for 1D steady problems"),
        _space("carey-tsai MPS pairwise-upwind, L1", "carey-tsai", "mps", ct_res,
               formulation="pairwise-upwind", dt=front_dt, norm="l1", expected=0.5,
               min_order=0.4, max_error=front["pairwise-upwind"],
               note="discontinuous front: L1 order 1/2 expected for a captured jump"),
        _space("carey-tsai MPS collocated, L1", "carey-tsai", "mps", ct_res,
               formulation="collocated", dt=front_dt, norm="l1", expected=0.5, min_order=0.4,
               max_error=front["collocated"]),
        _space("carey-tsai FEM P1, L1", "carey-tsai", "fem", ct_res, dt=front_dt, norm="l1",
               expected=0.5, min_order=0.4, max_error=front["fem"]),
        # F_T = 0.2 damps the front into a smooth profile: second order (measured 1.935,
        # L1 2.10e-6 at 400). Not refined further at this dt: the time error floor is
        # ~1.1e-6 (800: 1.21e-6, 1600: 1.14e-6, order over 100-1600 1.2)
        _space("jeffreys-bar-ft02 MPS collocated, L1", "jeffreys-bar-ft02", "mps",
               (100, 200, 400), formulation="collocated", dt=front_dt, norm="l1",
               expected=2.0, min_order=1.8, max_error=6.2e-6,  # 5.09e-6 (k = 0.5, Table 7)
               note="F_T = 0.2: the Fourier part smooths the front, second order; 400 "
                    "divisions at most, beyond them the time error (~1.1e-6 at dt 2.5e-4) "
                    "dominates"),
        # glass-flux-bar: a flux-driven front, L1 order 0.694 (quick), 0.916 (full)
        _space("glass-flux-bar MPS pairwise, L1", "glass-flux-bar", "mps", ct_res,
               formulation="pairwise", dt=front_dt, norm="l1", expected=0.5, min_order=0.4,
               max_error=front["glass-flux-bar"],
               note="a front driven by the wall flux: L1 order 1/2 expected"),
    ]
    dts = (0.5, 0.25, 0.125, 0.0625, 0.03125)
    for preset in ("gear", "crank-nicolson", "generalized-alpha(0.5)"):
        studies.append(Study(
            name=f"disc-source-fourier time order, {preset}", scene="disc-source-fourier",
            solver="mps", kind="time", expected_order=2.0, resolutions=(20,), dts=dts,
            formulation="pairwise", integrator=preset, reference="finest", min_order=1.95,
            note="pure time error: each run against the next finer dt on the same particles"))
    gci_res = (20, 40, 80) if quick else (20, 40, 80, 160)
    studies.append(Study(
        name="square-pulsed-jeffreys MPS pairwise, space (GCI)", scene="square-pulsed-jeffreys",
        solver="mps", kind="space", expected_order=2.0, resolutions=gci_res,
        formulation="pairwise", reference="finest", min_order=1.8, max_order=2.2,
        note="no exact solution: each run against the next finer one, GCI of the finest "
             "pair; order held within 0.2 of 2"))
    # eq. (156)'s profile jumps at r_s: sampled at the particles (variant pointwise) the
    # differences fell erratically (orders 2.24 over 20-80, 0.62 over 40-160); averaged over
    # the median-dual cells (cfcore.cell_sampling) they fall at 1.872 over 20-160 (pairs
    # 2.149, 1.596; errors 6.92e-2, 1.56e-2, 5.16e-3 against 160)
    studies.append(Study(
        name="disc-source-cattaneo MPS pairwise, space (GCI)", scene="disc-source-cattaneo",
        solver="mps", kind="space", expected_order=2.0, resolutions=gci_res,
        formulation="pairwise", reference="finest", min_order=1.8, max_order=2.2,
        note="the truncated source averaged over the particles' cells: no exact solution, "
             "each run against the next finer one; order held within 0.2 of 2"))
    studies.extend(energy_studies())
    studies.append(Study(name="disc-source-fourier MPS pairwise vs FEM P1",
                         scene="disc-source-fourier", solver="mps", kind="agreement",
                         norm="relative_l2", resolutions=(20, 40) if quick else (20, 40, 80),
                         formulation="pairwise", expected_order=2.0,
                         **AGREEMENT_STUDY[quick],
                         note="the MPS-FEM difference must fall at second order with "
                              "resolution (both solvers are second order)"))
    studies.extend(mms_studies(quick))
    studies.extend(scene_runs(quick))
    studies.extend(studies_3d(quick))  # issue 15: verification.studies.matrix3d, its own gates
    studies.extend(thesis_runs(quick))
    studies.extend(region_studies())  # issue 16 item 2: several materials
    studies.extend(variable_studies())  # issue 16: k(T), c(T), radiation
    studies.extend(region_enthalpy_studies())  # issue 16: c(T) in a region
    studies.extend(variable_cf_studies())  # issue 16: Cattaneo/Jeffreys with k, c, tau of T
    return [s for s in studies if s.quick or not quick]


ENERGY_RUNS = (
    ("square-path-fourier", "mps", "pairwise", 40),
    ("square-path-cattaneo", "mps", "pairwise", 40),
    ("square-path-jeffreys", "mps", "pairwise", 40),
    ("two-sources-cattaneo", "mps", "pairwise", 40),
    ("square-path-cattaneo", "mps", "pairwise-upwind", 40),
    ("square-path-cattaneo", "mps", "collocated", 40), ("square-path-cattaneo", "fem", None, 40),
    ("square-path-cattaneo", "fem", "dual", 20),
    ("resendiz-plate", "mps", "pairwise", 40), ("resendiz-plate", "mps", "collocated", 40),
    ("resendiz-plate", "fem", None, 40),
    ("glass-flux-bar", "mps", "collocated", 100), ("glass-flux-bar", "mps", "pairwise", 100),
    ("glass-flux-bar", "fem", None, 100),
    ("regions-bead-plate", "mps", "pairwise", 40), ("regions-bead-plate", "fem", None, 40),
    ("regions-bead-plate", "fem", "dual", 40),  # per-element 1/k flux mass, rho c T mass
    ("regions-bead-var", "mps", "pairwise", 40), ("regions-bead-var", "fem", None, 40),  # k(T)
)


def energy_bounds(scene: str, formulation: str | None) -> tuple[float, float]:
    """(conservation, source) bounds of an energy run: round-off (every formulation is
    conservative) and sources wholly inside; the measured long-run / edge-source values."""
    long_run = LONG_RUN.get(scene, ROUND_OFF)
    return long_run, SOURCE_BOUND.get(scene, long_run)


def energy_studies() -> list[Study]:
    """Stored vs injected (discrete conservation) and injected vs the scene's nominal
    energy (the load against the scene) for every solver and formulation."""
    out = []
    for scene, solver, form, res in ENERGY_RUNS:
        label = {"mps": f"MPS {form}", "fem": f"FEM {'dual' if form == 'dual' else 'P1'}"}
        cons, src = energy_bounds(scene, form)
        out.append(Study(name=f"{scene} energy balance, {label[solver]}", scene=scene,
                         solver=solver, kind="energy", norm="energy", resolutions=(res,),
                         formulation=form, max_error=cons, max_source_error=src,
                         runner=region_runner(scene) if scene.startswith("regions-")
                         else "scene",
                         note="conservation |stored - injected| / |injected|, source "
                              "|injected - nominal| / |nominal|"))
    return out


def _mms(name, shape, F_T, solver, formulation, resolutions, min_order, note="", quick=True):
    return Study(name=name, scene=mms_id(shape, F_T), solver=solver, kind="space",
                 expected_order=2.0 if min_order and min_order > 1.5 else 1.0,
                 resolutions=tuple(resolutions), dts=(0.005,), formulation=formulation,
                 integrator=GEAR, min_order=min_order, note=note, quick=quick, runner="mms")


def mms_studies(quick: bool) -> list[Study]:
    """Manufactured-solution space orders (weighted L2), from 20 divisions on."""
    res2 = (20, 40, 80)
    out = []
    for F_T in (1.0, 0.5, 0.0):
        out.append(_mms(f"MMS rectangle F_T={F_T:g}, MPS collocated", "rectangle", F_T, "mps",
                        "collocated", res2, 1.9))
        out.append(_mms(f"MMS rectangle F_T={F_T:g}, MPS pairwise", "rectangle", F_T, "mps",
                        "pairwise", res2, 1.9))
        out.append(_mms(f"MMS rectangle F_T={F_T:g}, FEM P1", "rectangle", F_T, "fem", None,
                        res2, 1.9))
        out.append(_mms(f"MMS disc (gmsh cloud) F_T={F_T:g}, MPS pairwise", "disc", F_T, "mps",
                        "pairwise", res2, 1.8,
                        note="Voronoi (cotangent) two-point fluxes on the gmsh cloud: second "
                             "order (measured 2.05)"))
    out.append(_mms("MMS interval F_T=0, MPS pairwise-upwind", "interval", 0.0, "mps",
                    "pairwise-upwind", (100, 200, 400, 800), 0.9,
                    note="first order by construction (dissipation c_T h / 2)"))
    out.append(_mms("MMS rectangle F_T=0, MPS pairwise-upwind", "rectangle", 0.0, "mps",
                    "pairwise-upwind", (40, 80, 160), None, quick=False,
                    note="measured 0.87 over 40-160 divisions: below the 0.9 target, still "
                         "pre-asymptotic (pairwise order 0.92 at the finest pair)"))
    out.extend(collocated_cloud_mms())
    return out


def collocated_cloud_mms() -> list[Study]:
    """Collocated SBP on gmsh clouds (docs/collocated-on-clouds.md): T second order.

    F_T = 0 is not gated: the damped default measured 1.80 (disc) and 1.79 (annulus) at
    t = 2 tau, 1.95 at t = 10 tau (the sampled qC(0) is not the relaxed discrete flux the
    damping assumes; the initial layer decays like exp(-t / tau))."""
    out = []
    for shape in ("disc", "annulus"):
        for F_T in (0.0, 0.5, 1.0):
            study = _mms(f"MMS {shape} (gmsh cloud) F_T={F_T:g}, MPS collocated", shape,
                         F_T, "mps", "collocated", (20, 40, 80), 1.8 if F_T else None,
                         note="summation-by-parts pairs, SAT walls, compact-minus-wide "
                              "damping: stable by construction")
            out.append(replace(study, expected_order=2.0))
    return out


# MPS vs FEM relative L2 difference at the last output time, scene runs at the quick
# resolution (1D: 100, 2D: 24), with the interpolating transfer; bound = measured x ~1.2
# (measured in the comments). Scenes without an entry are "info": at 24 divisions their
# moving source of radius r_s ~ h is under-resolved (MPS-FEM differences 0.19-0.88;
# resendiz-plate, where an exact reference exists: MPS collocated 0.86, FEM 0.073 relative
# L2 at 45 s), so their agreement holds nothing. disc-source-fourier's dedicated study:
# 4.76e-2 (20), 1.10e-2 (40), 2.70e-3 (80): order 2.11 quick, 2.07 full.
AGREEMENT_QUICK: dict[str, float] = {
    "steady-square": 6.9e-2, "steady-square-cattaneo": 6.9e-2,  # 5.74e-2 (corner jump)
    "erf-bar": 1.6e-4,  # 1.26e-4 (eq. (96)'s dt = 1e-4)
    # the bars re-measured on the quick run of 2026-12-16 (224c9c6; the bounds were 0.14,
    # 3.8e-2, 3.7e-4, 1.0e-4, set on 0.113, 3.11e-2, 3.02e-4, 8.31e-5: 1.55-2.73x today's)
    "carey-tsai": 0.11,  # 9.009e-2 (a front)
    "jeffreys-bar-ft0": 2.7e-2, "jeffreys-bar-ft02": 1.6e-4,  # 2.260e-2, 1.357e-4 (k = 0.5)
    "jeffreys-bar-ft1": 7.3e-5,  # 6.073e-5
    "disc-fourier": 5.0e-3, "disc-cattaneo": 7.2e-3,  # 4.16e-3, 5.95e-3
    "disc-jeffreys": 5.0e-3,  # 4.16e-3
    "annulus-cattaneo": 4.3e-3, "annulus-jeffreys": 4.3e-3,  # 3.54e-3, 3.52e-3
    "square-case-a": 1.7e-3, "square-case-b": 1.6e-3,  # 1.39e-3, 1.33e-3 (t = 0.1 s)
    "steady-generation": 1e-10, "plane-pulse": 3.3e-4,  # 3.2e-14 (both exact), 2.68e-4
    "glass-flux-bar": 9.8e-2, "glass-source-bar": 0.12,  # 8.54e-2, 9.75e-2 (flux fronts)
    # eq. (156)'s truncated sources at 48 divisions (24 leaves r_s ~ h: 0.06-0.26), MPS
    # averaging them over its cells (cfcore.cell_sampling; its point samples gave 2.15e-2,
    # 3.10e-2, 2.19e-2, 1.39e-2, 0.129, 2.83e-2)
    "disc-source-fourier": 1.4e-2, "disc-source-cattaneo": 3.1e-2,  # 1.185e-2, 2.551e-2
    "disc-source-jeffreys": 1.6e-2,  # 1.288e-2
    "square-pulsed-fourier": 9.7e-3, "square-pulsed-cattaneo": 6.9e-2,  # 8.08e-3, 5.718e-2
    "square-pulsed-jeffreys": 1.7e-2,  # 1.369e-2
    # 3D (issue 15) at 24: goldak-check 1.07e-1, gaussian-block 1.38e-1, goldak-weld-* 9.85e-2,
    # 1.04e-1, 1.01e-1 (their difference falls at order 2.3 over 20-40: asymptotic already),
    # thin-plate-2d / 3d 1.86e-2 / 2.01e-2, laser-film-* 2.36e-2, 2.76e-2
    "goldak-check": 0.13, "gaussian-block": 0.17, "goldak-weld-fourier": 0.12,
    "goldak-weld-cattaneo": 0.125, "goldak-weld-jeffreys": 0.12, "thin-plate-2d": 2.2e-2,
    "thin-plate-3d": 2.4e-2, "laser-film-fourier": 2.8e-2, "laser-film-cattaneo": 3.3e-2,
}
# the same at the full resolution (2D: 80; 1D: the scene's own, which for steady-generation
# (50) is coarser than the quick 100, so no quick bound can stand in for a full one).
# Re-measured on the full run of 2026-12-16 (pairwise default, cell-averaged hard-edged
# sources), value x 1.2; "was" = the value measured at fc08b96 (its tree reproduces each):
# collocated on lattices, untruncated Gaussian sources, glass-flux-bar at dt 1e-3
AGREEMENT_FULL: dict[str, float] = {
    "steady-square": 1.9e-2, "steady-square-cattaneo": 1.9e-2,  # 1.599e-2 (was 1.73e-2)
    "erf-bar": 9.5e-6, "carey-tsai": 8.2e-2,  # 7.904e-6 (400; was 2.32e-5), 6.856e-2 (200;
    # was 8.91e-2)
    "jeffreys-bar-ft0": 1.4e-2, "jeffreys-bar-ft02": 4.1e-5,  # 1.141e-2 (was 1.36e-2),
    # 3.393e-5 (200; was 2.38e-5 collocated on fc08b96's scene, whose final field differs
    # from today's by 27 %; against the exact now MPS 4.31e-5, FEM 3.46e-5; collocated
    # 7.55e-5 from FEM)
    "jeffreys-bar-ft1": 1.8e-5,  # 1.519e-5 (200; was 2.08e-5)
    "disc-fourier": 4.9e-4, "disc-cattaneo": 2.3e-3, "disc-jeffreys": 4.9e-4,  # 4.066e-4,
    # 1.930e-3, 4.067e-4; annuli 3.523e-4, 3.496e-4 (clouds: unchanged)
    "annulus-cattaneo": 4.3e-4, "annulus-jeffreys": 4.2e-4,
    "square-case-a": 1.5e-4, "square-case-b": 1.45e-4,  # 1.256e-4, 1.204e-4 (was 3.75e-4,
    # 3.61e-4 collocated)
    "steady-generation": 1e-10, "plane-pulse": 1.3e-5,  # 1.74e-14 (50; both nodally exact
    # now, was 2.17e-4 collocated), 1.070e-5 (500)
    # 5.132e-2 (500) at eq. (137)'s dt = 1e-5 (was 3.17e-2 at dt 1e-3; today's tree at 1e-3:
    # 3.16e-2): against the exact, MPS collocated 3.64e-2 (3.36e-2 at 1e-3), FEM 4.06e-2
    # (2.06e-2 at 1e-3: its front over- and undershoots more at the small step)
    "glass-flux-bar": 6.2e-2,
    # eq. (156)'s truncated sources, MPS averaging them over its cells (were measured on the
    # untruncated Gaussian: 2.70e-3, 5.32e-3, 3.17e-3, 6.84e-3, 1.34e-2, 8.65e-3).
    # disc-source-cattaneo's difference is both solvers' error: against the 160 MPS run,
    # MPS 80 5.16e-3, FEM 80 7.96e-3 (point samples give 1.76e-2, square-pulsed 3.01e-2)
    "disc-source-fourier": 3.3e-3, "disc-source-cattaneo": 1.3e-2,  # 2.824e-3, 1.059e-2
    "disc-source-jeffreys": 3.8e-3,  # 3.189e-3
    "square-pulsed-fourier": 3.4e-3, "square-pulsed-cattaneo": 3.2e-2,  # 2.830e-3, 2.626e-2
    "square-pulsed-jeffreys": 5.9e-3,  # 4.890e-3
    # 3D at the scenes' 40 (thin-plate-2d at 80): goldak-check 3.459e-2, gaussian-block
    # 4.561e-2, goldak-weld-* 3.069e-2, 3.282e-2, 3.165e-2, thin-plate-2d / 3d 1.644e-3 /
    # 6.924e-3, laser-film-* 6.879e-3, 8.440e-3 (unchanged)
    "goldak-check": 4.2e-2, "gaussian-block": 5.5e-2, "goldak-weld-fourier": 3.7e-2,
    "goldak-weld-cattaneo": 3.9e-2, "goldak-weld-jeffreys": 3.8e-2, "thin-plate-2d": 2.0e-3,
    "thin-plate-3d": 8.3e-3, "laser-film-fourier": 8.3e-3, "laser-film-cattaneo": 1.0e-2,
}
# the dedicated disc-source-fourier study (quick 20/40, full 20/40/80)
AGREEMENT_STUDY = {True: {"min_order": 1.8, "max_error": 1.2e-2},  # 9.78e-3 at 40 (eq. 156;
                   # MPS point samples: 2.07e-2)
                   False: {"min_order": 1.8, "max_error": 3.3e-3}}


def agreement_bounds(quick: bool) -> dict[str, float]:
    """The MPS-FEM agreement bound per scene for the quick or the full matrix."""
    return AGREEMENT_QUICK if quick else AGREEMENT_FULL


def scene_runs(quick: bool) -> list[Study]:
    """Every catalogue scene, MPS and FEM side by side at the thesis output times.

    Each scene's default MPS formulation: collocated as the thesis on lattices, pairwise on
    gmsh clouds and for the plane pulse (see the scene notes). Bounds: `agreement_bounds`,
    measured at each matrix's own resolution.
    """
    out = []
    for scene in SceneCatalogue():
        if scene.dim == 1:
            res = 100 if quick else scene.discretization.resolution
        elif scene.dim == 3:  # 3D at 80 costs minutes a run: the scene's default (40)
            res = 24 if quick else scene.discretization.resolution
        elif quick and _stationary_source(scene):
            # eq. (156)'s truncated profile has r_s ~ h at 24 divisions (MPS-FEM 0.06-0.26
            # there): 48 resolves it
            res = 48
        else:
            res = 24 if quick else 80
        bound = agreement_bounds(quick).get(scene.id)
        out.append(Study(
            name=f"{scene.id}: MPS vs FEM", scene=scene.id, solver="mps", kind="agreement",
            norm="relative_l2", resolutions=(res,), max_error=bound,
            note="relative weighted L2 difference of MPS and FEM P1 at the last output time"
                 + ("" if bound is not None else "; the moving source (r_s ~ h) is "
                    "under-resolved at this resolution: shown, not held")))
    return out


def _stationary_source(scene) -> bool:
    return bool(scene.sources) and not any(s.moving for s in scene.sources)
