"""Truncated Gaussian source (eq. 156): two derivations agree, energy, untruncated limit,
quadrature convergence, odd images, and the catalogue scenes it is wired to."""

import dataclasses
from types import SimpleNamespace

import numpy as np
import pytest

from verification.exact.moving import PiecewiseLinearPath, moving_gaussian
from verification.exact.truncated import disc_centred, truncated_gaussian

STEEL = {"k": 25.0, "rho": 7600.0, "c": 658.0}  # Table 24 steel (square-path)
DISC_STEEL = {"k": 51.9, "rho": 7870.0, "c": 486.0}
D, P, RS, A = 1e-3, 10.0, 0.002, 0.05
LEGS = [SimpleNamespace(until=1.0, velocity=(-0.025, 0.0)),
        SimpleNamespace(until=2.0, velocity=(0.0, 0.025))]
PATH = PiecewiseLinearPath.from_legs((0.0375, 0.0125), LEGS)  # square-path's first legs
REST = PiecewiseLinearPath.straight((0.0, 0.0), (0.0, 0.0), 1.0)


def _gauss_grid(a, b, panels, order=6):
    xi, wi = np.polynomial.legendre.leggauss(order)
    out = []
    for length, n in ((a, panels), (b, panels)):
        edges = np.linspace(0.0, length, n + 1)
        half = 0.5 * np.diff(edges)
        out.append((((0.5 * (edges[1:] + edges[:-1]))[:, None] + half[:, None] * xi).ravel(),
                    (half[:, None] * wi).ravel()))
    (x, wx), (y, wy) = out
    X, Y = np.meshgrid(x, y, indexing="ij")
    return np.c_[X.ravel(), Y.ravel()], np.outer(wx, wy).ravel()


@pytest.mark.parametrize("t", [1.0, 5.0])
def test_images_equal_fourier_bessel(t):
    """Free-space quadrature (Marcum-Q disc integral) vs the disc's Fourier-Bessel series
    before the heat reaches the rim (e^-30 at t = 5 s): two derivations, measured 3e-12."""
    r = np.linspace(0.0, 0.05, 26)
    r[5] = 0.01  # exactly on the truncation edge
    pts = np.c_[r, 0.0 * r]
    a = truncated_gaussian(pts, t, **DISC_STEEL, d=1.0, power=1.0, r_s=0.01, path=REST)
    b = disc_centred(pts, t, **DISC_STEEL, d=1.0, power=1.0, r_s=0.01, R_d=0.1)
    err = np.max(np.abs(a - b)) / np.max(b)
    assert err < 1e-10, f"images vs Fourier-Bessel: {err:.2e}"


@pytest.mark.parametrize("t", [0.7, 2.0])
def test_heat_content(t):
    """Insulated square-path plate, source on for [0, 0.5] s: stored heat = P 0.5 s
    (Gauss grid of 2.5 mm panels, 6 nodes: the field is analytic after switch-off; measured
    2e-14; while the source is on, the kink of T at the disc edge limits a plate quadrature
    to ~1e-6, so that case is checked by the disc series below)."""
    pts, wts = _gauss_grid(A, A, 20)
    T = truncated_gaussian(pts, t, **STEEL, d=D, power=P, r_s=RS, path=PATH, plate=(A, A),
                           on=(0.0, 0.5))
    stored = STEEL["rho"] * STEEL["c"] * D * np.sum(wts * T)
    assert abs(stored - P * 0.5) < 1e-10 * P * 0.5, f"stored {stored!r} vs injected {P * 0.5}"


@pytest.mark.parametrize("t", [0.3, 2.0])
def test_quadrature_converged(t):
    """Doubling the Gauss order, quartering the panels and a 10x lower grading floor change
    T by < 1e-6 relative (measured ~1e-10), on a grid including points on the disc edge."""
    g = np.linspace(0.0, A, 21)
    X, Y = np.meshgrid(g, g)
    pts = np.r_[np.c_[X.ravel(), Y.ravel()], PATH.position([t]) + [[RS, 0.0], [0.0, -RS]]]
    kw = dict(**STEEL, d=D, power=P, r_s=RS, path=PATH, plate=(A, A))
    T = truncated_gaussian(pts, t, **kw)
    fine = truncated_gaussian(pts, t, **kw, order=16, dl=0.25, travel=0.25, floor=1e-5)
    conv = np.max(np.abs(T - fine)) / np.max(fine)
    assert conv < 1e-6, f"quadrature refinement changes T by {conv:.2e}"


