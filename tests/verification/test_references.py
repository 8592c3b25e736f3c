"""Analytic references wired to the catalogue scenes, and the values the thesis states."""

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue
from verification.driver.run import run_scene
from verification.exact.pulse import infinite_pulse
from verification.exact.references import reference_for, surface_flux_for

CATALOGUE = SceneCatalogue()


@pytest.mark.parametrize("t,stated", [(0.0005, 7979.0), (0.001, 5642.0), (0.005, 2523.0)])
def test_erf_bar_surface_flux_as_stated(t, stated):
    """erf-bar: q(0, t) = k T_s / sqrt(pi alpha t), the thesis's values to its 4 digits."""
    q = surface_flux_for(CATALOGUE.get("erf-bar"))(t)
    assert abs(q - stated) < 0.5, f"q(0, {t}) = {q:.2f} W/m^2, thesis {stated}"


def test_erf_bar_errors_at_every_output_time():
    """Every output time is in `errors` with its field and surface-flux errors: at the
    appendix code's dt = 2.5e-4 (the catalogue runs eq. (96)'s 1e-4) the field is 6.6 % off
    at 0.0005 s and the wall flux 99 % (two steps), while the last time (the thesis's
    headline) reads 4.5e-4 and 0.12 %."""
    r = run_scene(CATALOGUE.get("erf-bar"), "mps", dt=2.5e-4)
    e = {t: r.errors[f"t={t:g}"] for t in (0.0005, 0.001, 0.005)}
    assert 0.05 < e[0.0005]["relative_l2"] < 0.08, e[0.0005]
    assert 0.01 < e[0.001]["relative_l2"] < 0.02, e[0.001]
    assert e[0.005]["relative_l2"] < 5e-4 and e[0.005]["surface_flux_error"] < 2e-3, e[0.005]
    assert e[0.0005]["surface_flux_error"] > 0.5, e[0.0005]


@pytest.mark.parametrize("t", [0.1, 0.2, 0.5])
def test_carey_tsai_front_at_x_equals_t(t):
    """c_T = 1: the front is at x = t, with the Baumeister-Hamill jump e^{-t/(2 tau)}."""
    sc = CATALOGUE.get("carey-tsai")
    ref = reference_for(sc)
    eps = 1e-6
    behind, ahead = ref(np.array([[t - eps], [t + eps]]), t)
    jump = np.exp(-t / (2 * sc.material.tau))
    assert ahead == 0.0 and abs(behind - jump) < 1e-4, (t, behind, ahead, jump)


@pytest.mark.parametrize("solver,formulation", [("exact", None), ("mps", "pairwise"),
                                                ("fem", None)])
def test_steady_generation_as_stated(solver, formulation):
    """T(0.25, 0.5, 0.75) = 0.84375, 0.625, 0.34375; the compact stencils are nodally exact
    (resolution 40 puts a node on each probe; between nodes the probe interpolates)."""
    sc = CATALOGUE.get("steady-generation")
    stated = np.array([0.84375, 0.625, 0.34375])
    if solver == "exact":
        values = reference_for(sc)(np.array([[0.25], [0.5], [0.75]]), 0.0)
    else:
        values = run_scene(sc, solver, resolution=40, formulation=formulation).probes[0]
    assert np.abs(values - stated).max() < 1e-10, values


@pytest.mark.parametrize("t", [0.001, 0.005, 0.01])
def test_plane_pulse_surface_value(t):
    """T(0, t) = Q/sqrt(4 pi alpha t) in free space (eq. (130)), doubled at the insulated
    end; the far end adds images of 2Q at x = 2mL, e^{-(mL)^2/(alpha t)} each (1.4e-11 at
    t = 0.01)."""
    sc = CATALOGUE.get("plane-pulse")
    Q, alpha, L = sc.sources[0].power, sc.material.alpha, sc.domain.size[0]
    free = Q / np.sqrt(4 * np.pi * alpha * t)
    assert abs(infinite_pulse(np.zeros(1), t, alpha, Q)[0] - free) < 1e-12 * free
    at_end = reference_for(sc)(np.zeros((1, 1)), t)[0] - sc.initial.T
    m = np.arange(-5, 6)
    images = 2 * free * np.sum(np.exp(-((m * L) ** 2) / (alpha * t)))
    assert abs(at_end - images) < 1e-12 * free, (at_end, images)
    assert abs(at_end - 2 * free) < 1e-10 * free, (at_end, 2 * free)


# square-case-a/b against the C/F double series at t = 0.1 (measured: MPS 6.61e-4 / 6.38e-4,
# FEM 3.42e-4 / 3.33e-4 at resolution 50; the review's independent check 6.6e-4, 3.4e-4)
SQUARE = {("square-case-a", "mps"): 6.61e-4, ("square-case-a", "fem"): 3.42e-4,
          ("square-case-b", "mps"): 6.38e-4, ("square-case-b", "fem"): 3.33e-4}


