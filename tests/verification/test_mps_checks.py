"""Issue-3 acceptance checks of the MPS solver through the verification pipeline.

erf bar (relative L2, surface heat flow vs k (Ts - Ti) / sqrt(pi alpha t)), Carey-Tsai
Cattaneo bar (L1, monotone upwind front), steady Laplace square (eq. (90) centre value),
steady generation (exact), energy balance of the adiabatic moving-source scenes
(docs/references.md#energy-balance), lab vs source frame for a subsonic straight-line source, and
the thesis's unnormalised gaussian (erratum E6) against the renormalised one.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

import mps
from cfcore.catalogue import SceneCatalogue
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.presets import first_order_scheme
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    IntegratorChoice,
    Leg,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.sources import SourceEvaluator
from cfcore.system import build_cf_system
from mps.geometry import particles_for
from verification.driver.run import run_scene
from verification.exact.laplace import laplace_square

CATALOGUE = SceneCatalogue()


@pytest.mark.parametrize("formulation", ["collocated", "pairwise"])
def test_erf_bar_relative_l2(formulation):
    r = run_scene(CATALOGUE.get("erf-bar"), "mps", resolution=400, dt=2.5e-4,
                  integrator="gear", formulation=formulation)
    err = r.errors["t=0.005"]["relative_l2"]
    assert err < 1e-3, err  # measured 4.5e-4 (both)


@pytest.mark.parametrize("formulation", ["collocated", "pairwise"])
def test_erf_bar_surface_heat_flow(formulation):
    """Discrete heat flow into the bar through the wall vs q_s = k (Ts - Ti) / sqrt(pi alpha t).

    The flux compared is the heat that closes the discrete energy balance of the FREE
    particles, Q = -sum_{i free} ((K T)_i - F_i) = sum_{i free} rho c V_i T_i' (W per unit
    area in 1D): what crosses from the held wall particle into the body. With
    1^T K = 0 (pairwise) it equals the reaction of the Dirichlet row,
    rho c V_0 T_0' + (K T)_0 - F_0 with T_0' = 0, i.e. the two-point face flux
    k (T_0 - T_1) / h at x = h / 2; that identity is asserted too. For collocated the
    Dirichlet-row reaction is V_0 (D q)_0, the wall half-cell's own imbalance (~0), not a
    heat flow, so only the balance flux is checked there. From the tenth step on (the step
    start is singular) it is within 2% of q_s (measured -0.51% at step 10, -0.12% at 20).
    """
    scene = CATALOGUE.get("erf-bar")
    scene = dataclasses.replace(scene, discretization=dataclasses.replace(
        scene.discretization, resolution=400, formulation=formulation))
    d = mps.discretise(scene)
    system = build_cf_system(d.operators, scene.material)
    scheme = first_order_scheme(IntegratorChoice("gear"))
    dt = 2.5e-4
    traj = integrate(system, scheme, dt, 20, d.initial_T, output_steps=None)
    m = scene.material
    Ts, Ti = scene.boundary_on("left").value, scene.initial.T
    wall = int(np.argmin(d.points[:, 0]))
    free = np.setdiff1d(np.arange(system.n_T), [wall])
    rel = []
    for t, u in zip(traj.times[10:], traj.states[10:]):
        residual = system.K @ u - system.load(t)
        balance = -np.sum(residual[free])
        exact = m.k * (Ts - Ti) / math.sqrt(math.pi * m.alpha * t)
        rel.append(balance / exact - 1.0)
        if formulation == "pairwise":
            reaction = residual[wall]  # + rho c V_0 T_0', zero for a constant wall value
            assert abs(reaction - balance) < 1e-9 * exact, (reaction, balance)
    assert len(rel) == 11 and np.max(np.abs(rel)) < 0.02, rel


@pytest.mark.parametrize("formulation", ["collocated", "pairwise", "pairwise-upwind"])
def test_carey_tsai_l1_and_upwind_overshoot(formulation):
    """Cattaneo bar, 401 particles, dt = 1e-3, Gear, t = 0.5 (measured L1 1.44e-2,
    8.2e-3, 1.71e-2). Upwind: no overshoot at t = 0.5 nor at any step up to it (the exact
    maximum is the wall value 1 until the front reflects), and no undershoot."""
    scene = CATALOGUE.get("carey-tsai")
    outs = tuple(np.round(np.arange(1, 501) * 1e-3, 6))
    scene = dataclasses.replace(scene, time=dataclasses.replace(scene.time, outputs=outs))
    r = run_scene(scene, "mps", resolution=400, dt=1e-3, integrator="gear",
                  formulation=formulation)
    e = r.errors["t=0.5"]
    assert e["l1"] < 2e-2, e["l1"]
    if formulation == "pairwise-upwind":
        assert e["overshoot"] <= 1e-3, e["overshoot"]
        assert r.T.max() <= 1.0 + 1e-3 and r.T.min() >= -1e-3, (r.T.max(), r.T.min())


# relative weighted L2 of the whole field against eq. (90), measured at 33 / 66 divisions;
# T jumps from 1 to 0 at the corner (1, 0), which limits the order to 1
STEADY_SQUARE = {"collocated": (1.793e-2, 9.019e-3), "pairwise": (2.304e-3, 1.160e-3)}


@pytest.mark.parametrize("formulation", list(STEADY_SQUARE))
def test_steady_square_field(formulation):
    """Laplace, T(x, 0) = x (Boundary.gradient): the whole field against the series of
    eq. (90), not the centre value 1/8 that symmetry makes exact for any symmetric scheme."""
    errs = []
    for res in (33, 66):
        r = run_scene(CATALOGUE.get("steady-square"), "mps", resolution=res,
                      formulation=formulation)
        exact = laplace_square(r.points)
        w = r.weights
        errs.append(float(np.sqrt(np.sum(w * (r.T[0] - exact) ** 2) / np.sum(w * exact**2))))
        assert abs(errs[-1] - r.errors["relative_l2"]) < 1e-12 * errs[-1]
        bottom = np.flatnonzero((r.points[:, 1] == 0.0) & (r.points[:, 0] < 1.0))
        assert np.abs(r.T[0][bottom] - r.points[bottom, 0]).max() < 1e-12
    order = float(np.log2(errs[0] / errs[1]))
    measured = STEADY_SQUARE[formulation]
    assert errs[1] <= 1.1 * measured[1], f"{formulation}: relative L2 {errs}"
    assert 0.9 <= order <= 1.2, f"{formulation}: order {order:.3f} from {errs}"


@pytest.mark.parametrize("formulation", ["pairwise", "pairwise-upwind", "collocated"])
def test_steady_generation_exact(formulation):
    """The compact three-point stencil (the collocated Fourier part too) is exact for the
    quadratic: max error 1e-10."""
    r = run_scene(CATALOGUE.get("steady-generation"), "mps", formulation=formulation)
    assert r.errors["max"] < 1e-10, r.errors["max"]


ADIABATIC = ["square-path-fourier", "square-path-cattaneo", "square-path-jeffreys",
             "two-sources-fourier", "two-sources-cattaneo", "two-sources-jeffreys"]


@pytest.mark.parametrize("formulation", ["pairwise", "collocated"])
@pytest.mark.parametrize("scene_id", ADIABATIC)
def test_moving_source_energy_balance(scene_id, formulation):
    """Stored energy change = GS4-integrated discrete power within the matrix's bound (both
    formulations conservative: pairwise 1^T div = 0; collocated SBP 1^T Q^T = (Q 1)^T = 0);
    injected = P t_end (the source stays 6 radii inside the plate) for both."""
    from verification.studies.matrix import energy_bounds

    r = run_scene(CATALOGUE.get(scene_id), "mps", resolution=40, formulation=formulation)
    e = r.energy
    power = sum(s.power for s in r.scene.sources)
    assert abs(e["injected"] - power * r.scene.time.end) < 1e-12 * power * r.scene.time.end
    cons, src = energy_bounds(scene_id, formulation)
    assert e["conservation_error"] < cons, e
    assert e["source_error"] < src, e


def _straight_line(mat, formulation, frame):
    """Source at speed 5 along x, alpha = 1: lab plate 6 x 2 (source 1 -> 4), source-frame
    plate 3 x 2 with the source held at (2, 1), cold inflow (T = 0) on the right."""
    v, end = 5.0, 0.6
    if frame == "lab":
        domain, start, bcs = Domain("rectangle", (6.0, 2.0)), (1.0, 1.0), ()
        res = 120
    else:
        domain, start = Domain("rectangle", (3.0, 2.0)), (2.0, 1.0)
        bcs, res = (Boundary("right", "temperature", 0.0),), 60
    src = Source("gaussian", 1.0, start, radius=0.15, path=(Leg(end, (v, 0.0)),))
    return Scene("line", "line", mat, domain, sources=(src,),
                 boundaries=bcs + (Boundary("all", "insulated"),),
                 time=TimeSettings(end, 0.005),
                 discretization=DiscretizationChoice(resolution=res, formulation=formulation,
                                                     frame=frame))


@pytest.mark.parametrize("formulation", ["collocated", "pairwise"])
@pytest.mark.parametrize("mat", [Material(1.0, 1.0, 1.0),
                                 Material(1.0, 1.0, 1.0, tau=0.004, F_T=0.0)],
                         ids=lambda m: m.model)
def test_source_frame_matches_lab_frame(mat, formulation):
    """Quasi-steady field around the source (15 time units alpha / v^2): the lab run at
    t = 0.6, shifted by the source's travel, agrees with the source-frame run (central
    advection) within 1% of the peak on |xi| <= 0.6 (measured 0.41-0.61% at h = 0.05,
    dt = 0.005; 0.30-0.45% at dt = 0.0025: discretisation, not frame, error). The
    Cattaneo case has c_T = 15.8, Mach 0.32."""
    lab = run_scene(_straight_line(mat, formulation, "lab"), "mps")
    src = run_scene(_straight_line(mat, formulation, "source"), "mps")
    if mat.tau:
        assert abs(src.mach[0] - 5.0 / math.sqrt(1.0 / 0.004)) < 1e-12
    xi = src.points - np.array([2.0, 1.0])
    sel = np.all(np.abs(xi) <= 0.6 + 1e-9, axis=1)
    dist, idx = cKDTree(lab.points).query(src.points[sel] + np.array([2.0, 0.0]))
    assert dist.max() < 1e-9  # both lattices have h = 0.05: same points in the source frame
    T_lab, T_src = lab.T[-1][idx], src.T[-1][sel]
    rel = np.abs(T_lab - T_src).max() / T_src.max()
    assert rel < 1e-2, rel


def _lattice_profile_sum(h, src):
    """sum over lattice offsets m h within the source's reach of its profile g(|m h|) h^2,
    divided by the profile's integral (eq. 156: pi r_s^2 (1 - e^-1) when truncated)."""
    r_s, reach = src.radius, src.reach
    m = np.arange(-int(reach / h) - 1, int(reach / h) + 2)
    mx, my = np.meshgrid(m * h, m * h)
    r2 = mx**2 + my**2
    integral = math.pi * r_s**2 * (1.0 - math.exp(-1.0) if src.shape == "truncated-gaussian"
                                   else 1.0)
    return float(np.sum(np.exp(-r2 / r_s**2)[r2 <= reach**2]) * h**2 / integral)


