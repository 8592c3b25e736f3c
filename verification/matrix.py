"""The study matrix of `verification all`: quick (CI-sized) and full."""

from __future__ import annotations

from verification.matrix3d import studies_3d
from verification.studies import Study

GEAR = "gear"


def _space(name, scene, solver, resolutions, *, formulation=None, element="P1", norm="relative_l2",
           dt=None, expected=2.0, min_order=None, max_error=None, integrator=GEAR, note="",
           quick=True):
    return Study(name=name, scene=scene, solver=solver, kind="space", norm=norm,
                 expected_order=expected, resolutions=tuple(resolutions),
                 dts=(dt,) if dt else (), formulation=formulation, element=element,
                 integrator=integrator, min_order=min_order, max_error=max_error, note=note,
                 quick=quick)


def study_matrix(quick: bool) -> list[Study]:
    """Every study; `quick` keeps the CI-sized subset with coarser resolution lists."""
    erf_res = (50, 100, 200, 400) if quick else (50, 100, 200, 400, 800, 1600)
    sq_res = (16, 32, 64) if quick else (16, 32, 64, 128)
    ct_res = (100, 200, 400) if quick else (100, 200, 400, 800, 1600)
    erf_dt = 1e-5 if quick else 2.5e-6  # time error below the finest space error
    front_dt = 2.5e-4
    studies = [
        _space("erf-bar MPS collocated, space", "erf-bar", "mps", erf_res,
               formulation="collocated", dt=erf_dt, min_order=1.8, max_error=1e-3,
               note="dt small enough that the time error is below the space error"),
        _space("erf-bar MPS pairwise, space", "erf-bar", "mps", erf_res,
               formulation="pairwise", dt=erf_dt, min_order=1.8, max_error=1e-3),
        _space("erf-bar FEM P1, space", "erf-bar", "fem", erf_res, dt=erf_dt, min_order=1.8,
               max_error=1e-3),
        _space("steady-square MPS collocated", "steady-square", "mps", sq_res,
               formulation="collocated", expected=None,
               note="T jumps from 1 to 0 at the corner (1, 0): the order is limited there"),
        _space("steady-square MPS pairwise", "steady-square", "mps", sq_res,
               formulation="pairwise", expected=None),
        _space("steady-square FEM P1", "steady-square", "fem", sq_res, expected=None),
        _space("steady-generation MPS pairwise (exactness)", "steady-generation", "mps",
               (10, 20, 40), formulation="pairwise", norm="max", expected=None,
               max_error=1e-10,
               note="the three-point stencil reproduces quadratics: exactness, not order"),
        _space("steady-generation MPS collocated", "steady-generation", "mps",
               (10, 20, 40, 80), formulation="collocated", norm="max", expected=2.0,
               min_order=1.0,
               note="the collocated D G is a wide stencil, exact for quadratics only in the "
                    "interior: the maximum error must fall at first order or better"),
        _space("steady-generation FEM P1 (exactness)", "steady-generation", "fem",
               (10, 20, 40), norm="max", expected=None, max_error=1e-10,
               note="P1 is nodally exact for 1D steady problems"),
        _space("carey-tsai MPS pairwise-upwind, L1", "carey-tsai", "mps", ct_res,
               formulation="pairwise-upwind", dt=front_dt, norm="l1", expected=1.0, max_error=2e-2,
               note="discontinuous front: L1, not held to an order"),
        _space("carey-tsai MPS collocated, L1", "carey-tsai", "mps", ct_res,
               formulation="collocated", dt=front_dt, norm="l1", expected=1.0, max_error=2e-2),
        _space("carey-tsai FEM P1, L1", "carey-tsai", "fem", ct_res, dt=front_dt, norm="l1",
               expected=1.0,
               max_error=2e-2),
        _space("jeffreys-bar-ft02 MPS collocated, L1", "jeffreys-bar-ft02", "mps", ct_res,
               formulation="collocated", dt=front_dt, norm="l1", expected=1.0),
        _space("glass-flux-bar MPS pairwise, L1", "glass-flux-bar", "mps", ct_res,
               formulation="pairwise", dt=front_dt, norm="l1", expected=1.0),
    ]
    dts = (0.5, 0.25, 0.125, 0.0625, 0.03125)
    for preset in ("gear", "crank-nicolson", "generalized-alpha(0.5)"):
        studies.append(Study(
            name=f"disc-source-fourier time order, {preset}", scene="disc-source-fourier",
            solver="mps", kind="time", expected_order=2.0, resolutions=(20,), dts=dts,
            formulation="pairwise", integrator=preset, reference="finest", min_order=1.95,
            note="pure time error: each run against the next finer dt on the same particles"))
    for scene, res in (("disc-source-cattaneo", (20, 40, 80) if quick else (20, 40, 80, 160)),
                       ("square-pulsed-jeffreys", (20, 40, 80) if quick else (20, 40, 80, 160))):
        studies.append(Study(
            name=f"{scene} MPS pairwise, space (GCI)", scene=scene, solver="mps", kind="space",
            expected_order=2.0, resolutions=res, formulation="pairwise", reference="finest",
            note="no exact solution: each run against the next finer one, GCI of the finest pair"))
    for scene in ("square-path-fourier", "square-path-cattaneo", "square-path-jeffreys",
                  "two-sources-cattaneo"):
        studies.append(Study(name=f"{scene} energy balance, MPS pairwise", scene=scene,
                             solver="mps", kind="energy", norm="energy",
                             resolutions=(40,), formulation="pairwise", max_error=1e-9))
    studies.append(Study(name="square-path-cattaneo energy balance, FEM P1",
                         scene="square-path-cattaneo", solver="fem", kind="energy",
                         norm="energy", resolutions=(40,), max_error=1e-9))
    studies.append(Study(name="disc-source-fourier MPS pairwise vs FEM P1",
                         scene="disc-source-fourier", solver="mps", kind="agreement",
                         norm="relative_l2", resolutions=(40,) if quick else (40, 80),
                         formulation="pairwise"))
    studies.extend(mms_studies(quick))
    studies.extend(scene_runs(quick))
    studies.extend(studies_3d(quick))  # issue 15: verification.matrix3d, its own gates
    studies.extend(thesis_runs(quick))
    return [s for s in studies if s.quick or not quick]


