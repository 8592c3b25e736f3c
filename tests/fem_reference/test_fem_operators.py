"""Primal mixed operators: -div grad is the stiffness, masses, BC assembly, condensation."""

import numpy as np
import pytest
import scipy.sparse as sp
from skfem import BilinearForm, CellBasis
from skfem.helpers import dot, grad

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import LinearSystem, integrate
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Scene
from cfcore.system import build_cf_system
from fem_reference import discretise
from fem_reference.meshes import build_mesh
from fem_reference.primal import LAGRANGE, primal_operators

DOMAINS = [
    (Domain("interval", (1.0,)), 12),
    (Domain("rectangle", (1.0, 0.6), thickness=0.05), 10),
    (Domain("box", (1.0, 0.5, 0.5)), 4),
    (Domain("disc", radius=0.1, thickness=0.02), 12),
]


@BilinearForm
def _laplace(u, v, w):
    return dot(grad(u), grad(v))


@pytest.mark.parametrize("element", ["P1", "P2"])
@pytest.mark.parametrize("domain,res", DOMAINS)
def test_stiffness_is_minus_div_grad(domain, res, element):
    """-div @ grad equals d (grad phi_i, grad phi_j) from skfem's own assembly."""
    scene = Scene("s", "s", Material(1.0, 1.0, 1.0), domain)
    mesh = build_mesh(domain, res)
    ops, _ = primal_operators(scene, mesh, element)
    d = domain.thickness if domain.dim == 2 else 1.0
    K = d * _laplace.assemble(CellBasis(mesh, LAGRANGE[mesh.dim()][element]()))
    diff = abs(-(ops.div @ ops.grad) - K).max()
    assert diff < 1e-12 * abs(K).max(), f"max |(-D G) - K| = {diff:.3e}"
    # mass_q @ grad = -div^T exactly: the projection identity
    assert abs(ops.mass_q @ ops.grad + ops.div.T).max() < 1e-12 * abs(ops.div).max()


@pytest.mark.parametrize("domain,res", DOMAINS)
def test_masses_integrate_measure(domain, res):
    """1^T mass_T 1 and the output weights are the domain measure times the thickness."""
    disc = discretise(Scene("s", "s", Material(1.0, 1.0, 1.0), domain), res)
    d = domain.thickness if domain.dim == 2 else 1.0
    area = disc.operators.mass_T.sum()
    expected = domain.measure * d
    # polygonal disc: inscribed polygon misses O(h^2) of the area
    tol = 1e-12 if domain.shape != "disc" else 0.02
    assert abs(area / expected - 1.0) < tol, f"1^T M 1 = {area}, measure {expected}"
    assert abs(disc.weights.sum() - area) < 1e-12 * area
    assert disc.operators.mass_q.nnz == disc.operators.n_q  # P0 flux mass is diagonal


@pytest.mark.parametrize("kind", ["flux", "convection"])
def test_natural_boundary_terms(kind):
    """<g, phi> sums to g |side| d; the Robin matrix sums to h |side| d."""
    dom = Domain("rectangle", (2.0, 1.0), thickness=0.1)
    b = Boundary("top", kind, value=7.0, h=3.0, T_inf=5.0)
    disc = discretise(Scene("s", "s", Material(1.0, 1.0, 1.0), dom, boundaries=(b,)), 8)
    load = disc.operators.load_T(0.0).sum()
    if kind == "flux":
        assert abs(load - 7.0 * 2.0 * 0.1) < 1e-12
    else:
        assert abs(load - 3.0 * 5.0 * 2.0 * 0.1) < 1e-12
        assert abs(disc.operators.robin.sum() - 3.0 * 2.0 * 0.1) < 1e-12


def test_cattaneo_condenses_to_temperature_solve():
    """P0 qC block is diagonal: the stepper condenses, and matches the uncondensed solve."""
    mat = Material(1.0, 1.0, 1.0, tau=0.05, F_T=0.3)
    dom = Domain("rectangle", (1.0, 1.0))
    bcs = (Boundary("left", "temperature", 1.0),)
    disc = discretise(Scene("c", "c", mat, dom, boundaries=bcs), 12)
    system = build_cf_system(disc.operators, mat)
    n_T = disc.operators.n_T
    assert system.n_q == disc.operators.n_q
    qq = system.M[n_T:, n_T:]
    assert qq.nnz == system.n_q and abs(qq - sp.diags(qq.diagonal())).max() == 0.0
    scheme = GS4FirstOrder.from_spectral_radii(0.5, 0.5)
    u0 = np.concatenate([disc.initial_T, np.zeros(system.n_q)])
    tr = integrate(system, scheme, 0.01, 20, u0, output_steps=[20])
    assert tr.condensed

    # the same system without flux_dofs: no condensation
    plain = LinearSystem(system.M, system.K, system.load, system.constraint)
    ref = integrate(plain, scheme, 0.01, 20, u0, output_steps=[20])
    assert not ref.condensed
    err = np.abs(tr.states[-1] - ref.states[-1]).max()
    assert err < 1e-12, f"condensed vs coupled: {err:.2e}"
