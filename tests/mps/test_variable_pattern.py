"""The T-dependent MPS matrices on their fixed patterns equal scipy's products (round-off)."""

from dataclasses import replace

import numpy as np
import pytest
import scipy.sparse as sp

from cfcore.properties import Property, StepProperties, make_material
from verification.studies import variable_study as vs
from verification.studies.variable_cf_study import CF_ENERGY


def _system(F_T: float):
    """The radiating bar of `cfvar-enthalpy` with k(T), c(T), tau(T) (F_T = 1: Fourier)."""
    scene = vs.radiation_scene(20, 0.25)
    p = vs.RADIATION
    tau = Property.parse(CF_ENERGY["tau"], "material.tau") if F_T < 1 else 0.0
    mat = make_material(scene.material.k_of_T, Property.parse("450 + 0.15*(T - 300)",
                        "material.c"), p["rho"], tau, F_T, p["T0"])
    scene = replace(scene, material=mat)
    return scene, vs.discretise(scene, "mps").system


def _scipy_matrices(scene, system, T):
    """C and K assembled as before (scipy products and bmat) from the same operators."""
    ops, mat = system.operators, scene.material
    props = StepProperties.of(mat, scene.initial.T)
    grad, div = sp.csr_matrix(ops.grad), sp.csr_matrix(ops.div)
    mean = abs(grad).sign() * 0.5
    k_e = mean @ props.k(T)
    F_T = mat.F_T if mat.has_cattaneo_flux else 1.0
    K_F = -(div @ sp.diags(F_T * k_e) @ grad) + (0 if ops.robin is None else ops.robin)
    C_T = sp.diags(mat.rho * props.c(T) * ops.mass_T.diagonal())
    if not mat.has_cattaneo_flux:
        return C_T, K_F
    mass_q = sp.csr_matrix(ops.mass_q)
    C = sp.block_diag([C_T, sp.diags(mean @ props.tau(T)) @ mass_q])
    K = sp.bmat([[K_F, div], [mass_q @ sp.diags((1 - F_T) * k_e) @ grad, mass_q]])
    return C, K


@pytest.mark.parametrize("F_T", [0.5, 1.0])
def test_newton_matrices_unchanged_to_round_off(F_T):
    scene, system = _system(F_T)
    rng = np.random.default_rng(1)
    for _ in range(3):  # the patterns are reused from call to call
        T = scene.initial.T + rng.uniform(-200.0, 400.0, system.n_T)
        u = np.concatenate([T, rng.standard_normal(system.n_q)])
        C_ref, K_ref = _scipy_matrices(scene, system, T)
        for got, want in ((system.capacity(u), C_ref), (system.conduction(u), K_ref)):
            g, w = got.toarray(), want.toarray()  # 41 unknowns: entry by entry
            rel = np.abs(g - w) / np.maximum(np.abs(w), 1e-300)
            assert g.shape == w.shape and rel.max() <= 1e-14, rel.max()
