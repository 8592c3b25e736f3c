"""Measurements of docs/collocated-on-clouds.md: the collocated constructions side by side.

    python tools/collocated_comparison.py spectra [--res 12]
    python tools/collocated_comparison.py mms SHAPES F_TS [--res 20,40,80]
    python tools/collocated_comparison.py agree SCENES [--res 60]
    python tools/collocated_comparison.py cost SCENE [--res 60]

Each command loops over --constructions (keys of mps.collocated.CONSTRUCTIONS) by switching
mps.discretise.COLLOCATED_CONSTRUCTION; `agree` and `cost` also run pairwise.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import mps  # noqa: E402
from cfcore.catalogue import SceneCatalogue  # noqa: E402
from cfcore.material import Material  # noqa: E402
from cfcore.scene import Boundary, DiscretizationChoice, Domain, Scene  # noqa: E402
from cfcore.system import build_cf_system  # noqa: E402

DISCRETISE = sys.modules["mps.discretise"]
ALL = "sbp-compact,sbp-wide,sbp-meshless-compact,corrected-dg"


def _use(name: str) -> str:
    form = "pairwise" if name == "pairwise" else "collocated"
    DISCRETISE.COLLOCATED_CONSTRUCTION = name if form == "collocated" else "sbp-compact"
    return form


def spectra(args) -> None:
    """max Re lambda / |lambda|max of -M^-1 K, insulated disc and annulus, dense eig."""
    doms = {"disc": Domain("disc", radius=1.0),
            "annulus": Domain("annulus", radius=1.0, inner_radius=0.4)}
    for name in args.constructions.split(","):
        _use(name)
        for shape, dom in doms.items():
            rel, big = [], []
            for r_e in (1.05, 1.5, 2.1, 3.1):
                for F_T in (0.0, 0.5, 1.0):
                    mat = Material(1.0, 1.0, 1.0, tau=0.0 if F_T == 1 else 0.1, F_T=F_T)
                    sc = Scene("s", "s", mat, dom, boundaries=(Boundary("all", "insulated"),),
                               discretization=DiscretizationChoice(resolution=args.res))
                    d = mps.discretise(sc, formulation="collocated", kernel_radius=r_e)
                    s = build_cf_system(d.operators, mat)
                    ev = np.linalg.eigvals(-np.linalg.solve(s.M.toarray(), s.K.toarray()))
                    rel.append(ev.real.max() / np.abs(ev).max())
                    big.append(np.abs(ev).max())
            print(f"{name:22s} {shape:8s} N {d.info['n_particles']} max Re/|l|max (r_e x F_T): "
                  + " ".join(f"{v:.1e}" for v in rel)
                  + " | |l|max at 2.1h: " + " ".join(f"{v:.3g}" for v in big[6:9]), flush=True)


def mms(args) -> None:
    from verification.studies.executor import RunSpec
    from verification.studies.mms_study import execute_mms, mms_id

    res = [int(r) for r in args.res.split(",")]
    for name in args.constructions.split(","):
        _use(name)
        for shape in args.shapes.split(","):
            for F_T in (float(f) for f in args.fts.split(",")):
                errs = []
                for r in res:
                    try:
                        num, _ = execute_mms(RunSpec(scene=mms_id(shape, F_T), solver="mps",
                                                     resolution=r, dt=0.005, integrator="gear",
                                                     formulation="collocated"))
                        errs.append(num["errors"]["relative_l2"])
                    except Exception as exc:  # the unstable control diverges
                        errs.append(np.nan)
                        print(f"  {name} {shape} F_T={F_T:g} res {r}: {type(exc).__name__}")
                h = 1.0 / np.asarray(res, dtype=float)
                ok = np.isfinite(errs)
                slope = np.polyfit(np.log(h[ok]), np.log(np.asarray(errs)[ok]), 1)[0] \
                    if ok.sum() > 1 else np.nan
                print(f"{name:22s} {shape:8s} F_T={F_T:g} rel L2 "
                      + " ".join(f"{e:.2e}" for e in errs) + f" order {slope:.3f}", flush=True)


def agree(args) -> None:
    """Relative weighted L2 of MPS - FEM at the end time on the shared gmsh nodes."""
    from scipy.spatial import cKDTree

    from verification.driver.run import run_scene

    cat = SceneCatalogue()
    for sid in args.scenes.split(","):
        sc = cat.get(sid)
        fem = run_scene(sc, "fem", resolution=args.res)
        for name in ["pairwise"] + args.constructions.split(","):
            t0 = time.perf_counter()
            try:
                r = run_scene(sc, "mps", resolution=args.res, formulation=_use(name))
            except Exception as exc:
                print(f"{sid:22s} {name:22s} failed: {type(exc).__name__}", flush=True)
                continue
            dist, idx = cKDTree(fem.points).query(r.points)
            assert dist.max() < 1e-12 * np.ptp(r.points), "point sets differ"
            w, Tm, Tf = r.weights, r.T[-1], fem.T[-1][idx]
            rel = np.sqrt(np.sum(w * (Tm - Tf) ** 2) / np.sum(w * Tf**2))
            print(f"{sid:22s} {name:22s} t = {r.times[-1]:g}: rel L2 vs FEM {rel:.3e} "
                  f"(wall {time.perf_counter() - t0:.1f} s, {r.unknowns} unknowns)", flush=True)


def cost(args) -> None:
    from cfcore.march import GS4Stepper, integrate
    from cfcore.presets import first_order_scheme
    from verification.driver.run import configure

    sc0 = SceneCatalogue().get(args.scene)
    for name in ["pairwise"] + args.constructions.split(","):
        sc = configure(sc0, args.res, None, None, _use(name))
        t0 = time.perf_counter()
        d = mps.discretise(sc)
        t1 = time.perf_counter()
        s = build_cf_system(d.operators, sc.material)
        scheme = first_order_scheme(sc.integrator)
        st = GS4Stepper(s, scheme, sc.time.dt)
        t2 = time.perf_counter()
        integrate(s, scheme, sc.time.dt, 100, d.initial_T, output_steps=[100], stepper=st)
        t3 = time.perf_counter()
        print(f"{args.scene} {name:22s} N {d.info['n_particles']} unknowns {s.n} nnz(K) "
              f"{s.K.nnz}: discretise {t1 - t0:.2f} s, factorise {t2 - t1:.2f} s, "
              f"100 steps {t3 - t2:.2f} s", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--constructions", default=ALL)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("spectra")
    s.add_argument("--res", type=int, default=12)
    s = sub.add_parser("mms")
    s.add_argument("shapes")
    s.add_argument("fts")
    s.add_argument("--res", default="20,40,80")
    s = sub.add_parser("agree")
    s.add_argument("scenes")
    s.add_argument("--res", type=int, default=60)
    s = sub.add_parser("cost")
    s.add_argument("scene")
    s.add_argument("--res", type=int, default=60)
    args = ap.parse_args()
    {"spectra": spectra, "mms": mms, "agree": agree, "cost": cost}[args.cmd](args)


if __name__ == "__main__":
    main()
