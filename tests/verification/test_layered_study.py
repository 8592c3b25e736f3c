"""Several materials, the issue's check: the two-layer slab converges at order >= 1.9 (FEM)
and >= 1.8 (MPS) against its exact series, by interface placement; the weld bead's energy
closes with per-region rho c. Gates from verification.matrix.region_studies."""

from __future__ import annotations

import numpy as np
import pytest

from verification.executor import execute
from verification.matrix import energy_studies, region_studies
from verification.studies import run_error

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
