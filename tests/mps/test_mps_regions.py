"""Pairwise MPS with several materials (mps.regions): series conductances, harmonic mean on
a Voronoi face, exact steady layers, per-region energy, collocated refused."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore.scene import SceneError
from cfcore.system import build_cf_system
from mps.discretise import discretise
from verification.driver.run import run_scene, solve_steady
from verification.studies.layered_study import region_scene


def slab(a: float, steady: bool = True):
    scene = region_scene("regions-slab-node")
    region = replace(scene.regions[0], box=((a,), (1.0,)))
    return replace(scene, regions=(region,), time=replace(scene.time, steady=steady))


def steady_exact(x, a, k1=1.0, k2=5.0):
    q = 1.0 / (a / k1 + (1.0 - a) / k2)
    return np.where(x <= a, 1.0 - q * x / k1, q * (1.0 - x) / k2)


@pytest.mark.parametrize("a", [0.4, 0.45, 0.4123])  # on a particle, on a face, anywhere
def test_steady_layers_exact_at_particles(a):
    d = discretise(slab(a), resolution=20)
    T = d.system.temperature(solve_steady(d.system))
    err = np.abs(T - steady_exact(d.points[:, 0], a)).max()
    assert err < 1e-12, f"steady two-layer slab, interface {a}: max error {err:.3e}"


def test_face_edge_takes_the_harmonic_mean():
    d = discretise(slab(0.45), resolution=10)
    k_e = d.system.k_F
    assert np.allclose(sorted(set(np.round(k_e, 12))), [1.0, 2 * 1.0 * 5.0 / 6.0, 5.0])
    assert d.info["cut_edges"] == 1 and d.info["split_cells"] == 0


def test_node_interface_splits_one_cell():
    d = discretise(slab(0.4), resolution=20)
    assert d.info["cut_edges"] == 0 and d.info["split_cells"] == 1
    rcV = d.system.operators.mass_T.diagonal() * 1.0  # base rho c = 1
    i = int(np.argmin(np.abs(d.points[:, 0] - 0.4)))
    assert rcV[i] == pytest.approx(0.5 * 0.05 * (1.0 + 0.25))


def test_collocated_refused_in_one_line():
    with pytest.raises(SceneError) as err:
        discretise(slab(0.4), formulation="collocated")
    assert "pairwise" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("formulation", ["pairwise", "pairwise-upwind"])
def test_regions_without_overrides_reproduce_the_homogeneous_system(formulation):
    scene = region_scene("regions-bead-plate")
    scene = replace(scene, material=replace(scene.material, tau=0.05, F_T=0.3),
                    regions=(replace(scene.regions[0], k=None, rho=None, c=None),))
    if formulation == "pairwise-upwind":
        with pytest.raises(SceneError, match="pairwise"):
            discretise(scene, resolution=10, formulation=formulation)
        return
    d = discretise(scene, resolution=10)
    ref = build_cf_system(d.operators, scene.material)
    for name in ("M", "K"):
        diff = abs(getattr(d.system, name) - getattr(ref, name)).max()
        assert diff < 1e-12, f"{name} differs by {diff:.3e}"


def test_bead_energy_uses_the_region_heat_capacity():
    scene = region_scene("regions-bead-plate")
    r = run_scene(scene, solver="mps")
    e = r.energy
    assert e["conservation_error"] < 1e-12 and e["source_error"] < 1e-12, e
    # with the base rho c everywhere the stored energy would be far off: the bead matters
    assert scene.initial.T == 0.0 and scene.material.rho * scene.material.c == 1.0
    naive = float(np.sum(r.weights * r.T[-1]))
    assert abs(naive - e["stored"]) / e["stored"] > 0.1, (naive, e["stored"])


def test_gmsh_physical_group_region_on_a_cloud(tmp_path):
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate, steady_exact

    scene = scene_from_dict(coated_plate(tmp_path), base_dir=tmp_path)
    d = discretise(scene)
    T = d.system.temperature(solve_steady(d.system))
    err = np.abs(T - steady_exact(d.points[:, 1])).max()
    assert err < 1e-10, f"coated plate cloud (group 'coating'): max error {err:.3e}"


def test_unknown_group_is_a_one_line_error(tmp_path):
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate

    scene = scene_from_dict(coated_plate(tmp_path, group="paint"), base_dir=tmp_path)
    with pytest.raises(SceneError) as err:
        discretise(scene)
    assert "no physical group 'paint'" in str(err.value) and "\n" not in str(err.value)


def test_edge_along_an_interface_takes_the_face_average():
    """An interface on the lattice line x = 0.4 halves the faces of the edges along it."""
    scene = region_scene("regions-bead-plate")
    scene = replace(scene, regions=(replace(scene.regions[0], box=((0.4, 0.0), (1.0, 0.5))),))
    d = discretise(scene, resolution=10)
    x = d.points
    edges = d.operators.grad.tocoo()
    on_line = np.zeros(d.operators.grad.shape[0], dtype=bool)
    rows = {}
    for r, c in zip(edges.row, edges.col):
        rows.setdefault(r, []).append(c)
    for r, (i, j) in rows.items():
        on_line[r] = abs(x[i, 0] - 0.4) < 1e-12 and abs(x[j, 0] - 0.4) < 1e-12
    assert on_line.sum() == 5
    assert np.allclose(d.system.k_F[on_line], 0.5 * (1.0 + 4.0)), d.system.k_F[on_line]


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_weld_bead_example_runs_and_closes_its_energy(solver):
    from pathlib import Path

    from cfcore.scene_file import load_scene

    scene = load_scene(Path(__file__).resolve().parents[2] / "examples" / "weld-bead.toml")
    r = run_scene(scene, solver=solver)
    e = r.energy
    assert e["conservation_error"] < 1e-12 and e["source_error"] < 1e-9, e