@pytest.mark.parametrize("scene,solver", list(SQUARE))
def test_square_cases_against_double_series(scene, solver):
    r = run_scene(CATALOGUE.get(scene), solver)
    e = r.errors["t=0.1"]["relative_l2"]
    assert e <= 1.1 * SQUARE[(scene, solver)], f"{scene} {solver}: relative L2 {e:.3e}"
    assert r.errors["t=0.05"]["relative_l2"] < 2e-3, r.errors["t=0.05"]


def test_square_case_b_insulated_side_in_reference():
    """Case B's reference has zero normal gradient on its insulated side (x = L, read from
    eq. (114)) and T = 1 on the other three."""
    sc = CATALOGUE.get("square-case-b")
    assert sc.boundary_on("right").kind == "insulated"
    ref = reference_for(sc)
    y = np.linspace(0.1, 0.9, 5)
    side = ref(np.stack([np.ones(5), y], 1), 0.05)
    inside = ref(np.stack([np.full(5, 1 - 1e-6), y], 1), 0.05)
    held = ref(np.array([[0.0, 0.5], [0.5, 1.0], [0.5, 0.0]]), 0.05)
    assert np.abs(side - inside).max() < 1e-6 and np.abs(held - 1.0).max() < 1e-9


def _gauss_grid(length, panels, order=6):
    xi, wi = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(0.0, length, panels + 1)
    half = 0.5 * np.diff(edges)
    nodes = (0.5 * (edges[1:] + edges[:-1]))[:, None] + half[:, None] * xi
    return nodes.ravel(), (half[:, None] * wi).ravel()


def _resendiz_gaussian():
    """resendiz-plate with the untruncated Gaussian of the same peak (the moving-Gaussian
    reference's profile; the catalogue runs eq. (156)'s truncated one)."""
    from dataclasses import replace

    sc = CATALOGUE.get("resendiz-plate")
    src = sc.sources[0]
    power = src.power / (1.0 - np.exp(-1.0))  # same q_max: P = q_max pi r_s^2 d
    return replace(sc, sources=(replace(src, shape="gaussian", power=power),))


def test_resendiz_reference_energy():
    """resendiz-plate (moving Gaussian, -1000 W/m^2 on every side): the reference's heat
    content at t = 5 s is P t minus the side loss 1000 x perimeter x thickness x t
    (Gauss-Legendre, 4 nodes on 1 mm panels: the eq. (156) truncation leaves a kink in T at
    the disc edge, 2 mm panels of 6 nodes give only 3e-6; measured 9e-8 at 1 mm x 6)."""
    sc = CATALOGUE.get("resendiz-plate")
    ref, t = reference_for(sc), 5.0
    a, b = sc.domain.size
    d = sc.domain.thickness
    (x, wx), (y, wy) = _gauss_grid(a, 100, 4), _gauss_grid(b, 50, 4)
    X, Y = np.meshgrid(x, y, indexing="ij")
    T = ref(np.stack([X.ravel(), Y.ravel()], 1), t).reshape(X.shape) - sc.initial.T
    m = sc.material
    stored = m.rho * m.c * d * (wx @ T @ wy)
    expected = (sc.sources[0].power - 1000.0 * 2 * (a + b) * d) * t
    assert abs(stored - expected) < 1e-6 * abs(expected), (stored, expected)


def test_resendiz_fem_against_reference():
    """FEM P1 at h = 1 mm against the truncated-source reference (measured 6.5e-3, 4.4e-3,
    3.6e-3 at 5, 15, 25 s; with the untruncated Gaussian before issue 11 it read 4.7e-3,
    3.1e-3, 2.5e-3: the eq. (156) profile, cut at r_s = 2 h, is harder to resolve)."""
    r = run_scene(CATALOGUE.get("resendiz-plate"), "fem")
    errs = [r.errors[f"t={t:g}"]["relative_l2"] for t in (5.0, 15.0, 25.0)]
    assert max(errs) < 7e-3, errs


def test_resendiz_gaussian_fem_against_reference():
    """The untruncated Gaussian copy against the moving-Gaussian images plus the side loss:
    FEM P1 at h = 1 mm, measured 4.7e-3, 3.1e-3, 2.5e-3 at 5, 15, 25 s."""
    r = run_scene(_resendiz_gaussian(), "fem")
    errs = [r.errors[f"t={t:g}"]["relative_l2"] for t in (5.0, 15.0, 25.0)]
    assert max(errs) < 5.5e-3, errs