def test_unnormalised_source_power_depends_on_resolution():
    """Square-path source (eq. 156 truncated, r_s = 2 mm) on the MPS lattices of resolution 10
    and 20 (h = 5, 2.5 mm): the thesis's q_max g V_i (normalise=False) injects a resolution-
    and position-dependent power (at 20 the source sits on nodes, so only its own node is
    within r_s: exactly the lattice sum of g, 0.787 P; at 10 the path runs 2.5 mm from every
    node, so it injects nothing at all); ours injects P to 1e-12."""
    scene = CATALOGUE.get("square-path-fourier")
    src, d = scene.sources[0], scene.domain.thickness
    assert src.shape == "truncated-gaussian"
    times = np.linspace(0.0, 4.0, 41)
    powers = {}
    for res in (10, 20):
        p = particles_for(scene.domain, res)
        for norm in (False, True):
            ev = SourceEvaluator(scene.sources, p.points, p.volumes * d, normalise=norm,
                                 thickness=d)
            powers[res, norm] = np.array([ev(t).sum() for t in times]) / src.power
    for res in (10, 20):
        assert np.abs(powers[res, True] - 1.0).max() < 1e-12
    expected = _lattice_profile_sum(0.0025, src)
    assert np.abs(powers[20, False] - expected).max() < 1e-12, (powers[20, False], expected)
    assert abs(expected - 1.0) > 5e-3, expected
    assert powers[10, False].max() < 1e-12, powers[10, False]
    assert np.abs(powers[10, False].mean() - powers[20, False].mean()) > 0.1


