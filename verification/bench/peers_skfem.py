"""scikit-fem by hand: P1 (Q1 on the 3D box) with consistent mass and BDF2, splu reused.

What a user of scikit-fem writes for the time-to-error problems, B u' + C u = r(t):

- Fourier: B = M, C = alpha K (u the temperature), r = M g(t) with g the nodal closed-form
  source of `verification.bench.peers_problems.GaussianSource`;
  the erf bar's wall node held at T_s.
- Cattaneo (carey-tsai), tau T'' + T' = alpha T_xx as the pair (T, V = T'):
  B = [[M, 0], [0, tau M]], C = [[0, -M], [alpha K, M]], the wall node T_s (V = 0 there).

BDF2 (BDF1 for the first step): (3/2 B + dt C) u^{n+1} = B (2 u^n - u^{n-1}/2) + dt r^{n+1},
both matrices factorised once by splu. Wall time: mesh, assembly, factorisations, stepping.
Error weights: the lumped mass (row sums of M).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from skfem import (
    Basis,
    BilinearForm,
    ElementHex1,
    ElementLineP1,
    ElementTriP1,
    MeshHex,
    MeshLine1,
    MeshTri,
    asm,
)
from skfem.helpers import dot, grad

from verification.bench.peers_problems import axes, peer_source


def _mesh(scene, res):
    ax = axes(scene, res)
    if len(ax) == 1:
        return MeshLine1.init_tensor(ax[0]), ElementLineP1()
    if len(ax) == 2:
        return MeshTri.init_tensor(*ax), ElementTriP1()
    return MeshHex.init_tensor(*ax), ElementHex1()


def _assemble(scene, res):
    mesh, elem = _mesh(scene, res)
    basis = Basis(mesh, elem)
    M = asm(BilinearForm(lambda u, v, w: u * v), basis).tocsr()
    K = asm(BilinearForm(lambda u, v, w: dot(grad(u), grad(v))), basis).tocsr()
    return mesh, M, K


def _bdf2(B, C, r, u, dt, steps):
    """Constant-step BDF2 from u (BDF1 first); r(t) the right-hand side."""
    lu1 = spla.splu((B + dt * C).tocsc())
    lu2 = spla.splu((1.5 * B + dt * C).tocsc())
    u_old, u = u, lu1.solve(B @ u + dt * r(dt))
    for k in range(2, steps + 1):
        u, u_old = lu2.solve(B @ (2.0 * u - 0.5 * u_old) + dt * r(k * dt)), u
    return u


def skfem_run(scene, res: int, steps: int) -> dict:
    """One run: the node field at the end, its points and weights, and the wall time."""
    t0, c0 = time.perf_counter(), time.process_time()
    mesh, M, K = _assemble(scene, res)
    pts = mesh.p.T.copy()
    n, dt, m = len(pts), scene.time.end / steps, scene.material
    left = scene.boundary_on("left") if scene.dim == 1 else None
    fixed = np.flatnonzero(np.isclose(pts[:, 0], 0.0)) if left is not None and \
        left.kind == "temperature" else np.zeros(0, int)
    free = np.setdiff1d(np.arange(n), fixed)
    g = np.full(len(fixed), left.value if len(fixed) else 0.0)
    Mff, Kff, Kfc = M[free][:, free], K[free][:, free], K[free][:, fixed]
    nf = len(free)
    if m.model == "fourier":
        src = peer_source(scene)
        lift = -m.alpha * (Kfc @ g)
        B, C = Mff, m.alpha * Kff
        if src is None:
            def r(t):
                return lift
        else:
            def r(t):
                return Mff @ src.rate(pts[free], t) + lift
        u = _bdf2(B, C, r, np.full(nf, scene.initial.T), dt, steps)[:nf]
    else:  # Cattaneo, F_T = 0
        Z = sp.csr_matrix((nf, nf))
        B = sp.bmat([[Mff, Z], [Z, m.tau * Mff]], format="csr")
        C = sp.bmat([[Z, -Mff], [m.alpha * Kff, Mff]], format="csr")
        rhs = np.concatenate([np.zeros(nf), -m.alpha * (Kfc @ g)])
        u = _bdf2(B, C, lambda t: rhs, np.zeros(2 * nf), dt, steps)[:nf]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    T = np.empty(n)
    T[free], T[fixed] = u, g
    return {"points": pts, "weights": np.asarray(M.sum(axis=1)).ravel(), "T": T, "t": steps * dt,
            "wall_s": wall, "cpu_s": cpu}
