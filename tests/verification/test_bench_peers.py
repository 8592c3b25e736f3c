"""Time-to-error against the peers: the error measure, the peers' own answers, the table."""

from __future__ import annotations

import math

import numpy as np
import pytest

from verification.bench.peers import _record, peer_runs, tte_rows
from verification.bench.peers_fd import cattaneo_fd, fourier_fd
from verification.bench.peers_problems import exact_at, field_error, peer_source, problems

PROBLEMS = problems()


@pytest.mark.parametrize("norm,expected", [("l2", 0.01), ("l1", 0.01)])
def test_field_error_known_answer(norm, expected):
    x = np.linspace(0.0, 1.0, 101)
    w = np.full(x.size, 0.01)
    exact = np.sin(3 * x) + 2.0
    assert field_error(exact, exact, w, norm) == 0.0
    got = field_error(1.01 * exact, exact, w, norm)
    assert abs(got - expected) < 1e-12, got


@pytest.mark.parametrize("name", ["gaussian-plate", "goldak-block"])
def test_fd_insulated_box_conserves(name):
    """Mirror ends with trapezoid weights: w^T A = 0, so the FD peer keeps the energy."""
    fd = fourier_fd(PROBLEMS[name].scene, 10)
    leak = np.abs(fd.weights @ fd.A).max() / np.abs(fd.A).max()
    assert leak < 1e-12, leak


def test_peer_source_delivers_the_power():
    """The closed-form rate integrates (trapezoid, fine grid) to P / (rho c d)."""
    sc = PROBLEMS["gaussian-plate"].scene
    fd = fourier_fd(sc, 400)
    src = peer_source(sc)
    m = sc.material
    got = fd.weights @ src.rate(fd.points, 0.1)
    want = sc.sources[0].power / (m.rho * m.c * sc.domain.thickness)
    assert abs(got / want - 1.0) < 1e-6, got / want


def test_cattaneo_fd_reaches_the_exact_front():
    """carey-tsai's FD peer operator, marched by scipy BDF2, is within 3e-2 (L1) of the
    exact travelling jump (PETSc's run of the same system gave 2.05e-2 at 400/500)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    prob = PROBLEMS["carey-tsai"]
    sc = prob.scene
    fd = cattaneo_fd(sc, 400)
    steps, identity = 500, sp.identity(fd.A.shape[0], format="csc")
    dt = sc.time.end / steps
    u_old = fd.u0
    u = spla.spsolve((identity - dt * fd.A).tocsc(), u_old + dt * fd.b)
    lu = spla.splu((1.5 * identity - dt * fd.A).tocsc())
    for _ in range(steps - 1):
        u, u_old = lu.solve(2.0 * u - 0.5 * u_old + dt * fd.b), u
    err = field_error(fd.field(u), exact_at(prob, fd.points, sc.time.end), fd.weights, "l1")
    assert 1e-3 < err < 3e-2, err


def _skfem_erf():
    pytest.importorskip("skfem")
    from verification.bench.peers_skfem import skfem_run

    prob = PROBLEMS["erf-bar"]
    r = skfem_run(prob.scene, 200, 40)
    return prob, _record(prob, "skfem", 200, 40, r["wall_s"], r["T"], r["points"],
                         r["weights"], r["t"])


def test_skfem_peer_error_and_moved_nodes():
    """The peer reaches its BDF2 error; the same field against the exact solution at nodes
    moved by 5 % of the bar must show a large error (the comparison can fail)."""
    prob, rec = _skfem_erf()
    assert rec["error"] < 2e-4, rec
    assert rec["error_moved"] > 100 * rec["error"], rec


def test_petsc_peer_matches_the_fd_answer():
    from verification.bench.peers_petsc import petsc_python

    py = petsc_python()
    if py is None:
        pytest.skip("no system python with petsc4py (python3-petsc4py-real)")
    prob = PROBLEMS["erf-bar"]
    runs, notes = peer_runs(prob, True, 1, py)
    petsc = [r for r in runs if r["peer"].startswith("PETSc")]
    assert petsc and not notes, notes
    errs = [r["error"] for r in petsc]
    assert min(errs) < 1e-4 and all(r["error_moved"] > 0.1 for r in petsc), petsc


def test_petsc_peer_against_scipy_bdf2():
    """PETSc's TSBDF2 on the FD system equals the same BDF2 done with scipy (to 1e-9): its
    start, logged from the IFunction times and shifts, is backward Euler to dt/2, BDF2 of
    step dt/2 to dt, then BDF2 of step dt on the history (0, dt, 2 dt, ...)."""
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from verification.bench.peers_petsc import petsc_python, petsc_run

    py = petsc_python()
    if py is None:
        pytest.skip("no system python with petsc4py (python3-petsc4py-real)")
    sc = PROBLEMS["gaussian-plate"].scene
    src = peer_source(sc)
    r = petsc_run(lambda: fourier_fd(sc, 20), sc.time.end, 10, src, py, repeat=1)
    fd, dt = r["fd"], sc.time.end / 10
    eye = sp.identity(fd.A.shape[0], format="csc")

    def g(t):
        return fd.b + src.rate(fd.points, t)

    def solve(shift, rhs):
        return spla.spsolve((shift * eye - fd.A).tocsc(), rhs)

    h = dt / 2
    half = solve(1.0 / h, fd.u0 / h + g(h))
    u_old, u = fd.u0, solve(1.5 / h, (2.0 * half - 0.5 * fd.u0) / h + g(dt))
    for k in range(2, 11):
        u, u_old = solve(1.5 / dt, (2.0 * u - 0.5 * u_old) / dt + g(k * dt)), u
    diff = np.abs(r["u"] - u).max() / np.abs(u).max()
    assert diff < 1e-9, diff


def test_tte_rows_pick_the_fastest_that_reaches():
    prob = PROBLEMS["erf-bar"]
    ours = [{"peer": "ours", "config": "a", "n": 1, "steps": 1, "wall_s": 1.0, "error": 5e-4},
            {"peer": "ours", "config": "b", "n": 2, "steps": 2, "wall_s": 3.0, "error": 5e-5}]
    peers = [{"peer": "p", "n": 1, "steps": 1, "wall_s": 2.0, "error": 8e-4},
             {"peer": "p", "n": 2, "steps": 2, "wall_s": 0.5, "error": 2e-3}]
    rows = tte_rows(prob, ours, peers)
    by = {r["target"]: r for r in rows}
    assert by[1e-3]["ours_s"] == 1.0 and by[1e-3]["peer_s"] == 2.0, by[1e-3]
    assert by[1e-3]["speedup"] == 2.0 and by[1e-3]["ours_config"].startswith("a"), by[1e-3]
    assert by[1e-4]["ours_s"] == 3.0 and math.isnan(by[1e-4]["peer_s"]), by[1e-4]
    assert math.isnan(by[1e-3]["speedup_cpu"]), by[1e-3]  # no CPU times recorded


def test_tte_rows_cpu_columns_pick_by_cpu_time():
    """The CPU columns take the least CPU time among the runs that reach the target (which
    need not be the fastest by wall)."""
    prob = PROBLEMS["erf-bar"]
    ours = [{"peer": "ours", "config": "a", "n": 1, "steps": 1, "wall_s": 1.0, "cpu_s": 0.9,
             "error": 5e-4},
            {"peer": "ours", "config": "b", "n": 2, "steps": 2, "wall_s": 1.5, "cpu_s": 0.4,
             "error": 5e-4}]
    peers = [{"peer": "p", "n": 1, "steps": 1, "wall_s": 2.0, "cpu_s": 1.2, "error": 8e-4}]
    by = {r["target"]: r for r in tte_rows(prob, ours, peers)}
    assert by[1e-3]["ours_cpu_s"] == 0.4 and by[1e-3]["peer_cpu_s"] == 1.2, by[1e-3]
    assert abs(by[1e-3]["speedup_cpu"] - 3.0) < 1e-12 and by[1e-3]["speedup"] == 2.0, by[1e-3]


def test_exact_solutions_differ_from_moved_ones():
    """Each problem's exact field changes under the 5 % shift used as the known wrong answer."""
    for prob in PROBLEMS.values():
        sc = prob.scene
        pts = np.stack(np.meshgrid(*[np.linspace(0.1 * L, 0.9 * L, 5) for L in
                                     sc.domain.size], indexing="ij"), -1).reshape(-1, sc.dim)
        t = sc.time.end
        shift = np.zeros(sc.dim)
        shift[0] = 0.05 * sc.domain.size[0]
        a, b = exact_at(prob, pts, t), exact_at(prob, pts + shift, t)
        assert np.abs(a - b).max() > 1e-2 * np.abs(a).max(), prob.name


