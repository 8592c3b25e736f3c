"""SceneBuilder.region: several materials from Python, checked like the scene file."""

from __future__ import annotations

import pytest

from cfcore.scene import SceneError
from verification.driver.api import SceneBuilder, Simulation


def slab() -> SceneBuilder:
    return (SceneBuilder("api-slab").material(k=1.0, rho=1.0, c=1.0).interval(1.0)
            .boundary("left", "temperature", value=1.0)
            .boundary("right", "temperature", value=0.0)
            .time(0.01, 1e-3).discretization(resolution=20, formulation="pairwise"))


def test_region_builds_and_runs():
    scene = slab().region("coat", box=[[0.4], [1.0]], k=5.0, rho=0.5).build()
    assert scene.regions[0].k == 5.0 and scene.regions[0].rho == 0.5
    assert Simulation(scene).run() is not None


def test_region_keys_checked_at_once_and_values_at_build():
    with pytest.raises(SceneError, match="unknown key 'regions\\[0\\].kappa'"):
        slab().region("coat", box=[[0.4], [1.0]], kappa=5.0)
    with pytest.raises(SceneError, match="reaches outside the interval"):
        slab().region("coat", box=[[0.4], [1.5]], k=5.0).build()