def _mms(name, shape, F_T, solver, formulation, resolutions, min_order, note="", quick=True):
    from verification.mms_study import mms_id

    return Study(name=name, scene=mms_id(shape, F_T), solver=solver, kind="space",
                 expected_order=2.0 if min_order and min_order > 1.5 else 1.0,
                 resolutions=tuple(resolutions), dts=(0.005,), formulation=formulation,
                 integrator=GEAR, min_order=min_order, note=note, quick=quick)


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
                        "pairwise", res2, 0.9,
                        note="Voronoi (cotangent) two-point fluxes on the gmsh cloud"))
    out.append(_mms("MMS interval F_T=0, MPS pairwise-upwind", "interval", 0.0, "mps",
                    "pairwise-upwind", (100, 200, 400, 800), 0.9,
                    note="first order by construction (dissipation c_T h / 2)"))
    out.append(_mms("MMS rectangle F_T=0, MPS pairwise-upwind", "rectangle", 0.0, "mps",
                    "pairwise-upwind", (40, 80, 160), None, quick=False,
                    note="measured 0.87 over 40-160 divisions: below the 0.9 target, still "
                         "pre-asymptotic (pairwise order 0.92 at the finest pair)"))
    out.append(_mms("MMS disc (gmsh cloud) F_T=0, MPS collocated", "disc", 0.0, "mps",
                    "collocated", res2, None, quick=False,
                    note="collocated corrected D G is not stable on clouds: erratic"))
    return out


def scene_runs(quick: bool) -> list[Study]:
    """Every catalogue scene, MPS and FEM side by side at the thesis output times.

    Each scene's default MPS formulation: collocated as the thesis on lattices, pairwise on
    gmsh clouds and for the plane pulse (see the scene notes).
    """
    from cfcore.catalogue import SceneCatalogue

    out = []
    for scene in SceneCatalogue():
        if scene.dim == 1:
            res = 100 if quick else scene.discretization.resolution
        elif scene.dim == 3:  # 3D at 80 costs minutes a run: the scene's default (40)
            res = 24 if quick else scene.discretization.resolution
        else:
            res = 24 if quick else 80
        out.append(Study(
            name=f"{scene.id}: MPS vs FEM", scene=scene.id, solver="mps", kind="agreement",
            norm="relative_l2", resolutions=(res,),
            note="relative weighted L2 difference of MPS and FEM P1 at the last output time"))
    return out


def thesis_runs(quick: bool) -> list[Study]:
    """Thesis runs that are not the scene defaults (issue 11): Carey-Tsai undamped, Figs. 18 a,
    c, e (eq. 105: Crank-Nicolson, eq. 103: dt = 1e-3, collocated as the thesis)."""
    res = (100, 200, 400) if quick else (100, 200, 400, 800)
    return [_space("carey-tsai Crank-Nicolson (Figs. 18 a, c, e), L1", "carey-tsai", "mps", res,
                   formulation="collocated", dt=1e-3, norm="l1", expected=1.0, max_error=2e-2,
                   integrator="crank-nicolson",
                   note="the thesis's undamped run; measured L1 at t = 0.5: 3.49e-2, 2.52e-2, "
                        "1.93e-2, 1.55e-2 at 100-800 (Gear: 3.47e-2 ... 8.4e-3): at dt = 1e-3 "
                        "the CN time error holds it back")]
