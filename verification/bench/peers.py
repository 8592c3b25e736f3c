"""Time to an exact error against tools a user would pick: scikit-fem by hand, PETSc TS.

Erf bar (unit bar, alpha = k / (rho c), T = 100 at x = 0 from t = 0, far end insulated):

- scikit-fem by hand: P1 on `MeshLine1.init_tensor`, consistent mass, BDF2 (BDF1 first step)
  with the matrix 3/2 M + dt K factorised once by splu and reused.
- PETSc TS (petsc4py from Debian's python3-petsc4py, run by the system python in a
  subprocess, since PyPI's petsc4py compiles PETSc): three-point finite differences on the
  same nodes, TSBDF order 2 at fixed dt, linear problem, KSP preonly + LU reused.

Both are written for this bench (not taken from elsewhere) and timed around the stepping
and its factorisation only, like ours (the grid/mesh build is not counted on any side).
Error: relative L2 at the end with trapezoid node weights against the image-sum solution.
Each peer is skipped with a message when it cannot be imported or run.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import tempfile
import time

import numpy as np
import scipy.sparse.linalg as spla

from cfcore.linsolve import clear_cache
from cfcore.march import integrate
from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from mps import discretise
from verification.bench.common import (
    rel_l2,
    scene_variant,
    table,
    time_at_error,
    warm_up,
)
from verification.exact.references import reference_for

PETSC_DIRS = ("/usr/lib/petsc", "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real")
TARGETS = (1e-3, 1e-4)

PETSC_SCRIPT = r'''
import json, sys, time
import numpy as np
from petsc4py import PETSc
n, alpha, Ts, end, steps = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3]), \
    float(sys.argv[4]), int(sys.argv[5])
h = 1.0 / n
m = n  # unknowns: nodes 1..n (node 0 held at Ts); insulated end by a mirrored neighbour
A = PETSc.Mat().createAIJ([m, m], nnz=3)
b = PETSc.Vec().createSeq(m)
c = alpha / h**2
for i in range(m):
    A.setValue(i, i, -2.0 * c)
    if i > 0:
        A.setValue(i, i - 1, c)
    if i < m - 1:
        A.setValue(i, i + 1, c if i > 0 or True else 0.0)
A.setValue(m - 1, m - 2, 2.0 * c)  # mirror at the insulated end
A.assemble()
b.set(0.0)
b.setValue(0, c * Ts)
b.assemble()
u = PETSc.Vec().createSeq(m)
u.set(0.0)

def ifunction(ts, t, x, xdot, f):
    A.mult(x, f)
    f.aypx(-1.0, xdot)
    f.axpy(-1.0, b)

def ijacobian(ts, t, x, xdot, shift, J, P):
    P.zeroEntries()
    P.shift(shift)
    P.axpy(-1.0, A)
    if J != P:
        J.assemble()
    return True

J = A.duplicate(copy=True)
ts = PETSc.TS().create()
ts.setProblemType(PETSc.TS.ProblemType.LINEAR)
ts.setType(PETSc.TS.Type.BDF)
ts.setIFunction(ifunction, PETSc.Vec().createSeq(m))
ts.setIJacobian(ijacobian, J, J)
ts.setTimeStep(end / steps)
ts.setMaxSteps(steps)
ts.setMaxTime(end)
ts.setExactFinalTime(PETSc.TS.ExactFinalTime.MATCHSTEP)
opts0 = PETSc.Options()
opts0["ts_adapt_type"] = "none"
ts.getSNES().setType("ksponly")
ts.getSNES().getKSP().setType("preonly")
ts.getSNES().getKSP().getPC().setType("lu")
opts = PETSc.Options()
opts["ts_bdf_order"] = 2
opts["snes_lag_jacobian"] = -2
opts["snes_lag_preconditioner"] = -2
ts.setFromOptions()
t0 = time.perf_counter()
ts.solve(u)
wall = time.perf_counter() - t0
print(json.dumps({"wall_s": wall, "u": [Ts] + u.getArray().tolist(), "t": ts.getTime()}))
'''


def _erf_setup():
    scene = scene_variant("erf-bar")
    m = scene.material
    return scene, m.k / (m.rho * m.c), scene.boundaries[0].value, scene.time.end, \
        reference_for(scene)


def _weights(n: int) -> np.ndarray:
    w = np.full(n + 1, 1.0 / n)
    w[[0, -1]] *= 0.5
    return w


def skfem_erf(n: int, steps: int) -> dict:
    """P1 + BDF2 by hand with scikit-fem assembly; wall time of factor + stepping."""
    # lazy, as every peer: a missing one is skipped with a note (`run`)
    from skfem import Basis, BilinearForm, ElementLineP1, MeshLine1, asm
    from skfem.helpers import dot, grad

    scene, alpha, Ts, end, ref = _erf_setup()
    mesh = MeshLine1.init_tensor(np.linspace(0.0, 1.0, n + 1))
    basis = Basis(mesh, ElementLineP1())
    M = asm(BilinearForm(lambda u, v, w: u * v), basis).tocsr()
    K = asm(BilinearForm(lambda u, v, w: alpha * dot(grad(u), grad(v))), basis).tocsr()
    x = mesh.p[0]
    fixed = np.flatnonzero(np.isclose(x, 0.0))
    free = np.setdiff1d(np.arange(n + 1), fixed)
    dt = end / steps
    Mff, Kff, Kfc = M[free][:, free], K[free][:, free], K[free][:, fixed]
    g = np.full(len(fixed), Ts)
    t0 = time.perf_counter()
    lu1 = spla.splu((Mff + dt * Kff).tocsc())
    lu2 = spla.splu((1.5 * Mff + dt * Kff).tocsc())
    load = -dt * (Kfc @ g)  # the wall value is constant from t = 0+
    u_old = np.zeros(len(free))
    u = lu1.solve(Mff @ u_old + load)
    for _ in range(steps - 1):
        u, u_old = lu2.solve(Mff @ (2.0 * u - 0.5 * u_old) + load), u
    wall = time.perf_counter() - t0
    T = np.zeros(n + 1)
    T[free], T[fixed] = u, Ts
    exact = ref(x[:, None], end)
    return {"peer": "scikit-fem P1 BDF2", "n": n, "steps": steps, "wall_s": wall,
            "error": rel_l2(T, exact, _weights(n))}


def petsc_python() -> tuple[str, dict] | None:
    """The system python that imports petsc4py, with its environment, or None."""
    for d in PETSC_DIRS:
        env = dict(os.environ, PETSC_DIR=d, OMP_NUM_THREADS="1")
        try:
            ok = subprocess.run(["/usr/bin/python3", "-c", "from petsc4py import PETSc"],
                                env=env, capture_output=True, timeout=60).returncode == 0
        except (OSError, subprocess.TimeoutExpired):
            ok = False
        if ok:
            return "/usr/bin/python3", env
    return None


def petsc_erf(n: int, steps: int, py: tuple[str, dict]) -> dict:
    """The erf bar by PETSc (petsc4py in a subprocess): wall time and error of one run."""
    scene, alpha, Ts, end, ref = _erf_setup()
    with tempfile.NamedTemporaryFile("w", suffix=".py", delete=False) as fh:
        fh.write(PETSC_SCRIPT)
    try:
        out = subprocess.run([py[0], fh.name, str(n), str(alpha), str(Ts), str(end),
                              str(steps)], env=py[1], capture_output=True, text=True,
                             timeout=600, check=True)
    finally:
        os.unlink(fh.name)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    x = np.linspace(0.0, 1.0, n + 1)
    T = np.asarray(res["u"])
    return {"peer": "PETSc TS BDF2", "n": n, "steps": steps, "wall_s": res["wall_s"],
            "error": rel_l2(T, ref(x[:, None], res["t"]), _weights(n))}


def run(quick: bool) -> dict:
    """Ours against the peer codes on the erf bar: time to each target error."""
    grid = [(200, 40), (400, 40), (400, 80)] if quick else [
        (100, 20), (200, 40), (400, 40), (400, 80), (800, 80), (800, 160), (1600, 160)]
    runs, notes = [], []
    try:
        import skfem  # noqa: F401

        runs += [skfem_erf(n, s) for n, s in grid]
    except ImportError as exc:
        notes.append(f"scikit-fem skipped: {exc}")
    py = petsc_python()
    if py is None:
        notes.append("PETSc TS skipped: no system python with petsc4py (apt-get install "
                     "python3-petsc4py)")
    else:
        try:
            runs += [petsc_erf(n, s, py) for n, s in grid]
        except (subprocess.SubprocessError, OSError, ValueError) as exc:
            notes.append(f"PETSc TS failed: {type(exc).__name__}")
    ours = _ours_erf(grid)
    tte = []
    for target in TARGETS:
        t_ours = time_at_error([r["error"] for r in ours], [r["wall_s"] for r in ours], target)
        for peer in sorted({r["peer"] for r in runs}):
            sel = [r for r in runs if r["peer"] == peer]
            t_peer = time_at_error([r["error"] for r in sel], [r["wall_s"] for r in sel],
                                   target)
            tte.append({"problem": "erf-bar", "target": target, "ours_s": t_ours,
                        "peer": peer, "peer_s": t_peer,
                        "speedup": t_peer / t_ours if t_ours > 0 else math.nan})
    text = table("Erf bar: wall time to an exact relative L2 error, ours (MPS 1D, GS4 gear) "
                 "vs peers written by hand", ["problem", "target", "ours [s]", "peer",
                                              "peer [s]", "speedup"],
                 [[a["problem"], a["target"], a["ours_s"], a["peer"], a["peer_s"],
                   a["speedup"]] for a in tte])
    if notes:
        text += "\n" + "\n".join(notes)
    return {"runs": runs + ours, "time_to_error": tte, "notes": notes, "text": text}


def _ours_erf(grid) -> list[dict]:
    warm_up()
    out = []
    for n, steps in grid:
        scene = scene_variant("erf-bar", resolution=n)
        d = discretise(scene)
        system = build_cf_system(d.operators, scene.material)
        ref = _erf_setup()[4]
        scheme = first_order_scheme(scene.integrator)
        end = scene.time.end
        clear_cache()
        t0 = time.perf_counter()
        tr = integrate(system, scheme, end / steps, steps, d.initial_T, output_steps=[steps])
        wall = time.perf_counter() - t0
        out.append({"peer": "ours", "n": n, "steps": steps, "wall_s": wall,
                    "error": rel_l2(tr.states[-1][: system.n_T], ref(d.points, end),
                                    d.weights)})
    return out
