"""A scene as the march's inputs: the C/F system, u0 (T0 and zero fluxes), dt, the scheme
and the probe matrix (shared by the fast-path tests of tests/cfcore)."""

from __future__ import annotations

import numpy as np

from cfcore.presets import first_order_scheme
from cfcore.system import build_cf_system
from mps import discretise


def march_inputs(sc):
    """(system, u0, dt, scheme, probe matrix) of scene `sc`, discretised by MPS."""
    d = discretise(sc)
    system = build_cf_system(d.operators, sc.material)
    n_q = system.M.shape[0] - len(d.initial_T)
    return system, np.concatenate([d.initial_T, np.zeros(n_q)]), sc.time.dt, \
        first_order_scheme(sc.integrator), d.probe_matrix
