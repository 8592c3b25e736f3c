"""Collocated SBP formulation on gmsh clouds: SBP identities, no growing mode, energy decay."""

import sys

import numpy as np
import pytest
import scipy.sparse as sp

import mps
from cfcore.material import Material
from cfcore.presets import first_order_scheme
from cfcore.scene import Boundary, DiscretizationChoice, Domain, IntegratorChoice, Scene
from cfcore.system import build_cf_system
from mps.cloud import gmsh_cloud
from mps.collocated import collocated_operators
from mps.damping import compact_minus_wide
from mps.neighbours import find_neighbours
from mps.particles import lattice
from mps.sbp import compatible_measures, sbp_pairs

DOMAINS = {"disc": Domain("disc", radius=1.0),
           "annulus": Domain("annulus", radius=1.0, inner_radius=0.4)}


def _material(F_T):
    return Material(1.0, 1.0, 1.0, tau=0.0 if F_T == 1.0 else 0.1, F_T=F_T)


INSULATED = (Boundary("all", "insulated"),)


def _scene(shape, mat, bcs=INSULATED, res=10):
    return Scene("s", "s", mat, DOMAINS[shape], boundaries=bcs,
                 discretization=DiscretizationChoice(resolution=res))


def _spectrum(system):
    """Eigenvalues of -M^-1 K on the free dofs (dense: small clouds only)."""
    free = np.setdiff1d(np.arange(system.n), system.constraint.dofs)
    M = system.M.toarray()[np.ix_(free, free)]
    K = system.K.toarray()[np.ix_(free, free)]
    return np.linalg.eigvals(-np.linalg.solve(M, K))


@pytest.mark.parametrize("shape", DOMAINS)
@pytest.mark.parametrize("prior", ["meshless", "galerkin"])
@pytest.mark.parametrize("r_e", [1.05, 2.1])
def test_sbp_identities(shape, prior, r_e):
    """Q + Q^T = E (diagonal), Q 1 = 0, Q x_c = V delta_kc, to round-off."""
    p = gmsh_cloud(DOMAINS[shape], 12)
    pairs = sbp_pairs(p, find_neighbours(p.points, r_e * p.h), prior)
    scale = pairs.volumes.max()
    for k, Q in enumerate(pairs.Q):
        sym = (Q + Q.T).tocsr()
        off = sym - sp.diags(sym.diagonal())
        assert abs(off).max() < 1e-12 * scale, abs(off).max()
        assert np.abs(Q @ np.ones(p.n)).max() < 1e-11 * scale
        for c in range(2):
            err = np.abs(Q @ p.points[:, c] - pairs.volumes * (k == c)).max()
            assert err < 1e-11 * scale, (k, c, err)
    assert pairs.residual < 1e-10, pairs.residual


@pytest.mark.parametrize("shape", DOMAINS)
def test_disc_and_annulus_measures_are_already_compatible(shape):
    """The quadratic divergence theorem holds on the gmsh disc/annulus (no projection)."""
    p = gmsh_cloud(DOMAINS[shape], 12)
    V, A, defect = compatible_measures(p)
    assert defect < 1e-13, defect
    assert np.array_equal(V, p.volumes) and np.array_equal(A, p.faces.measure)


@pytest.mark.parametrize("shape", DOMAINS)
@pytest.mark.parametrize("r_e", [1.05, 1.5, 2.1, 3.1])
@pytest.mark.parametrize("F_T", [0.0, 0.5, 1.0])
def test_no_growing_mode_on_clouds(shape, r_e, F_T):
    """max Re lambda(-M^-1 K) <= 1e-10 |lambda|max, insulated walls (SAT boundary)."""
    mat = _material(F_T)
    d = mps.discretise(_scene(shape, mat), formulation="collocated", kernel_radius=r_e)
    ev = _spectrum(build_cf_system(d.operators, mat))
    scale = np.abs(ev).max()
    assert ev.real.max() <= 1e-10 * scale, (ev.real.max(), scale)


@pytest.mark.parametrize("shape", DOMAINS)
def test_no_growing_mode_with_temperature_and_convection(shape):
    mat = _material(0.5)
    bcs = (Boundary("outer", "temperature", 0.0),
           Boundary("all", "convection", h=5.0, T_inf=1.0))
    d = mps.discretise(_scene(shape, mat, bcs), formulation="collocated")
    ev = _spectrum(build_cf_system(d.operators, mat))
    assert ev.real.max() <= 1e-10 * np.abs(ev).max(), ev.real.max()


def test_previous_corrected_dg_grows_on_the_disc(monkeypatch):
    """Control: the previous corrected D G on the same cloud HAS growing modes."""
    monkeypatch.setattr(sys.modules["mps.discretise"], "COLLOCATED_CONSTRUCTION",
                        "corrected-dg")
    mat = _material(0.5)
    d = mps.discretise(_scene("disc", mat), formulation="collocated")
    ev = _spectrum(build_cf_system(d.operators, mat))
    assert ev.real.max() > 1e-3 * np.abs(ev).max(), ev.real.max()


