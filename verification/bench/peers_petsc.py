"""PETSc TS (petsc4py) on the finite-difference problems of `verification.bench.peers_fd`.

petsc4py comes from Debian's python3-petsc4py (PyPI's compiles PETSc), so it runs under the
system python in a subprocess, fed the CSR matrix, b, u0 and the source as an .npz file.
TSBDF order 2 (or TSCN, for the problems with smooth data) at fixed dt (TSBDF's start,
logged: backward Euler to dt/2, BDF2 of step dt/2 to dt, then BDF2 of step dt on the history
0, dt, 2 dt, ...), problem type linear, SNES
ksponly, KSP preonly with LU: the Jacobian shift I - A is rebuilt only when the shift changes
(TS's shift varies in the last bits from step to step, which refactorised 15 times in 50
steps), so the LU factor is reused between steps. Wall time: from building the PETSc matrix
to the end of TSSolve, measured inside the subprocess (its interpreter start and imports are
not counted), plus the parent's scipy assembly; the CPU time of the same two parts beside
it (`cpu_s`, min over the repeats; every side repeats a configuration as `again` says).
The source g(t) is the closed form of `verification.bench.peers_problems.GaussianSource`,
re-implemented in the script (numpy only).
"""

from __future__ import annotations

import os
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy.sparse as sp

PETSC_DIRS = ("/usr/lib/petsc", "/usr/lib/petscdir/petsc3.18/x86_64-linux-gnu-real")
SYSTEM_PYTHON = "/usr/bin/python3"
LONG_RUN_S = 5.0  # a run longer than this is not repeated (here and in the other sides)
# every side repeats a configuration at least `repeat` times and until its runs add up to
# SAMPLE_S (MAX_REPEAT times at most), the minimum kept: on the shared two cores the same
# 0.5 ms erf-bar rung took 0.45 .. 0.97 ms as the min of three (one session, measured)
SAMPLE_S = 0.03
MAX_REPEAT = 40


def again(k: int, total: float, best: float, repeat: int) -> bool:
    """Whether a side runs its configuration once more after k runs taking `total` seconds
    (fastest `best`): to `repeat` runs, then while they add up to less than SAMPLE_S; a run
    over LONG_RUN_S is not repeated."""
    if best > LONG_RUN_S or k >= MAX_REPEAT:
        return False
    return k < repeat or total < SAMPLE_S

SCRIPT = r'''
import sys, time
import numpy as np
from petsc4py import PETSc
with np.load(sys.argv[1]) as f:
    d = {k: f[k] for k in f.files}  # an NpzFile reads the archive at every access
end, steps, repeat = float(d["end"]), int(d["steps"]), int(d["repeat"])
method = str(d["method"])
src = "coef" in d


def rate(t):
    # separable: one factor per axis on that axis's nodes, their outer product in C order
    out = np.full(1, float(d["coef"]))
    for k in range(int(d["dim"])):
        L, r, x = d["size"][k], d["radii"][k], d[f"axis{k}"]
        p = np.interp(t, d["path_t"], d["path_p"][:, k])
        f = np.zeros(len(x))
        for m in (-1, 0, 1):
            f += np.exp(-((x - p - 2 * m * L) / r) ** 2) + np.exp(-((x + p - 2 * m * L) / r) ** 2)
        out = np.multiply.outer(out, f)
    return out.ravel()


def solve():
    n = d["shape"][0]
    A = PETSc.Mat().createAIJ([n, n], csr=(d["indptr"], d["indices"], d["data"]))
    J = A.duplicate(copy=True)
    b = PETSc.Vec().createWithArray(d["b"].copy())
    g = b.duplicate()
    last = [None]

    def ifunction(ts, t, x, xdot, f):
        A.mult(x, f)
        f.aypx(-1.0, xdot)
        f.axpy(-1.0, b)
        if src:
            g.setArray(rate(t))
            f.axpy(-1.0, g)

    def ijacobian(ts, t, x, xdot, shift, Jm, P):
        if last[0] is None or abs(shift - last[0]) > 1e-10 * abs(shift):  # round-off
            A.copy(P, structure=PETSc.Mat.Structure.SAME_NONZERO_PATTERN)
            P.scale(-1.0)
            P.shift(shift)
            last[0] = shift
        return True

    u = PETSc.Vec().createWithArray(d["u0"].copy())
    ts = PETSc.TS().create()
    ts.setProblemType(PETSc.TS.ProblemType.LINEAR)
    ts.setType(PETSc.TS.Type.BDF if method == "bdf2" else PETSc.TS.Type.CN)
    ts.setIFunction(ifunction, b.duplicate())
    ts.setIJacobian(ijacobian, J, J)
    ts.setTimeStep(end / steps)
    ts.setMaxSteps(steps)
    ts.setMaxTime(end)
    ts.setExactFinalTime(PETSc.TS.ExactFinalTime.MATCHSTEP)
    opts = PETSc.Options()
    opts["ts_adapt_type"] = "none"
    opts["ts_bdf_order"] = 2
    ts.getSNES().setType("ksponly")
    ts.getSNES().getKSP().setType("preonly")
    ts.getSNES().getKSP().getPC().setType("lu")
    ts.setFromOptions()
    ts.solve(u)
    return u.getArray().copy(), ts.getTime(), ts.getStepNumber()


best = best_cpu = float("inf")
k, total = 0, 0.0
while k == 0 or (best <= float(d["long"]) and k < int(d["max_repeat"])  # the parent's
                 and (k < repeat or total < float(d["sample"]))):  # `again`
    t0, c0 = time.perf_counter(), time.process_time()
    u, t_end, nsteps = solve()
    wall = time.perf_counter() - t0
    best, total, k = min(best, wall), total + wall, k + 1
    best_cpu = min(best_cpu, time.process_time() - c0)
np.savez(sys.argv[2], u=u, t=t_end, steps=nsteps, wall=best, cpu=best_cpu)
'''


