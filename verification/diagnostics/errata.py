"""The thesis errata with the measured effect of each one we can run.

Every measured row carries `measured`: the numbers its `effect` text prints (E6 thesis: the
smallest power drift over the three resolutions), for the tests to hold against bounds.

Each measurement runs our formulation and the thesis's variant of the same scene and
reports the difference: E1 (energy row S + (1-F_T) tau dS/dt), E2 (qC row without its
identity), E3 (moving source plus frame terms), E4 (start from v0 = 0), E5 (pulse without
the image factor 2), E6 (unnormalised source weight), E8 (second source start), E9 (one
step short), E11-E14 (`diagnostics.errata_gs4`). Rows of the `cfcore.variant` flags also
carry `scene`, `quantity`, `ours_value`, `thesis_value`, `exact_value`: one quantity of the
same scene from ours, the thesis's variant and the exact solution
(`diagnostics.errata_variants`).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from cfcore.catalogue import SceneCatalogue
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.presets import first_order_scheme
from cfcore.scene import Boundary, Domain, IntegratorChoice, Scene, Source, TimeSettings
from cfcore.system import build_cf_system
from cfcore.variant import rate_load
from verification.diagnostics.errata_gs4 import gs4_errata
from verification.diagnostics.errata_variants import variant_columns, variant_rows


def _rel_l2(a, b, w) -> float:
    return float(np.sqrt(np.sum(w * (a - b) ** 2) / np.sum(w * b**2)))


def e1_energy_row() -> dict:
    """Adiabatic Cattaneo bar, uniform source ramped S = S0 t: the thesis's extra tau dS/dt
    term injects tau S0 t more energy than the source delivers (S0 t^2 / 2)."""
    from mps import discretise

    mat = Material(1.0, 1.0, 1.0, 0.5, 0.0)
    scene = Scene("e1-bar", "E1", mat, Domain("interval", size=(1.0,)),
                  boundaries=(Boundary("all", "insulated"),),
                  sources=(Source("uniform", 1.0, (0.5,)),),
                  time=TimeSettings(1.0, 1e-3))
    scheme = first_order_scheme(IntegratorChoice("gear"))
    d = discretise(replace(scene, discretization=replace(scene.discretization, resolution=100,
                                                        formulation="pairwise")))
    base = d.operators.load_T

    def ours(t):
        return t * base(0.0)

    thesis = rate_load(ours, scene)  # the variant's S + (1 - F_T) tau (S(t+dt) - S(t))/dt

    out = {}
    for name, load in (("ours", ours), ("thesis", thesis)):
        system = build_cf_system(replace(d.operators, load_T=load), mat)
        tr = integrate(system, scheme, 1e-3, 1000, d.initial_T, output_steps=[1000])
        out[name] = system.stored_energy(tr.states[-1]) / 0.5  # delivered: S0 t^2 / 2 = 0.5
    return {"id": "E1", "what": "two-field energy row carries S + (1-F_T) tau dS/dt",
            "ours": "S only", "thesis": "S + (1-F_T) tau dS/dt",
            "scene": "adiabatic Cattaneo bar, S = t (built here), 100 particles",
            "quantity": "stored / delivered energy at t = 1 s", "ours_value": out["ours"],
            "thesis_value": out["thesis"], "exact_value": 1.0,
            "measured": {"ours": out["ours"], "thesis": out["thesis"]},
            "effect": f"stored / delivered energy at t = 1 s (tau = 0.5, S = t): ours "
                      f"{out['ours']:.12f}, thesis {out['thesis']:.6f}; {_e1_edge()}"}


def _e1_edge(resolution: int = 50) -> str:
    """Eq. (85) on the supersonic edge approach (tau = 10 s): T range, ours vs E1."""
    from verification.driver.run import run_scene

    scene = SceneCatalogue().get("cattaneo-edge-approach")
    T = {v: run_scene(scene, "mps", resolution=resolution, variant=v).T[-1]
         for v in ("ours", "E1")}
    return (f"cattaneo-edge-approach ({resolution}), T range at the end: ours "
            f"[{T['ours'].min():.3g}, {T['ours'].max():.4g}] K, eq. (85) [{T['E1'].min():.3g}, "
            f"{T['E1'].max():.3g}] K; the ch.-7 code weights the term by 1 - W1 = 0 (W1 = 1), "
            f"so the thesis's own runs did not carry it")


def e2_cattaneo_row() -> dict:
    """carey-tsai with the qC row missing its identity: tau qC' = -(1-F_T) k grad T."""
    from verification.driver.run import discretise
    from verification.exact.references import reference_for

    scene = SceneCatalogue().get("carey-tsai")
    scene = replace(scene, discretization=replace(scene.discretization, resolution=400,
                                                  formulation="pairwise"))
    d = discretise(scene, "mps")
    scheme = first_order_scheme(IntegratorChoice("gear"))
    ref = reference_for(scene)(d.points, 0.5)
    errs, at = {}, {}
    i = int(np.argmin(np.abs(d.points[:, 0] - 0.1)))
    for name in ("ours", "thesis"):
        system = build_cf_system(d.operators, scene.material)
        if name == "thesis":
            drop = sp.block_diag([sp.csr_matrix((system.n_T, system.n_T)), d.operators.mass_q])
            system = replace(system, K=(system.K - drop).tocsr())
        tr = integrate(system, scheme, 1e-3, 500, d.initial_T, output_steps=[500])
        T = system.temperature(tr.states[-1])
        errs[name] = float(np.sum(d.weights * np.abs(T - ref)))
        at[name] = float(T[i])
    return {"id": "E2", "what": "eq. (84) drops the identity on the qC row",
            "ours": "qC + tau qC' = -(1-F_T) k grad T", "thesis": "tau qC' = -(1-F_T) k grad T",
            "scene": "carey-tsai (400, pairwise, mps)",
            "quantity": f"T at ({d.points[i, 0]:.4g}) m, t = 0.5 s", "ours_value": at["ours"],
            "thesis_value": at["thesis"], "exact_value": float(ref[i]),
            "measured": errs,
            "effect": f"carey-tsai t = 0.5, 400 particles, L1 error vs Baumeister-Hamill: ours "
                      f"{errs['ours']:.3e}, thesis {errs['thesis']:.3e}"}


