"""Gates of the beyond-the-thesis material studies: several materials and T-dependent k, c,
radiation (the rest of the matrix: `verification.studies.matrix`, 3D: `matrix3d`)."""

from __future__ import annotations

from dataclasses import replace

from verification.studies import variable_study as vs
from verification.studies.layered_study import NOTES
from verification.studies.study import Study
from verification.studies.study import space_study as _space

# several materials (issue 16 item 2; scenes: verification.studies.layered_study, mms_regions).
# Two-layer slab vs its eigenfunction series at t = 0.05, dt 5e-5; relative L2 at 20 .. 160
# (face: 10, 30, 90, 270): MPS node 6.86e-4 .. 1.057e-5 (order 2.007), FEM node 3.23e-3 ..
# 5.11e-5 (1.993), MPS face 3.90e-3 .. 5.50e-6 (1.993), MPS off 5.95e-4, 2.83e-4, 4.24e-5,
# 1.023e-5 (2.033), FEM off 1.05e-2, 1.00e-2, 2.44e-4, 1.61e-4 (the centroid rule moves the
# interface by 0.0123, 0.0123, 2e-4, 2e-4: shown, not held). Material-jump MMS, dt 0.005:
# interval MPS 1.830e-4 at 160 (2.001), FEM 1.773e-6 (2.034); rectangle at 80 MPS 3.708e-4
# (2.000), FEM 5.690e-5 (1.998). (scene, solver, resolutions, dt, min order, max error)
REGION_GATES = (
    ("regions-slab-node", "mps", (20, 40, 80, 160), 5e-5, 1.8, 1.3e-5),
    ("regions-slab-node", "fem", (20, 40, 80, 160), 5e-5, 1.9, 6.2e-5),
    ("regions-slab-face", "mps", (10, 30, 90, 270), 5e-5, 1.8, 6.6e-6),
    ("regions-slab-off", "mps", (20, 40, 80, 160), 5e-5, 1.8, 1.3e-5),
    ("regions-slab-off", "fem", (20, 40, 80, 160), 5e-5, None, None),
    ("regions-mms-interval", "mps", (20, 40, 80, 160), 0.005, 1.8, 2.2e-4),
    ("regions-mms-interval", "fem", (20, 40, 80, 160), 0.005, 1.9, 2.2e-6),
    ("regions-mms-rectangle", "mps", (20, 40, 80), 0.005, 1.8, 4.5e-4),
    ("regions-mms-rectangle", "fem", (20, 40, 80), 0.005, 1.9, 6.9e-5),
    # k(T), c(T) on both sides of the jump (studies.mms_regions_variable), dt 0.005, relative
    # L2 at t = 0.1: interval 20 .. 160 MPS 2.359e-3 .. 3.674e-5 (2.001), FEM 3.522e-5 ..
    # 5.366e-7 (2.012); rectangle 20 .. 80 MPS 1.607e-3 .. 1.003e-4 (2.001), FEM 3.116e-4
    # .. 1.958e-5 (1.996); Newton 3.3 - 6.4 iterations per step
    ("regions-mms-var-interval", "mps", (20, 40, 80, 160), 0.005, 1.8, 4.4e-5),
    ("regions-mms-var-interval", "fem", (20, 40, 80, 160), 0.005, 1.9, 6.4e-7),
    ("regions-mms-var-rectangle", "mps", (20, 40, 80), 0.005, 1.8, 1.2e-4),
    ("regions-mms-var-rectangle", "fem", (20, 40, 80), 0.005, 1.9, 2.35e-5),
)


# the dual mixed FEM (RT0 x P0) with several materials: the strip (the node slab in 2D) at
# the element centroids, dt 5e-5, 20 .. 160: relative L2 1.248e-3, 3.103e-4, 7.735e-5,
# 1.921e-5 (order 2.007). (scene, resolutions, dt, min order, max error)
DUAL_REGION_GATES = (
    ("regions-strip-node", (20, 40, 80, 160), 5e-5, 1.9, 2.3e-5),
)