def test_wide_truncation_is_the_gaussian():
    """cut = 4 r_s: the moving untruncated Gaussian up to its mass beyond 4 r_s, e^-16."""
    pts, _ = _gauss_grid(A, A, 8, 3)
    a = truncated_gaussian(pts, 1.5, **STEEL, d=D, power=P, r_s=RS, path=PATH, plate=(A, A),
                           cut=4.0)
    b = moving_gaussian(pts, 1.5, **STEEL, d=D, power=P, r_s=RS, path=PATH, plate=(A, A))
    err = np.max(np.abs(a - b)) / np.max(b)
    assert err < 3 * np.exp(-16.0), f"cut 4 r_s vs the Gaussian: {err:.2e}"


def test_cold_sides_and_switch_off():
    """Odd images: T = 0 on the sides; the source on for [0, 0.5] s only, heat content
    decreasing after switch-off (the sides remove it)."""
    s = np.linspace(0.0, A, 11)
    edges = np.r_[np.c_[s, 0 * s], np.c_[s, A + 0 * s], np.c_[0 * s, s], np.c_[A + 0 * s, s]]
    kw = dict(**STEEL, d=D, power=P, r_s=RS, path=PATH, plate=(A, A), cold=True, on=(0.0, 0.5))
    T_edge = truncated_gaussian(edges, 1.5, **kw)
    T_mid = truncated_gaussian(PATH.position([0.5]), 1.5, **kw)
    assert np.max(np.abs(T_edge)) < 1e-12 * T_mid[0], (np.max(np.abs(T_edge)), T_mid)
    pts, wts = _gauss_grid(A, A, 10, 4)
    heat = [np.sum(wts * truncated_gaussian(pts, t, **kw)) for t in (0.5, 2.0, 6.0)]
    assert heat[0] > heat[1] > heat[2] > 0.0, heat


def test_disc_series_energy_and_rim():
    """Fourier-Bessel disc: T = 0 on the rim; d/dt of the heat content equals P minus the
    rim loss, and at early times the content equals P t (no loss yet)."""
    R_d, t = 0.1, 5.0
    ang = np.linspace(0.0, 2 * np.pi, 9)
    rim = disc_centred(R_d * np.c_[np.cos(ang), np.sin(ang)], 15.0, **DISC_STEEL, d=1.0,
                       power=1.0, r_s=0.01, R_d=R_d)
    assert np.max(np.abs(rim)) < 1e-15, rim
    xi, wi = np.polynomial.legendre.leggauss(40)
    edges = np.linspace(0.0, R_d, 201)
    r = ((edges[1:] + edges[:-1])[:, None] / 2 + np.diff(edges)[:, None] / 2 * xi).ravel()
    w = (np.diff(edges)[:, None] / 2 * wi).ravel() * 2 * np.pi * r
    T = disc_centred(np.c_[r, 0 * r], t, **DISC_STEEL, d=1.0, power=1.0, r_s=0.01, R_d=R_d)
    stored = DISC_STEEL["rho"] * DISC_STEEL["c"] * np.sum(w * T)
    assert abs(stored - t) < 1e-6 * t, f"stored {stored!r} vs {t}"


def _short(sid, shape=None):
    """The scene run to t = 1 s at dt = 0.01 s (time error far below the space error)."""
    from cfcore.catalogue import SceneCatalogue

    sc = SceneCatalogue().get(sid)
    time = dataclasses.replace(sc.time, end=1.0, outputs=(1.0,), dt=0.01)
    if shape is None:
        return dataclasses.replace(sc, time=time)
    src = tuple(dataclasses.replace(s, shape=shape, radius=0.5 * s.radius) for s in sc.sources)
    return dataclasses.replace(sc, time=time, sources=src)