def e3_double_motion() -> dict:
    cols = variant_columns("E3")
    return {"id": "E3", "what": "chapter-7 code moves the source and adds frame advection",
            "ours": "one frame per run (lab default; source frame for M < 1, one leg)",
            "thesis": "source moves; K rows +v.G T (no rho c), tau v.G qC (no identity)",
            "effect": cols.pop("l2") + "; the code's advection lacks rho c, so it acts as a "
                      "velocity v / (rho c)", **cols}


def e4_zero_start() -> dict:
    cols = variant_columns("E4")
    return {"id": "E4", "what": "starts from u'0 = 0; Newton on a linear system; dense 5N",
            "ours": "consistent v0, one factorised sparse solve per step", "thesis": "v0 = 0",
            "effect": cols.pop("l2"), **cols}


def e5_pulse_image() -> dict:
    from verification.driver.run import run_scene
    from verification.exact.pulse import infinite_pulse

    scene = SceneCatalogue().get("plane-pulse")
    r = run_scene(scene, "mps", formulation="pairwise")
    x, T, w = r.points[:, 0], r.T[-1], r.weights
    from verification.exact.references import reference_for

    ours = _rel_l2(T, reference_for(scene)(r.points, 0.01), w)
    thesis = _rel_l2(T, infinite_pulse(x, 0.01, 1.0, 1.0), w)
    return {"id": "E5", "what": "plane-pulse solution (eq. 130) misses the image factor 2",
            "ours": "2 Q/sqrt(4 pi alpha t) e^(-x^2/4 alpha t) + far-end images",
            "thesis": "Q/sqrt(4 pi alpha t) e^(-x^2/4 alpha t)",
            "measured": {"ours": ours, "thesis": thesis},
            "effect": f"MPS at t = 0.01 against ours: relative L2 {ours:.2e}; against eq. (130):"
                      f" {thesis:.2f}"}