def region_studies() -> list[Study]:
    """Several materials: space orders by interface placement (FEM >= 1.9, MPS >= 1.8)."""
    out = [replace(_space(f"{sc} {'MPS pairwise' if so == 'mps' else 'FEM P1'}, space", sc, so,
                          res, formulation="pairwise" if so == "mps" else None, dt=dt,
                          min_order=order, max_error=bound, note=NOTES[sc, so]),
                   runner=region_runner(sc)) for sc, so, res, dt, order, bound in REGION_GATES]
    out += [replace(_space(f"{sc} FEM dual RT0 x P0, space", sc, "fem", res, formulation="dual",
                           dt=dt, min_order=order, max_error=bound, note=NOTES[sc, "fem"]),
                    runner="regions-cells") for sc, res, dt, order, bound in DUAL_REGION_GATES]
    return out


# c(T) in a region: the bead (k(T) both, c = 2 + 0.5 T in it) at 40, its enthalpy defect
# |stored - injected| / |injected| at dt 1e-3 ... 6.25e-5: MPS 1.113e-2, 3.575e-3, 1.076e-3,
# 3.057e-4, 8.30e-5 (pairs 1.64, 1.73, 1.82, 1.88: rising to 2), FEM 8.81e-3, 2.85e-3,
# 8.68e-4, 2.507e-4, 6.915e-5 (1.63, 1.71, 1.79, 1.86); gated on the last three dts
REGION_ENTHALPY = {"dts": (2.5e-4, 1.25e-4, 6.25e-5), "resolution": 40, "order": 1.8}


def region_enthalpy_studies() -> list[Study]:
    """The bead with c(T): the enthalpy defect falls at order >= 1.8 in dt."""
    p = REGION_ENTHALPY
    return [Study(name=f"regions-bead-cvar enthalpy defect {label}, time",
                  scene="regions-bead-cvar", solver=solver, kind="time", norm="defect",
                  expected_order=2.0, resolutions=(p["resolution"],), dts=p["dts"],
                  formulation=form, min_order=p["order"], runner="regions-enthalpy",
                  quick=False,  # 560 steps of the 861-unknown nonlinear bead: full only
                  note="|stored enthalpy - injected| / |injected|: the capacity C(u_W) v_W "
                       "is exact for energy only to O(dt^2)")
            for solver, form, label in (("mps", "pairwise", "MPS pairwise"),
                                        ("fem", None, "FEM P1"))]


def region_runner(scene: str) -> str:
    """The executor's runner of a several-material scene (`studies.executor.RUNNERS`)."""
    if scene.startswith("regions-mms-var-"):
        return "regions-mms-var"
    return "regions-mms" if scene.startswith("regions-mms-") else "regions"


# issue 16: T-dependent k, c and radiation (verification.studies.variable_study). Measured (quick =
# full): Kirchhoff max error 10-80 divisions: MPS pairwise 4.62e-4 ... 7.37e-6 (order 1.99),
# FEM P1 2.43e-8 ... 6.31e-12 (3.97: P1 nodal superconvergence in 1D); MMS k(T), c(T)
# relative L2 at 10, 20, 40 (dt 5e-3): MPS 5.00e-4, 1.25e-4, 3.12e-5 (2.00), FEM 2.01e-3,
# 5.15e-4, 1.29e-4 (1.98); time at 4000 divisions, dt 0.04 ... 0.005: MPS 2.65e-5 ...
# 1.66e-7 (about 2.4, pre-asymptotic from above); radiation bar (50 divisions, dt 1 s):
# stored - injected 4e-13 (MPS), 2.5e-13 (FEM), against the trapezoid rule of the radiated
# power 6.73e-7 (both; 2.7e-6 at dt 2, 1.09e-5 at dt 4: second order); relative L2 of
# successive dt (8 ... 1 s) on the end field: 3.77e-6, 9.28e-7, 2.31e-7 (2.01, both
# solvers); with c(T) as well, the enthalpy defect at 20 divisions, dt 1, 0.5, 0.25: MPS
# 1.38e-6, 3.71e-7, 9.67e-8 (fit 1.92), FEM 2.02e-6, 5.79e-7, 1.58e-7 (fit 1.84; pairwise
# 1.80, 1.87: still rising)
VARIABLE_BOUNDS = {"order": 1.9, "radiation_conservation": 1e-10, "radiation_trapezoid": 1e-6,
                   "enthalpy_order": 1.8}