def _errors(scene, solver, formulation, res, ref=None):
    from verification.driver.run import run_scene

    out = []
    for n in res:
        r = run_scene(scene, solver, resolution=n, formulation=formulation)
        if ref is None:
            out.append(r.errors["t=1"]["relative_l2"])
        else:
            e = r.T[-1] - ref(r.points)
            out.append(np.sqrt(np.sum(r.weights * e**2) / np.sum(r.weights * ref(r.points)**2)))
    return np.array(out)


RES = (20, 40, 80)


@pytest.mark.parametrize("sid,solver,form,floor", [
    ("square-pulsed-fourier", "fem", None, 1.8),  # measured 0.106, 0.024, 7.2e-3: 1.94
    ("disc-source-fourier", "fem", None, 1.7),  # measured 0.148, 0.043, 0.012: 1.81
    # cell-averaged source (cfcore.cell_sampling): 0.0459, 0.0121, 3.13e-3: 1.94 (point
    # samples, variant pointwise: 0.254, 0.096, 0.036: 1.41)
    ("square-pulsed-fourier", "mps", "pairwise", 1.8),
    # median-dual cells of the disc cloud: 0.0546, 0.0186, 4.72e-3: 1.77 (pointwise: 0.094,
    # 0.072, 0.034: 0.72)
    ("disc-source-fourier", "mps", "pairwise", 1.6),
])
def test_solvers_converge_to_reference(sid, solver, form, floor):
    """FEM P1 and MPS pairwise at 20, 40, 80 divisions against the reference at t = 1 s (an
    independent cross-check: a wrong reference would stall them). FEM reaches ~2, MPS
    pairwise too now that it averages the profile's jump at r_s over the lattice cells (the
    smooth control below converges at 2.1 on the same lattices)."""
    e = _errors(_short(sid), solver, form, RES)
    slope = -np.polyfit(np.log(RES), np.log(e), 1)[0]
    assert slope > floor, f"{sid} {solver} {form}: errors {e}, order {slope:.2f}"


def test_mps_smooth_control_order_two():
    """Control: square-pulsed with the catalogue's 'gaussian' (cut at 4 r_s, r_s = 1 cm), the
    reference at cut = 4 with odd images: MPS pairwise order 2 (measured 2.14)."""
    sc = _short("square-pulsed-fourier", shape="gaussian")
    s, m = sc.sources[0], sc.material
    path = PiecewiseLinearPath.from_legs(s.position, s.path)
    def ref(p):
        return truncated_gaussian(p, 1.0, m.k, m.rho, m.c, sc.domain.thickness, s.power,
                                  s.radius, path, s.on, plate=tuple(sc.domain.size), cold=True,
                                  cut=4.0)
    e = _errors(sc, "mps", "pairwise", RES, ref)
    slope = -np.polyfit(np.log(RES), np.log(e), 1)[0]
    assert slope > 1.9, f"smooth control: errors {e}, order {slope:.2f}"


@pytest.mark.parametrize("sid,until", [
    ("disc-source-fourier", None), ("square-pulsed-fourier", 15.0),
    ("square-path-fourier", 4.0), ("two-sources-fourier", 2.0), ("resendiz-plate", 44.0),
    ("fourier-edge-approach", "none"), ("square-pulsed-cattaneo", "none")])
def test_wired_scenes(sid, until):
    """The truncated-source scenes the reference fits (source inside the body; resendiz-plate
    until 44 s, where the source reaches the right edge); the Fourier edge approach would
    need ~500 images per node (alpha = 0.01 m^2/s) and is left out."""
    from cfcore.catalogue import SceneCatalogue
    from verification.exact.references import reference_for

    ref = reference_for(SceneCatalogue().get(sid))
    if until == "none":
        assert ref is None, sid
        return
    assert ref is not None, sid
    got = getattr(ref, "valid_until", None)
    assert (got is None) if until is None else abs(got - until) < 2e-3 * until, (sid, got)
