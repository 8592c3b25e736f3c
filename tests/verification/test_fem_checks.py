"""Issue-4 acceptance checks of the FEM reference through the verification pipeline.

Every check runs a catalogue scene with `verification.driver.run.run_scene(..., solver="fem")` and
asserts the measured error or energy balance (docs/fem.md, docs/references.md,
docs/output-contract.md).
"""

import dataclasses

import numpy as np
import pytest
from scipy.interpolate import griddata

from cfcore.catalogue import SceneCatalogue
from verification.driver.run import run_scene
from verification.exact.laplace import laplace_square
from verification.studies.matrix import ROUND_OFF

CATALOGUE = SceneCatalogue()


def shortened(scene, end):
    """The scene stopped at `end` (outputs after it dropped)."""
    t = scene.time
    return dataclasses.replace(scene, time=dataclasses.replace(
        t, end=end, outputs=tuple(o for o in t.outputs if o <= end)))


def nearest(points, x):
    return int(np.argmin(np.linalg.norm(points - np.asarray(x), axis=1)))


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_steady_square_centre(element):
    """T(1/2, 1/2) = 1/8 (by symmetry of the four rotated problems) within 0.2% at 64/side."""
    r = run_scene(CATALOGUE.get("steady-square"), solver="fem", resolution=64, element=element)
    i = nearest(r.points, (0.5, 0.5))
    assert np.allclose(r.points[i], 0.5)
    centre = r.T[0, i]
    assert abs(centre - 0.125) < 2e-3 * 0.125, f"{element}: centre {centre:.8f}"
    # off the symmetry point as well: (1/4, 1/4) against the series of eq. (90)
    j = nearest(r.points, (0.25, 0.25))
    exact = laplace_square(r.points[j : j + 1])[0]
    assert abs(r.T[0, j] - exact) < 2e-3 * exact, f"(1/4, 1/4): {r.T[0, j]:.6f} vs {exact:.6f}"


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_erf_bar(element):
    """dx = 0.0025, dt = 1e-4 (eq. 96), Gear: relative L2 at t = 0.005 below 1e-3."""
    scene = CATALOGUE.get("erf-bar")
    r = run_scene(scene, solver="fem", element=element)
    assert r.resolution == 400 and r.dt == 1e-4 and r.integrator == "gear"
    assert np.isclose(scene.domain.size[0] / r.resolution, 0.0025)
    err = r.errors["t=0.005"]["relative_l2"]
    assert err < 1e-3, f"{element}: relative L2 at t = 0.005 is {err:.3e}"


def test_carey_tsai_gear():
    """Cattaneo step bar, 400 elements, Gear: L1 error at t = 0.5 below 2e-2."""
    r = run_scene(CATALOGUE.get("carey-tsai"), solver="fem", resolution=400, integrator="gear")
    err = r.errors["t=0.5"]["l1"]
    assert err < 2e-2, f"carey-tsai L1 at t = 0.5: {err:.3e}"


MOVING = ["square-path-fourier", "square-path-cattaneo", "square-path-jeffreys",
          "two-sources-fourier", "two-sources-cattaneo", "two-sources-jeffreys"]


@pytest.mark.parametrize("formulation", ["primal", "dual"])
@pytest.mark.parametrize("scene_id", MOVING)
def test_moving_source_energy_balance(scene_id, formulation):
    """Adiabatic plate: stored energy = GS4-integrated injected energy to 1e-9 (h = r_s)."""
    scene = shortened(CATALOGUE.get(scene_id), 1.5)
    assert scene.adiabatic
    r = run_scene(scene, solver="fem", resolution=25, formulation=formulation)
    e = r.energy
    power = sum(s.power for s in scene.sources)
    assert abs(e["nominal"] - power * 1.5) < 1e-12 * power * 1.5, e  # wholly inside
    assert e["conservation_error"] < ROUND_OFF, f"{scene_id}/{formulation}: {e}"
    assert e["source_error"] < ROUND_OFF, f"{scene_id}/{formulation}: {e}"


def test_moving_source_energy_balance_p2():
    scene = shortened(CATALOGUE.get("square-path-jeffreys"), 1.5)
    e = run_scene(scene, solver="fem", resolution=25, element="P2").energy
    assert e["conservation_error"] < ROUND_OFF and e["source_error"] < ROUND_OFF, f"P2: {e}"


def gaussian_profile(scene):
    """The scene with its source untruncated: the moving-gaussian reference needs that profile
    (the catalogue's is the eq. (156) Gaussian cut at r_s, which has no closed form)."""
    sources = tuple(dataclasses.replace(s, shape="gaussian") for s in scene.sources)
    return dataclasses.replace(scene, sources=sources,
                               references=("moving-gaussian",) + scene.references)


def fem_vs_mps(resolution):
    """Relative L2 (FEM lumped weights) of MPS minus FEM at t = 15 s on the FEM vertices.

    MPS runs the pairwise formulation: the collocated one is unstable on gmsh clouds
    (eigenvalues with positive real part, docs/model.md#total-flux-walls)."""
    scene = gaussian_profile(CATALOGUE.get("disc-source-fourier"))
    f = run_scene(scene, solver="fem", resolution=resolution)
    m = run_scene(scene, solver="mps", resolution=resolution, formulation="pairwise")
    k, km = nearest(f.times[:, None], [15.0]), nearest(m.times[:, None], [15.0])
    assert f.times[k] == 15.0 and m.times[km] == 15.0
    T_m = griddata(m.points, m.T[km], f.points, method="linear")
    inside = np.isfinite(T_m)
    assert inside.mean() > 0.99
    diff = T_m[inside] - f.T[k][inside]
    w = f.weights[inside]
    return np.sqrt(np.sum(w * diff**2) / np.sum(w * f.T[k][inside] ** 2)), f, m


def test_fem_vs_mps_disc_source():
    """h = 5 mm (r_s = 2 h): measured 1.10e-2; vs exact FEM 3.3e-3, MPS 1.21e-2."""
    rel, f, m = fem_vs_mps(40)
    assert rel < 2.2e-2, f"FEM vs MPS relative L2 at t = 15 s: {rel:.3e}"
    assert f.errors["relative_l2"] < 2 * 3.4e-3 and m.errors["relative_l2"] < 2 * 1.21e-2


@pytest.mark.slow
def test_fem_vs_mps_disc_source_fine():
    """h = 2 mm (the scene's resolution 100): measured 1.73e-3."""
    rel, _, _ = fem_vs_mps(100)
    assert rel < 3.5e-3, f"FEM vs MPS relative L2 at t = 15 s: {rel:.3e}"


def test_glass_boundary_source():
    """Eqs. (134)-(135) as a source on the first element: L1 against Glass-Tamma at t = 1
    below 5e-2 (measured 3.41e-2; the flux BC 4.26e-2) and the injected energy stored."""
    r = run_scene(CATALOGUE.get("glass-source-bar"), solver="fem", resolution=100, dt=1e-4)
    assert r.errors["t=1"]["l1"] < 5e-2, r.errors["t=1"]
    assert r.energy["conservation_error"] < 1e-9, r.energy
    assert r.energy["source_error"] < 1e-9, r.energy
