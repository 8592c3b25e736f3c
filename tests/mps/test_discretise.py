"""mps.discretise end to end: the erf bar with the GS4 stepper, probes, fluxes, frame checks."""

import dataclasses

import numpy as np
import pytest
from scipy.special import erfc

import mps
from cfcore.gs4 import GS4FirstOrder
from cfcore.march import integrate
from cfcore.material import Material
from cfcore.scene import (
    Boundary,
    DiscretizationChoice,
    Domain,
    Leg,
    Scene,
    SceneError,
    Source,
    TimeSettings,
)
from cfcore.system import build_cf_system


def _erf_bar_exact(x, t, L=1.0, alpha=10.0, Ts=100.0):
    """Finite bar, T(0) = Ts, insulated at L: image sum of erfc (docs/references.md#erf)."""
    s = 2.0 * np.sqrt(alpha * t)
    return Ts * sum((-1) ** k * (erfc((2 * k * L + x) / s) + erfc((2 * (k + 1) * L - x) / s))
                    for k in range(6))


@pytest.mark.parametrize("formulation", ["collocated", "pairwise", "pairwise-upwind"])
@pytest.mark.parametrize("r_e", [2.1, 1.05])
def test_erf_bar_relative_l2(formulation, r_e):
    sc = Scene("erf", "erf", Material(10.0, 1.0, 1.0), Domain("interval", (1.0,)),
               boundaries=(Boundary("left", "temperature", 100.0),
                           Boundary("right", "insulated")),
               time=TimeSettings(0.005, 2.5e-4),
               discretization=DiscretizationChoice(resolution=400))
    d = mps.discretise(sc, formulation=formulation, kernel_radius=r_e)
    assert d.info["n_particles"] == 401 and abs(d.info["h"] - 0.0025) < 1e-15
    traj = integrate(build_cf_system(d.operators, sc.material),
                     GS4FirstOrder.from_spectral_radii(0.0, 0.0), 2.5e-4, 20, d.initial_T)
    T = traj.states[-1][:401]
    exact = _erf_bar_exact(d.points[:, 0], traj.times[-1])
    err = np.sqrt(np.sum(d.weights * (T - exact) ** 2) / np.sum(d.weights * exact**2))
    assert err < 1e-3, err


def _plate(**kw):
    return Scene("p", "p", Material(3.0, 2.0, 1.5, tau=0.1, F_T=0.3),
                 Domain("rectangle", (1.0, 0.6), thickness=0.02),
                 time=TimeSettings(1.0, 0.1, probes=((0.33, 0.21), (0.9, 0.55))), **kw)


@pytest.mark.parametrize("formulation", ["collocated", "pairwise"])
def test_probes_weights_and_flux_reconstruction(formulation):
    sc = _plate(discretization=DiscretizationChoice(resolution=20, formulation=formulation))
    d = mps.discretise(sc)
    assert abs(d.weights.sum() - 0.6 * 0.02) < 1e-14
    a = np.array([1.5, -0.7])
    T = d.points @ a + 4.0
    probes = np.array(sc.time.probes)
    assert np.abs(d.probe_matrix @ T - (probes @ a + 4.0)).max() < 1e-12
    q = -sc.material.k * (d.operators.grad @ T)  # total flux of a linear field, flux space
    qp = d.flux_at_points(q)
    assert qp.shape == (d.points.shape[0], 2)
    interior = np.all((d.points > 1e-9) & (d.points < [1.0 - 1e-9, 0.6 - 1e-9]), axis=1)
    assert np.abs(qp[interior] + sc.material.k * a).max() < 1e-12


def test_plane_pulse_in_initial_temperature():
    sc = Scene("pp", "pp", Material(1.0, 1.0, 1.0), Domain("interval", (0.5,)),
               sources=(Source("plane-pulse", 2.0, (0.0,)),))
    d = mps.discretise(sc, resolution=50)
    assert abs(np.sum(d.weights * d.initial_T) - 2.0) < 1e-12