def test_glass_boundary_source_is_the_flux_bc():
    """Eqs. (134)-(135): the flux q_BC put in as q_BC/dx on the boundary particle
    (glass-source-bar). Pairwise gives the flux-BC field of glass-flux-bar exactly (measured
    difference 0.0 at h = 0.01, dt = 1e-4; L1 4.07e-2 against Glass-Tamma at t = 1). The
    collocated D G of the first build, a 2h-wide stencil, sent that particle's heat to every
    other particle (T(0, 1) = 2.80 against the exact 1.45); the SBP collocated with its
    compact Fourier part reads 1.427 (pairwise 1.41)."""
    flux, source = CATALOGUE.get("glass-flux-bar"), CATALOGUE.get("glass-source-bar")
    assert source.discretization.formulation == "pairwise"
    a = run_scene(flux, "mps", resolution=100, dt=1e-4, formulation="pairwise")
    b = run_scene(source, "mps", resolution=100, dt=1e-4)
    assert np.abs(a.T - b.T).max() < 1e-12 * np.abs(a.T).max(), np.abs(a.T - b.T).max()
    assert b.errors["t=1"]["l1"] < 5e-2, b.errors["t=1"]
    assert b.energy["conservation_error"] < 1e-9, b.energy
    assert b.energy["source_error"] < 1e-9, b.energy
    c = run_scene(source, "mps", resolution=100, dt=1e-4, formulation="collocated")
    from verification.exact.references import reference_for

    exact = float(reference_for(source)(np.zeros((1, 1)), 1.0)[0])
    assert abs(c.T[-1][0] - exact) < 0.03 * exact, (c.T[-1][0], exact)
