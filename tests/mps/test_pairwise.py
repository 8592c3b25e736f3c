"""Pairwise edge formulation: conservation to round-off, order-2 Voronoi fluxes on a gmsh disc,
monotone upwind Cattaneo fronts."""

import numpy as np
import pytest

import mps
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import integrate, solve_steady
from cfcore.material import Material
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    Leg,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.system import build_cf_system

GEAR = GS4FirstOrder.from_spectral_radii(0.0, 0.0)


@pytest.mark.parametrize("formulation", ["pairwise", "pairwise-upwind"])
@pytest.mark.parametrize("mat", [Material(1.0, 1.0, 1.0, tau=0.05, F_T=0.0),
                                 Material(1.0, 1.0, 1.0, tau=0.05, F_T=0.5)],
                         ids=lambda m: m.model)
def test_energy_conserved_with_moving_gaussian(formulation, mat):
    """Insulated 2D lattice, moving gaussian: stored energy = GS4-integrated power (1e-12);
    the path keeps 6 radii from the edges, so the plate receives all of P (erfc(6) ~ 2e-17)."""
    src = Source("gaussian", 7.0, (0.3, 0.4), radius=0.05,
                 path=(Leg(0.1, (2.0, 1.0)), Leg(0.2, (0.0, -1.5))))
    sc = Scene("e", "e", mat, Domain("rectangle", (1.0, 0.8), thickness=0.01), sources=(src,),
               boundaries=(Boundary("all", "insulated"),),
               discretization=DiscretizationChoice(resolution=30, formulation=formulation))
    d = mps.discretise(sc)
    system = build_cf_system(d.operators, mat)
    traj = integrate(system, GEAR, 0.005, 40, d.initial_T)
    stored = np.array([system.stored_energy(u) - system.stored_energy(traj.states[0])
                       for u in traj.states])
    rel = np.abs(stored[-1] - traj.injected_energy[-1]) / abs(traj.injected_energy[-1])
    assert rel < 1e-12, rel
    assert abs(traj.injected_energy[-1] - 7.0 * 0.2) < 1e-12 * 7.0


def test_divergence_columns_sum_to_zero():
    sc = Scene("e", "e", Material(1, 1, 1), Domain("disc", radius=0.1),
               discretization=DiscretizationChoice(resolution=12, formulation="pairwise"))
    ops = mps.discretise(sc).operators
    assert np.abs(np.ones(ops.n_T) @ ops.div).max() < 1e-15 * ops.div.max() * 10


def test_voronoi_fluxes_converge_order_two_on_gmsh_disc():
    """Steady uniform generation in a disc, T = 0 on the rim: T = q (R^2 - r^2) / (4 k)."""
    R, k, q = 0.1, 2.0, 1000.0
    errors, hs = [], []
    for res in (10, 20, 40):
        sc = Scene("g", "g", Material(k, 1.0, 1.0), Domain("disc", radius=R),
                   sources=(Source("uniform", q, (0.0, 0.0)),),
                   boundaries=(Boundary("outer", "temperature", 0.0),),
                   discretization=DiscretizationChoice(resolution=res, formulation="pairwise"))
        d = mps.discretise(sc)
        T = solve_steady(build_cf_system(d.operators, sc.material))
        exact = q * (R**2 - np.sum(d.points**2, axis=1)) / (4 * k)
        errors.append(np.sqrt(np.sum(d.weights * (T - exact) ** 2) / np.sum(d.weights)))
        hs.append(d.info["h"])
    slope = np.polyfit(np.log(hs), np.log(errors), 1)[0]
    assert slope > 1.8, (slope, errors)


def _cattaneo_bar(formulation, res, scheme=GEAR):
    mat = Material(0.5, 1.0, 1.0, tau=0.5, F_T=0.0)  # c_T = 1 (Carey-Tsai)
    sc = Scene("c", "c", mat, Domain("interval", (1.0,)),
               boundaries=(Boundary("left", "temperature", 1.0), Boundary("right", "insulated")),
               time=TimeSettings(0.5, 1e-3),
               discretization=DiscretizationChoice(resolution=res, formulation=formulation))
    d = mps.discretise(sc)
    traj = integrate(build_cf_system(d.operators, mat), scheme, 1e-3, 500, d.initial_T)
    return traj.states[:, : d.points.shape[0]]


BACKWARD_EULER = GS4FirstOrder(0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, "backward-euler")
CRANK_NICOLSON = GS4FirstOrder.from_spectral_radii(1.0, 1.0)


@pytest.mark.parametrize("scheme", [GEAR, CRANK_NICOLSON, BACKWARD_EULER],
                         ids=["gear", "crank-nicolson", "backward-euler"])
@pytest.mark.parametrize("res", [100, 200, 400])
def test_upwind_front_is_monotone(res, scheme):
    """Before the front reaches the far wall the exact T decreases in x from 1 to 0. Upwinded,
    every step stays in [0, 1] and decreasing in x (wall face: characteristic flux, see
    `upwind_dissipation`); the central pairwise scheme rings (max ~1.15-1.2 with Gear and
    CN). With the dissipation dropped on the wall edge it overshot by 1.0-2.5% (measured
    before the fix)."""
    T_up = _cattaneo_bar("pairwise-upwind", res, scheme)
    assert T_up.max() <= 1.0 + 1e-12 and T_up.min() >= -1e-12, (T_up.max(), T_up.min())
    rise = np.diff(T_up, axis=1).max()
    assert rise <= 1e-12, rise
    if scheme is not BACKWARD_EULER:  # BE's own damping nearly hides the central ringing
        T_c = _cattaneo_bar("pairwise", res, scheme)
        assert T_c.max() > 1.1, T_c.max()


