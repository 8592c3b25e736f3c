"""The laser-film scenes (cfcore.catalogue.ch3d): energy to 1e-10, Mach 0.5, a lag that matters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue
from verification.driver.run import run_scene
from verification.studies.executor import _simplex_cells
from verification.studies.runner import field_transfer

CAT = SceneCatalogue()


def _rel(a, b, w) -> float:
    return float(np.sqrt(np.sum(w * (a - b) ** 2) / np.sum(w * b**2)))


@pytest.mark.parametrize("solver", ["mps", "fem"])
@pytest.mark.parametrize("model", ["fourier", "cattaneo"])
def test_stored_equals_injected_equals_nominal(model, solver):
    e = run_scene(CAT.get(f"laser-film-{model}"), solver, resolution=20).energy
    assert e["conservation_error"] <= 1e-10 and e["source_error"] <= 1e-10, e
    # the film absorbs 1 - e^-(alpha L) = 1 - e^-2 of the 2 W beam for 32 ms, times the
    # lateral share erf(0.5 mm / r_s), r_s = w / sqrt(2), across the 1 mm wide film (x: 1 - 2e-9)
    share = (1.0 - math.exp(-2.0)) * math.erf(0.0005 * math.sqrt(2.0) / 0.0002)
    assert abs(e["nominal"] / (2.0 * 0.032 * share) - 1.0) < 1e-8, e


def test_thermal_mach_is_one_half():
    (mach,) = CAT.get("laser-film-cattaneo").mach_numbers()
    assert abs(mach - 0.5) < 1e-3, mach


def test_the_lag_matters_beyond_the_discretisation_error():
    """Fourier vs Cattaneo differ by far more than MPS vs FEM (measured at 20: 7.8e-2 vs
    3.3e-2 for Cattaneo; at 40: 7.5e-2 vs 8.4e-3)."""
    runs = {(m, s): run_scene(CAT.get(f"laser-film-{m}"), s, resolution=20)
            for m in ("fourier", "cattaneo") for s in ("mps", "fem")}
    w = runs["fourier", "mps"].weights
    lag = _rel(runs["cattaneo", "mps"].T[-1], runs["fourier", "mps"].T[-1], w)
    fem = runs["cattaneo", "fem"]
    fields = {"points": fem.points, "cells": _simplex_cells(fem.cells, 3)}
    fem_on_mps = field_transfer(fields, runs["cattaneo", "mps"].points) @ fem.T[-1]
    disc = _rel(runs["cattaneo", "mps"].T[-1], fem_on_mps, w)
    assert lag > 2.0 * disc and runs["cattaneo", "mps"].T[-1].max() > runs[
        "fourier", "mps"].T[-1].max(), f"lag {lag:.3e}, MPS-FEM {disc:.3e}"