def test_source_frame_advection_and_refusals():
    mat = Material(1.0, 1.0, 1.0, tau=0.5, F_T=0.0)  # c_T = sqrt2
    leg = (Leg(2.0, (0.5, 0.0)),)
    sc = Scene("f", "f", mat, Domain("rectangle", (1.0, 0.5)),
               sources=(Source("gaussian", 1.0, (0.2, 0.25), radius=0.05, path=leg),),
               time=TimeSettings(1.0, 0.1),
               discretization=DiscretizationChoice(resolution=20, frame="source"))
    d = mps.discretise(sc)
    # v . grad of a linear field is exact: advect_T T = V (v . a)
    T = 2.0 * d.points[:, 0] - d.points[:, 1]
    assert np.abs(d.operators.advect_T @ T - d.weights * 1.0).max() < 1e-12
    # the source is held at its start: its heat stays put
    assert np.allclose(d.operators.load_T(0.0), d.operators.load_T(0.9))
    fast = Scene("f", "f", mat, sc.domain,
                 sources=(Source("gaussian", 1.0, (0.2, 0.25), radius=0.05,
                                 path=(Leg(2.0, (3.0, 0.0)),)),),
                 time=sc.time, discretization=sc.discretization)
    with pytest.raises(SceneError, match="subsonic"):
        mps.discretise(fast)


def test_unknown_side_is_an_error():
    sc = _plate(boundaries=(Boundary("outer", "insulated"),))
    with pytest.raises(SceneError, match="outer"):
        mps.discretise(sc, resolution=10)



@pytest.mark.parametrize("domain", ["rectangle", "disc"])
@pytest.mark.parametrize("formulation", ["collocated", "pairwise", "pairwise-upwind"])
def test_probe_at_a_particle_reads_the_particle(domain, formulation):
    """The probe map interpolates: at a particle it returns that particle's value (the
    linear MLS fit it replaces read -8.7 % at disc-source-fourier's source peak)."""
    shape = Domain("rectangle", (1.0, 0.6)) if domain == "rectangle" else Domain("disc",
                                                                                 radius=0.1)
    sc = Scene("p", "p", Material(3.0, 2.0, 1.5, tau=0.1, F_T=0.3), shape,
               time=TimeSettings(1.0, 0.1),
               discretization=DiscretizationChoice(resolution=20, formulation=formulation))
    points = mps.discretise(sc).points
    idx = np.random.default_rng(3).choice(len(points), 25, replace=False)
    sc = dataclasses.replace(sc, time=TimeSettings(1.0, 0.1, probes=tuple(map(tuple,
                                                                            points[idx]))))
    d = mps.discretise(sc)
    T = np.random.default_rng(4).random(len(points))
    err = np.abs(d.probe_matrix @ T - T[idx]).max()
    assert err < 1e-9, f"{domain} {formulation}: probe at particles off by {err:.3e}"


def test_local_probe_matrix_interpolates_linear_fields():
    """Above LOCAL_PROBE_TRIANGULATION particles the probe rows come from a local
    triangulation: linear fields exact, coincident probes take their particle's value,
    others convex weights on nearby particles."""
    from mps.discretise import LOCAL_PROBE_TRIANGULATION, probe_matrix

    m = 240
    axis = np.linspace(0.0, 1.0, m)
    points = np.stack(np.meshgrid(axis, axis, indexing="ij"), -1).reshape(-1, 2)
    assert len(points) > LOCAL_PROBE_TRIANGULATION
    rng = np.random.default_rng(5)
    probes = np.concatenate([rng.uniform(0.0, 1.0, (40, 2)), points[[0, 777, 30000]]])
    P = probe_matrix(points, probes)
    f = 2.0 * points[:, 0] - 3.0 * points[:, 1] + 1.0
    want = 2.0 * probes[:, 0] - 3.0 * probes[:, 1] + 1.0
    worst = float(np.abs(P @ f - want).max())
    assert worst < 1e-12, f"linear field at the probes: {worst:.2e}"
    for row, j in zip(range(40, 43), [0, 777, 30000]):
        assert P[row].nnz == 1 and P[row, j] == 1.0, P[row]
    assert P.data.min() >= -1e-10 and np.allclose(P.sum(axis=1), 1.0), P.data.min()
    reach = max(float(np.abs(points[P.indices[P.indptr[i]:P.indptr[i + 1]]] - probes[i]).max())
                for i in range(40))
    assert reach < 2.0 / (m - 1), f"a probe row uses a particle {reach:.3g} away"
