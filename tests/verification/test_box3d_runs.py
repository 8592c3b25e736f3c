"""3D scenes (cfcore.catalogue.ch3d): MPS and FEM against the box image sum, stored energy.

Measured (loaded 2-core machine, dt = 0.02 s Gear, relative weighted L2 at t = 1 s against
`verification.exact.box3d`): goldak-check MPS pairwise 1.24e-1, 2.02e-2, 5.85e-3 and FEM P1
7.34e-2, 2.05e-2, 5.46e-3 at resolutions 20, 40, 80 (resolution 80: MPS 69 s, FEM 337 s);
gaussian-block at 80: MPS 6.51e-3 (59 s), FEM 6.03e-3 (149 s).
"""

from __future__ import annotations

import numpy as np
import pytest

from cfcore.catalogue import SceneCatalogue
from cfcore.norms import observed_order
from verification.driver.run import run_scene

CAT = SceneCatalogue()
P_T = 200.0 * 1.0  # every 3D scene: 200 W for 1 s


@pytest.mark.parametrize("sid", ["goldak-check", "goldak-weld-cattaneo"])
@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_stored_energy_is_power_times_time(sid, solver):
    r = run_scene(CAT.get(sid), solver, resolution=20)
    stored = r.energy["stored"]
    assert abs(stored / P_T - 1.0) < 1e-6, f"{sid} {solver}: stored {stored!r} J vs P t {P_T}"


@pytest.mark.parametrize("solver, bound", [("mps", 2.5e-2), ("fem", 2.5e-2)])
def test_goldak_check_converges_to_the_image_sum(solver, bound):
    """Resolutions 20, 40: second order (measured MPS 2.61, FEM 1.84), error at 40 near the
    measured 2.0e-2; the 2e-2 bound of the issue is met at resolution 80 (slow test)."""
    errs = [run_scene(CAT.get("goldak-check"), solver, resolution=n).errors["relative_l2"]
            for n in (20, 40)]
    order = observed_order(1.0 / np.array([20.0, 40.0]), np.array(errs))
    assert order >= 1.7 and errs[-1] <= bound, f"{solver}: errors {errs}, order {order:.2f}"


@pytest.mark.slow
@pytest.mark.parametrize("sid", ["goldak-check", "gaussian-block"])
@pytest.mark.parametrize("solver", ["mps", "fem"])
def test_resolution_80_meets_the_issue_bound(sid, solver):
    r = run_scene(CAT.get(sid), solver, resolution=80)
    err = r.errors["relative_l2"]
    assert err <= 2e-2, f"{sid} {solver} at 80: relative L2 {err:.3e}"
    assert abs(r.energy["stored"] / P_T - 1.0) < 1e-6, r.energy
