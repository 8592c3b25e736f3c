"""Energy checked against the scene: the share of an edge source, collocated flux walls, and
loads that conserve energy but are wrong (doubled, thesis erratum E1) failing source_error."""

from dataclasses import replace

import numpy as np
import pytest

from cfcore.march import integrate
from cfcore.material import Material
from cfcore.presets import first_order_scheme
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    IntegratorChoice,
    Scene,
    Source,
    TimeSettings,
)
from cfcore.system import build_cf_system
from verification.driver.energy import energy_block, nominal_energy
from verification.driver.run import _energy, discretise, run_scene
from verification.studies.matrix import ROUND_OFF, SOURCE_BOUND

CATTANEO = Material(20.0, 2000.0, 500.0, tau=0.5, F_T=0.3)
PLATE = Domain("rectangle", (0.1, 0.05), thickness=0.002)
# all source bounds of the matrix: a wrong load must fail every one of them
LOOSEST_SOURCE_GATE = max([ROUND_OFF, *SOURCE_BOUND.values()])


def edge_scene(formulation=None, resolution=40):
    """A gaussian P = 10 W, r_s = 5 mm, centred on the insulated bottom edge at x = 0.05,
    10 radii from the side walls: the plate receives P/2 (half the profile is outside)."""
    src = Source("gaussian", 10.0, (0.05, 0.0), radius=0.005)
    return Scene("edge", "edge", CATTANEO, PLATE, boundaries=(Boundary("all", "insulated"),),
                 sources=(src,), time=TimeSettings(2.0, 0.05),
                 discretization=DiscretizationChoice(resolution=resolution,
                                                     formulation=formulation or "pairwise"))


@pytest.mark.parametrize("solver,formulation", [("mps", "collocated"), ("mps", "pairwise"),
                                                ("fem", None), ("fem", "dual")])
def test_gaussian_on_an_insulated_edge_delivers_half(solver, formulation):
    """nominal = P/2 x on-time = 10 J; injected within 2e-3 of it (measured: round-off, the
    discrete profile is renormalised to the exact share at every resolution)."""
    r = run_scene(edge_scene(formulation), solver, formulation=formulation)
    e = r.energy
    assert abs(e["nominal"] - 10.0 / 2 * 2.0) < 1e-12, e
    assert e["source_error"] < 2e-3, e
    assert abs(e["injected"] - 10.0) < 1e-12 * 10.0, f"injected {e['injected']!r}"


@pytest.mark.parametrize("resolution", [10, 40])
def test_edge_share_holds_at_every_resolution(resolution):
    """sum_i P_i = P/2 on the particles and at the FEM quadrature points, coarse or fine."""
    for solver in ("mps", "fem"):
        d = discretise(edge_scene(resolution=resolution), solver)
        total = float(np.sum(d.operators.load_T(0.3)))
        assert abs(total - 5.0) < 1e-12 * 5.0, f"{solver} {resolution}: {total!r}"


@pytest.mark.parametrize("dim", [1, 2])
def test_collocated_flux_wall_injects_the_prescribed_load(dim):
    """g = 5 W/m^2 on the left, insulated elsewhere: injected = g |side| d t to 1e-9, the
    wall load is reported apart, and the stored energy equals the prescribed input to
    round-off: the SBP closure applies exactly the face load (measured 2e-16 .. 3e-15; the
    first build's corrected D G missed it by h^2: 5.1e-4, 1.4e-4, 3.5e-5 in 1D)."""
    if dim == 1:
        dom = Domain("interval", (1.0,))
        area = 1.0
    else:
        dom = Domain("rectangle", (1.0, 0.5), thickness=0.1)
        area = 0.5 * 0.1
    bcs = (Boundary("left", "flux", 5.0), Boundary("all", "insulated"))
    errs = []
    res = (20, 40, 80)
    for n in res:
        sc = Scene("w", "w", Material(1.0, 1.0, 1.0), dom, boundaries=bcs,
                   time=TimeSettings(0.1, 0.005),
                   discretization=DiscretizationChoice(resolution=n, formulation="collocated"))
        e = run_scene(sc, "mps").energy
        prescribed = 5.0 * area * 0.1
        assert abs(e["injected"] - prescribed) < 1e-9 * prescribed, e
        assert abs(e["nominal"] - prescribed) < 1e-12 * prescribed, e
        assert e["wall_power"]["prescribed"] == pytest.approx(5.0 * area, rel=1e-12)
        errs.append(e["conservation_error"])
    assert max(errs) < 1e-13, f"conservation errors {errs}"