@pytest.mark.parametrize("shape", DOMAINS)
@pytest.mark.parametrize("F_T, construction", [(0.0, "sbp-compact"), (1.0, "sbp-wide")])
def test_linear_steady_state_is_exact_on_clouds(shape, F_T, construction, monkeypatch):
    """T = 3 + 2 x - y, q = -k grad T: K u = -A (q.n) (the SAT wall term) to round-off.

    The compact Fourier part (P1 stiffness) sees the polygon's facet normals, not the arc
    normals of the SAT faces, so the exactness check of the Fourier part uses 'sbp-wide'.
    """
    monkeypatch.setattr(sys.modules["mps.discretise"], "COLLOCATED_CONSTRUCTION", construction)
    mat = Material(2.0, 1.0, 1.0, tau=0.0 if F_T == 1.0 else 0.1, F_T=F_T)
    g = np.array([2.0, -1.0])
    p = gmsh_cloud(DOMAINS[shape], 12)
    d = mps.discretise(_scene(shape, mat, res=12), formulation="collocated")
    system = build_cf_system(d.operators, mat)
    T = 3.0 + d.points @ g
    u = T if system.n_q == 0 else np.r_[T, -(1 - F_T) * mat.k * np.repeat(g, p.n)]
    qn = -mat.k * p.faces.normal @ g
    wall = np.bincount(p.faces.index, p.faces.measure * qn, minlength=p.n)
    residual = system.K @ u + np.r_[wall, np.zeros(system.n_q)]
    assert np.abs(residual).max() < 1e-10, np.abs(residual).max()


def _energy_run(steps, preset, res=8):
    """Random T, qC on the insulated disc (F_T = 0.5): energy 1/2 u^T P u at every 100 steps."""
    from cfcore.march import integrate

    mat = _material(0.5)
    d = mps.discretise(_scene("disc", mat, res=res), formulation="collocated")
    system = build_cf_system(d.operators, mat)
    rng = np.random.default_rng(3)
    u0 = rng.standard_normal(system.n)
    P = system.M.diagonal().copy()
    P[system.n_T:] /= (1.0 - mat.F_T) * mat.k
    out = list(range(0, steps + 1, 100))
    tr = integrate(system, first_order_scheme(IntegratorChoice(preset)), 1e-3, steps, u0,
                   output_steps=out, start="zero")
    return np.einsum("ti,i,ti->t", tr.states, P, tr.states) / 2.0


@pytest.mark.parametrize("preset", ["crank-nicolson", "gear"])
def test_energy_does_not_grow(preset):
    """1e4 steps: the energy never exceeds its start; Crank-Nicolson: never increases."""
    E = _energy_run(10_000, preset)
    assert E.max() <= E[0] * (1 + 1e-12), (E.max(), E[0])
    if preset == "crank-nicolson":
        assert np.all(np.diff(E) <= 1e-12 * E[0]), np.diff(E).max()


@pytest.mark.slow
def test_energy_stress_1e5_steps():
    E = _energy_run(100_000, "crank-nicolson")
    assert np.all(np.diff(E) <= 1e-12 * E[0]), np.diff(E).max()
    assert E[-1] < E[0], (E[-1], E[0])


@pytest.mark.parametrize("kind", ["disc", "annulus", "rectangle", "interval", "box"])
def test_compact_minus_wide_damping_is_psd_and_conservative(kind):
    """D = K - C^T max(V, M_L)^-1 C: eigenvalues >= -1e-12 max, D 1 = 0, D x = 0."""
    if kind in DOMAINS:
        p = gmsh_cloud(DOMAINS[kind], 10)
    else:
        size = {"rectangle": (1.0, 0.7), "interval": (1.0,), "box": (1.0, 1.0, 1.0)}[kind]
        p = lattice(Domain(kind, size), 4 if kind == "box" else 9)
    D = compact_minus_wide(p, p.volumes).toarray()
    ev = np.linalg.eigvalsh(D)
    assert ev.min() >= -1e-12 * ev.max(), (ev.min(), ev.max())
    assert np.abs(D @ np.ones(p.n)).max() < 1e-12 * ev.max()
    assert ev.max() > 0.1, ev.max()  # the damping is not void


def test_damping_on_a_1d_lattice_is_a_quarter_biharmonic():
    """Interior rows of D on a 1D lattice: (h^2 / 4) K V^-1 K, i.e. [1 -4 6 -4 1] / (4 h)."""
    p = lattice(Domain("interval", (1.0,)), 10)
    D = compact_minus_wide(p, p.volumes).toarray()
    h = p.h
    assert np.allclose(D[5, 3:8] * 4 * h, [1, -4, 6, -4, 1], atol=1e-12), D[5, 3:8] * 4 * h


@pytest.mark.parametrize("shape, lattice_kind", [("disc", False), ("rectangle", True)])
def test_default_construction_per_particle_kind(shape, lattice_kind):
    """Default: damped on clouds (damping matrix present), compact on lattices (none)."""
    from mps.boundary import boundary_data

    p = gmsh_cloud(DOMAINS[shape], 10) if not lattice_kind else \
        lattice(Domain("rectangle", (1.0, 1.0)), 8)
    sc = Scene("s", "s", _material(0.5), DOMAINS.get(shape, Domain("rectangle", (1.0, 1.0))),
               boundaries=INSULATED)
    co = collocated_operators(p, find_neighbours(p.points, 2.1 * p.h), boundary_data(p, sc, 1.0),
                              1.0)
    assert (co.damping is None) == lattice_kind
    assert co.laplacian is not None
