"""Per-dof C/F system (cfcore.region_system): a region covering the whole domain with a
C-flux reproduces the homogeneous C/F run; Fourier regions carry no qC; energy closes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore.material import Material
from cfcore.region_system import Coefficients
from cfcore.regions import Region
from verification.driver.run import run_scene
from verification.studies.layered_study import region_scene


def test_fourier_flux_dofs_carry_no_relaxing_flux():
    mats = (Material(1.0, 1.0, 1.0), Material(2.0, 1.0, 1.0, 0.1, 0.25))
    co = Coefficients.from_materials(np.eye(2), mats, np.array([0, 1, 1]))
    assert co.cattaneo
    assert np.allclose(co.k_F, [1.0, 0.5, 0.5]) and np.allclose(co.k_C, [0.0, 1.5, 1.5])
    assert np.allclose(co.tau, [0.1, 0.1, 0.1])


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_whole_domain_region_with_a_c_flux_is_the_homogeneous_run(solver):
    """Base Fourier, one region = the whole plate with tau, F_T (and k, rho, c): the same
    temperatures as the scene whose base material is that region's."""
    scene = region_scene("regions-bead-plate")
    mat = Material(4.0, 3.0, 2.0, 0.05, 0.3)
    whole = Region("all", ((0.0, 0.0), (1.0, 0.5)), k=4.0, rho=3.0, c=2.0, tau=0.05, F_T=0.3)
    with_region = replace(scene, regions=(whole,))
    homogeneous = replace(scene, material=mat, regions=())
    a = run_scene(with_region, solver=solver, resolution=20)
    b = run_scene(homogeneous, solver=solver, resolution=20)
    diff = np.abs(a.T[-1] - b.T[-1]).max() / np.abs(b.T[-1]).max()
    assert diff < 1e-10, f"{solver}: relative difference {diff:.3e}"
    assert a.energy["conservation_error"] < 1e-12, a.energy


@pytest.mark.parametrize("solver", ["mps", "fem"])
@pytest.mark.parametrize("over", [{"tau": 0.01, "F_T": 0.0}, {"tau": 0.01, "F_T": 0.5}])
def test_cattaneo_bead_conserves_energy(solver, over):
    scene = region_scene("regions-bead-plate")
    scene = replace(scene, regions=(replace(scene.regions[0], **over),))
    e = run_scene(scene, solver=solver, resolution=20).energy
    assert e["conservation_error"] < 1e-12 and e["source_error"] < 1e-12, e
