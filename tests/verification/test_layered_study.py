"""Several materials, the issue's check: the two-layer slab converges at order >= 1.9 (FEM)
and >= 1.8 (MPS) against its exact series, by interface placement; the weld bead's energy
closes with per-region rho c. Gates from verification.studies.matrix_materials.region_studies."""

from __future__ import annotations

import numpy as np
import pytest

from verification.studies.executor import execute
from verification.studies.matrix import energy_studies
from verification.studies.matrix_materials import region_studies
from verification.studies.study import run_error

SPACE = region_studies()
ENERGY = [s for s in energy_studies() if s.scene.startswith("regions-")]


@pytest.mark.parametrize("study", SPACE, ids=lambda s: s.name)
def test_two_layer_slab_order(study):
    runs = [execute(spec)[0] for spec in study.specs()]
    h = np.array([r["h"] for r in runs])
    err = np.array([run_error(r, study.norm) for r in runs])
    slope = np.polyfit(np.log(h), np.log(err), 1)[0]
    if study.min_order is None:  # shown, not held: still convergent overall
        assert err[-1] < err[0], f"{study.name}: errors {err}"
        return
    assert slope >= study.min_order, f"{study.name}: order {slope:.3f}, errors {err}"
    assert err[-1] <= study.max_error, f"{study.name}: finest error {err[-1]:.3e}"


@pytest.mark.parametrize("study", ENERGY, ids=lambda s: s.name)
def test_bead_energy_against_the_scene(study):
    (spec,) = study.specs()
    e = execute(spec)[0]["energy"]
    assert e["conservation_error"] <= study.max_error, e
    assert e["source_error"] <= study.max_source_error, e
    assert e["nominal"] == pytest.approx(1.0 * 0.02, rel=1e-12)  # P t (W through the plate)


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_coated_plate_on_gmsh_groups_against_the_layered_series(solver, tmp_path):
    """The coated plate (gmsh physical groups, insulated sides) is a layered slab in y:
    relative L2 at t = 0.02 against the series, 10-80 divisions. Measured: MPS cloud
    5.35e-3, 4.16e-3, 6.89e-4, 1.63e-4 (finest pairs 2.59, 2.08); FEM 1.70e-2, 5.45e-3,
    1.30e-3, 3.25e-4 (2.07, 2.00)."""
    from cfcore.scene_file import scene_from_dict
    from tests.coating_geo import coated_plate
    from verification.driver.run import run_scene
    from verification.exact.layered_slab import LayeredSlab

    d = coated_plate(tmp_path)
    d["time"] = {"end": 0.02, "dt": 1e-4}
    scene = scene_from_dict(d, base_dir=tmp_path)
    slab = LayeredSlab((0.0, 0.4, 0.5), (1.0, 0.2), (1.0, 2.0), 0.0, 1.0, 0.0, 40.0 / 0.02)
    errs = []
    for n in (20, 40, 80):
        r = run_scene(scene, solver=solver, resolution=n)
        exact = slab(r.points[:, 1], 0.02)
        e = r.T[-1] - exact
        errs.append(np.sqrt(np.sum(r.weights * e**2) / np.sum(r.weights * exact**2)))
    order = np.log(errs[-2] / errs[-1]) / np.log(2.0)
    assert order >= 1.8, f"{solver}: errors {errs}, finest-pair order {order:.3f}"