@pytest.mark.parametrize("quick", [True, False])
def test_ours_ladder_keeps_p1_fem_uncapped_in_1d(quick):
    """carey-tsai's targets are reached first by P1 FEM (L1 1.05e-2 at 200 nodes, 250 steps):
    a cap on FEM resolution in 1D would leave them to pairwise, which needs 1600 nodes."""
    from verification.bench.ours_ladder import candidates

    assert ("fem", "P1", None) in candidates(1, quick), candidates(1, quick)


@pytest.mark.parametrize("name", ["erf-bar", "carey-tsai", "gaussian-plate", "goldak-block"])
def test_problems_have_no_probes(name):
    """No peer reads probes, so ours builds no probe transfer either (a fair set-up)."""
    assert PROBLEMS[name].scene.time.probes == (), PROBLEMS[name].scene.time.probes


def test_every_side_repeats_to_the_same_sample():
    """`again`: at least `repeat` runs, then until they add up to SAMPLE_S, at most
    MAX_REPEAT; a run over LONG_RUN_S alone. A 1 ms run is taken SAMPLE_S / 1 ms times."""
    from verification.bench import peers_petsc as pp

    def count(wall: float, repeat: int) -> int:
        k, total, best = 0, 0.0, float("inf")
        while k == 0 or pp.again(k, total, best, repeat):
            k, total, best = k + 1, total + wall, min(best, wall)
        return k

    assert count(1e-3, 3) == round(pp.SAMPLE_S / 1e-3), count(1e-3, 3)
    assert count(0.02, 3) == 3, count(0.02, 3)  # longer runs: the `repeat` floor
    assert count(1e-6, 3) == pp.MAX_REPEAT, count(1e-6, 3)
    assert count(2 * pp.LONG_RUN_S, 3) == 1, count(2 * pp.LONG_RUN_S, 3)
    assert count(0.1, 1) == 1 and count(0.1, 2) == 2
