"""PETSc TS adaptive BDF2 on the pulsed scene of `verification.bench.adaptive`.

The same free-dof ODE u' = A u + b0 + chi(t) s that scipy's reference integrates (A =
-M^-1 K_ff with M diagonal, s the source's load over M, chi = 1 inside a window), written
to an npz and integrated by the system python's petsc4py (Debian python3-petsc4py; PyPI's
petsc4py compiles PETSc) in a subprocess: TS BDF order 2, TSAdapt basic at rtol, LU,
restarted at every window edge as ours is. Wall time: TSSolve calls only (in-process timer).
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from cfcore.adaptive import break_times
from verification.bench.ivp import _ode
from verification.bench.peers_petsc import petsc_python

SCRIPT = r'''
import json, sys, time
import numpy as np
from petsc4py import PETSc
d = np.load(sys.argv[1])
rtol, dt0 = float(sys.argv[2]), float(sys.argv[3])
n = int(d["n"])
A = PETSc.Mat().createAIJ([n, n], csr=(d["indptr"].astype(PETSc.IntType),
                                       d["indices"].astype(PETSc.IntType), d["data"]))
A.assemble()
b0, s = PETSc.Vec().createWithArray(d["b0"].copy()), PETSc.Vec().createWithArray(d["s"].copy())
edges, chis, outs = d["edges"], d["chi"], set(d["outs"].tolist())
u = PETSc.Vec().createWithArray(d["u0"].copy())
state = {"chi": 0.0}

def ifunction(ts, t, x, xdot, f):
    A.mult(x, f)
    f.aypx(-1.0, xdot)
    f.axpy(-1.0, b0)
    f.axpy(-state["chi"], s)

def ijacobian(ts, t, x, xdot, shift, J, P):
    A.copy(P)
    P.scale(-1.0)
    P.shift(shift)
    return True

J = A.duplicate(copy=True)
wall, steps, rejected, states = 0.0, 0, 0, []
for a, b, chi in zip(edges[:-1], edges[1:], chis):
    state["chi"] = float(chi)
    ts = PETSc.TS().create()
    ts.setProblemType(PETSc.TS.ProblemType.LINEAR)
    ts.setType(PETSc.TS.Type.BDF)
    ts.setIFunction(ifunction, PETSc.Vec().createSeq(n))
    ts.setIJacobian(ijacobian, J, J)
    ts.setTime(float(a))
    ts.setTimeStep(min(dt0, float(b - a)))
    ts.setMaxTime(float(b))
    ts.setMaxSteps(10**7)
    ts.setExactFinalTime(PETSc.TS.ExactFinalTime.MATCHSTEP)
    ts.setTolerances(rtol=rtol, atol=rtol * float(d["scale"]))
    ts.getSNES().setType("ksponly")
    ts.getSNES().getKSP().setType("preonly")
    ts.getSNES().getKSP().getPC().setType("lu")
    opts = PETSc.Options()
    opts["ts_bdf_order"] = 2
    opts["ts_adapt_type"] = "basic"
    ts.setFromOptions()
    t0 = time.perf_counter()
    ts.solve(u)
    wall += time.perf_counter() - t0
    steps += ts.getStepNumber()
    rejected += ts.getStepRejections()
    if float(b) in outs:
        states.append(u.getArray().tolist())
print(json.dumps({"wall_s": wall, "steps": steps, "rejected": rejected, "states": states}))
'''


def petsc_adaptive(scene, system, u0: np.ndarray, rtol: float, dt0: float,
                   scale: float) -> dict | None:
    """PETSc TS BDF2 (adaptive) on the free-dof ODE; None when no petsc4py is found.
    Returns wall_s, steps, rejected and the free-dof states at the output times."""
    py = petsc_python()
    if py is None:
        return None
    rhs, J, f = _ode(system)
    J = J.tocsr()
    outs = scene.time.output_times
    edges = sorted({0.0, *break_times(scene), *outs})
    zero = np.zeros(len(f))
    b_off = rhs(-1.0, zero)  # before any window: the source is off
    b_on = rhs(0.5, zero)  # inside the first window (0, 1)
    mids = [0.5 * (a + b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    chi = [float(any(s.active(t) for s in scene.sources)) for t in mids]
    with tempfile.TemporaryDirectory() as tmp:
        data, script = Path(tmp) / "system.npz", Path(tmp) / "ts.py"
        np.savez(data, n=len(f), indptr=J.indptr, indices=J.indices, data=J.data, b0=b_off,
                 s=b_on - b_off, edges=np.array(edges), chi=np.array(chi),
                 outs=np.array(outs), u0=np.asarray(u0, dtype=float)[f], scale=scale)
        script.write_text(SCRIPT)
        out = subprocess.run([py[0], str(script), str(data), str(rtol), str(dt0)],
                             env=dict(py[1], OMP_NUM_THREADS="1"), capture_output=True,
                             text=True, timeout=900, check=True)
    res = json.loads(out.stdout.strip().splitlines()[-1])
    res["free"] = f
    return res


def petsc_rows(scene, system, u0, ref: np.ndarray, size: float, rtols, dt0: float) -> list:
    """Error (full T at the outputs against the reference) and wall time per rtol."""
    rows = []
    for rtol in rtols:
        res = petsc_adaptive(scene, system, u0, rtol, dt0, size)
        if res is None:
            return []
        full = np.tile(np.asarray(u0, dtype=float), (len(res["states"]), 1))
        full[:, res["free"]] = np.array(res["states"])
        err = float(np.abs(full[:, : system.n_T] - ref).max() / size)
        rows.append({"rtol": rtol, "error": err, "wall_s": res["wall_s"],
                     "steps": res["steps"], "rejected": res["rejected"]})
    return rows


def available() -> bool:
    """True where the system python imports petsc4py."""
    return petsc_python() is not None and os.path.exists("/usr/bin/python3")
