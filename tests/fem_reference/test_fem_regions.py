"""Primal FEM with per-element properties (fem_reference.regions): exact steady layers on
aligned meshes, the centroid rule off them, energy with per-region rho c, dual refused."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore.scene import SceneError
from cfcore.system import build_cf_system
from fem_reference.discretise import discretise
from verification.driver.run import run_scene, solve_steady
from verification.studies.layered_study import region_scene


def slab(a: float):
    scene = region_scene("regions-slab-node")
    return replace(scene, regions=(replace(scene.regions[0], box=((a,), (1.0,))),),
                   time=replace(scene.time, steady=True))


def steady_exact(x, a, k1=1.0, k2=5.0):
    q = 1.0 / (a / k1 + (1.0 - a) / k2)
    return np.where(x <= a, 1.0 - q * x / k1, q * (1.0 - x) / k2)


@pytest.mark.parametrize("lumped", [False, True])
def test_steady_layers_exact_on_an_aligned_mesh(lumped):
    d = discretise(slab(0.4), resolution=20, lumped=lumped)
    T = d.system.temperature(solve_steady(d.system))
    err = np.abs(T - steady_exact(d.points[:, 0], 0.4)).max()
    assert err < 1e-12, f"max error {err:.3e}"


def test_off_mesh_interface_moves_to_the_centroid_face():
    """a = 0.4123 at 20 elements: the element [0.40, 0.45] has its centroid in layer 2, so
    the discrete interface is x = 0.40 and the steady solution is that slab's, exactly."""
    d = discretise(slab(0.4123), resolution=20)
    T = d.system.temperature(solve_steady(d.system))
    x = d.points[:, 0]
    assert np.abs(T - steady_exact(x, 0.40)).max() < 1e-12
    assert np.abs(T - steady_exact(x, 0.4123)).max() > 1e-3


def strip(k2: float = 5.0):
    scene = region_scene("regions-strip-node")
    return replace(scene, regions=(replace(scene.regions[0], k=k2),),
                   time=replace(scene.time, steady=True))


@pytest.mark.parametrize("k2", [5.0, 0.2])
def test_dual_steady_layers_at_the_cells(k2):
    """Steady strip with the dual mixed FEM: the RT0 flux is constant, so the P0 cell values
    are the exact piecewise-linear profile at the centroids (to round-off); without the
    1/k_K weighting of the flux mass (one material) they are far off."""
    from fem_reference.dual import dual_system

    d = discretise(strip(k2), resolution=20, formulation="dual")
    mesh = d.basis_T.mesh
    x = mesh.p[0, mesh.t].mean(axis=0)
    T = d.system.temperature(solve_steady(d.system))
    err = np.abs(T - steady_exact(x, 0.4, k2=k2)).max()
    assert err < 1e-10, f"k2 = {k2}: max error {err:.3e}"
    one = dual_system(d.operators, d.system.material)  # k = 1 everywhere: not the layers
    wrong = np.abs(one.temperature(solve_steady(one)) - steady_exact(x, 0.4, k2=k2)).max()
    assert wrong > 1e-2, f"unweighted flux mass: max error {wrong:.3e}"


def test_dual_with_a_relaxing_region_refused_in_one_line():
    scene = region_scene("regions-strip-node")
    scene = replace(scene, regions=(replace(scene.regions[0], tau=0.01, F_T=0.5),))
    with pytest.raises(SceneError) as err:
        discretise(scene, resolution=10, formulation="dual")
    assert "Fourier" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("element", ["P1", "P2"])
def test_regions_without_overrides_reproduce_the_homogeneous_system(element):
    scene = region_scene("regions-bead-plate")
    scene = replace(scene, material=replace(scene.material, tau=0.05, F_T=0.3),
                    regions=(replace(scene.regions[0], k=None, rho=None, c=None),))
    d = discretise(scene, resolution=10, element=element)
    ref = build_cf_system(d.operators, scene.material)
    for name in ("M", "K"):
        diff = abs(getattr(d.system, name) - getattr(ref, name)).max()
        assert diff < 1e-12, f"{name} differs by {diff:.3e}"


def test_bead_energy_and_element_counts():
    scene = region_scene("regions-bead-plate")
    r = run_scene(scene, solver="fem")
    e = r.energy
    assert e["conservation_error"] < 1e-12 and e["source_error"] < 1e-12, e
    d = discretise(scene, resolution=20)
    # bead [0.3, 0.7] x [0.3, 0.5] on a 20 x 10 grid of squares, two triangles each
    assert "elements [64]" in " ".join(d.info["notes"]), d.info["notes"]


def test_gmsh_physical_group_region(tmp_path):
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate, steady_exact

    scene = scene_from_dict(coated_plate(tmp_path), base_dir=tmp_path)
    d = discretise(scene)
    T = d.system.temperature(solve_steady(d.system))
    err = np.abs(T - steady_exact(d.points[:, 1])).max()
    assert err < 1e-10, f"coated plate (group 'coating'): max error {err:.3e}"


def test_unknown_group_is_a_one_line_error(tmp_path):
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate

    scene = scene_from_dict(coated_plate(tmp_path, group="paint"), base_dir=tmp_path)
    with pytest.raises(SceneError) as err:
        discretise(scene)
    assert "no physical group 'paint'" in str(err.value) and "\n" not in str(err.value)