def e6_unnormalised_source() -> dict:
    from cfcore.sources import SourceEvaluator
    from mps.geometry import particles_for

    scene = SceneCatalogue().get("square-path-fourier")
    src = replace(scene.sources[0], shape="truncated-gaussian")
    d = scene.domain.thickness
    drift = {}
    for res in (25, 50, 100):
        p = particles_for(scene.domain, res)
        for normalise in (True, False):
            ev = SourceEvaluator([src], p.points, p.volumes * d, normalise=normalise,
                                 thickness=d)
            drift[(res, normalise)] = float(ev(0.0).sum() / src.power - 1.0)
    thesis = ", ".join(f"{drift[(r, False)]:+.2e} (h = r_s/{src.radius * r / 0.05:.0f})"
                       for r in (25, 50, 100))
    ours = max(abs(drift[(r, True)]) for r in (25, 50, 100))
    cols = variant_columns("E6")
    cols.pop("l2")
    return {"id": "E6", "what": "source weight summed without normalisation", **cols,
            "ours": "renormalised every step", "thesis": "q_max exp(-r^2/r_s^2) sampled",
            "measured": {"ours": ours,
                         "thesis": min(abs(drift[(r, False)]) for r in (25, 50, 100))},
            "effect": f"injected power error, truncated gaussian r_s = 2 mm: thesis {thesis}; "
                      f"ours at most {ours:.1e}"}


def e8_second_source() -> dict:
    src = SceneCatalogue().get("two-sources-fourier").sources
    first_start = np.array(src[0].position)
    ends = {}
    for name, start in (("ours", src[1].position), ("thesis", (0.0125, 0.0275))):
        ends[name] = replace(src[1], position=tuple(start)).position_at(2.0)
    miss = {k: float(np.linalg.norm(v - first_start)) for k, v in ends.items()}
    return {"id": "E8", "what": "second source starts at (0.0125, 0.0275)",
            "ours": "(0.0125, 0.0375)", "thesis": "(0.0125, 0.0275)",
            "measured": miss,
            "effect": f"gap between the second source's end and the first's start: ours "
                      f"{miss['ours']:.1e} m, thesis {miss['thesis']:.4f} m"}


def e9_step_count() -> dict:
    from verification.exact.erf import bar_step

    x = np.linspace(0.0, 1.0, 401)
    a, b = bar_step(x, 0.005, 10.0, 1.0, 0.0, 100.0), bar_step(x, 0.00475, 10.0, 1.0, 0.0, 100.0)
    diff = float(np.sqrt(np.sum((b - a) ** 2) / np.sum(a**2)))
    return {"id": "E9", "what": "round(totTime/dt) - 1 steps", "ours": "round(end/dt) steps",
            "thesis": "t = 0.00475 s labelled 0.005 s", "measured": {"difference": diff},
            "effect": f"erf-bar exact fields at 0.00475 vs 0.005 s differ by {diff:.2e} "
                      f"(relative L2)"}


DESCRIBED = [
    {"id": "E7", "what": "tau_T/tau_q of Tables 8, 13, 14; Table 5 length; Table 25 and 27 units",
     "ours": "F_T kept, tau_T = F_T tau_q; L = 1 m; mm units converted",
     "thesis": "inconsistent tables", "effect": "choices listed in each scene's notes"},
    {"id": "E10", "what": "collocated flux/insulated BCs on qC alone",
     "ours": "total normal flux essential at boundary particles",
     "thesis": "qF kept, v0 = 0, Newton",
     "effect": "asserted in tests/mps/test_collocated.py: with qC-only walls D G has "
               "eigenvalues with Re > 0 on a 12x12 lattice; with the total-flux walls none"},
]


def _order(row: dict) -> tuple:
    rid = row["id"]
    return (0, int(rid[1:]), "") if rid[0] == "E" and rid[1:].isdigit() else (1, 0, rid)


def errata_table() -> list[dict]:
    """Every erratum, measured where it can be run, then the variant flags raw, explicit,
    thesis (all flags) on one scene each."""
    rows = [e1_energy_row(), e2_cattaneo_row(), e3_double_motion(), e4_zero_start(),
            e5_pulse_image(), e6_unnormalised_source(), e8_second_source(), e9_step_count()]
    rows += DESCRIBED + gs4_errata() + variant_rows()
    return sorted(rows, key=_order)