def petsc_python() -> tuple[str, dict] | None:
    """(system python, environment) under which petsc4py imports, or None."""
    for d in PETSC_DIRS:
        env = dict(os.environ, PETSC_DIR=d, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1")
        try:
            ok = subprocess.run([SYSTEM_PYTHON, "-c", "from petsc4py import PETSc"], env=env,
                                capture_output=True, timeout=60).returncode == 0
        except (OSError, subprocess.TimeoutExpired):
            ok = False
        if ok:
            return SYSTEM_PYTHON, env
    return None


def _with_diagonal(A) -> sp.csr_matrix:
    """A in CSR with every diagonal entry stored (explicit zeros kept): the shifted
    Jacobian shift I - A then has A's pattern."""
    C = (sp.csr_matrix(A) + sp.identity(A.shape[0], format="csr")).tocoo()
    data = C.data.copy()
    data[C.row == C.col] -= 1.0
    out = sp.csr_matrix((data, (C.row, C.col)), shape=A.shape)
    out.sort_indices()
    return out


def petsc_run(build, end: float, steps: int, source, py: tuple[str, dict],
              repeat: int = 3, method: str = "bdf2") -> dict:
    """Assemble with `build()` (timed, min of `repeat`), march in PETSc (TSBDF order 2 or,
    method 'cn', TSCN); the final state."""
    t_asm = c_asm = np.inf
    k, total = 0, 0.0
    while k == 0 or again(k, total, t_asm, repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fd = build()
        wall = time.perf_counter() - t0
        t_asm, total, k = min(t_asm, wall), total + wall, k + 1
        c_asm = min(c_asm, time.process_time() - c0)
    A = _with_diagonal(fd.A)
    data = dict(shape=np.array(A.shape), indptr=A.indptr.astype(np.int32),
                indices=A.indices.astype(np.int32), data=A.data, b=fd.b, u0=fd.u0,
                end=end, steps=steps, repeat=repeat, method=method, long=LONG_RUN_S,
                sample=SAMPLE_S, max_repeat=MAX_REPEAT)
    if source is not None:
        data |= dict(coef=source.coef, radii=np.array(source.radii), path_t=source.path_t,
                     path_p=source.path_p, size=np.array(source.size),
                     dim=len(source.size))
        data |= {f"axis{k}": np.unique(fd.points[:, k]) for k in range(len(source.size))}
    with tempfile.TemporaryDirectory(prefix="cfheat-petsc-") as tmp:
        tmp = Path(tmp)
        (tmp / "run.py").write_text(SCRIPT)
        np.savez(tmp / "in.npz", **data)
        proc = subprocess.run([py[0], str(tmp / "run.py"), str(tmp / "in.npz"),
                               str(tmp / "out.npz")], env=py[1], capture_output=True,
                              text=True, timeout=900, check=False)
        if proc.returncode:
            raise RuntimeError("PETSc run failed: " + proc.stderr.strip()[-400:])
        with np.load(tmp / "out.npz") as res:
            out = {k: res[k] for k in res.files}
    if int(out["steps"]) != steps:
        raise ValueError(f"PETSc took {int(out['steps'])} steps, asked for {steps}")
    return {"fd": fd, "u": out["u"], "t": float(out["t"]),
            "wall_s": float(out["wall"]) + t_asm, "cpu_s": float(out["cpu"]) + c_asm}