def variable_studies() -> list[Study]:
    """k(T) Kirchhoff bar, k(T) c(T) MMS space and time orders, radiation energy balance."""
    order = VARIABLE_BOUNDS["order"]
    out = []
    for solver, label in (("mps", "MPS pairwise"), ("fem", "FEM P1")):
        form = "pairwise" if solver == "mps" else None
        out += [
            Study(name=f"k(T) Kirchhoff bar {label}, max error", scene="var-kirchhoff",
                  solver=solver, kind="space", norm="max", expected_order=2.0,
                  resolutions=vs.KIRCHHOFF_RES, formulation=form, min_order=order,
                  note="steady, k = exp(T/2), uniform generation: verification.exact."
                       "kirchhoff"),
            Study(name=f"MMS k(T), c(T) {label}, space", scene="var-mms-space",
                  solver=solver, kind="space", expected_order=2.0,
                  resolutions=vs.MMS_SPACE_RES, dts=(vs.MMS_SPACE_DT,), formulation=form,
                  min_order=order, note="unit square, sympy forcing, nonlinear GS4 step"),
            Study(name=f"MMS k(T), c(T) {label}, time", scene="var-mms-time", solver=solver,
                  kind="time", expected_order=2.0, resolutions=(vs.MMS_TIME_RES,),
                  dts=vs.MMS_TIME_DTS, formulation=form, min_order=order,
                  note="bar at 4000 divisions: GS4 (gear) stays second order with Newton"),
            Study(name=f"radiation bar energy balance, {label}", scene="var-radiation",
                  solver=solver, kind="energy", norm="energy",
                  resolutions=(vs.RADIATION_RES,), dts=(vs.RADIATION_DT,), formulation=form,
                  max_error=VARIABLE_BOUNDS["radiation_conservation"],
                  max_source_error=VARIABLE_BOUNDS["radiation_trapezoid"],
                  note="conservation: stored - injected (GS4 recursion of P_n with the "
                       "radiated power); source: against the trapezoid rule of P_n"),
            Study(name=f"radiation bar {label}, time (successive dt)",
                  scene="var-radiation-time", solver=solver, kind="time",
                  expected_order=2.0, resolutions=(vs.RADIATION_RES,),
                  dts=vs.RADIATION_TIME_DTS, formulation=form, reference="finest",
                  min_order=order,
                  note="the end field against the run at dt / 2 (the fine-dt reference of "
                       "itself)"),
            Study(name=f"radiation bar with c(T) enthalpy balance {label}, time",
                  scene="var-enthalpy", solver=solver, kind="time", norm="defect",
                  expected_order=2.0, resolutions=(vs.ENTHALPY_RES,), dts=vs.ENTHALPY_DTS,
                  formulation=form, min_order=VARIABLE_BOUNDS["enthalpy_order"],
                  note="|int rho H(T) - stored_0 - injected| / |stored change|: the "
                       "capacity C(u_W) v_W is exact for energy only to O(dt^2)"),
        ]
    return [replace(st, runner="variable") for st in out]  # studies.variable_study runs them



