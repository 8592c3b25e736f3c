"""The stencil step of cfcore.lattice_step against the CSR step of cfcore.step_kernels."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from cfcore import lattice_step
from cfcore import step_kernels as kern
from cfcore.catalogue import SceneCatalogue
from cfcore.lattice_solve import lattice_form
from cfcore.march import GS4Stepper, integrate
from cfcore.presets import first_order_scheme
from cfcore.scene import Boundary, Domain, Leg, Source
from cfcore.system import build_cf_system
from mps import discretise

pytestmark = pytest.mark.skipif(not kern.AVAILABLE, reason="the stencil step is compiled")
RTOL = 1e-13  # round-off: the stencil sums K x in another order than the CSR rows


def _case(dim: int, res: int, steps: int = 30, depth: float = 1.0):
    sc = SceneCatalogue().get("square-path-fourier")
    sc = replace(sc, discretization=replace(sc.discretization, resolution=res),
                 time=replace(sc.time, end=steps * sc.time.dt, outputs=()))
    L = sc.domain.size[0]
    if dim == 2 and depth != 1.0:
        sc = replace(sc, domain=replace(sc.domain, size=(L, depth * L)))
    if dim == 3:
        srcs = tuple(Source(s.shape, s.power, (*s.position[:2], 0.5 * depth * L), s.radius,
                            tuple(Leg(leg.until, (*leg.velocity[:2], 0.0)) for leg in s.path))
                     for s in sc.sources)
        sc = replace(sc, domain=Domain("box", size=(L, L, depth * L)), sources=srcs,
                     boundaries=(Boundary("all", "insulated"),), time=replace(sc.time, probes=()))
    d = discretise(sc, formulation="pairwise")
    system = build_cf_system(d.operators, sc.material)
    scheme = first_order_scheme(sc.integrator)
    stepper = GS4Stepper(system, scheme, sc.time.dt, solver="lattice", steps=steps)
    return sc, d, system, scheme, stepper


CASES = {"2D 25^2": (2, 24), "2D 31 x 16": (2, 30, 30, 0.5), "3D 9^3": (3, 8),
         "3D 13 x 13 x 7": (3, 12, 30, 0.5)}


@pytest.mark.parametrize("case", sorted(CASES))
def test_stencil_rhs_equals_csr_rhs(case):
    *_, stepper = _case(*CASES[case])
    assert stepper.fused()
    ls = lattice_step.prepare(stepper)
    assert ls is not None, "the pairwise lattice's K is a Kronecker sum"
    p = stepper._packed
    rng = np.random.default_rng(1)
    u, v, R_n, R_new, w = (rng.standard_normal(len(stepper.f)) for _ in range(5))
    rate = kern.rhs_reduced(p.I, p.io, p.F, p.fo, p.work, p.wo, u, v, R_n, R_new, w, p.scal)
    m0 = stepper.solve.inner.form.shape[0]
    b_csr = (p.b.reshape(m0, -1) * ls.inv_rest).ravel()  # W_rest^-1 r, the solve's input
    b = np.full_like(b_csr, np.nan)
    rate_s = lattice_step.rhs(ls.shape, ls.c, ls.M_d, ls.inv_rest, ls.rest_j, u, v, R_n,
                              R_new, w, p.scal, b)
    err = np.abs(b - b_csr).max() / np.abs(b_csr).max()
    assert err <= RTOL, f"{case}: stencil vs CSR right-hand side {err:.3g}"
    assert abs(rate_s - rate) <= RTOL * abs(rate), (rate_s, rate)
    # the comparison can fail: one stencil coefficient off by 1e-6
    bad = np.array(ls.c)
    bad[-1] *= 1.0 + 1e-6
    lattice_step.rhs(ls.shape, bad, ls.M_d, ls.inv_rest, ls.rest_j, u, v, R_n, R_new, w,
                     p.scal, b)
    assert np.abs(b - b_csr).max() / np.abs(b_csr).max() > 1e3 * RTOL


@pytest.mark.parametrize("case", sorted(CASES))
def test_stencil_march_equals_csr_march(case):
    sc, d, system, scheme, stepper = _case(*CASES[case])
    steps = round(sc.time.end / sc.time.dt)

    def march():
        return integrate(system, scheme, sc.time.dt, steps, d.initial_T,
                         output_steps=[steps // 2, steps], probe_matrix=d.probe_matrix,
                         stepper=stepper)

    fast = march()
    assert lattice_step.of(stepper) is not None
    stepper._lattice_step = (stepper.solve, None)  # the CSR step of cfcore.step_kernels
    ref = march()
    scale = np.abs(ref.states[-1]).max()
    err = max(np.abs(a - b).max() for a, b in zip(fast.states, ref.states)) / scale
    assert err <= RTOL, f"{case}: states differ by {err:.3g} x max |T|"
    assert np.abs(fast.probes - ref.probes).max(initial=0.0) <= RTOL * scale
    assert np.allclose(fast.power, ref.power, rtol=RTOL, atol=0.0)


def test_not_a_kronecker_sum_is_refused():
    *_, stepper = _case(2, 24)
    K = stepper.K_ff.tolil()
    K[3, 4] *= 1.0 + 1e-9  # one entry off: not the lattice's
    K[4, 3] *= 1.0 + 1e-9
    assert lattice_form(K.tocsr(), positive=False) is None
    assert lattice_form(stepper.K_ff, positive=False) is not None
    assert lattice_form(stepper.K_ff) is None, "K has c_0 = 0: refused as the solve's S"


def test_a_stepper_at_another_dt_has_its_own_stencil_step():
    """`GS4Stepper.with_dt` copies the stepper: the kept stencil step (and its solve) must
    not serve the copy, whose effective matrix differs."""
    sc, d, system, scheme, stepper = _case(2, 24)
    steps = 12
    first = lattice_step.of(stepper)
    other = stepper.with_dt(0.5 * sc.time.dt)
    ls = lattice_step.of(other)
    assert ls is not None and ls.solve is other.solve.inner is not first.solve
    fresh = GS4Stepper(system, scheme, 0.5 * sc.time.dt, solver="lattice", steps=steps)
    a = integrate(system, scheme, 0.5 * sc.time.dt, steps, d.initial_T, output_steps=[steps],
                  stepper=other)
    b = integrate(system, scheme, 0.5 * sc.time.dt, steps, d.initial_T, output_steps=[steps],
                  stepper=fresh)
    err = np.abs(a.states[-1] - b.states[-1]).max() / np.abs(b.states[-1]).max()
    assert err <= RTOL, err