def _pairwise_run(scene, load_factory):
    """Run `scene` (MPS pairwise) with its load replaced by load_factory(base load)."""
    d = discretise(scene, "mps")
    ops = replace(d.operators, load_T=load_factory(d.operators.load_T))
    system = build_cf_system(ops, scene.material)
    scheme = first_order_scheme(IntegratorChoice("gear"))
    traj = integrate(system, scheme, scene.time.dt, scene.time.steps, d.initial_T,
                     output_steps=[scene.time.steps])
    return _energy(scene, system, d, traj, traj.states)


def test_doubled_source_fails_source_error():
    """A doubled source conserves energy to round-off (stored = injected) but is caught by
    source_error = 1: injected against the scene's nominal P t."""
    src = Source("gaussian", 4.0, (0.05, 0.025), radius=0.004)
    scene = replace(edge_scene(), sources=(src,))
    good = _pairwise_run(scene, lambda base: base)
    bad = _pairwise_run(scene, lambda base: (lambda t: 2.0 * base(t)))
    assert abs(good["nominal"] - 4.0 * 2.0) < 1e-9, good
    for e in (good, bad):
        assert e["conservation_error"] < ROUND_OFF, e
    assert good["source_error"] < ROUND_OFF, good
    assert bad["source_error"] > LOOSEST_SOURCE_GATE, bad
    assert abs(bad["source_error"] - 1.0) < 1e-9, bad


def test_thesis_e1_load_fails_source_error():
    """Adiabatic Cattaneo bar, uniform generation ramped S = t (S0 = 1 W/m^3, tau = 0.5):
    the delivered energy is S0 t^2 / 2 = 0.5 J at t = 1. The thesis's energy row
    S + (1 - F_T) tau dS/dt injects tau S0 t = 0.5 J more: conservation still holds to
    round-off, source_error is 1."""
    mat = Material(1.0, 1.0, 1.0, 0.5, 0.0)
    scene = Scene("e1", "e1", mat, Domain("interval", size=(1.0,)),
                  boundaries=(Boundary("all", "insulated"),),
                  sources=(Source("uniform", 1.0, (0.5,)),), time=TimeSettings(1.0, 1e-3),
                  discretization=DiscretizationChoice(resolution=100, formulation="pairwise"))
    delivered = 0.5  # int_0^1 S0 t dt over a unit length
    out = {}
    for name, extra in (("ours", 0.0), ("thesis", (1.0 - mat.F_T) * mat.tau)):
        e = _pairwise_run(scene, lambda base, x=extra: (lambda t: (t + x) * base(0.0)))
        out[name] = energy_block(e["stored"], e["injected"], delivered, True, 1.0)
    for e in out.values():
        assert e["conservation_error"] < ROUND_OFF, out
    assert out["ours"]["source_error"] < 1e-6, out  # GS4 quadrature of the ramp
    assert out["thesis"]["source_error"] > LOOSEST_SOURCE_GATE, out
    assert abs(out["thesis"]["source_error"] - 1.0) < 1e-5, out


def test_nominal_from_the_scene_alone():
    """Uniform generation q |D| d t, flux sides g |side| d t, sources P x share x on-time."""
    gen = Scene("g", "g", Material(1.0, 1.0, 1.0), PLATE,
                boundaries=(Boundary("left", "flux", 3.0), Boundary("all", "insulated")),
                sources=(Source("uniform", 2.0, (0.0, 0.0)),
                         Source("gaussian", 1.0, (0.1, 0.05), radius=0.003, on=(0.5, 1.5))),
                time=TimeSettings(2.0, 0.1))
    value, how = nominal_energy(gen, 2.0)
    expected = 2.0 * 0.1 * 0.05 * 0.002 * 2.0 + 3.0 * 0.05 * 0.002 * 2.0 + 1.0 / 4 * 1.0
    assert abs(value - expected) < 1e-12 * expected, (value, expected, how)
