"""Dual mixed RT0 x P0: essential flux BCs, algebraic qF rows, agreement with the primal method."""

import numpy as np
import pytest
from skfem import CellBasis

from cfcore.gs4 import GS4FirstOrder
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.scene import Boundary, Domain, Initial, Scene
from fem_reference import build_system, discretise
from fem_reference.dual import dual_operators
from fem_reference.meshes import build_mesh
from fem_reference.outputs import probe_matrix
from fem_reference.primal import primal_operators

SCHEME = GS4FirstOrder.from_spectral_radii(0.5, 0.5)


@pytest.mark.parametrize("formulation", ["primal", "dual"])
@pytest.mark.parametrize("tau,F_T", [(0.0, 1.0), (0.02, 0.0), (0.02, 0.4)])
def test_flux_boundary_energy(formulation, tau, F_T):
    """50 W/m^2 into the left side of an insulated plate: stored energy = g Ly d t."""
    mat = Material(2.0, 3.0, 4.0, tau=tau, F_T=F_T)
    dom = Domain("rectangle", (1.0, 0.5), thickness=0.2)
    scene = Scene("f", "f", mat, dom, boundaries=(Boundary("left", "flux", 50.0),))
    disc = discretise(scene, 10, formulation=formulation)
    system = build_system(disc, mat)
    assert abs(system.power(0.3) - 50.0 * 0.5 * 0.2) < 1e-12
    steps, dt = 20, 0.01
    tr = integrate(system, SCHEME, dt, steps, disc.initial_T, output_steps=[steps])
    stored = system.stored_energy(tr.states[-1])
    expected = 50.0 * 0.5 * 0.2 * steps * dt
    assert abs(stored - expected) < 1e-12 * expected, f"stored {stored}, expected {expected}"


def test_dual_has_algebraic_flux_rows():
    """M rows of q (the total flux, qF = q - qC) are empty; qC rows carry tau."""
    mat = Material(1.0, 1.0, 1.0, tau=0.1, F_T=0.5)
    scene = Scene("a", "a", mat, Domain("rectangle", (1.0, 1.0)))
    disc = discretise(scene, 6, formulation="dual")
    system = build_system(disc, mat)
    n_T, n_f = system.n_T, disc.operators.n_q
    assert system.n_q == 2 * n_f
    rows = np.diff(system.M.indptr)
    assert np.all(rows[n_T : n_T + n_f] == 0)
    assert np.all(rows[:n_T] > 0) and np.all(rows[n_T + n_f :] > 0)


def _jeffreys_scene():
    mat = Material(1.0, 1.0, 1.0, tau=0.05, F_T=0.4)
    bump = Initial(0.0, 1.0, (0.4, 0.55), 0.15)
    bcs = (Boundary("left", "temperature", 0.0), Boundary("top", "flux", 2.0))
    return Scene("j", "j", mat, Domain("rectangle", (1.0, 1.0)), initial=bump, boundaries=bcs)


def _run(scene, res, formulation, element="P1", steps=20, dt=0.005):
    disc = discretise(scene, res, element=element, formulation=formulation)
    system = build_system(disc, scene.material)
    tr = integrate(system, SCHEME, dt, steps, disc.initial_T, output_steps=[steps])
    return tr.states[-1][: system.n_T]


def test_dual_converges_to_primal_jeffreys():
    """RT0 x P0 T approaches a fine P2 solution at first order in L2 (Jeffreys, mixed BCs)."""
    scene = _jeffreys_scene()
    ref_mesh = build_mesh(scene.domain, 32)
    _, ref_spaces = primal_operators(scene, ref_mesh, "P2")
    T_ref = _run(scene, 32, "primal", "P2")
    res, errs = np.array([8, 16, 32]), []
    for n in res:
        mesh = build_mesh(scene.domain, n)
        _, basis_T, _ = dual_operators(scene, mesh)
        fine = CellBasis(mesh, basis_T.elem, intorder=4)
        x = np.asarray(fine.global_coordinates()).reshape(2, -1).T
        ref_at_q = (probe_matrix(ref_spaces.basis_T, x) @ T_ref).reshape(fine.dx.shape)
        T_e = _run(scene, n, "dual")
        errs.append(np.sqrt(np.sum((T_e[:, None] - ref_at_q) ** 2 * fine.dx)))
    slope = -np.polyfit(np.log(res), np.log(errs), 1)[0]
    assert slope >= 0.9, f"dual vs P2 reference: order {slope:.3f}, errors {errs}"


def test_dual_discretisation_carries_its_system():
    scene = _jeffreys_scene()
    disc = discretise(scene, 6, formulation="dual")
    assert disc.system is not None and not hasattr(disc.operators, "grad")  # qF stays a field
    assert (disc.system.K - build_system(disc, scene.material).K).nnz == 0


@pytest.mark.parametrize("formulation", ["primal", "dual"])
def test_affine_flux_boundary(formulation):
    """Flux value + gradient . x on the top side: power = d int_0^1 (10 + 20 x) dx = 20 d."""
    mat = Material(1.0, 1.0, 1.0)
    dom = Domain("rectangle", (1.0, 0.5), thickness=0.2)
    bc = (Boundary("top", "flux", 10.0, gradient=(20.0, 0.0)),)
    disc = discretise(Scene("g", "g", mat, dom, boundaries=bc), 8, formulation=formulation)
    power = build_system(disc, mat).power(0.0)
    assert abs(power - 20.0 * 0.2) < 1e-12, f"{formulation}: power {power}"


def test_affine_temperature_boundary_dofs():
    """P2 boundary dofs (vertices and edge midpoints) get T = value + gradient . x exactly."""
    mat = Material(1.0, 1.0, 1.0)
    bc = (Boundary("bottom", "temperature", 0.5, gradient=(2.0, 3.0)),)
    scene = Scene("g", "g", mat, Domain("rectangle", (1.0, 1.0)), boundaries=bc)
    ops, spaces = primal_operators(scene, build_mesh(scene.domain, 4), "P2")
    con = ops.constraint_T
    x = spaces.basis_T.doflocs[:, con.dofs]
    assert len(con.dofs) == 9 and np.all(x[1] == 0.0)
    assert np.abs(con.values(0.0) - (0.5 + 2.0 * x[0])).max() < 1e-15
