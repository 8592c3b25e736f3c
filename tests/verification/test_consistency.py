"""2D/3D thin-plate consistency (verification.studies.consistency): holds for the catalogue
pair, fails for a 3D plate with a doubled source."""

from __future__ import annotations

from dataclasses import replace

import pytest

from cfcore.catalogue import SceneCatalogue
from verification.driver.run import run_scene
from verification.studies.consistency import plate_difference, within_discretisation

CAT = SceneCatalogue()


def _fields(r) -> dict:
    out = {"points": r.points, "weights": r.weights, "T": r.T}
    if r.cells:
        from verification.studies.executor import _simplex_cells

        out["cells"] = _simplex_cells(r.cells, r.points.shape[1])
    return out


def _row(scene3d, solver: str, n: int = 20) -> dict:
    form = "pairwise" if solver == "mps" else None
    r2 = run_scene(CAT.get("thin-plate-2d"), solver, resolution=n, formulation=form)
    r3 = run_scene(scene3d, solver, resolution=n, formulation=form)
    d = plate_difference(_fields(r3), _fields(r2), scene3d.domain.size[2])
    return {"resolution": n, "error": d, "error_2d": r2.errors["relative_l2"],
            "error_3d": r3.errors["relative_l2"]}


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_thin_plate_agrees_within_the_discretisation_error(solver):
    row = _row(CAT.get("thin-plate-3d"), solver)
    ok, text = within_discretisation([row])
    assert ok, text
    bound = 1e-12 if solver == "mps" else 2e-3  # measured 1.38e-15, 1.40e-3 at 20
    assert row["error"] <= bound, text


@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_a_doubled_3d_source_fails_the_check(solver):
    scene = CAT.get("thin-plate-3d")
    doubled = replace(scene, sources=tuple(replace(s, power=2.0 * s.power)
                                           for s in scene.sources))
    row = _row(doubled, solver)
    ok, text = within_discretisation([row])
    assert not ok and row["error"] > 0.5, text  # d_23 ~ 1 (T doubles)
