"""The formulation registry, the probe triangulation of large sets and the lattice check."""

import dataclasses
import sys

import numpy as np
import pytest

from cfcore.scene import Boundary, DiscretizationChoice, SceneError
from cfcore.transfer import transfer_matrix
from mps import discretise
from mps.checks import check_particles
from mps.formulations import REGISTRY, Pairwise, formulation_for, register

front = sys.modules["mps.discretise"]  # the module (the package exports the function)


def test_registry_holds_the_scene_file_formulations():
    from cfcore.scene import FORMULATIONS

    assert tuple(REGISTRY) == FORMULATIONS
    assert all(REGISTRY[name].name == name for name in REGISTRY)


@pytest.mark.parametrize("name", ["upwind", "Pairwise", "fem"])
def test_unknown_name_is_one_line_naming_the_known_ones(tiny_scene, name):
    with pytest.raises(SceneError) as err:
        discretise(tiny_scene("interval"), resolution=10, formulation=name)
    msg = str(err.value)
    assert "\n" not in msg and repr(name) in msg, msg
    assert all(known in msg for known in REGISTRY), msg


def test_a_registered_formulation_is_found_by_name(tiny_scene):
    @register
    class Halved(Pairwise):
        name = "test-halved"

        def _extra(self, s, po, edges, out):
            out.notes.append("halved")

    try:
        d = discretise(tiny_scene("interval"), resolution=10, formulation="test-halved")
        assert formulation_for("test-halved").name == "test-halved"
        assert d.info["formulation"] == "test-halved" and "halved" in d.info["notes"]
    finally:
        del REGISTRY["test-halved"]
    with pytest.raises(SceneError, match="test-halved"):
        formulation_for("test-halved")


def test_variant_complaint_comes_before_an_unknown_name(tiny_scene):
    sc = tiny_scene("interval")
    sc = dataclasses.replace(sc, discretization=DiscretizationChoice(variant="raw"))
    with pytest.raises(SceneError, match="collocated arrangement, got formulation 'nope'"):
        discretise(sc, resolution=10, formulation="nope")


@pytest.mark.parametrize("jitter", [0.0, 0.2])
def test_local_probe_triangulation_interpolates(monkeypatch, jitter):
    """Above the threshold the probes use a local Delaunay; it stays interpolating and
    exact for linear fields, and on a generic (jittered) set it equals the full one."""
    rng = np.random.default_rng(3)
    g = np.linspace(0.0, 1.0, 41)
    pts = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    pts[:, :] += jitter * 0.025 * rng.uniform(-1, 1, pts.shape) * (0 < pts) * (pts < 1)
    probes = np.array([[0.31, 0.47], [0.5, 0.5], pts[100], [0.013, 0.991]])
    monkeypatch.setattr(front, "LOCAL_PROBE_TRIANGULATION", 0)
    W = front.probe_matrix(pts, probes)
    assert np.allclose(W.sum(axis=1), 1.0)
    lin = 2.0 + 3.0 * pts[:, 0] - 0.5 * pts[:, 1]
    assert np.allclose(W @ lin, 2.0 + 3.0 * probes[:, 0] - 0.5 * probes[:, 1], atol=1e-12)
    assert W[2].nnz == 1 and W[2, 100] == 1.0
    assert W.min() >= -1e-12, "not interpolating: negative weight"
    if jitter:
        full = transfer_matrix(pts, probes)
        assert abs(W - full).max() < 1e-12


@pytest.mark.parametrize("r_e", [2.1, 0.9])
def test_lattice_check_matches_the_tree_check(tiny_scene, r_e):
    from mps.particles import lattice

    p = lattice(tiny_scene("rectangle").domain, 12)
    messages = []
    for spacing in (None, p.spacing):
        try:
            check_particles(p.points, p.h, r_e, "thesis", spacing=spacing)
            messages.append(None)
        except SceneError as exc:
            messages.append(str(exc))
    assert messages[0] == messages[1], messages
    assert (messages[0] is None) == (r_e > 1.0), messages


def test_pairwise_flux_reconstruction_is_built_on_first_use(tiny_scene, monkeypatch):
    import mps.formulations as forms

    calls = []
    real = forms.flux_reconstruction
    monkeypatch.setattr(forms, "flux_reconstruction",
                        lambda *a: calls.append(1) or real(*a))
    sc = tiny_scene("rectangle", tau=0.01, F_T=0.5, boundary=Boundary("all", "insulated"))
    d = discretise(sc, resolution=8, formulation="pairwise")
    assert not calls
    q = np.ones(d.operators.n_q)
    first, again = d.flux_at_points(q), d.flux_at_points(q)
    assert calls == [1] and np.array_equal(first, again) and first.shape == (81, 2)