def _scipy_operators(p, edges, thick):
    """The products of the pairwise docstring by scipy: grad = diag(1/l) B, div = -B^T
    diag(a), L = div grad, the reference for the direct CSR build."""
    import scipy.sparse as sp

    B = edges.incidence()
    a = edges.a * thick
    grad = sp.diags(1.0 / edges.length) @ B
    div = -(B.T @ sp.diags(a))
    return tuple(sp.csr_matrix(m) for m in (sp.diags(p.volumes * thick),
                                            sp.diags(a * edges.length / p.dim), grad, div,
                                            div @ grad))


@pytest.mark.parametrize("domain,res", [(Domain("interval", (1.0,)), 10),
                                        (Domain("rectangle", (1.0, 0.6), thickness=0.02), 10),
                                        (Domain("rectangle", (1.0, 1.0)), 70),
                                        (Domain("box", (1.0, 0.5, 0.4)), 10),
                                        (Domain("disc", radius=0.1), 10)],
                         ids=["interval", "rectangle", "rectangle-large", "box", "disc"])
def test_direct_operators_equal_the_scipy_products(domain, res):
    """Both builds (direct arrays, scipy products above csr.SORT_MAX edges) give the
    matrices of the docstring."""
    import scipy.sparse as sp

    from mps.geometry import particles_for
    from mps.pairwise import edges_for, pairwise_operators

    p = particles_for(domain, res)
    edges = edges_for(p)
    thick = domain.plate_thickness(p.dim)
    got = pairwise_operators(p, edges, thick)
    ref = _scipy_operators(p, edges, thick)
    for name, g, r in zip(("mass_T", "mass_q", "grad", "div", "laplacian"),
                          (got.mass_T, got.mass_q, got.grad, got.div, got.laplacian), ref):
        scale = abs(r).max()
        err = abs(g - r).max() / scale
        assert err <= 4e-16, f"{name}: max |direct - scipy| / max |scipy| = {err:.3g}"
        fresh = sp.csr_matrix((g.data, g.indices, g.indptr), shape=g.shape)  # flag recomputed
        assert g.format == "csr" and fresh.has_canonical_format, f"{name}: not canonical"


def _bitwise(a, b, what):
    """Equal arrays (value, dtype, shape) or CSR matrices (structure and data)."""
    if hasattr(a, "indptr"):
        for part in ("indptr", "indices", "data"):
            _bitwise(getattr(a, part), getattr(b, part), f"{what}.{part}")
        assert a.shape == b.shape, f"{what}: shape {a.shape} vs {b.shape}"
        return
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype and a.shape == b.shape, f"{what}: {a.dtype}{a.shape} vs " \
        f"{b.dtype}{b.shape}"
    diff = np.flatnonzero(a != b)
    assert diff.size == 0, f"{what}: {diff.size} entries differ, first at {diff[:3]}: " \
        f"{a.ravel()[diff[:3]].tolist()} vs {b.ravel()[diff[:3]].tolist()}"


@pytest.mark.parametrize("res", [1, 2, 5, 50, 401])
@pytest.mark.parametrize("length,thick", [(1.0, 1.0), (0.37, 0.02)])
def test_chain_fast_paths_equal_the_general_builds(res, length, thick, monkeypatch):
    """1D lattices: the chain edges and the closed-form div and L equal the general builds
    (the per-axis edge loop, the sorted entries) bitwise."""
    import mps.pairwise as pw
    from mps.particles import lattice

    p = lattice(Domain("interval", (length,)), res)
    fast_edges, general_edges = pw.lattice_edges(p), pw._lattice_edges(p)
    for name in ("i", "j", "a", "length"):
        _bitwise(getattr(fast_edges, name), getattr(general_edges, name), f"edges.{name}")
    fast = pw.pairwise_operators(p, fast_edges, thick)
    assert pw._is_chain(fast_edges), "a 1D lattice's edges are a chain"
    monkeypatch.setattr(pw, "_is_chain", lambda e: False)
    general = pw.pairwise_operators(p, general_edges, thick)
    for name in ("mass_T", "mass_q", "grad", "div", "laplacian"):
        _bitwise(getattr(fast, name), getattr(general, name), name)


def test_chain_detection_refuses_other_edges():
    """Only the edges (k, k + 1) in order are a chain: a 2D lattice's, a reversed or a
    shortened list are not."""
    import mps.pairwise as pw
    from mps.particles import lattice

    assert not pw._is_chain(pw.lattice_edges(lattice(Domain("rectangle", (1.0, 0.5)), 4)))
    e = pw.lattice_edges(lattice(Domain("interval", (1.0,)), 6))
    assert pw._is_chain(e)
    assert not pw._is_chain(pw.Edges(e.i[::-1], e.j[::-1], e.a, e.length, e.n_points))
    assert not pw._is_chain(pw.Edges(e.i[:-1], e.j[:-1], e.a[:-1], e.length[:-1],
                                     e.n_points))