# issue 16 item 1 for Cattaneo (F_T = 0) and Jeffreys (F_T = 0.5): k = 1 + T^2/2,
# c = 1 + T/5, tau = 0.05 (1 + T/2) in the block [T, qC] (verification.studies.
# variable_cf_study). Measured, relative L2 of T: space at 20 ... 160 divisions (dt 1e-3):
# MPS C 2.483e-4 ... 3.854e-6 (2.003), J 2.410e-4 ... 3.745e-6 (2.002); FEM C 4.514e-4 ...
# 7.076e-6 (1.999), J 3.320e-4 ... 5.208e-6 (1.998); time at 2000 divisions, dt 0.04 ...
# 0.005: MPS C 6.813e-4 ... 1.001e-5 (2.031), J 2.935e-4 ... 4.452e-6 (2.016), FEM C 2.044,
# J 2.043; unit square at 10, 20, 40 (dt 2e-3): MPS C 7.758e-4 ... 4.837e-5 (2.002), J
# 5.836e-4 ... 3.638e-5 (2.002), FEM C 3.560e-3 ... 2.373e-4 (1.954), J 2.517e-3 ...
# 1.632e-4 (1.973; pairwise 1.92, 1.98 and 1.96, 1.99: rising). Radiating bar with tau(T),
# F_T = 0.5 (20 divisions, dt 1): stored - injected 3.0e-15 (MPS), 2.3e-15 (FEM), against
# the trapezoid rule of P_n 6.73e-7 (both); with
# c(T) the enthalpy defect at dt 1, 0.5, 0.25: MPS 1.40e-6, 3.74e-7, 9.72e-8 (1.92), FEM
# 2.10e-6, 5.98e-7, 1.62e-7 (1.85), as for Fourier.
def variable_cf_studies() -> list[Study]:
    """C/F MMS with k(T), c(T), tau(T): space and time orders; the energy balance."""
    from verification.studies import variable_cf_study as cs

    order, out = VARIABLE_BOUNDS["order"], []
    for solver, label in (("mps", "MPS pairwise"), ("fem", "FEM P1")):
        form = "pairwise" if solver == "mps" else None
        for model in cs.MODELS:
            out += [
                Study(name=f"MMS {model} k(T), c(T), tau(T) {label}, space",
                      scene=f"cfvar-mms-space-{model}", solver=solver, kind="space",
                      expected_order=2.0, resolutions=cs.CF_SPACE_RES,
                      dts=(cs.CF_SPACE_DT,), formulation=form, min_order=order,
                      note="bar, quasi-static qC, both rows forced (sympy)"),
                Study(name=f"MMS {model} k(T), c(T), tau(T) {label}, square, space",
                      scene=f"cfvar-mms-square-{model}", solver=solver, kind="space",
                      expected_order=2.0, resolutions=cs.CF_SQUARE_RES,
                      dts=(cs.CF_SQUARE_DT,), formulation=form, min_order=order,
                      note="unit square, quasi-static qC, both rows forced (sympy)"),
                Study(name=f"MMS {model} k(T), c(T), tau(T) {label}, time",
                      scene=f"cfvar-mms-time-{model}", solver=solver, kind="time",
                      expected_order=2.0, resolutions=(cs.CF_TIME_RES,),
                      dts=cs.CF_TIME_DTS, formulation=form, min_order=order,
                      note="bar at 2000 divisions: GS4 (gear) second order with Newton"),
            ]
        out += [
            Study(name=f"Jeffreys tau(T) radiating bar energy balance, {label}",
                  scene="cfvar-energy", solver=solver, kind="energy", norm="energy",
                  resolutions=(cs.CF_ENERGY_RES,), dts=(1.0,), formulation=form,
                  max_error=VARIABLE_BOUNDS["radiation_conservation"],
                  max_source_error=VARIABLE_BOUNDS["radiation_trapezoid"],
                  note="conservation: stored - injected (GS4 recursion of P_n with the "
                       "radiated power); source: against the trapezoid rule of P_n"),
            Study(name=f"Jeffreys tau(T), c(T) enthalpy balance {label}, time",
                  scene="cfvar-enthalpy", solver=solver, kind="time", norm="defect",
                  expected_order=2.0, resolutions=(cs.CF_ENERGY_RES,), dts=cs.CF_ENERGY_DTS,
                  formulation=form, min_order=VARIABLE_BOUNDS["enthalpy_order"],
                  note="|int rho H(T) - stored_0 - injected| / |stored change|: O(dt^2)"),
        ]
    return [replace(st, runner="variable-cf") for st in out]
