"""Savings of the skips (docs/performance.md): unknowns and time per step with and without each.

qC drop at F_T = 1 (a decoupled tau qC' + qC = 0 kept vs dropped), condensation (the same
Cattaneo matrix solved coupled vs condensed to T), 1D vs 2D strip (erf bar as an interval vs
a two-row rectangle), local source evaluation (4 r_s reach vs every particle). The qF
elimination is measured in `bench_thesis` (5N dense strip with qF vs ours).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import scipy.sparse as sp

from cfcore.linsolve import clear_cache
from cfcore.march import GS4Stepper, LinearSystem, integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import Domain
from cfcore.sources import SourceEvaluator
from cfcore.system import build_cf_system
from verification.bench.common import best_time, scene_variant, table


def _per_step(system, scheme, dt, u0, steps=20) -> tuple[int, float]:
    clear_cache()
    st = GS4Stepper(system, scheme, dt)
    tr = integrate(system, scheme, dt, steps, u0, output_steps=[steps], stepper=st)
    return int(system.M.shape[0]), (tr.wall_time - tr.setup_time) / steps


def run(quick: bool) -> dict:
    from mps import discretise

    res = 99 if quick else 315
    rows = []
    # condensation
    sc = scene_variant("square-path-cattaneo", resolution=res, formulation="pairwise")
    d = discretise(sc)
    cs = build_cf_system(d.operators, sc.material)
    scheme, dt = first_order_scheme(sc.integrator), sc.time.dt
    n1, t1 = _per_step(cs, scheme, dt, d.initial_T)
    coupled = LinearSystem(cs.M, cs.K, cs.load, cs.constraint)
    n0, t0 = _per_step(coupled, scheme, dt, np.concatenate([d.initial_T, np.zeros(cs.n_q)]))
    rows.append(["condensation (Cattaneo)", n0, t0, n1, t1])
    # qC drop at F_T = 1
    sf = scene_variant("square-path-fourier", resolution=res, formulation="pairwise")
    d = discretise(sf)
    fs = build_cf_system(d.operators, sf.material)
    ops = d.operators
    tau = 5.0
    M = sp.block_diag([fs.M, tau * ops.mass_q], format="csr")
    K = sp.bmat([[fs.K, ops.div], [None, ops.mass_q]], format="csr")
    nq = ops.n_q
    kept = LinearSystem(M, K, lambda t: np.concatenate([fs.load(t), np.zeros(nq)]),
                        fs.constraint, np.arange(fs.n, fs.n + nq))
    n0, t0 = _per_step(kept, scheme, dt, np.concatenate([d.initial_T, np.zeros(nq)]))
    n1, t1 = _per_step(fs, scheme, dt, d.initial_T)
    rows.append(["qC drop at F_T = 1", n0, t0, n1, t1])
    # 1D vs 2D strip
    se = scene_variant("erf-bar")
    strip = replace(se, domain=Domain("rectangle", size=(1.0, 1.0 / 400)),
                    time=replace(se.time, probes=()))
    out = []
    for s in (strip, se):
        dd = discretise(s)
        out.append(_per_step(build_cf_system(dd.operators, s.material),
                             first_order_scheme(s.integrator), s.time.dt, dd.initial_T))
    rows.append(["1D vs 2D strip (erf bar)", *out[0], *out[1]])
    # local source evaluation
    d = discretise(sf)
    src = sf.sources
    local = SourceEvaluator(src, d.points, d.weights)
    w = d.weights

    def everywhere(t):
        c = src[0].position_at(t)[:2]
        g = np.exp(-np.sum((d.points - c) ** 2, axis=1) / src[0].radius ** 2) * w
        return src[0].power * g / g.sum()

    tl = best_time(lambda: local(0.3), 5)
    tg = best_time(lambda: everywhere(0.3), 5)
    local(0.3)
    rows.append(["local source evaluation", len(w), tg, int(local.touched), tl])
    text = table("Skips: unknowns and time per step without / with each skip",
                 ["skip", "N without", "without [s]", "N with", "with [s]"], rows)
    return {"rows": [dict(zip(["skip", "n_without", "s_without", "n_with", "s_with"], r))
                     for r in rows], "text": text}
